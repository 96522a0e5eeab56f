//! Affine forms: every operation encloses the real function it models (random formulas over
//! three symbols, checked at random points of the box and at its vertices, in exact rational
//! arithmetic), order reduction only widens, and a rotation applied 50 times keeps the exact
//! spread where interval arithmetic wraps.

use interval::{Affine, Interval};
use num_rational::BigRational;
use num_traits::{Signed, ToPrimitive, Zero};
use proptest::prelude::*;

type Q = BigRational;
type Form = Affine<8>;

/// A formula over the symbols `θ0, θ1, θ2`.
#[derive(Clone, Debug)]
enum Formula {
    Sym(usize),
    Const(f64),
    Add(Box<Formula>, Box<Formula>),
    Sub(Box<Formula>, Box<Formula>),
    Mul(Box<Formula>, Box<Formula>),
    Div(Box<Formula>, Box<Formula>),
    Neg(Box<Formula>),
    Scale(Box<Formula>, f64),
    Shift(Box<Formula>, f64),
    /// `f + y` with `y` anywhere in `[lo, hi]`; the point check uses `lo + t·(hi − lo)`.
    AddInterval(Box<Formula>, f64, f64, f64),
    /// `f · y` likewise.
    MulInterval(Box<Formula>, f64, f64, f64),
    Sqr(Box<Formula>),
    Recip(Box<Formula>),
    Sqrt(Box<Formula>),
    Sin(Box<Formula>),
    Cos(Box<Formula>),
    Tan(Box<Formula>),
    Atan(Box<Formula>),
    Clamp(Box<Formula>, f64, f64),
    Min(Box<Formula>, f64),
    Max(Box<Formula>, f64),
    /// The hull of both; the point check follows the first (`true`) or the second.
    Hull(Box<Formula>, Box<Formula>, bool),
    /// Order reduction of the single form (protected symbols, kept symbols).
    Reduce(Box<Formula>, usize, usize),
}

fn formula() -> impl Strategy<Value = Formula> {
    use Formula as F;
    let leaf = prop_oneof![(0usize..3).prop_map(F::Sym), (-3.0..3.0f64).prop_map(F::Const)];
    leaf.prop_recursive(5, 24, 2, |inner| {
        let b = |f: Formula| Box::new(f);
        prop_oneof![
            (inner.clone(), inner.clone()).prop_map(move |(x, y)| F::Add(b(x), b(y))),
            (inner.clone(), inner.clone()).prop_map(move |(x, y)| F::Sub(b(x), b(y))),
            (inner.clone(), inner.clone()).prop_map(move |(x, y)| F::Mul(b(x), b(y))),
            (inner.clone(), inner.clone()).prop_map(move |(x, y)| F::Div(b(x), b(y))),
            inner.clone().prop_map(move |x| F::Neg(b(x))),
            (inner.clone(), -2.0..2.0f64).prop_map(move |(x, s)| F::Scale(b(x), s)),
            (inner.clone(), -2.0..2.0f64).prop_map(move |(x, s)| F::Shift(b(x), s)),
            (inner.clone(), -1.0..1.0f64, 0.0..0.5f64, 0.0..=1.0f64)
                .prop_map(move |(x, lo, w, t)| F::AddInterval(b(x), lo, lo + w, t)),
            (inner.clone(), -1.5..1.5f64, 0.0..0.5f64, 0.0..=1.0f64)
                .prop_map(move |(x, lo, w, t)| F::MulInterval(b(x), lo, lo + w, t)),
            inner.clone().prop_map(move |x| F::Sqr(b(x))),
            inner.clone().prop_map(move |x| F::Recip(b(x))),
            inner.clone().prop_map(move |x| F::Sqrt(b(x))),
            inner.clone().prop_map(move |x| F::Sin(b(x))),
            inner.clone().prop_map(move |x| F::Cos(b(x))),
            inner.clone().prop_map(move |x| F::Tan(b(x))),
            inner.clone().prop_map(move |x| F::Atan(b(x))),
            (inner.clone(), -2.0..2.0f64, 0.0..2.0f64).prop_map(move |(x, lo, w)| F::Clamp(
                b(x),
                lo,
                lo + w
            )),
            (inner.clone(), -2.0..2.0f64).prop_map(move |(x, v)| F::Min(b(x), v)),
            (inner.clone(), -2.0..2.0f64).prop_map(move |(x, v)| F::Max(b(x), v)),
            (inner.clone(), inner.clone(), any::<bool>()).prop_map(move |(x, y, left)| F::Hull(
                b(x),
                b(y),
                left
            )),
            (inner, 0usize..4, 0usize..3).prop_map(move |(x, p, k)| F::Reduce(b(x), p, k)),
        ]
    })
}

/// A symbol's value: `-1`, `0`, `1` (vertices and centre) or anywhere in between.
fn coordinate() -> impl Strategy<Value = f64> {
    prop_oneof![Just(-1.0), Just(0.0), Just(1.0), -1.0..=1.0f64]
}

fn iv(lo: f64, hi: f64) -> Interval {
    Interval::new(lo, hi).expect("ordered bounds")
}

fn exact(x: f64) -> Q {
    Q::from_float(x).expect("finite")
}

/// The largest double `≤ q`.
fn down(q: &Q) -> f64 {
    let mut x = q.to_f64().unwrap_or(f64::NAN);
    if !x.is_finite() {
        return f64::NEG_INFINITY;
    }
    while exact(x) > *q {
        x = x.next_down();
    }
    x
}

/// The smallest double `≥ q`.
fn up(q: &Q) -> f64 {
    -down(&-q)
}

/// A rigorous enclosure `[lo, hi]` (exact rationals) of a real value; `None`: no information.
type Ref = Option<(Q, Q)>;

fn point(x: f64) -> Ref {
    Some((exact(x), exact(x)))
}

fn r_add(a: &Ref, b: &Ref) -> Ref {
    let ((al, ah), (bl, bh)) = (a.as_ref()?, b.as_ref()?);
    Some((al + bl, ah + bh))
}

fn r_neg(a: &Ref) -> Ref {
    let (l, h) = a.as_ref()?;
    Some((-h, -l))
}

fn r_mul(a: &Ref, b: &Ref) -> Ref {
    let ((al, ah), (bl, bh)) = (a.as_ref()?, b.as_ref()?);
    let p = [al * bl, al * bh, ah * bl, ah * bh];
    let lo = p.iter().min().cloned()?;
    let hi = p.iter().max().cloned()?;
    Some((lo, hi))
}

fn r_sqr(a: &Ref) -> Ref {
    let (l, h) = a.as_ref()?;
    if !l.is_negative() {
        Some((l * l, h * h))
    } else if !h.is_positive() {
        Some((h * h, l * l))
    } else {
        Some((Q::zero(), (l * l).max(h * h)))
    }
}

fn r_recip(a: &Ref) -> Ref {
    let (l, h) = a.as_ref()?;
    if l.is_positive() || h.is_negative() { Some((h.recip(), l.recip())) } else { None }
}

fn r_clamp(a: &Ref, lo: f64, hi: f64) -> Ref {
    let (l, h) = a.as_ref()?;
    let c = |q: &Q| {
        if lo > f64::NEG_INFINITY && *q < exact(lo) {
            exact(lo)
        } else if hi < f64::INFINITY && *q > exact(hi) {
            exact(hi)
        } else {
            q.clone()
        }
    };
    Some((c(l), c(h)))
}

/// `f` of a rational enclosure, through an outward `f64` interval and the crate's `f`.
fn r_apply(a: &Ref, f: impl Fn(Interval) -> Result<Interval, interval::IntervalError>) -> Ref {
    let (l, h) = a.as_ref()?;
    let x = Interval::new(down(l), up(h)).ok()?;
    let y = f(x).ok()?;
    y.is_bounded().then(|| (exact(y.lo()), exact(y.hi())))
}

/// The point `lo + t·(hi − lo)` of `[lo, hi]`.
fn pick(lo: f64, hi: f64, t: f64) -> f64 {
    (lo + t * (hi - lo)).clamp(lo, hi)
}

/// The form's set at `eps`, exactly: `c + Σ aᵢ·epsᵢ ± e` (`None` for the entire line).
fn exact_set(f: &Form, eps: &[f64; 8]) -> Option<(Q, Q)> {
    if f.is_entire() {
        return None;
    }
    let mut v = exact(f.center());
    for (a, x) in f.coeffs().iter().zip(eps) {
        v += exact(*a) * exact(*x);
    }
    let e = exact(f.error());
    Some((&v - &e, v + e))
}

struct Ctx {
    syms: [Form; 3],
    eps: [f64; 8],
    /// Nodes whose affine operation refused (a domain error) and became the constant 1.
    refused: usize,
}

/// Checks a node: the form's exact set at `eps` meets the reference enclosure of the real
/// value (for a reference without libm functions, a point: the set contains the exact value),
/// and `eval` and `range` contain the exact set.
fn check(f: &Form, r: &Ref, ctx: &Ctx, what: &Formula) -> Result<(), TestCaseError> {
    let Some((lo, hi)) = exact_set(f, &ctx.eps) else { return Ok(()) };
    let at = f.eval(&ctx.eps).expect("in the box");
    prop_assert!(exact(at.lo()) <= lo && hi <= exact(at.hi()), "eval {at} of {f:?}");
    let range = f.range();
    prop_assert!(exact(range.lo()) <= lo && hi <= exact(range.hi()), "range {range} of {f:?}");
    if let Some((rl, rh)) = r {
        prop_assert!(
            *rl <= hi && lo <= *rh,
            "{what:?} at {:?}: form {f:?} is [{}, {}] there, the value is in [{}, {}]",
            &ctx.eps[..3],
            lo.to_f64().unwrap_or(f64::NAN),
            hi.to_f64().unwrap_or(f64::NAN),
            rl.to_f64().unwrap_or(f64::NAN),
            rh.to_f64().unwrap_or(f64::NAN),
        );
    }
    Ok(())
}

/// Evaluates the formula as a form and as a reference enclosure at `ctx.eps`, checking every
/// node. An affine operation that refuses its argument (domain error) makes the node the
/// constant 1 in both evaluations.
fn run(f: &Formula, ctx: &mut Ctx) -> Result<(Form, Ref), TestCaseError> {
    use Formula as F;
    let one = || (Form::constant(1.0).expect("finite"), point(1.0));
    let or_one = |res: Result<Form, interval::IntervalError>, r: Ref, ctx: &mut Ctx| match res {
        Ok(form) => (form, r),
        Err(_) => {
            ctx.refused += 1;
            one()
        }
    };
    let out = match f {
        F::Sym(i) => {
            let s = ctx.syms[*i];
            let v = exact(s.center()) + exact(s.coeffs()[*i]) * exact(ctx.eps[*i]);
            (s, Some((v.clone(), v)))
        }
        F::Const(c) => (Form::constant(*c).expect("finite"), point(*c)),
        F::Add(a, b) | F::Sub(a, b) | F::Mul(a, b) | F::Div(a, b) | F::Hull(a, b, _) => {
            let (fa, ra) = run(a, ctx)?;
            let (fb, rb) = run(b, ctx)?;
            match f {
                F::Add(..) => (fa.add(&fb), r_add(&ra, &rb)),
                F::Sub(..) => (fa.sub(&fb), r_add(&ra, &r_neg(&rb))),
                F::Mul(..) => (fa.mul(&fb), r_mul(&ra, &rb)),
                F::Div(..) => or_one(fa.div(&fb), r_mul(&ra, &r_recip(&rb)), ctx),
                F::Hull(_, _, left) => (fa.hull(&fb), if *left { ra } else { rb }),
                _ => unreachable!("binary nodes only"),
            }
        }
        F::Neg(a) => {
            let (fa, ra) = run(a, ctx)?;
            (fa.neg(), r_neg(&ra))
        }
        F::Scale(a, s) => {
            let (fa, ra) = run(a, ctx)?;
            (fa.scale(*s), r_mul(&ra, &point(*s)))
        }
        F::Shift(a, s) => {
            let (fa, ra) = run(a, ctx)?;
            (fa.shift(*s), r_add(&ra, &point(*s)))
        }
        F::AddInterval(a, lo, hi, t) => {
            let (fa, ra) = run(a, ctx)?;
            (fa.add_interval(iv(*lo, *hi)), r_add(&ra, &point(pick(*lo, *hi, *t))))
        }
        F::MulInterval(a, lo, hi, t) => {
            let (fa, ra) = run(a, ctx)?;
            (fa.mul_interval(iv(*lo, *hi)), r_mul(&ra, &point(pick(*lo, *hi, *t))))
        }
        F::Sqr(a) => {
            let (fa, ra) = run(a, ctx)?;
            (fa.sqr(), r_sqr(&ra))
        }
        F::Recip(a) => {
            let (fa, ra) = run(a, ctx)?;
            or_one(fa.recip(), r_recip(&ra), ctx)
        }
        F::Sqrt(a) => {
            let (fa, ra) = run(a, ctx)?;
            // The real value is ≥ 0 where the form's range is (its check above passed).
            let ra = ra.map(|(l, h)| (l.max(Q::zero()), h));
            or_one(fa.sqrt(), r_apply(&ra, Interval::sqrt), ctx)
        }
        F::Sin(a) => {
            let (fa, ra) = run(a, ctx)?;
            (fa.sin(), r_apply(&ra, |x| Ok(x.sin())))
        }
        F::Cos(a) => {
            let (fa, ra) = run(a, ctx)?;
            (fa.cos(), r_apply(&ra, |x| Ok(x.cos())))
        }
        F::Tan(a) => {
            let (fa, ra) = run(a, ctx)?;
            or_one(fa.tan(), r_apply(&ra, Interval::tan), ctx)
        }
        F::Atan(a) => {
            let (fa, ra) = run(a, ctx)?;
            (fa.atan(), r_apply(&ra, |x| Ok(x.atan())))
        }
        F::Clamp(a, lo, hi) => {
            let (fa, ra) = run(a, ctx)?;
            (fa.clamp(*lo, *hi).expect("valid bounds"), r_clamp(&ra, *lo, *hi))
        }
        F::Min(a, v) => {
            let (fa, ra) = run(a, ctx)?;
            (fa.min_scalar(*v).expect("valid bound"), r_clamp(&ra, f64::NEG_INFINITY, *v))
        }
        F::Max(a, v) => {
            let (fa, ra) = run(a, ctx)?;
            (fa.max_scalar(*v).expect("valid bound"), r_clamp(&ra, *v, f64::INFINITY))
        }
        F::Reduce(a, protected, keep) => {
            let (mut fa, ra) = run(a, ctx)?;
            Affine::reduce(std::slice::from_mut(&mut fa), *protected, *keep);
            (fa, ra)
        }
    };
    check(&out.0, &out.1, ctx, f)?;
    Ok(out)
}

fn setup(ranges: [(f64, f64); 3], eps: [f64; 3]) -> Ctx {
    let syms = [0, 1, 2].map(|i| {
        let (lo, w) = ranges[i];
        Form::symbol(i, iv(lo, lo + w)).expect("valid symbol")
    });
    let mut full = [0.0; 8];
    full[..3].copy_from_slice(&eps);
    Ctx { syms, eps: full, refused: 0 }
}

fn ranges() -> impl Strategy<Value = [(f64, f64); 3]> {
    [(-3.0..3.0f64, 0.0..2.0f64), (-3.0..3.0f64, 0.0..2.0f64), (-3.0..3.0f64, 0.0..2.0f64)]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(4096))]

    /// At a point `ε` of the box (vertices and centre included), for random formulas and
    /// symbol ranges, at every node of the formula: the form's exact set at `ε` (rational
    /// arithmetic) meets a rigorous enclosure of the real value there. Without libm functions
    /// below the node, that enclosure is the exact value, so the set must contain it (one
    /// rounding left out of an error term fails this); `sin`, `cos`, `tan`, `atan`, `sqrt` are
    /// enclosed by the crate's interval functions of a tight enclosure of their argument, a few
    /// ulps wide. (Containing that whole interval is not implied by soundness: `x − x` is
    /// exactly 0 as a form but ±the argument's width in interval arithmetic.) A window around
    /// the root's value then must meet `intersect_interval` of the root likewise.
    #[test]
    fn every_operation_encloses_the_function(
        f in formula(),
        ranges in ranges(),
        eps in [coordinate(), coordinate(), coordinate()],
        (w0, w1) in (0.0..1.0f64, 0.0..1.0f64),
    ) {
        let mut ctx = setup(ranges, eps);
        let (form, r) = run(&f, &mut ctx)?;
        if let Some((lo, hi)) = &r {
            let x = iv(down(lo) - w0, up(hi) + w1);
            let cut = form.intersect_interval(x);
            prop_assert!(cut.is_some(), "{f:?}: {form:?} misses {x}, which holds its value");
            check(&cut.expect("some"), &r, &ctx, &f)?;
        }
    }

    /// Order reduction of a family of forms sharing symbols only widens each form's set at
    /// every point, and leaves the protected symbols' coefficients as they were.
    #[test]
    fn reduction_only_widens(
        fs in [formula(), formula(), formula()],
        ranges in ranges(),
        eps in [coordinate(), coordinate(), coordinate()],
        protected in 0usize..4,
        keep in 0usize..3,
    ) {
        let mut ctx = setup(ranges, eps);
        let mut forms = [Form::ENTIRE; 3];
        for (slot, f) in forms.iter_mut().zip(&fs) {
            *slot = run(f, &mut ctx)?.0;
        }
        let before = forms;
        Affine::reduce(&mut forms, protected, keep);
        for (b, a) in before.iter().zip(&forms) {
            prop_assert_eq!(&b.coeffs()[..protected], &a.coeffs()[..protected]);
            if let (Some((bl, bh)), Some((al, ah))) = (exact_set(b, &ctx.eps), exact_set(a, &ctx.eps)) {
                prop_assert!(al <= bl && bh <= ah, "{b:?} reduced to {a:?}");
            } else {
                prop_assert!(a.is_entire() || !b.is_entire());
            }
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(4096))]

    /// Splitting a form on a symbol: at every point `ε` of the box, the half on `εᵢ`'s side,
    /// read at `εᵢ' = 2εᵢ ± 1` (exact rationals), contains the form's exact set at `ε` (both
    /// halves at `εᵢ = 0`); a symbol the form does not use gives the form twice.
    #[test]
    fn splitting_a_symbol_keeps_every_point(
        f in formula(),
        ranges in ranges(),
        eps in [coordinate(), coordinate(), coordinate()],
        i in 0usize..8,
    ) {
        let mut ctx = setup(ranges, eps);
        let form = run(&f, &mut ctx)?.0;
        let halves = form.split(i).expect("a symbol of the form");
        let at: Vec<Q> = ctx.eps.iter().map(|x| exact(*x)).collect();
        let Some((lo, hi)) = exact_set_at(&form, &at) else { return Ok(()) };
        let two = exact(2.0);
        for (k, half) in halves.iter().enumerate() {
            let side = if k == 0 { ctx.eps[i] <= 0.0 } else { ctx.eps[i] >= 0.0 };
            if !side {
                continue;
            }
            let mut moved = at.clone();
            moved[i] = &two * &at[i] + exact(if k == 0 { 1.0 } else { -1.0 });
            let (hl, hh) = exact_set_at(half, &moved).expect("a bounded form splits bounded");
            prop_assert!(hl <= lo && hi <= hh, "half {k} of {form:?} on symbol {i}: {half:?}");
        }
        if form.coeffs()[i] == 0.0 {
            prop_assert_eq!(halves, [form; 2]);
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(4096))]

    /// `recip` and `div` of forms whose range has one sign (positive or negative, narrow or
    /// wide, one or two symbols, with an error term): the random formulas above mostly reach
    /// them with ranges around 0, where they refuse.
    #[test]
    fn reciprocals_enclose_on_ranges_of_one_sign(
        (lo0, w0) in (0.05..50.0f64, 0.0..60.0f64),
        (lo1, w1) in (0.0..5.0f64, 0.0..5.0f64),
        spread in 0.0..1.0f64,
        negative in any::<bool>(),
        eps in [coordinate(), coordinate(), coordinate()],
        t in 0.0..=1.0f64,
    ) {
        let mut ctx = setup([(lo0, w0), (lo1, w1), (-1.0, 2.0)], eps);
        let sum = Formula::AddInterval(
            Box::new(Formula::Add(Box::new(Formula::Sym(0)), Box::new(Formula::Sym(1)))),
            0.0,
            spread,
            t,
        );
        let x = if negative { Formula::Neg(Box::new(sum)) } else { sum };
        run(&Formula::Recip(Box::new(x.clone())), &mut ctx)?;
        run(&Formula::Div(Box::new(Formula::Sym(2)), Box::new(x)), &mut ctx)?;
        prop_assert_eq!(ctx.refused, 0);
    }
}

/// [`exact_set`] at a rational point.
fn exact_set_at(f: &Form, eps: &[Q]) -> Option<(Q, Q)> {
    if f.is_entire() {
        return None;
    }
    let mut v = exact(f.center());
    for (a, x) in f.coeffs().iter().zip(eps) {
        v += exact(*a) * x;
    }
    let e = exact(f.error());
    Some((&v - &e, v + e))
}

/// The domain refusals do not swallow the test: over many formulas most nodes run their
/// operation.
#[test]
fn refusals_are_rare() {
    use proptest::strategy::ValueTree;
    use proptest::test_runner::TestRunner;
    let mut runner = TestRunner::deterministic();
    let (mut nodes, mut refused) = (0usize, 0usize);
    for _ in 0..500 {
        let f = formula().new_tree(&mut runner).expect("tree").current();
        let mut ctx = setup([(0.5, 1.0), (-1.0, 0.5), (-2.5, 1.5)], [0.5, -1.0, 0.0]);
        run(&f, &mut ctx).expect("sound");
        nodes += count(&f);
        refused += ctx.refused;
    }
    println!("{refused} of {nodes} nodes refused");
    assert!(refused * 5 < nodes, "{refused} of {nodes} nodes refused");
}

fn count(f: &Formula) -> usize {
    use Formula as F;
    match f {
        F::Sym(_) | F::Const(_) => 1,
        F::Add(a, b) | F::Sub(a, b) | F::Mul(a, b) | F::Div(a, b) | F::Hull(a, b, _) => {
            1 + count(a) + count(b)
        }
        F::Neg(a)
        | F::Scale(a, _)
        | F::Shift(a, _)
        | F::AddInterval(a, ..)
        | F::MulInterval(a, ..)
        | F::Sqr(a)
        | F::Recip(a)
        | F::Sqrt(a)
        | F::Sin(a)
        | F::Cos(a)
        | F::Tan(a)
        | F::Atan(a)
        | F::Clamp(a, ..)
        | F::Min(a, _)
        | F::Max(a, _)
        | F::Reduce(a, ..) => 1 + count(a),
    }
}

/// A box `[0.5, 1.5] × [−0.2, 0.2]` rotated 50 times by the double-precision matrix of 0.3 rad.
#[test]
fn rotations_act_exactly_on_the_symbols_where_a_box_wraps() {
    let (s, c) = 0.3f64.sin_cos();
    let mut x = Form::symbol(0, iv(0.5, 1.5)).expect("valid");
    let mut y = Form::symbol(1, iv(-0.2, 0.2)).expect("valid");
    let (mut bx, mut by) = (x.range(), y.range());
    // The exact image of the box under the same matrix: its centre and generators, in
    // rationals.
    let q = |v: f64| exact(v);
    let (qc, qs) = (q(c), q(s));
    let mut pts = [[q(1.0), q(0.0)], [q(0.5), q(0.0)], [q(0.0), q(0.2)]];
    for _ in 0..50 {
        (x, y) = (x.scale(c).sub(&y.scale(s)), x.scale(s).add(&y.scale(c)));
        (bx, by) = (bx * c - by * s, bx * s + by * c);
        for p in &mut pts {
            *p = [&qc * &p[0] - &qs * &p[1], &qs * &p[0] + &qc * &p[1]];
        }
    }
    // The exact x-spread: twice the sum of the generators' x-components.
    let spread = (q(2.0) * (pts[1][0].abs() + pts[2][0].abs())).to_f64().expect("finite");
    let form = x.range().width();
    let boxed = bx.width();
    println!("50 rotations: exact spread {spread:.6}, affine {form:.6}, interval {boxed:.1}");
    // Sound: at every vertex, the exact image of that corner lies in the form's set.
    for (e0, e1) in [(-1.0, -1.0), (-1.0, 1.0), (1.0, -1.0), (1.0, 1.0), (0.3, -0.7)] {
        let corner = &pts[0][0] + q(e0) * &pts[1][0] + q(e1) * &pts[2][0];
        let mut eps = [0.0; 8];
        eps[0] = e0;
        eps[1] = e1;
        let (lo, hi) = exact_set(&x, &eps).expect("bounded");
        assert!(lo <= corner && corner <= hi, "corner ({e0}, {e1})");
    }
    // The form's width is the exact spread plus its error term: each step's coefficient
    // roundings (about 1e-16 relative) join it, and it is itself rotated as a box, growing by
    // |cos| + |sin| ≈ 1.25 per step, so 50 steps make it about 1.25^50 · 50 · 1e-16 ≈ 4e-10
    // relative at most (5e-11 measured); 1e-9 leaves a margin over that estimate.
    assert!(form >= spread && form <= spread * (1.0 + 1e-9), "{form} against {spread}");
    // The box grows by about |cos| + |sin| = 1.25 per step (1.25^50 ≈ 7e4); 1000 leaves a
    // wide margin.
    assert!(boxed >= 1000.0 * spread, "the box wraps: {boxed} against {spread}");
}
