//! proptest strategies biased towards the hard cases of interval arithmetic: zeros, multiples of
//! π/2 (nudged by a few ulps), huge and tiny magnitudes, subnormals, infinite bounds, point
//! intervals and intervals straddling 0; plus exact-oracle helpers (error-free transforms).

use std::f64::consts::FRAC_PI_2;

use interval::Interval;
use proptest::prelude::*;

/// Moves `x` by `d` floating-point numbers.
pub(crate) fn nudge(mut x: f64, d: i32) -> f64 {
    for _ in 0..d.unsigned_abs() {
        x = if d > 0 { x.next_up() } else { x.next_down() };
    }
    x
}

/// A finite bound value, biased towards the hard cases.
pub(crate) fn finite_bound() -> impl Strategy<Value = f64> {
    let sign = prop_oneof![Just(1.0), Just(-1.0)];
    prop_oneof![
        4 => -10.0..10.0f64,
        2 => Just(0.0),
        4 => (-40i32..=40, -3i32..=3).prop_map(|(k, d)| nudge(f64::from(k) * FRAC_PI_2, d)),
        1 => (sign.clone(), 1.0..10.0f64, -320i32..-200).prop_map(|(s, m, e)| s * m * 10f64.powi(e)),
        1 => (sign.clone(), 1.0..10.0f64, 200i32..308).prop_map(|(s, m, e)| s * m * 10f64.powi(e)),
        1 => (sign, 1u64..(1 << 52)).prop_map(|(s, b)| s * f64::from_bits(b)),
        2 => -1e6..1e6f64,
        1 => -1e16..1e16f64,
        1 => prop_oneof![Just(f64::MAX), Just(-f64::MAX), Just(1.0), Just(-1.0)],
    ]
}

/// A bound value that is occasionally infinite.
pub(crate) fn bound() -> impl Strategy<Value = f64> {
    prop_oneof![
        30 => finite_bound(),
        1 => Just(f64::INFINITY),
        1 => Just(f64::NEG_INFINITY),
    ]
}

fn make(a: f64, b: f64) -> Interval {
    let (lo, hi) = if a <= b { (a, b) } else { (b, a) };
    // [inf, inf] and [-inf, -inf] are not intervals: widen them to a half-line.
    let lo = if lo == f64::INFINITY { f64::MAX } else { lo };
    let hi = if hi == f64::NEG_INFINITY { -f64::MAX } else { hi };
    Interval::new(lo, hi).expect("strategy builds valid intervals")
}

/// A random interval: arbitrary pairs, points, straddling, and narrow ones.
pub(crate) fn interval() -> impl Strategy<Value = Interval> {
    prop_oneof![
        3 => (bound(), bound()).prop_map(|(a, b)| make(a, b)),
        1 => finite_bound().prop_map(|a| make(a, a)),
        2 => (finite_bound(), finite_bound()).prop_map(|(a, b)| make(-a.abs(), b.abs())),
        2 => (finite_bound(), 0.0..1.0f64, -30i32..2)
            .prop_map(|(a, w, e)| make(a, a + w * 2f64.powi(e) * a.abs().max(1.0))),
    ]
}

/// A random bounded interval.
pub(crate) fn bounded_interval() -> impl Strategy<Value = Interval> {
    prop_oneof![
        3 => (finite_bound(), finite_bound()).prop_map(|(a, b)| make(a, b)),
        1 => finite_bound().prop_map(|a| make(a, a)),
        2 => (finite_bound(), finite_bound()).prop_map(|(a, b)| make(-a.abs(), b.abs())),
        2 => (finite_bound(), 0.0..1.0f64, -30i32..2)
            .prop_map(|(a, w, e)| make(a, a + w * 2f64.powi(e) * a.abs().max(1.0))),
    ]
}

/// A finite point of `x`: an endpoint, 0, the multiple of π/2 nearest its middle, or an
/// interpolated point, chosen by `(t, c)`.
pub(crate) fn point_in(x: Interval, t: f64, c: u8) -> f64 {
    let (lo, hi) = (x.lo().max(-f64::MAX), x.hi().min(f64::MAX));
    let p = match c {
        0 => lo,
        1 => hi,
        2 => 0.0,
        3 => (x.mid() / FRAC_PI_2).round() * FRAC_PI_2,
        _ => lo * (1.0 - t) + hi * t,
    };
    p.clamp(lo, hi)
}

/// An interval and a finite point in it.
pub(crate) fn interval_and_point() -> impl Strategy<Value = (Interval, f64)> {
    (interval(), 0.0..=1.0f64, 0u8..7).prop_map(|(x, t, c)| (x, point_in(x, t, c)))
}

/// An interval inside `[-1, 1]` and a point in it.
pub(crate) fn unit_interval_and_point() -> impl Strategy<Value = (Interval, f64)> {
    let v = prop_oneof![
        4 => -1.0..=1.0f64,
        1 => prop_oneof![Just(1.0), Just(-1.0), Just(0.0), Just(0.5), Just(-0.5)],
        1 => (-4i32..=0).prop_map(|d| nudge(1.0, d)),
        1 => (-300i32..-1).prop_map(|e| 10f64.powi(e)),
    ];
    (v.clone(), v, 0.0..=1.0f64, 0u8..7).prop_map(|(a, b, t, c)| {
        let x = make(a, b);
        (x, point_in(x, t, c))
    })
}

// ---------------------------------------------------------------------------------------------
// Exact oracles. `(s, e)` stands for the exact value s + e, where s is its round-to-nearest
// value and only the sign of e matters. Since s = RN(s + e), a double d < s is < s + e too.

/// Whether `lo <= s + e` exactly.
fn le_exact(lo: f64, s: f64, e: f64) -> bool {
    if s.is_infinite() {
        return s > 0.0 || lo == f64::NEG_INFINITY;
    }
    lo < s || (lo == s && e >= 0.0)
}

/// Whether `hi >= s + e` exactly.
fn ge_exact(hi: f64, s: f64, e: f64) -> bool {
    if s.is_infinite() {
        return s < 0.0 || hi == f64::INFINITY;
    }
    hi > s || (hi == s && e <= 0.0)
}

/// Whether `r` contains the exact value `s + e`.
pub(crate) fn contains_exact(r: Interval, s: f64, e: f64) -> bool {
    le_exact(r.lo(), s, e) && ge_exact(r.hi(), s, e)
}

/// Whether `r` contains `[next_down(v), next_up(v)]`, the 1-ulp neighbourhood guaranteed to
/// contain an exact value whose round-to-nearest (or ≤ 1-ulp libm) value is `v`, clamped to
/// the function's range `[min, max]`.
pub(crate) fn contains_neighbourhood(r: Interval, v: f64, min: f64, max: f64) -> bool {
    r.contains(v.next_down().max(min)) && r.contains(v.next_up().min(max))
}

/// TwoSum: `a + b = s + e` exactly (unless s overflows).
pub(crate) fn two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    if !s.is_finite() {
        return (s, 0.0);
    }
    let bb = s - a;
    (s, (a - (s - bb)) + (b - bb))
}

/// Below this magnitude FMA-based error terms may be inexact (underflow).
const UNDERFLOW_GUARD: f64 = 1e-280;

/// `r` contains `x · y`: exactly via FMA, or through the 1-ulp neighbourhood near underflow.
pub(crate) fn contains_product(r: Interval, x: f64, y: f64) -> bool {
    if x == 0.0 || y == 0.0 {
        return r.contains(0.0);
    }
    let p = x * y;
    if p.is_finite() && p.abs() < UNDERFLOW_GUARD {
        return contains_neighbourhood(r, p, f64::NEG_INFINITY, f64::INFINITY);
    }
    let e = if p.is_finite() { x.mul_add(y, -p) } else { 0.0 };
    contains_exact(r, p, e)
}

/// `r` contains `x / y` (y ≠ 0): exactly via the FMA remainder, or the 1-ulp neighbourhood near
/// underflow.
pub(crate) fn contains_quotient(r: Interval, x: f64, y: f64) -> bool {
    let q = x / y;
    if x == 0.0 {
        return r.contains(0.0);
    }
    if q.is_finite() && (q.abs() < UNDERFLOW_GUARD || x.abs() < UNDERFLOW_GUARD) {
        return contains_neighbourhood(r, q, f64::NEG_INFINITY, f64::INFINITY);
    }
    if !q.is_finite() {
        return contains_exact(r, q, 0.0);
    }
    let rem = (-q).mul_add(y, x); // x − q·y, exact
    let sign = if rem == 0.0 { 0.0 } else { rem.signum() * y.signum() };
    contains_exact(r, q, sign)
}

/// `r` contains `√x` (x ≥ 0).
pub(crate) fn contains_sqrt(r: Interval, x: f64) -> bool {
    let s = x.sqrt();
    if x < UNDERFLOW_GUARD {
        return x == 0.0 && r.contains(0.0) || contains_neighbourhood(r, s, 0.0, f64::INFINITY);
    }
    contains_exact(r, s, (-s).mul_add(s, x))
}
