//! Outward rounding helpers (crate-internal).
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
fn two_product_err(a: f64, b: f64, p: f64) -> f64 {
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
