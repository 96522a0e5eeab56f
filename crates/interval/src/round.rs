//! Outward rounding helpers (crate-internal, but for [`product_down`] and [`sum_down`]).
//!
//! Policy ("mode A" of the design notes): every arithmetic primitive is evaluated in the default
//! round-to-nearest mode and the result is then moved one floating-point number outwards with
//! [`f64::next_down`] / [`f64::next_up`]. IEEE 754 `+ − × ÷ √` are correctly rounded (error at
//! most half a unit in the last place), so one step encloses the exact value, also across binade
//! boundaries and on overflow (`next_down(+inf) = f64::MAX`) or underflow.

/// Rounds a round-to-nearest result of a correctly rounded operation downwards.
#[inline(always)]
pub(crate) fn rd(x: f64) -> f64 {
    // `f64::next_down` with its rare cases (±0, −inf, NaN) moved off the common path: the
    // result is bit for bit the same (checked against it by the unit tests).
    let b = x.to_bits();
    // (Wrapping: the all-ones NaN pattern must not trip overflow checks; NaN returns `x`.)
    let y = f64::from_bits(if x > 0.0 { b.wrapping_sub(1) } else { b.wrapping_add(1) });
    if x == 0.0 {
        -f64::from_bits(1)
    } else if x.is_nan() || x == f64::NEG_INFINITY {
        x
    } else {
        y
    }
}

/// Rounds a round-to-nearest result of a correctly rounded operation upwards.
#[inline(always)]
pub(crate) fn ru(x: f64) -> f64 {
    // `f64::next_up`, as [`rd`].
    let b = x.to_bits();
    let y = f64::from_bits(if x < 0.0 { b.wrapping_sub(1) } else { b.wrapping_add(1) });
    if x == 0.0 {
        f64::from_bits(1)
    } else if x.is_nan() || x == f64::INFINITY {
        x
    } else {
        y
    }
}

/// Moves `x` down by `n` floating-point numbers (used for libm results).
#[inline]
pub(crate) fn down_by(mut x: f64, n: u32) -> f64 {
    for _ in 0..n {
        x = rd(x);
    }
    x
}

/// Moves `x` up by `n` floating-point numbers (used for libm results).
#[inline]
pub(crate) fn up_by(mut x: f64, n: u32) -> f64 {
    for _ in 0..n {
        x = ru(x);
    }
    x
}

/// Product of two bounds with the interval convention `0 · ∞ = 0`.
#[inline(always)]
pub(crate) fn mul0(a: f64, b: f64) -> f64 {
    let p = a * b;
    // NaN only arises from 0 · ±inf here (bounds are never NaN).
    if p.is_nan() { 0.0 } else { p }
}

/// Veltkamp split constant `2^27 + 1`.
const SPLIT: f64 = 134_217_729.0;

/// The exact error `a·b − fl(a·b)` by Dekker's algorithm (no FMA needed). Exact as long as
/// nothing overflows or underflows (|a|, |b| well inside the normal range), which holds for
/// the moderate arguments it is used on (multiples of π/2 below the reduction limit).
#[inline]
pub(crate) fn two_product_err(a: f64, b: f64, p: f64) -> f64 {
    let split = |x: f64| {
        let c = SPLIT * x;
        let hi = c - (c - x);
        (hi, x - hi)
    };
    let (ah, al) = split(a);
    let (bh, bl) = split(b);
    ((ah * bh - p) + ah * bl + al * bh) + al * bl
}

/// `a·b` rounded downwards exactly (the largest double ≤ a·b), for moderate `a`, `b`.
#[inline]
pub(crate) fn mul_down(a: f64, b: f64) -> f64 {
    let p = a * b;
    if two_product_err(a, b, p) < 0.0 { rd(p) } else { p }
}

/// `a·b` rounded downwards: the largest double ≤ `a·b` (exact products stay exact), for any
/// finite `a`, `b`. Where Dekker's error-free product is not exact (a product near the underflow
/// range, or an operand near overflow), one step down instead, which is still a lower bound;
/// an overflowing product is returned as it is (±inf).
#[must_use]
pub fn product_down(a: f64, b: f64) -> f64 {
    let p = a * b;
    if !p.is_finite() {
        return p;
    }
    if p == 0.0 {
        // Zero operands give an exact 0; otherwise the product underflowed from the sign's side.
        let negative = (a < 0.0) != (b < 0.0);
        return if a == 0.0 || b == 0.0 || !negative { 0.0 } else { rd(0.0) };
    }
    if p.abs() < 1e-280 || a.abs() > 1e300 || b.abs() > 1e300 {
        return rd(p);
    }
    mul_down(a, b)
}

/// `a + b` rounded downwards: the largest double ≤ `a + b` (exact sums stay exact; TwoSum tells
/// whether the rounded sum is above the exact one). An overflowing sum is returned as it is.
#[must_use]
pub fn sum_down(a: f64, b: f64) -> f64 {
    let s = a + b;
    if !s.is_finite() {
        return s;
    }
    let bb = s - a;
    let err = (a - (s - bb)) + (b - bb);
    if err < 0.0 { rd(s) } else { s }
}

/// `a·b` rounded upwards exactly (the smallest double ≥ a·b), for moderate `a`, `b`.
#[inline]
pub(crate) fn mul_up(a: f64, b: f64) -> f64 {
    let p = a * b;
    if two_product_err(a, b, p) > 0.0 { ru(p) } else { p }
}

/// `a − b` rounded upwards exactly (TwoSum decides whether the rounded difference is low).
#[inline]
pub(crate) fn sub_up(a: f64, b: f64) -> f64 {
    let b = -b;
    let s = a + b;
    if !s.is_finite() {
        return s;
    }
    let bb = s - a;
    let err = (a - (s - bb)) + (b - bb);
    if err > 0.0 { ru(s) } else { s }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    #[allow(clippy::float_cmp, reason = "exactness is what is tested")]
    fn rounding_helpers_bound_from_below() {
        assert!(product_down(0.9, 0.7) <= 0.9 * 0.7);
        assert!(product_down(0.9, 0.7) > 0.0);
        assert_eq!(product_down(0.5, 0.0), 0.0);
        assert!(sum_down(0.1, 0.2) <= 0.1 + 0.2);
        assert_eq!(sum_down(0.3, 0.0), 0.3);
        // Exact results stay exact; inexact ones are the double just below.
        assert_eq!(sum_down(0.0, 0.5), 0.5);
        assert_eq!(product_down(1.0, 0.7), 0.7);
        assert_eq!(product_down(0.5, 0.5), 0.25);
        assert!(sum_down(0.1, 0.2) < 0.1 + 0.2);
        // Near underflow: still below, and positive products stay positive.
        let tiny = product_down(1e-300, 1e-10);
        assert!(tiny > 0.0 && tiny < 1e-310);
    }

    /// `x = m·2^e` for a positive finite double.
    fn parts(x: f64) -> (u128, i32) {
        let bits = x.to_bits();
        let (exp, frac) = ((bits >> 52) & 0x7ff, bits & ((1 << 52) - 1));
        let exp = i32::try_from(exp).expect("11 bits");
        if exp == 0 { (u128::from(frac), -1074) } else { (u128::from(frac | 1 << 52), exp - 1075) }
    }

    /// The exact order of `m1·2^e1` and `m2·2^e2` (mantissas and exponent gaps small enough
    /// not to overflow, as in the ranges below).
    fn cmp((m1, e1): (u128, i32), (m2, e2): (u128, i32)) -> std::cmp::Ordering {
        let e = e1.min(e2);
        (m1 << (e1 - e)).cmp(&(m2 << (e2 - e)))
    }

    proptest::proptest! {
        /// The helpers return the largest double at or below the exact product and sum.
        #[test]
        fn the_rounding_helpers_are_exact_lower_bounds(a in 1e-6..4.0f64, b in 1e-6..4.0f64) {
            use std::cmp::Ordering::Greater;
            let ((ma, ea), (mb, eb)) = (parts(a), parts(b));
            let product = (ma * mb, ea + eb);
            let d = product_down(a, b);
            proptest::prop_assert!(cmp(parts(d), product) != Greater, "{a} {b} {d}");
            proptest::prop_assert!(cmp(parts(d.next_up()), product) == Greater, "{a} {b} {d}");
            let e = ea.min(eb);
            let sum = ((ma << (ea - e)) + (mb << (eb - e)), e);
            let d = sum_down(a, b);
            proptest::prop_assert!(cmp(parts(d), sum) != Greater, "{a} {b} {d}");
            proptest::prop_assert!(cmp(parts(d.next_up()), sum) == Greater, "{a} {b} {d}");
        }
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(20_000))]
        /// `rd`/`ru` are `f64::next_down`/`next_up`, bit for bit, on every double (random bit
        /// patterns, NaNs included).
        #[test]
        fn directed_steps_are_next_down_and_next_up(bits in proptest::num::u64::ANY) {
            let x = f64::from_bits(bits);
            // (Every NaN pattern included; the extreme ones are listed below.)
            proptest::prop_assert_eq!(rd(x).to_bits(), x.next_down().to_bits());
            proptest::prop_assert_eq!(ru(x).to_bits(), x.next_up().to_bits());
        }
    }

    #[test]
    fn directed_steps_match_on_the_special_values() {
        let tiny = f64::from_bits(1);
        for x in [
            0.0,
            -0.0,
            tiny,
            -tiny,
            f64::MIN_POSITIVE,
            -f64::MIN_POSITIVE,
            1.0,
            -1.0,
            f64::MAX,
            -f64::MAX,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
            f64::from_bits(u64::MAX),
            f64::from_bits(0x7FF0_0000_0000_0001),
            f64::from_bits(0xFFF0_0000_0000_0001),
        ] {
            assert_eq!(rd(x).to_bits(), x.next_down().to_bits(), "{x}");
            assert_eq!(ru(x).to_bits(), x.next_up().to_bits(), "{x}");
        }
    }
}
