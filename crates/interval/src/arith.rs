//! Arithmetic operators: `+ − × ÷`, negation, mixed interval/scalar operators, `recip`, `sqr`,
//! `sqrt`, `abs`, `min`, `max`, and the positive and negative parts.
//!
//! Every bound is rounded outwards (one `next_down`/`next_up` after each correctly rounded
//! primitive), so results enclose the exact real result. Operations that only select or negate
//! bounds (`neg`, `abs`, `min`, `max`, parts, `hull`) are exact and are not widened.
//!
//! Mixed operators with an `f64` operand treat it as the point interval `[s, s]`. A NaN or
//! infinite scalar is not a real number, so no real result exists; the infallible operators then
//! return [`Interval::ENTIRE`] (which is still an enclosure of anything) rather than NaN bounds.
//! Use [`Interval::point`] first to get an error instead.

use std::ops::{Add, AddAssign, Div, Mul, MulAssign, Neg, Sub, SubAssign};

use crate::round::{mul0, rd, ru};
use crate::{Interval, IntervalError};

impl Neg for Interval {
    type Output = Self;

    /// `[−hi, −lo]` (exact).
    #[inline(always)]
    fn neg(self) -> Self {
        Self::new_unchecked(-self.hi(), -self.lo())
    }
}

impl Add for Interval {
    type Output = Self;

    /// `[lo₁ + lo₂, hi₁ + hi₂]`, rounded outwards.
    #[inline(always)]
    fn add(self, rhs: Self) -> Self {
        Self::new_unchecked(rd(self.lo() + rhs.lo()), ru(self.hi() + rhs.hi()))
    }
}

impl Sub for Interval {
    type Output = Self;

    /// `[lo₁ − hi₂, hi₁ − lo₂]`, rounded outwards.
    #[inline(always)]
    fn sub(self, rhs: Self) -> Self {
        Self::new_unchecked(rd(self.lo() - rhs.hi()), ru(self.hi() - rhs.lo()))
    }
}

impl Mul for Interval {
    type Output = Self;

    /// The tight product: the min and max of the four endpoint products, each rounded outwards
    /// (branch-free; `0 · ∞` counts as 0).
    #[inline(always)]
    fn mul(self, rhs: Self) -> Self {
        let (a, b, c, d) = (self.lo(), self.hi(), rhs.lo(), rhs.hi());
        let (p1, p2, p3, p4) = (a * c, a * d, b * c, b * d);
        // `f64::min`/`max` ignore a NaN operand, and a NaN product can only be 0 · ±inf, whose
        // value is 0 under the interval convention; some other corner then supplies the bound,
        // except when all four are NaN ([0, 0] times an unbounded interval), fixed below.
        let lo = p1.min(p2).min(p3.min(p4));
        let hi = p1.max(p2).max(p3.max(p4));
        let lo = if lo.is_nan() { 0.0 } else { lo };
        let hi = if hi.is_nan() { 0.0 } else { hi };
        Self::new_unchecked(rd(lo), ru(hi))
    }
}

impl Div for Interval {
    type Output = Result<Self, IntervalError>;

    /// The tight quotient (min and max of the four endpoint quotients, rounded outwards).
    ///
    /// # Errors
    /// [`IntervalError::DivisionByZero`] if the divisor contains 0 (including `[0, 0]` and
    /// divisors with 0 as a bound).
    #[inline]
    fn div(self, rhs: Self) -> Result<Self, IntervalError> {
        if rhs.contains(0.0) {
            return Err(IntervalError::DivisionByZero { divisor: rhs });
        }
        let (a, b, c, d) = (self.lo(), self.hi(), rhs.lo(), rhs.hi());
        // A NaN quotient is ±inf/±inf; the other corner with the same numerator and the finite
        // (non-zero) divisor bound supplies the extreme value, so ignoring it is sound.
        let (q1, q2, q3, q4) = (a / c, a / d, b / c, b / d);
        let lo = q1.min(q2).min(q3.min(q4));
        let hi = q1.max(q2).max(q3.max(q4));
        Ok(Self::new_unchecked(rd(lo), ru(hi)))
    }
}

impl Interval {
    /// `s · self` for a finite scalar, rounded outwards (exactly `[0, 0]` for `s = 0` or
    /// `self = [0, 0]`).
    ///
    /// A NaN or infinite `s` gives [`Interval::ENTIRE`] (see the crate docs).
    #[inline]
    #[must_use]
    pub fn scale(self, s: f64) -> Self {
        if !s.is_finite() {
            return Self::ENTIRE;
        }
        // A zero factor (the scalar or the point interval [0, 0]) gives exactly 0.
        if s == 0.0 || (self.lo() == 0.0 && self.hi() == 0.0) {
            return Self::ZERO;
        }
        let (a, b) = (mul0(s, self.lo()), mul0(s, self.hi()));
        let (lo, hi) = if s > 0.0 { (a, b) } else { (b, a) };
        Self::new_unchecked(rd(lo), ru(hi))
    }

    /// `self + s` for a finite scalar, rounded outwards (exactly `self` for `s = 0`).
    ///
    /// A NaN or infinite `s` gives [`Interval::ENTIRE`] (see the crate docs).
    #[inline]
    #[must_use]
    pub fn shift(self, s: f64) -> Self {
        if !s.is_finite() {
            return Self::ENTIRE;
        }
        if s == 0.0 {
            return self;
        }
        Self::new_unchecked(rd(self.lo() + s), ru(self.hi() + s))
    }

    /// `1 / self`, rounded outwards.
    ///
    /// # Errors
    /// [`IntervalError::DivisionByZero`] if `self` contains 0.
    ///
    /// ```
    /// use interval::{Interval, IntervalError};
    /// let r = Interval::new(2.0, 4.0)?.recip()?;
    /// assert!(r.contains(0.25) && r.contains(0.5));
    /// let z = Interval::new(-1.0, 1.0)?;
    /// assert_eq!(z.recip(), Err(IntervalError::DivisionByZero { divisor: z }));
    /// # Ok::<(), IntervalError>(())
    /// ```
    #[inline]
    pub fn recip(self) -> Result<Self, IntervalError> {
        let (lo, hi) = self.bounds();
        if self.contains(0.0) {
            return Err(IntervalError::DivisionByZero { divisor: self });
        }
        let (rlo, rhi) = (rd(1.0 / hi), ru(1.0 / lo));
        // The sign of 1/x is the sign of x, which is constant: clamp the widening at 0.
        Ok(if lo > 0.0 {
            Self::new_unchecked(rlo.max(0.0), rhi)
        } else {
            Self::new_unchecked(rlo, rhi.min(0.0))
        })
    }

    /// `{x² : x ∈ self}` (tight: `[0, max²]` when 0 is inside), rounded outwards.
    #[inline]
    #[must_use]
    pub fn sqr(self) -> Self {
        let (lo, hi) = self.bounds();
        if lo >= 0.0 {
            Self::new_unchecked(rd(lo * lo).max(0.0), ru(hi * hi))
        } else if hi <= 0.0 {
            Self::new_unchecked(rd(hi * hi).max(0.0), ru(lo * lo))
        } else {
            Self::new_unchecked(0.0, ru((lo * lo).max(hi * hi)))
        }
    }

    /// `√self`, rounded outwards.
    ///
    /// # Errors
    /// [`IntervalError::OutOfDomain`] if `self` has a negative part (`lo < 0`; `-0.0` is fine).
    #[inline]
    pub fn sqrt(self) -> Result<Self, IntervalError> {
        let (lo, hi) = self.bounds();
        if lo < 0.0 {
            return Err(IntervalError::OutOfDomain {
                op: "sqrt",
                input: self,
                domain: "[0, +inf]",
            });
        }
        Ok(Self::new_unchecked(rd(lo.sqrt()).max(0.0), ru(hi.sqrt())))
    }

    /// `{|x| : x ∈ self}` (exact).
    #[inline]
    #[must_use]
    pub fn abs(self) -> Self {
        let (lo, hi) = self.bounds();
        if lo >= 0.0 {
            self
        } else if hi <= 0.0 {
            -self
        } else {
            Self::new_unchecked(0.0, (-lo).max(hi))
        }
    }

    /// `{min(x, y) : x ∈ self, y ∈ other}` (exact). `x.min(Interval::ZERO)` is the literal
    /// "projection onto ℝ⁻", `min(x, 0)`.
    #[inline]
    #[must_use]
    pub fn min(self, other: Self) -> Self {
        Self::new_unchecked(self.lo().min(other.lo()), self.hi().min(other.hi()))
    }

    /// `{max(x, y) : x ∈ self, y ∈ other}` (exact).
    #[inline]
    #[must_use]
    pub fn max(self, other: Self) -> Self {
        Self::new_unchecked(self.lo().max(other.lo()), self.hi().max(other.hi()))
    }

    /// The paper's positive part `p(x) = max(x, 0)` applied to the interval (exact).
    #[inline]
    #[must_use]
    pub fn pos_part(self) -> Self {
        Self::new_unchecked(self.lo().max(0.0), self.hi().max(0.0))
    }

    /// The paper's negative part `n(x) = max(−x, 0)` applied to the interval (exact; note the
    /// result is non-negative, see [`crate::n`] for the paper's ambiguity).
    #[inline]
    #[must_use]
    pub fn neg_part(self) -> Self {
        Self::new_unchecked((-self.hi()).max(0.0), (-self.lo()).max(0.0))
    }
}

impl Add<f64> for Interval {
    type Output = Interval;
    /// `self + [s, s]`, rounded outwards (see [`Interval::shift`]).
    #[inline]
    fn add(self, s: f64) -> Interval {
        self.shift(s)
    }
}
impl Add<Interval> for f64 {
    type Output = Interval;
    /// `[s, s] + x`, rounded outwards (see [`Interval::shift`]).
    #[inline]
    fn add(self, x: Interval) -> Interval {
        x.shift(self)
    }
}
impl Sub<f64> for Interval {
    type Output = Interval;
    /// `self − [s, s]`, rounded outwards.
    #[inline]
    fn sub(self, s: f64) -> Interval {
        self.shift(-s)
    }
}
impl Sub<Interval> for f64 {
    type Output = Interval;
    /// `[s, s] − x`, rounded outwards.
    #[inline]
    fn sub(self, x: Interval) -> Interval {
        (-x).shift(self)
    }
}
impl Mul<f64> for Interval {
    type Output = Interval;
    /// `self · s`, rounded outwards (see [`Interval::scale`]).
    #[inline]
    fn mul(self, s: f64) -> Interval {
        self.scale(s)
    }
}
impl Mul<Interval> for f64 {
    type Output = Interval;
    /// `s · x`, rounded outwards (see [`Interval::scale`]).
    #[inline]
    fn mul(self, x: Interval) -> Interval {
        x.scale(self)
    }
}
impl Div<f64> for Interval {
    type Output = Result<Interval, IntervalError>;
    /// `self / [s, s]`.
    ///
    /// # Errors
    /// [`IntervalError::InvalidBounds`] for a NaN or infinite `s`,
    /// [`IntervalError::DivisionByZero`] for `s = 0`.
    #[inline]
    fn div(self, s: f64) -> Result<Interval, IntervalError> {
        let divisor = Interval::point(s)?;
        if s == 0.0 {
            return Err(IntervalError::DivisionByZero { divisor });
        }
        // The two endpoint quotients (the four of the general quotient pair up).
        let (a, b) = (self.lo() / s, self.hi() / s);
        let (lo, hi) = if s > 0.0 { (a, b) } else { (b, a) };
        Ok(Interval::new_unchecked(rd(lo), ru(hi)))
    }
}
impl Div<Interval> for f64 {
    type Output = Result<Interval, IntervalError>;
    /// `[s, s] / x`.
    ///
    /// # Errors
    /// [`IntervalError::InvalidBounds`] for a NaN or infinite `s`,
    /// [`IntervalError::DivisionByZero`] if `x` contains 0.
    #[inline]
    fn div(self, x: Interval) -> Result<Interval, IntervalError> {
        let s = Interval::point(self)?;
        if x.contains(0.0) {
            return Err(IntervalError::DivisionByZero { divisor: x });
        }
        // The two endpoint quotients (the four of the general quotient pair up); never NaN,
        // the numerator being finite.
        let (q1, q2) = (s.lo() / x.lo(), s.lo() / x.hi());
        Ok(Interval::new_unchecked(rd(q1.min(q2)), ru(q1.max(q2))))
    }
}
impl AddAssign for Interval {
    #[inline]
    fn add_assign(&mut self, rhs: Interval) {
        *self = *self + rhs;
    }
}
impl SubAssign for Interval {
    #[inline]
    fn sub_assign(&mut self, rhs: Interval) {
        *self = *self - rhs;
    }
}
impl MulAssign for Interval {
    #[inline]
    fn mul_assign(&mut self, rhs: Interval) {
        *self = *self * rhs;
    }
}
impl AddAssign<f64> for Interval {
    #[inline]
    fn add_assign(&mut self, rhs: f64) {
        *self = *self + rhs;
    }
}
impl SubAssign<f64> for Interval {
    #[inline]
    fn sub_assign(&mut self, rhs: f64) {
        *self = *self - rhs;
    }
}
impl MulAssign<f64> for Interval {
    #[inline]
    fn mul_assign(&mut self, rhs: f64) {
        *self = *self * rhs;
    }
}

impl std::iter::Sum for Interval {
    fn sum<I: Iterator<Item = Interval>>(iter: I) -> Self {
        iter.reduce(|acc, x| acc + x).unwrap_or(Self::ZERO)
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
    fn division_by_an_interval_containing_zero_is_an_error() {
        let a = iv(1.0, 2.0);
        for d in [iv(-1.0, 1.0), iv(0.0, 1.0), iv(-1.0, 0.0), Interval::ZERO, Interval::ENTIRE] {
            assert_eq!(a / d, Err(IntervalError::DivisionByZero { divisor: d }));
            assert_eq!(d.recip(), Err(IntervalError::DivisionByZero { divisor: d }));
            assert_eq!(1.0 / d, Err(IntervalError::DivisionByZero { divisor: d }));
        }
        assert_eq!(a / 0.0, Err(IntervalError::DivisionByZero { divisor: Interval::ZERO }));
        assert!(matches!(a / f64::NAN, Err(IntervalError::InvalidBounds { .. })));
        assert!(matches!(f64::INFINITY / a, Err(IntervalError::InvalidBounds { .. })));
        let msg = IntervalError::DivisionByZero { divisor: iv(-1.0, 2.0) }.to_string();
        assert!(msg.contains("[-1, 2]") && msg.contains("contains 0"), "{msg}");
    }

    #[test]
    fn sqrt_of_a_negative_part_is_an_error() {
        let x = iv(-1.0, 4.0);
        assert_eq!(
            x.sqrt(),
            Err(IntervalError::OutOfDomain { op: "sqrt", input: x, domain: "[0, +inf]" })
        );
        assert!(iv(-0.0, 4.0).sqrt().is_ok_and(|r| r.contains(0.0) && r.contains(2.0)));
        let msg = x.sqrt().unwrap_err().to_string();
        assert!(
            msg.contains("sqrt") && msg.contains("[-1, 4]") && msg.contains("[0, +inf]"),
            "{msg}"
        );
    }

    #[test]
    fn products_are_tight_and_outward() {
        let r = iv(-1.0, 2.0) * iv(-3.0, 4.0);
        assert!(r.contains(-6.0) && r.contains(8.0));
        assert_eq!((r.lo().next_up(), r.hi().next_down()), (-6.0, 8.0));
        // 0 · ∞ = 0.
        assert_eq!(Interval::ZERO * Interval::ENTIRE, iv(0.0f64.next_down(), 0.0f64.next_up()));
        assert_eq!(iv(0.0, 1.0) * iv(1.0, f64::INFINITY), iv(0.0f64.next_down(), f64::INFINITY));
        // Overflow goes to infinity, never to NaN or a wrong finite value.
        let big = iv(f64::MAX, f64::MAX);
        assert_eq!(big * big, iv(f64::MAX, f64::INFINITY));
        assert_eq!(big + big, iv(f64::MAX, f64::INFINITY));
    }

    #[test]
    fn exact_operations_are_not_widened() {
        let x = iv(-1.5, 2.0);
        assert_eq!(-x, iv(-2.0, 1.5));
        assert_eq!(x.abs(), iv(0.0, 2.0));
        assert_eq!(x * 0.0, Interval::ZERO);
        assert_eq!(x + 0.0, x);
        assert_eq!(x.pos_part(), iv(0.0, 2.0));
        assert_eq!(x.neg_part(), iv(0.0, 1.5));
        assert_eq!(x.min(Interval::ZERO), iv(-1.5, 0.0));
        assert_eq!(x.max(Interval::ZERO), iv(0.0, 2.0));
        assert_eq!(x.sqr().lo(), 0.0);
    }

    #[test]
    fn non_finite_scalars_give_the_entire_line() {
        let x = iv(1.0, 2.0);
        assert_eq!(x * f64::NAN, Interval::ENTIRE);
        assert_eq!(f64::INFINITY * x, Interval::ENTIRE);
        assert_eq!(x + f64::NEG_INFINITY, Interval::ENTIRE);
        assert_eq!(f64::NAN - x, Interval::ENTIRE);
    }

    #[test]
    fn recip_keeps_its_sign() {
        let r = iv(10.0, f64::INFINITY).recip().expect("positive");
        assert_eq!(r.lo(), 0.0);
        assert!(r.contains(0.1));
        let r = iv(f64::NEG_INFINITY, -10.0).recip().expect("negative");
        assert_eq!(r.hi(), 0.0);
        let mut y = iv(1.0, 2.0);
        y += iv(1.0, 1.0);
        y -= 1.0;
        y *= 2.0;
        assert!(y.contains(2.0) && y.contains(4.0) && y.width() < 2.0 + 1e-14);
        let s: Interval = [iv(1.0, 1.0), iv(2.0, 2.0)].into_iter().sum();
        assert!(s.contains(3.0) && s.width() < 1e-15);
    }
}
