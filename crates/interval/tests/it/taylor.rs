//! Taylor models: every operation encloses the real function it models (random formulas over
//! two symbols, evaluated at random points of the box), and on the lane-keeping loop of the
//! paper's 2018 linear vehicle they stay within a small factor of the true spread where
//! interval arithmetic wraps.

use interval::{Interval, TaylorModel};
use num_rational::BigRational;
use num_traits::Zero;
use proptest::prelude::*;

/// A formula over the symbols `θ0 ∈ R0`, `θ1 ∈ R1`.
#[derive(Clone, Debug)]
enum Formula {
    Sym(usize),
    Const(f64),
    Add(Box<Formula>, Box<Formula>),
    Sub(Box<Formula>, Box<Formula>),
    Mul(Box<Formula>, Box<Formula>),
    Scale(Box<Formula>, f64),
    /// `f + x` with `x` anywhere in `[lo, hi]`; the point check uses `lo + t·(hi − lo)`.
    AddInterval(Box<Formula>, f64, f64, f64),
    /// `f · x` likewise.
    MulInterval(Box<Formula>, f64, f64, f64),
}

fn formula() -> impl Strategy<Value = Formula> {
    let leaf =
        prop_oneof![(0usize..2).prop_map(Formula::Sym), (-3.0..3.0f64).prop_map(Formula::Const)];
    leaf.prop_recursive(5, 24, 2, |inner| {
        prop_oneof![
            (inner.clone(), inner.clone())
                .prop_map(|(a, b)| Formula::Add(Box::new(a), Box::new(b))),
            (inner.clone(), inner.clone())
                .prop_map(|(a, b)| Formula::Sub(Box::new(a), Box::new(b))),
            (inner.clone(), inner.clone())
                .prop_map(|(a, b)| Formula::Mul(Box::new(a), Box::new(b))),
            (inner.clone(), -2.0..2.0f64).prop_map(|(a, s)| Formula::Scale(Box::new(a), s)),
            (inner.clone(), -1.0..1.0f64, 0.0..0.5f64, 0.0..1.0f64)
                .prop_map(|(a, lo, w, t)| Formula::AddInterval(Box::new(a), lo, lo + w, t)),
            (inner, -1.5..1.5f64, 0.0..0.5f64, 0.0..1.0f64)
                .prop_map(|(a, lo, w, t)| Formula::MulInterval(Box::new(a), lo, lo + w, t)),
        ]
    })
}

fn iv(lo: f64, hi: f64) -> Interval {
    Interval::new(lo, hi).expect("ordered bounds")
}

fn model(f: &Formula, ranges: [Interval; 2], degree: u8) -> TaylorModel<2> {
    match f {
        Formula::Sym(i) => TaylorModel::symbol(*i, ranges[*i], degree).expect("valid symbol"),
        Formula::Const(c) => TaylorModel::constant(*c, degree).expect("finite"),
        Formula::Add(a, b) => model(a, ranges, degree).add(&model(b, ranges, degree)),
        Formula::Sub(a, b) => model(a, ranges, degree).sub(&model(b, ranges, degree)),
        Formula::Mul(a, b) => model(a, ranges, degree).mul(&model(b, ranges, degree)),
        Formula::Scale(a, s) => model(a, ranges, degree).scale(*s),
        Formula::AddInterval(a, lo, hi, _) => model(a, ranges, degree).add_interval(iv(*lo, *hi)),
        Formula::MulInterval(a, lo, hi, _) => model(a, ranges, degree).mul_interval(iv(*lo, *hi)),
    }
}

/// A rigorous enclosure of the formula's real value where the symbols are `theta`
/// (intervals around the exact reals).
fn at(f: &Formula, theta: [Interval; 2]) -> Interval {
    let p = |x: f64| Interval::point(x).expect("finite");
    match f {
        Formula::Sym(i) => theta[*i],
        Formula::Const(c) => p(*c),
        Formula::Add(a, b) => at(a, theta) + at(b, theta),
        Formula::Sub(a, b) => at(a, theta) - at(b, theta),
        Formula::Mul(a, b) => at(a, theta) * at(b, theta),
        Formula::Scale(a, s) => at(a, theta) * *s,
        Formula::AddInterval(a, lo, hi, t) => at(a, theta) + pick(*lo, *hi, *t),
        Formula::MulInterval(a, lo, hi, t) => at(a, theta) * pick(*lo, *hi, *t),
    }
}

/// The point `lo + t·(hi − lo)` of `[lo, hi]` (clamped into it) as a point interval.
fn pick(lo: f64, hi: f64, t: f64) -> Interval {
    Interval::point((lo + t * (hi - lo)).clamp(lo, hi)).expect("finite")
}

/// The symbol's own map `u ↦ mid + rad·u` (read back from the model), enclosed.
fn symbol_at(range: Interval, degree: u8, i: usize, u: f64) -> Interval {
    let s = TaylorModel::<2>::symbol(i, range, degree).expect("valid symbol");
    let mut acc = s.remainder();
    for (e, c) in s.terms() {
        let c = Interval::point(*c).expect("finite");
        acc += if e[i] == 1 { c * Interval::point(u).expect("finite") } else { c };
    }
    acc
}

fn exact(x: f64) -> BigRational {
    BigRational::from_float(x).expect("finite")
}

/// The formula's exact real value where the symbols are the exact `theta`.
fn exact_at(f: &Formula, theta: &[BigRational; 2]) -> BigRational {
    match f {
        Formula::Sym(i) => theta[*i].clone(),
        Formula::Const(c) => exact(*c),
        Formula::Add(a, b) => exact_at(a, theta) + exact_at(b, theta),
        Formula::Sub(a, b) => exact_at(a, theta) - exact_at(b, theta),
        Formula::Mul(a, b) => exact_at(a, theta) * exact_at(b, theta),
        Formula::Scale(a, s) => exact_at(a, theta) * exact(*s),
        Formula::AddInterval(a, lo, hi, t) => exact_at(a, theta) + exact(pick(*lo, *hi, *t).lo()),
        Formula::MulInterval(a, lo, hi, t) => exact_at(a, theta) * exact(pick(*lo, *hi, *t).lo()),
    }
}

/// The symbol's own map `u ↦ mid + rad·u`, exactly (degree 0 keeps only `mid`: its remainder
/// is the ±rad, and the exact θ is taken at the same `mid + rad·u`).
fn exact_symbol(range: Interval, i: usize, u: f64) -> BigRational {
    let s = TaylorModel::<2>::symbol(i, range, 1).expect("valid symbol");
    let mut acc = BigRational::zero();
    for (e, c) in s.terms() {
        acc += if e[i] == 1 { exact(*c) * exact(u) } else { exact(*c) };
    }
    acc
}

/// The model's polynomial at `u`, exactly.
fn exact_poly(m: &TaylorModel<2>, u: [f64; 2]) -> BigRational {
    let mut acc = BigRational::zero();
    for (e, c) in m.terms() {
        let mut term = exact(*c);
        for (k, &p) in e.iter().enumerate() {
            for _ in 0..p {
                term *= exact(u[k]);
            }
        }
        acc += term;
    }
    acc
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(4096))]

    /// At a point `u` of the box, for random formulas, degrees and ranges:
    /// * exactly, in rational arithmetic, the real value of the formula lies in the model's
    ///   polynomial at `u` plus its remainder (one ulp of rounding left out of a remainder fails
    ///   this);
    /// * the model's interval enclosure at `u` meets the rigorous interval enclosure of the real
    ///   value there, with no slack, and the model's range contains its value.
    #[test]
    fn every_operation_encloses_the_function(
        f in formula(),
        lo0 in -3.0..3.0f64, w0 in 0.0..2.0f64,
        lo1 in -3.0..3.0f64, w1 in 0.0..2.0f64,
        u0 in -1.0..=1.0f64, u1 in -1.0..=1.0f64,
        degree in 0u8..7,
    ) {
        let ranges = [iv(lo0, lo0 + w0), iv(lo1, lo1 + w1)];
        let m = model(&f, ranges, degree);
        let theta = [exact_symbol(ranges[0], 0, u0), exact_symbol(ranges[1], 1, u1)];
        let gap = exact_at(&f, &theta) - exact_poly(&m, [u0, u1]);
        let rem = m.remainder();
        prop_assert!(
            exact(rem.lo()) <= gap && gap <= exact(rem.hi()),
            "{f:?} at u = ({u0}, {u1}): the value is {} off the polynomial, remainder {rem}",
            num_traits::ToPrimitive::to_f64(&gap).unwrap_or(f64::NAN)
        );
        let theta = [symbol_at(ranges[0], degree, 0, u0), symbol_at(ranges[1], degree, 1, u1)];
        let value = at(&f, theta);
        let enclosed = m.eval([u0, u1]).expect("in the box");
        prop_assert!(enclosed.overlaps(value), "{f:?} at u = ({u0}, {u1}): model {enclosed}, value {value}");
        prop_assert!(m.bound().contains_interval(enclosed));
    }

    /// A symbol covers its whole range, at the ends and inside, with no slack.
    #[test]
    fn symbols_cover_their_range(lo in -1e6..1e6f64, w in 0.0..1e6f64, t in 0.0..=1.0f64, degree in 0u8..7) {
        let range = iv(lo, lo + w);
        let s = TaylorModel::<1>::symbol(0, range, degree).expect("valid");
        let (mid, rad) = s.terms().iter().fold((0.0, 0.0), |(m, r), (e, c)| if e[0] == 0 { (*c, r) } else { (m, *c) });
        let theta = (lo + t * w).clamp(range.lo(), range.hi());
        // The u of θ, rounded either way: one of the two maps back onto θ's enclosure.
        let u = if rad > 0.0 { ((theta - mid) / rad).clamp(-1.0, 1.0) } else { 0.0 };
        let near = [u, u.next_up().min(1.0), u.next_down().max(-1.0)];
        prop_assert!(near.iter().any(|&u| s.eval([u]).expect("in the box").contains(theta)), "θ = {theta} from {s:?}");
        prop_assert!(s.bound().contains_interval(range));
    }
}

/// The 2018 linear vehicle's lane-keeping loop linearised at 15 Hz around a straight lane:
/// r' = r + v·dt·e, e' = (1 − dt·θ_b0)·e − (dt/v)·θ_b1·r, from an exact initial state.
const DT: f64 = 1.0 / 15.0;

fn sampled_width(r0: [f64; 2], r1: [f64; 2], v: f64, frames: usize) -> f64 {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for i in 0..=40 {
        for j in 0..=40 {
            let t0 = r0[0] + (r0[1] - r0[0]) * f64::from(i) / 40.0;
            let t1 = r1[0] + (r1[1] - r1[0]) * f64::from(j) / 40.0;
            let (mut r, mut e) = (0.5, 0.05);
            for _ in 0..frames {
                (r, e) = (r + v * DT * e, (1.0 - DT * t0) * e - DT / v * t1 * r);
            }
            lo = lo.min(r);
            hi = hi.max(r);
        }
    }
    hi - lo
}

fn taylor_width(
    r0: [f64; 2],
    r1: [f64; 2],
    v: f64,
    frames: usize,
    degree: u8,
) -> (f64, TaylorModel<2>) {
    let t0 = TaylorModel::<2>::symbol(0, iv(r0[0], r0[1]), degree).expect("valid");
    let t1 = TaylorModel::<2>::symbol(1, iv(r1[0], r1[1]), degree).expect("valid");
    let one = TaylorModel::<2>::constant(1.0, degree).expect("finite");
    let damp = one.sub(&t0.scale(DT));
    let gain = t1.scale(-DT / v);
    let mut r = TaylorModel::constant(0.5, degree).expect("finite");
    let mut e = TaylorModel::constant(0.05, degree).expect("finite");
    for _ in 0..frames {
        let r_next = r.add(&e.scale(v * DT));
        e = damp.mul(&e).add(&gain.mul(&r));
        r = r_next;
    }
    (r.bound().width(), r)
}

fn box_width(r0: [f64; 2], r1: [f64; 2], v: f64, frames: usize) -> f64 {
    let damp = iv(1.0 - DT * r0[1], 1.0 - DT * r0[0]);
    let gain = iv(r1[0], r1[1]) * (-DT / v);
    let (mut r, mut e) =
        (Interval::point(0.5).expect("finite"), Interval::point(0.05).expect("finite"));
    for _ in 0..frames {
        (r, e) = (r + e * (v * DT), damp * e + gain * r);
    }
    r.width()
}

#[test]
fn taylor_models_keep_the_lane_keeping_loop_tight_where_a_box_wraps() {
    // One cell of a 2 × 2 split of the 2018 box θ_b ∈ [2.5, 7.5] × [5, 15] (the low-damping,
    // high-gain corner, the slowest to converge), v = 8 m/s, at 2 s.
    let (r0, r1, v, frames) = ([2.5, 5.0], [10.0, 15.0], 8.0, 30);
    let sampled = sampled_width(r0, r1, v, frames);
    let (tm, model) = taylor_width(r0, r1, v, frames, 6);
    let boxed = box_width(r0, r1, v, frames);
    println!("2 s: sampled {sampled:.4}, Taylor model (degree 6) {tm:.4}, box {boxed:.4}");
    // Sound: every sampled θ's trajectory lies in the model at its point.
    for (a, b) in [(2.5, 10.0), (5.0, 15.0), (3.3, 12.1), (4.9, 10.2)] {
        let (mut r, mut e) = (0.5f64, 0.05f64);
        for _ in 0..frames {
            (r, e) = (r + v * DT * e, (1.0 - DT * a) * e - DT / v * b * r);
        }
        let u = [(a - 3.75) / 1.25, (b - 12.5) / 2.5].map(|x: f64| x.clamp(-1.0, 1.0));
        let enclosed = model.eval(u).expect("in the box").inflate(1e-12).expect("finite");
        assert!(enclosed.contains(r), "θ = ({a}, {b}): {r} outside {enclosed}");
    }
    assert!(tm >= sampled * 0.999, "an enclosure is at least the sampled hull");
    assert!(tm <= 3.0 * sampled, "degree 6: {tm} against {sampled}");
    assert!(boxed >= 50.0 * sampled, "the box wraps: {boxed} against {sampled}");
}
