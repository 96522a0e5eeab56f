//! The [`Interval`] type: construction, accessors, constants and set operations.

use std::fmt;

use crate::IntervalError;
use crate::round::{rd, ru, sub_up};

/// A closed, non-empty interval `[lo, hi]` of real numbers with `f64` bounds.
///
/// Invariant (checked by every constructor): neither bound is NaN, `lo <= hi`, `lo < +inf` and
/// `hi > -inf`. Bounds may be infinite (`[-inf, 3]` is the half-line of reals up to 3); such
/// intervals arise from overflow, which is rounded outwards to infinity rather than wrapped into
/// a wrong finite value. Operations never produce NaN bounds: the empty set is represented
/// by `None` (see [`Interval::intersect`]) and undefined operations by an [`IntervalError`].
///
/// The type is 16 bytes, `Copy`, and laid out as `#[repr(C)] { lo, hi }`.
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C)]
pub struct Interval {
    lo: f64,
    hi: f64,
}

/// Whether `[lo, hi]` satisfies the invariant.
#[inline]
pub(crate) const fn valid_bounds(lo: f64, hi: f64) -> bool {
    // `lo <= hi` is false for NaN; `lo < INF` and `hi > -INF` rule out the two empty "infinite
    // points".
    lo <= hi && lo < f64::INFINITY && hi > f64::NEG_INFINITY
}

impl Interval {
    /// The point interval `[0, 0]`.
    pub const ZERO: Self = Self { lo: 0.0, hi: 0.0 };
    /// The point interval `[1, 1]`.
    pub const ONE: Self = Self { lo: 1.0, hi: 1.0 };
    /// `[-1, 1]`, the range of `sin` and `cos`.
    pub const UNIT: Self = Self { lo: -1.0, hi: 1.0 };
    /// The whole real line `[-inf, +inf]`.
    pub const ENTIRE: Self = Self { lo: f64::NEG_INFINITY, hi: f64::INFINITY };
    /// A rigorous enclosure of π: the two adjacent doubles around it.
    pub const PI: Self = Self { lo: std::f64::consts::PI, hi: std::f64::consts::PI.next_up() };
    /// A rigorous enclosure of π/2: the two adjacent doubles around it.
    pub const FRAC_PI_2: Self =
        Self { lo: std::f64::consts::FRAC_PI_2, hi: std::f64::consts::FRAC_PI_2.next_up() };
    /// A rigorous enclosure of 2π: the two adjacent doubles around it.
    pub const TAU: Self = Self { lo: std::f64::consts::TAU, hi: std::f64::consts::TAU.next_up() };

    /// The interval `[lo, hi]`.
    ///
    /// # Errors
    /// [`IntervalError::InvalidBounds`] if a bound is NaN, `lo > hi`, or both bounds are the same
    /// infinity.
    ///
    /// ```
    /// use interval::{Interval, IntervalError};
    /// assert_eq!(Interval::new(1.0, 2.0)?.width(), 1.0);
    /// assert_eq!(
    ///     Interval::new(2.0, 1.0),
    ///     Err(IntervalError::InvalidBounds { lo: 2.0, hi: 1.0 })
    /// );
    /// # Ok::<(), IntervalError>(())
    /// ```
    pub const fn new(lo: f64, hi: f64) -> Result<Self, IntervalError> {
        if valid_bounds(lo, hi) {
            Ok(Self { lo, hi })
        } else {
            Err(IntervalError::InvalidBounds { lo, hi })
        }
    }

    /// The point interval `[x, x]` of a finite `x`.
    ///
    /// # Errors
    /// [`IntervalError::InvalidBounds`] (with `lo = hi = x`) if `x` is NaN or infinite: an
    /// infinity is not a real number, so `[inf, inf]` would be empty.
    pub const fn point(x: f64) -> Result<Self, IntervalError> {
        Self::new(x, x)
    }

    /// Builds an interval the caller has already proved valid (checked in debug builds).
    #[inline(always)]
    pub(crate) const fn new_unchecked(lo: f64, hi: f64) -> Self {
        debug_assert!(valid_bounds(lo, hi));
        Self { lo, hi }
    }

    /// The smallest interval containing every value of `values`.
    ///
    /// # Errors
    /// [`IntervalError::EmptyHull`] for an empty slice; [`IntervalError::InvalidBounds`] naming
    /// the value if one is NaN, or if the hull would be `[inf, inf]` / `[-inf, -inf]`.
    pub fn hull_of(values: &[f64]) -> Result<Self, IntervalError> {
        let Some(&first) = values.first() else { return Err(IntervalError::EmptyHull) };
        let (mut lo, mut hi) = (first, first);
        for &v in values {
            if v.is_nan() {
                return Err(IntervalError::InvalidBounds { lo: v, hi: v });
            }
            lo = lo.min(v);
            hi = hi.max(v);
        }
        Self::new(lo, hi)
    }

    /// Lower bound.
    #[inline(always)]
    #[must_use]
    pub const fn lo(self) -> f64 {
        self.lo
    }

    /// Upper bound.
    #[inline(always)]
    #[must_use]
    pub const fn hi(self) -> f64 {
        self.hi
    }

    /// Both bounds as `(lo, hi)`.
    #[inline(always)]
    #[must_use]
    pub const fn bounds(self) -> (f64, f64) {
        (self.lo, self.hi)
    }

    /// The smallest double ≥ the width `hi − lo` (exact when representable, `+inf` for an
    /// unbounded interval).
    #[inline]
    #[must_use]
    pub fn width(self) -> f64 {
        sub_up(self.hi, self.lo)
    }

    /// A point of the interval near its centre (not rounded in any direction; always inside).
    ///
    /// For unbounded intervals: `0` for the entire line, `±f64::MAX` for half-lines.
    #[must_use]
    pub fn mid(self) -> f64 {
        match (self.lo.is_infinite(), self.hi.is_infinite()) {
            (true, true) => 0.0,
            (true, false) => -f64::MAX,
            (false, true) => f64::MAX,
            (false, false) => {
                let m = 0.5 * (self.lo + self.hi);
                let m = if m.is_finite() { m } else { 0.5 * self.lo + 0.5 * self.hi };
                m.clamp(self.lo, self.hi)
            }
        }
    }

    /// An upper bound of the radius: `max(mid − lo, hi − mid)` rounded up, so that
    /// `[mid − rad, mid + rad]` contains the interval.
    #[must_use]
    pub fn rad(self) -> f64 {
        if self.is_point() {
            return 0.0;
        }
        let m = self.mid();
        sub_up(m, self.lo).max(sub_up(self.hi, m))
    }

    /// Magnitude: `max |x|` over the interval (exact).
    #[inline]
    #[must_use]
    pub fn mag(self) -> f64 {
        self.lo.abs().max(self.hi.abs())
    }

    /// Mignitude: `min |x|` over the interval (exact).
    #[inline]
    #[must_use]
    pub fn mig(self) -> f64 {
        if self.contains(0.0) { 0.0 } else { self.lo.abs().min(self.hi.abs()) }
    }

    /// Whether the interval is a single point.
    #[inline]
    #[must_use]
    pub fn is_point(self) -> bool {
        self.hi <= self.lo
    }

    /// Whether both bounds are finite.
    #[inline]
    #[must_use]
    pub fn is_bounded(self) -> bool {
        self.lo.is_finite() && self.hi.is_finite()
    }

    /// Whether `x` lies in the interval (NaN never does).
    #[inline]
    #[must_use]
    pub fn contains(self, x: f64) -> bool {
        self.lo <= x && x <= self.hi
    }

    /// Whether `other` is a subset of `self`.
    #[inline]
    #[must_use]
    pub fn contains_interval(self, other: Self) -> bool {
        self.lo <= other.lo && other.hi <= self.hi
    }

    /// Whether `self` is a subset of `other`.
    #[inline]
    #[must_use]
    pub fn is_subset(self, other: Self) -> bool {
        other.contains_interval(self)
    }

    /// Whether the two intervals have a point in common.
    #[inline]
    #[must_use]
    pub fn overlaps(self, other: Self) -> bool {
        self.lo <= other.hi && other.lo <= self.hi
    }

    /// The convex hull: the smallest interval containing both (exact, no rounding needed).
    #[inline]
    #[must_use]
    pub fn hull(self, other: Self) -> Self {
        Self::new_unchecked(self.lo.min(other.lo), self.hi.max(other.hi))
    }

    /// The intersection, or `None` if the intervals are disjoint (exact).
    #[inline]
    #[must_use]
    pub fn intersect(self, other: Self) -> Option<Self> {
        let lo = self.lo.max(other.lo);
        let hi = self.hi.min(other.hi);
        if lo <= hi { Some(Self::new_unchecked(lo, hi)) } else { None }
    }

    /// `[lo − eps, hi + eps]`, rounded outwards (exactly `self` when `eps == 0`).
    ///
    /// This is the "± noise · dt" widening of the reference predictor.
    ///
    /// # Errors
    /// [`IntervalError::InvalidRadius`] if `eps` is negative or NaN (`+inf` gives the entire
    /// line).
    pub fn inflate(self, eps: f64) -> Result<Self, IntervalError> {
        if eps > 0.0 {
            Ok(Self::new_unchecked(rd(self.lo - eps), ru(self.hi + eps)))
        } else if eps >= 0.0 {
            Ok(self)
        } else {
            Err(IntervalError::InvalidRadius { eps })
        }
    }

    /// Replaces bounds of magnitude below `1e-300` by `±1e-300` outwards, or by `0` where that
    /// is inwards of the sign (a sound widening, never a narrowing).
    ///
    /// Outward rounding turns an exact `0` into `±5e-324`, and products with subnormal
    /// operands or results take microcode assists on x86 (tens of times slower, and invisible
    /// in instruction counts); flushing keeps products with O(1)–O(100) factors normal.
    #[inline]
    #[must_use]
    pub fn flush_tiny(self) -> Self {
        const TINY: f64 = 1e-300;
        let (mut lo, mut hi) = (self.lo, self.hi);
        if lo.abs() < TINY {
            lo = if lo < 0.0 { -TINY } else { 0.0 };
        }
        if hi.abs() < TINY {
            hi = if hi > 0.0 { TINY } else { 0.0 };
        }
        Self::new_unchecked(lo, hi)
    }

    /// Clamps every point into `bounds`: `{clamp(x, bounds.lo, bounds.hi) : x ∈ self}` (exact).
    ///
    /// Used for saturations such as `a ∈ [−a_max, a_max]`.
    #[inline]
    #[must_use]
    pub fn clamp(self, bounds: Self) -> Self {
        Self::new_unchecked(
            self.lo.clamp(bounds.lo, bounds.hi),
            self.hi.clamp(bounds.lo, bounds.hi),
        )
    }
}

impl fmt::Display for Interval {
    /// Writes `[lo, hi]`, forwarding the format spec (e.g. `{:.3}`) to both bounds.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("[")?;
        fmt::Display::fmt(&self.lo, f)?;
        f.write_str(", ")?;
        fmt::Display::fmt(&self.hi, f)?;
        f.write_str("]")
    }
}

impl TryFrom<(f64, f64)> for Interval {
    type Error = IntervalError;

    fn try_from((lo, hi): (f64, f64)) -> Result<Self, IntervalError> {
        Self::new(lo, hi)
    }
}

impl TryFrom<f64> for Interval {
    type Error = IntervalError;

    fn try_from(x: f64) -> Result<Self, IntervalError> {
        Self::point(x)
    }
}

impl From<Interval> for (f64, f64) {
    fn from(x: Interval) -> Self {
        x.bounds()
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::float_cmp)]

    use super::*;

    #[test]
    fn invalid_bounds_are_errors_naming_them() {
        let inf = f64::INFINITY;
        assert_eq!(Interval::new(2.0, 1.0), Err(IntervalError::InvalidBounds { lo: 2.0, hi: 1.0 }));
        assert_eq!(Interval::new(inf, inf), Err(IntervalError::InvalidBounds { lo: inf, hi: inf }));
        assert_eq!(
            Interval::new(-inf, -inf),
            Err(IntervalError::InvalidBounds { lo: -inf, hi: -inf })
        );
        for (lo, hi) in [(f64::NAN, 1.0), (0.0, f64::NAN), (f64::NAN, f64::NAN)] {
            assert!(matches!(Interval::new(lo, hi), Err(IntervalError::InvalidBounds { .. })));
        }
        assert_eq!(Interval::point(inf), Err(IntervalError::InvalidBounds { lo: inf, hi: inf }));
        assert!(matches!(Interval::point(f64::NAN), Err(IntervalError::InvalidBounds { .. })));
        assert!(matches!(Interval::try_from(f64::NAN), Err(IntervalError::InvalidBounds { .. })));
        assert_eq!(
            Interval::try_from((3.0, 1.0)),
            Err(IntervalError::InvalidBounds { lo: 3.0, hi: 1.0 })
        );
        let msg = IntervalError::InvalidBounds { lo: 2.5, hi: 1.5 }.to_string();
        assert!(msg.contains("2.5") && msg.contains("1.5") && msg.contains("lo <= hi"), "{msg}");
    }

    #[test]
    fn half_lines_and_entire_are_valid() {
        let inf = f64::INFINITY;
        assert!(Interval::new(-inf, 3.0).is_ok());
        assert!(Interval::new(3.0, inf).is_ok());
        assert_eq!(Interval::new(-inf, inf), Ok(Interval::ENTIRE));
        assert_eq!(Interval::ENTIRE.mid(), 0.0);
        assert_eq!(Interval::new(-inf, 3.0).map(Interval::mid), Ok(-f64::MAX));
        assert_eq!(Interval::ENTIRE.width(), inf);
    }

    #[test]
    fn hull_of_checks_its_input() {
        assert_eq!(Interval::hull_of(&[]), Err(IntervalError::EmptyHull));
        assert!(matches!(
            Interval::hull_of(&[1.0, f64::NAN]),
            Err(IntervalError::InvalidBounds { .. })
        ));
        assert_eq!(Interval::hull_of(&[3.0, -1.0, 2.0]), Interval::new(-1.0, 3.0));
    }

    proptest::proptest! {
        /// Flushing only widens, and leaves no bound of magnitude in (0, 1e-300).
        #[test]
        fn flush_tiny_widens_and_leaves_no_subnormal(
            a in proptest::num::f64::NORMAL | proptest::num::f64::SUBNORMAL | proptest::num::f64::ZERO,
            b in proptest::num::f64::NORMAL | proptest::num::f64::SUBNORMAL | proptest::num::f64::ZERO,
        ) {
            let x = Interval::new(a.min(b), a.max(b)).expect("valid");
            let f = x.flush_tiny();
            proptest::prop_assert!(f.contains_interval(x));
            for v in [f.lo(), f.hi()] {
                proptest::prop_assert!(v == 0.0 || v.abs() >= 1e-300, "{f}");
            }
            if x.lo().abs() >= 1e-300 && x.hi().abs() >= 1e-300 {
                proptest::prop_assert_eq!(f, x);
            }
        }
    }

    #[test]
    fn inflate_rejects_negative_and_nan_radii() {
        let x = Interval::UNIT;
        assert_eq!(x.inflate(-0.5), Err(IntervalError::InvalidRadius { eps: -0.5 }));
        assert!(matches!(x.inflate(f64::NAN), Err(IntervalError::InvalidRadius { .. })));
        assert_eq!(x.inflate(0.0), Ok(x));
        assert_eq!(x.inflate(f64::INFINITY), Ok(Interval::ENTIRE));
        let y = x.inflate(0.5).expect("valid");
        assert!(y.lo() < -1.5 && y.hi() > 1.5 && y.hi() < 1.5 + 1e-15);
    }

    #[test]
    fn accessors_and_set_operations() {
        let x = Interval::new(-1.0, 3.0).expect("valid");
        assert_eq!((x.lo(), x.hi(), x.width(), x.mid(), x.rad()), (-1.0, 3.0, 4.0, 1.0, 2.0));
        assert_eq!((x.mag(), x.mig()), (3.0, 0.0));
        assert!(x.contains(0.0) && !x.contains(3.5) && !x.contains(f64::NAN));
        let y = Interval::new(2.0, 5.0).expect("valid");
        assert_eq!(x.hull(y), Interval::new(-1.0, 5.0).expect("valid"));
        assert_eq!(x.intersect(y), Some(Interval::new(2.0, 3.0).expect("valid")));
        assert_eq!(x.intersect(Interval::new(4.0, 5.0).expect("valid")), None);
        assert_eq!(y.mig(), 2.0);
        assert_eq!(x.clamp(Interval::UNIT), Interval::UNIT);
        assert_eq!(format!("{x}"), "[-1, 3]");
        assert_eq!(format!("{:.2}", Interval::PI), "[3.14, 3.14]");
        assert_eq!(std::mem::size_of::<Interval>(), 16);
        // The π enclosure is rigorous: the two doubles around π.
        assert!(Interval::PI.lo() < Interval::PI.hi());
        assert_eq!(Interval::PI.lo().next_up(), Interval::PI.hi());
    }
}
