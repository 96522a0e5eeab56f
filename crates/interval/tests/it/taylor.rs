//! Taylor models: every operation encloses the real function it models (random formulas over
//! two symbols, evaluated at random points of the box), and on the lane-keeping loop of the
//! paper's 2018 linear vehicle they stay within a small factor of the true spread where
//! interval arithmetic wraps.

use interval::{Interval, TaylorModel};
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

/// A rigorous enclosure of the formula's real value at the point θ (point intervals).
fn at(f: &Formula, theta: [f64; 2]) -> Interval {
    let p = |x: f64| Interval::point(x).expect("finite");
    match f {
        Formula::Sym(i) => p(theta[*i]),
        Formula::Const(c) => p(*c),
        Formula::Add(a, b) => at(a, theta) + at(b, theta),
        Formula::Sub(a, b) => at(a, theta) - at(b, theta),
        Formula::Mul(a, b) => at(a, theta) * at(b, theta),
        Formula::Scale(a, s) => at(a, theta) * *s,
        Formula::AddInterval(a, lo, hi, t) => {
            at(a, theta) + p(lo + t * (hi - lo)).intersect(iv(*lo, *hi)).unwrap_or(p(*lo))
        }
        Formula::MulInterval(a, lo, hi, t) => {
            at(a, theta) * p(lo + t * (hi - lo)).intersect(iv(*lo, *hi)).unwrap_or(p(*lo))
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(4096))]

    /// The model at a point of the box meets the rigorous enclosure of the real value there
    /// (both contain it), and the model's range contains its value at that point.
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
        // The symbol's point for u: mid + rad·u, clamped into the range.
        let theta = [0, 1].map(|i| {
            let r = ranges[i];
            (r.mid() + r.rad() * [u0, u1][i]).clamp(r.lo(), r.hi())
        });
        let us = [0, 1].map(|i| {
            let r = ranges[i];
            if r.rad() > 0.0 { ((theta[i] - r.mid()) / r.rad()).clamp(-1.0, 1.0) } else { 0.0 }
        });
        let value = at(&f, theta);
        let enclosed = m.eval(us).expect("in the box");
        // `us` is itself rounded: allow the model's own slope times that rounding.
        let slack = 1e-12 * (1.0 + enclosed.mag() + value.mag());
        let widened = enclosed.inflate(slack).expect("finite");
        prop_assert!(widened.overlaps(value), "{f:?} at {theta:?}: model {enclosed}, value {value}");
        prop_assert!(m.bound().inflate(slack).expect("finite").contains_interval(enclosed));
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
