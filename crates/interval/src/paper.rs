//! The 2018 paper's own helpers: the positive part [`p`], the negative part [`n`], and the
//! appendix's p/n product ([`Interval::paper_product`], [`Interval::paper_product_raw`]), kept
//! for reproducing the reference simulator. The public items carry the full discussion.

use crate::round::{mul0, rd, ru};
use crate::{Interval, IntervalError};

/// The paper's positive part `p(x) = max(x, 0)`.
#[inline]
#[must_use]
pub fn p(x: f64) -> f64 {
    x.max(0.0)
}

/// The paper's negative part, read as the non-negative magnitude `n(x) = max(−x, 0)`, so that
/// `x = p(x) − n(x)`.
///
/// # The ambiguity of `n`
///
/// The appendix defines its product with "`p(·)` and `n(·)` the projections onto ℝ⁺ and ℝ⁻".
/// Read literally, `n(x) = min(x, 0)` (which is also how the paper's features use `n`). With
/// that reading the product formula is **wrong**: the cross terms get the wrong sign, e.g.
/// `[−1, 2] × [3, 4]` comes out as `[4, 8]` instead of `[−4, 8]`. The formula is valid only for
/// the non-negative magnitude `n(x) = max(−x, 0)`, which is what highway-env implements and
/// what this function computes. The literal `min(x, 0)` is `x.min(0.0)` or, on intervals,
/// `x.min(Interval::ZERO)`.
#[inline]
#[must_use]
pub fn n(x: f64) -> f64 {
    (-x).max(0.0)
}

impl Interval {
    /// The appendix's p/n product with every operation rounded outwards: a sound, but not tight,
    /// enclosure of `{ab : a ∈ self, b ∈ rhs}` (`0 · ∞` counts as 0).
    ///
    /// The appendix formula, with [`p`] and [`n`]:
    ///
    /// ```text
    /// [a]×[b] = [ p(a̲)p(b̲) − p(ā)n(b̲) − n(a̲)p(b̄) + n(ā)n(b̄),
    ///             p(ā)p(b̄) − p(a̲)n(b̄) − n(ā)p(b̲) + n(a̲)n(b̲) ]
    /// ```
    ///
    /// It is sound (each of the four terms of `ab = (p(a) − n(a))(p(b) − n(b))` is bounded
    /// separately) but **not tight** when both operands straddle 0: `[−1, 2] × [−3, 4]` gives
    /// `[−10, 11]` where the tight product ([`std::ops::Mul`] on [`Interval`]) gives `[−6, 8]`.
    /// Use it only to follow the reference predictor; [`Interval::paper_product_raw`] evaluates
    /// the same formula exactly as highway-env does.
    ///
    /// ```
    /// use interval::Interval;
    /// let (a, b) = (Interval::new(-1.0, 2.0)?, Interval::new(-3.0, 4.0)?);
    /// let paper = a.paper_product(b);
    /// assert!(paper.contains(-10.0) && paper.contains(11.0)); // loose
    /// let tight = a * b;
    /// assert!(tight.contains(-6.0) && tight.contains(8.0) && !tight.contains(-6.1));
    /// # Ok::<(), interval::IntervalError>(())
    /// ```
    #[must_use]
    pub fn paper_product(self, rhs: Self) -> Self {
        let (al, ah, bl, bh) = (self.lo(), self.hi(), rhs.lo(), rhs.hi());
        // Terms are products of non-negative numbers: round them in the needed direction and
        // clamp lower roundings at 0.
        let dn = |x: f64, y: f64| rd(mul0(x, y)).max(0.0);
        let up = |x: f64, y: f64| ru(mul0(x, y));
        let lo =
            rd(rd(rd(dn(p(al), p(bl)) - up(p(ah), n(bl))) - up(n(al), p(bh))) + dn(n(ah), n(bh)));
        let hi =
            ru(ru(ru(up(p(ah), p(bh)) - dn(p(al), n(bh))) - dn(n(ah), p(bl))) + up(n(al), n(bl)));
        Self::new_unchecked(lo, hi)
    }

    /// The appendix's p/n product (see [`Interval::paper_product`]) evaluated in plain
    /// round-to-nearest arithmetic, left to right, exactly as highway-env's `intervals_product`
    /// does, to reproduce that simulator bit for bit (up to the sign of zero results).
    /// **Not rigorous**: rounding errors are not accounted for.
    ///
    /// # Errors
    /// [`IntervalError::InvalidBounds`] if the raw formula produces NaN (`0 · ∞` with unbounded
    /// operands) or, through rounding, inverted bounds.
    pub fn paper_product_raw(self, rhs: Self) -> Result<Self, IntervalError> {
        let (al, ah, bl, bh) = (self.lo(), self.hi(), rhs.lo(), rhs.hi());
        let lo = p(al) * p(bl) - p(ah) * n(bl) - n(al) * p(bh) + n(ah) * n(bh);
        let hi = p(ah) * p(bh) - p(al) * n(bh) - n(ah) * p(bl) + n(al) * n(bl);
        Self::new(lo, hi)
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::float_cmp)]

    use super::*;

    fn iv(lo: f64, hi: f64) -> Interval {
        Interval::new(lo, hi).expect("valid test interval")
    }

    #[test]
    fn p_and_n_split_a_number() {
        for x in [-2.5, 0.0, 3.0] {
            assert_eq!(p(x) - n(x), x);
            assert!(p(x) >= 0.0 && n(x) >= 0.0);
        }
        assert_eq!((p(-2.0), n(-2.0)), (0.0, 2.0));
    }

    #[test]
    fn raw_product_matches_the_appendix_formula() {
        assert_eq!(iv(-1.0, 2.0).paper_product_raw(iv(3.0, 4.0)), Ok(iv(-4.0, 8.0)));
        // Loose when both straddle 0.
        assert_eq!(iv(-1.0, 2.0).paper_product_raw(iv(-3.0, 4.0)), Ok(iv(-10.0, 11.0)));
        // The literal reading n = min(x, 0) would give [4, 8] here; ours contains the truth.
        assert!(iv(-1.0, 2.0).paper_product(iv(3.0, 4.0)).contains(-4.0));
        // 0 · ∞ is NaN in plain arithmetic: an error value, not a NaN interval.
        assert!(matches!(
            iv(1.0, f64::INFINITY).paper_product_raw(iv(1.0, 2.0)),
            Err(IntervalError::InvalidBounds { .. })
        ));
        let r = iv(1.0, f64::INFINITY).paper_product(iv(1.0, 2.0));
        assert!(r.contains(1.0) && r.hi() == f64::INFINITY);
    }

    #[test]
    fn rounded_product_encloses_the_raw_one() {
        let (a, b) = (iv(0.1, 0.7), iv(-0.3, 0.9));
        let raw = a.paper_product_raw(b).expect("finite");
        let r = a.paper_product(b);
        assert!(r.contains_interval(raw) && r.lo() < raw.lo() && r.hi() > raw.hi());
    }
}
