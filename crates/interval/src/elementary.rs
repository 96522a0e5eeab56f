//! Elementary functions: `sin`, `cos`, `tan`, `atan`, `asin`, `acos`, `exp`, and the generic
//! domain-checked monotone helpers [`Interval::map_increasing`] / [`Interval::map_decreasing`].
//!
//! Endpoints are evaluated with the platform libm (`f64::sin`, …), which is *not* correctly
//! rounded, and then widened by [`LIBM_ULPS`] floating-point numbers in each direction (glibc
//! documents at most 1 ulp of error for these functions; the second ulp is a safety margin for
//! other libms). Results of `sin`/`cos` are clamped to `[−1, 1]`, those of `atan`/`asin` to
//! the enclosure of `[−π/2, π/2]`.
//!
//! The sin/cos algorithm is described on the crate front page.

use crate::round::{down_by, mul_down, mul_up, rd, ru, up_by};
use crate::{Interval, IntervalError};

/// How many floating-point numbers libm endpoint values are widened by, in each direction.
pub const LIBM_ULPS: u32 = 2;

/// Above this magnitude, non-point `sin`/`cos` give `[−1, 1]` and non-point `tan` an error.
pub const REDUCTION_LIMIT: f64 = 281_474_976_710_656.0; // 2^48

const HALF_PI_LO: f64 = std::f64::consts::FRAC_PI_2;
const HALF_PI_HI: f64 = std::f64::consts::FRAC_PI_2.next_up();

/// Whether the exact `m·π/2` lies in `[lo, hi]` (decided exactly for |m| < 2^50).
///
/// For `m ≠ 0`, `m·π/2` lies strictly inside `(m·π̲/2, m·π̄/2)` (π is irrational), and for a
/// double `d` and a real `v`, `v < d ⟺ RD(v) < d` because no double lies in `(RD(v), v)`. So
/// the test below is exact given exactly rounded products.
#[inline]
fn multiple_of_half_pi_may_meet(m: f64, lo: f64, hi: f64) -> bool {
    if m == 0.0 {
        return lo <= 0.0 && 0.0 <= hi;
    }
    // Cheap outward test first (false only if surely disjoint).
    let (a, b) = (m * HALF_PI_LO, m * HALF_PI_HI);
    let (elo, ehi) = if m > 0.0 { (a, b) } else { (b, a) };
    if rd(elo) > hi || ru(ehi) < lo {
        return false;
    }
    // Exact test with directed products: the open enclosure meets [lo, hi].
    let (elo, ehi) = if m > 0.0 {
        (mul_down(m, HALF_PI_LO), mul_up(m, HALF_PI_HI))
    } else {
        (mul_down(m, HALF_PI_HI), mul_up(m, HALF_PI_LO))
    };
    elo < hi && lo < ehi
}

/// Whether no multiple of `π/2` lies in `[lo, hi]` (for `|lo|, |hi| ≤ REDUCTION_LIMIT`):
/// the cheap test that lets `sin`, `cos` and `tan` skip [`scan_extrema`]. It may answer
/// `false` for intervals that do avoid every multiple (the scan then decides), never `true`
/// for one that meets a multiple.
///
/// **Why it holds.** `q = fl(x·fl(2/π))` is within `2⁻⁵²·|q|` of the exact `x·2/π` (two
/// roundings of relative error `2⁻⁵³`), and the pads `2⁻⁴⁰·|q| + 10⁻³⁰⁰` exceed that error plus
/// the rounding of the padded sums. So `k = ⌊q_lo − pad⌋ = ⌊q_hi + pad⌋` gives
/// `k < lo·2/π ≤ hi·2/π < k + 1`: no integer `m` has `m·π/2` in `[lo, hi]`. (`|q| < 2⁴⁸` keeps
/// `⌊·⌋` exact.)
#[inline]
fn inside_one_quadrant(lo: f64, hi: f64) -> bool {
    const PAD: f64 = 1.0 / 1_099_511_627_776.0; // 2^-40
    let (ql, qh) = (lo * std::f64::consts::FRAC_2_PI, hi * std::f64::consts::FRAC_2_PI);
    floor_int(ql - (ql.abs() * PAD + 1e-300)) == floor_int(qh + (qh.abs() * PAD + 1e-300))
}

/// `⌊x⌋` as an integer for `|x| < 2⁶²` (exact: the truncation, one less for negative
/// non-integers), without a call to libm's `floor` (baseline x86-64 has no rounding
/// instruction).
#[inline]
fn floor_int(x: f64) -> i64 {
    #[expect(clippy::cast_possible_truncation, reason = "|x| < 2^62 fits in i64")]
    let t = x as i64;
    #[expect(clippy::cast_precision_loss, reason = "the comparison only asks whether x < t")]
    let below = x < t as f64;
    t - i64::from(below)
}

/// For `m·π/2` with `m ≡ parity (mod 2)` inside `[lo, hi]` (finite, `|·| ≤ REDUCTION_LIMIT`),
/// reports whether one with `m − parity ≡ 0 (mod 4)` (a maximum) and one with
/// `m − parity ≡ 2 (mod 4)` (a minimum) may be inside.
fn scan_extrema(lo: f64, hi: f64, parity: i64) -> (bool, bool) {
    let (m0, m1) = candidates(lo, hi);
    let (mut has_max, mut has_min) = (false, false);
    for m in m0..=m1 {
        let k = (m - parity).rem_euclid(4);
        if k % 2 != 0 {
            continue;
        }
        #[expect(clippy::cast_precision_loss, reason = "|m| < 2^53 is exact")]
        if multiple_of_half_pi_may_meet(m as f64, lo, hi) {
            if k == 0 {
                has_max = true;
            } else {
                has_min = true;
            }
        }
    }
    (has_max, has_min)
}

/// The range of integers `m` whose `m·π/2` may lie in `[lo, hi]` (finite,
/// `|·| ≤ REDUCTION_LIMIT`): `|lo·2/π| < 2^48`, so the rounded quotient is off by < 0.1 and
/// one unit of padding suffices (`⌈x⌉ = −⌊−x⌋`, without libm).
fn candidates(lo: f64, hi: f64) -> (i64, i64) {
    (
        floor_int(lo * std::f64::consts::FRAC_2_PI) - 1,
        -floor_int(-(hi * std::f64::consts::FRAC_2_PI)) + 1,
    )
}

/// For `[lo, hi]` (finite, `|·| ≤ REDUCTION_LIMIT`): whether some `m·π/2` with `m ≡ k (mod 4)`
/// may lie inside, for `k = 0..4` (`cos` has its maxima at `k = 0` and minima at `k = 2`,
/// `sin` at `k = 1` and `k = 3`). The same exact tests as [`scan_extrema`], for both
/// functions in one pass.
fn scan_quadrants(lo: f64, hi: f64) -> [bool; 4] {
    let (m0, m1) = candidates(lo, hi);
    let mut hit = [false; 4];
    for m in m0..=m1 {
        #[expect(clippy::cast_precision_loss, reason = "|m| < 2^53 is exact")]
        if multiple_of_half_pi_may_meet(m as f64, lo, hi) {
            #[expect(clippy::cast_possible_truncation, reason = "in 0..4")]
            let k = m.rem_euclid(4) as usize;
            hit[k] = true;
        }
    }
    hit
}

/// Shared body of `sin` (parity 1) and `cos` (parity 0).
fn sin_cos(x: Interval, parity: i64, f: fn(f64) -> f64) -> Interval {
    let (lo, hi) = x.bounds();
    let clamp = |a: f64, b: f64| Interval::new_unchecked(a.max(-1.0), b.min(1.0));
    if !x.is_bounded() {
        return Interval::UNIT;
    }
    if x.is_point() {
        let v = f(lo);
        return clamp(down_by(v, LIBM_ULPS), up_by(v, LIBM_ULPS));
    }
    if hi - lo >= std::f64::consts::TAU || x.mag() > REDUCTION_LIMIT {
        return Interval::UNIT;
    }
    let (fl, fh) = (f(lo), f(hi));
    let (mut rlo, mut rhi) = (down_by(fl.min(fh), LIBM_ULPS), up_by(fl.max(fh), LIBM_ULPS));
    let (has_max, has_min) =
        if inside_one_quadrant(lo, hi) { (false, false) } else { scan_extrema(lo, hi, parity) };
    if has_max {
        rhi = 1.0;
    }
    if has_min {
        rlo = -1.0;
    }
    clamp(rlo, rhi)
}

impl Interval {
    /// `{sin x : x ∈ self}`, enclosed for any input (see the crate docs).
    ///
    /// ```
    /// use interval::Interval;
    /// // The paper's rule misses the minimum at 3π/2 ≈ 4.712 here.
    /// let s = Interval::new(0.0, 8.0)?.sin();
    /// assert_eq!(s.bounds(), (-1.0, 1.0));
    /// # Ok::<(), interval::IntervalError>(())
    /// ```
    #[must_use]
    pub fn sin(self) -> Self {
        sin_cos(self, 1, f64::sin)
    }

    /// `{cos x : x ∈ self}`, enclosed for any input (see the crate docs).
    ///
    /// ```
    /// use interval::Interval;
    /// // [−3.2, −2.9] contains −π, so the lower bound is −1 (the paper's rule says ≈ −0.998).
    /// let c = Interval::new(-3.2, -2.9)?.cos();
    /// assert_eq!(c.lo(), -1.0);
    /// # Ok::<(), interval::IntervalError>(())
    /// ```
    #[must_use]
    pub fn cos(self) -> Self {
        sin_cos(self, 0, f64::cos)
    }

    /// `(self.sin(), self.cos())`, bound for bound, with one quadrant test for both: inside
    /// one quadrant both are monotone and the four widened endpoint values bound them.
    ///
    /// ```
    /// use interval::Interval;
    /// let x = Interval::new(0.50, 0.56)?;
    /// assert_eq!(x.sin_cos(), (x.sin(), x.cos()));
    /// # Ok::<(), interval::IntervalError>(())
    /// ```
    #[must_use]
    pub fn sin_cos(self) -> (Self, Self) {
        let (lo, hi) = self.bounds();
        if !self.is_bounded()
            || self.is_point()
            || hi - lo >= std::f64::consts::TAU
            || self.mag() > REDUCTION_LIMIT
        {
            return (self.sin(), self.cos());
        }
        let bounded = |a: f64, b: f64, max: bool, min: bool| {
            let lo = if min { -1.0 } else { down_by(a.min(b), LIBM_ULPS).max(-1.0) };
            let hi = if max { 1.0 } else { up_by(a.max(b), LIBM_ULPS).min(1.0) };
            Self::new_unchecked(lo, hi)
        };
        let hit = if inside_one_quadrant(lo, hi) { [false; 4] } else { scan_quadrants(lo, hi) };
        (bounded(lo.sin(), hi.sin(), hit[1], hit[3]), bounded(lo.cos(), hi.cos(), hit[0], hit[2]))
    }

    /// `{tan x : x ∈ self}` for an interval between two consecutive poles.
    ///
    /// # Errors
    /// [`IntervalError::OutOfDomain`] if the interval is unbounded, may contain a pole
    /// `(k + ½)π`, or is not a point and exceeds [`REDUCTION_LIMIT`] in magnitude (where no pole
    /// can be excluded cheaply).
    pub fn tan(self) -> Result<Self, IntervalError> {
        let (lo, hi) = self.bounds();
        let err = || IntervalError::OutOfDomain {
            op: "tan",
            input: self,
            domain: "an interval strictly between two consecutive poles (k + 1/2)π",
        };
        if !self.is_bounded() {
            return Err(err());
        }
        if self.is_point() {
            let t = lo.tan();
            return Ok(Self::new_unchecked(down_by(t, LIBM_ULPS), up_by(t, LIBM_ULPS)));
        }
        if hi - lo >= std::f64::consts::PI || self.mag() > REDUCTION_LIMIT {
            return Err(err());
        }
        // Poles are the odd multiples of π/2: parity 1, either kind of "extremum".
        let (a, b) =
            if inside_one_quadrant(lo, hi) { (false, false) } else { scan_extrema(lo, hi, 1) };
        if a || b {
            return Err(err());
        }
        Self::new(down_by(lo.tan(), LIBM_ULPS), up_by(hi.tan(), LIBM_ULPS)).map_err(|_| err())
    }

    /// `{atan x : x ∈ self}` (monotone on ℝ), clamped to the enclosure of `[−π/2, π/2]`.
    #[must_use]
    pub fn atan(self) -> Self {
        let (lo, hi) = self.bounds();
        Self::new_unchecked(
            down_by(lo.atan(), LIBM_ULPS).max(-HALF_PI_HI),
            up_by(hi.atan(), LIBM_ULPS).min(HALF_PI_HI),
        )
    }

    /// `{asin x : x ∈ self}`, clamped to the enclosure of `[−π/2, π/2]`.
    ///
    /// # Errors
    /// [`IntervalError::OutOfDomain`] unless `self ⊆ [−1, 1]`.
    pub fn asin(self) -> Result<Self, IntervalError> {
        let (lo, hi) = self.bounds();
        if !Self::UNIT.contains_interval(self) {
            return Err(IntervalError::OutOfDomain { op: "asin", input: self, domain: "[-1, 1]" });
        }
        Ok(Self::new_unchecked(
            down_by(lo.asin(), LIBM_ULPS).max(-HALF_PI_HI),
            up_by(hi.asin(), LIBM_ULPS).min(HALF_PI_HI),
        ))
    }

    /// `{acos x : x ∈ self}` (decreasing), clamped to the enclosure of `[0, π]`.
    ///
    /// # Errors
    /// [`IntervalError::OutOfDomain`] unless `self ⊆ [−1, 1]`.
    pub fn acos(self) -> Result<Self, IntervalError> {
        let (lo, hi) = self.bounds();
        if !Self::UNIT.contains_interval(self) {
            return Err(IntervalError::OutOfDomain { op: "acos", input: self, domain: "[-1, 1]" });
        }
        Ok(Self::new_unchecked(
            down_by(hi.acos(), LIBM_ULPS).max(0.0),
            up_by(lo.acos(), LIBM_ULPS).min(Self::PI.hi()),
        ))
    }

    /// `{eˣ : x ∈ self}` (monotone on ℝ; overflow gives `+inf` as upper bound).
    #[must_use]
    pub fn exp(self) -> Self {
        let (lo, hi) = self.bounds();
        Self::new_unchecked(down_by(lo.exp(), LIBM_ULPS).max(0.0), up_by(hi.exp(), LIBM_ULPS))
    }

    /// Applies a non-decreasing function `f` that is declared on `domain`, evaluating it at the
    /// two endpoints and widening the values by `ulps` floating-point numbers each way.
    ///
    /// This replaces the paper's "any other function is increasing": the caller states where
    /// `f` is monotone and how accurate its implementation is (`ulps` must bound the error of
    /// `f` in units in the last place; [`LIBM_ULPS`] for libm functions), and the helper checks
    /// the argument against the domain.
    ///
    /// # Errors
    /// [`IntervalError::NotInDomain`] unless `self ⊆ domain`; [`IntervalError::NanResult`] if `f`
    /// returns NaN at an endpoint; [`IntervalError::NotMonotone`] if `f(lo) > f(hi)` (so `f`
    /// is not non-decreasing after all).
    ///
    /// ```
    /// use interval::{Interval, IntervalError, LIBM_ULPS};
    /// let pos = Interval::new(0.0, f64::INFINITY)?;
    /// let y = Interval::new(1.0, 4.0)?.map_increasing("cbrt", pos, LIBM_ULPS, f64::cbrt)?;
    /// assert!(y.contains(1.0) && y.contains(4f64.cbrt()));
    /// let bad = Interval::new(-1.0, 4.0)?;
    /// assert_eq!(
    ///     bad.map_increasing("cbrt", pos, LIBM_ULPS, f64::cbrt),
    ///     Err(IntervalError::NotInDomain { op: "cbrt", input: bad, domain: pos })
    /// );
    /// # Ok::<(), IntervalError>(())
    /// ```
    pub fn map_increasing(
        self,
        op: &'static str,
        domain: Self,
        ulps: u32,
        f: impl Fn(f64) -> f64,
    ) -> Result<Self, IntervalError> {
        let (a, b) = self.eval_endpoints(op, domain, &f)?;
        if a > b {
            return Err(self.not_monotone(op, "non-decreasing", (a, b)));
        }
        Self::new(down_by(a, ulps), up_by(b, ulps))
    }

    fn not_monotone(
        self,
        op: &'static str,
        declared: &'static str,
        (at_lo, at_hi): (f64, f64),
    ) -> IntervalError {
        IntervalError::NotMonotone { op, declared, input: self, at_lo, at_hi }
    }

    /// Like [`Interval::map_increasing`] for a non-increasing `f`: the result is
    /// `[f(hi), f(lo)]` widened by `ulps`.
    ///
    /// # Errors
    /// As [`Interval::map_increasing`] ([`IntervalError::NotMonotone`] if `f(hi) > f(lo)`).
    pub fn map_decreasing(
        self,
        op: &'static str,
        domain: Self,
        ulps: u32,
        f: impl Fn(f64) -> f64,
    ) -> Result<Self, IntervalError> {
        let (a, b) = self.eval_endpoints(op, domain, &f)?;
        if b > a {
            return Err(self.not_monotone(op, "non-increasing", (a, b)));
        }
        Self::new(down_by(b, ulps), up_by(a, ulps))
    }

    fn eval_endpoints(
        self,
        op: &'static str,
        domain: Self,
        f: &impl Fn(f64) -> f64,
    ) -> Result<(f64, f64), IntervalError> {
        if !domain.contains_interval(self) {
            return Err(IntervalError::NotInDomain { op, input: self, domain });
        }
        let (lo, hi) = self.bounds();
        let (a, b) = (f(lo), f(hi));
        for (x, v) in [(lo, a), (hi, b)] {
            if v.is_nan() {
                return Err(IntervalError::NanResult { op, x, domain });
            }
        }
        Ok((a, b))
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
    fn a_function_of_the_wrong_monotonicity_is_named() {
        let x = iv(1.0, 2.0);
        let e = x.map_increasing("neg", Interval::ENTIRE, 0, |v| -v).expect_err("decreasing");
        assert_eq!(
            e,
            IntervalError::NotMonotone {
                op: "neg",
                declared: "non-decreasing",
                input: x,
                at_lo: -1.0,
                at_hi: -2.0
            }
        );
        assert!(e.to_string().starts_with("neg was declared non-decreasing but gives -1"), "{e}");
        let e = x.map_decreasing("id", Interval::ENTIRE, 0, |v| v).expect_err("increasing");
        assert!(matches!(e, IntervalError::NotMonotone { declared: "non-increasing", .. }), "{e}");
        // Constant functions are both.
        assert!(x.map_increasing("one", Interval::ENTIRE, 0, |_| 1.0).is_ok());
        assert!(x.map_decreasing("one", Interval::ENTIRE, 0, |_| 1.0).is_ok());
    }

    #[test]
    fn sin_cos_find_extrema_the_paper_misses() {
        assert_eq!(iv(-3.2, -2.9).cos().lo(), -1.0); // −π
        assert_eq!(iv(5.0, 7.0).cos().hi(), 1.0); // 2π
        assert_eq!(iv(-7.0, -4.0).cos().hi(), 1.0); // −2π
        assert_eq!(iv(0.0, 8.0).sin().lo(), -1.0); // 3π/2
        assert_eq!(iv(7.0, 8.0).sin().hi(), 1.0); // 5π/2 ≈ 7.85
        // Monotone pieces are not inflated to ±1.
        let c = iv(0.5, 1.0).cos();
        assert!(c.contains(0.5f64.cos()) && c.contains(1.0f64.cos()) && c.hi() < 0.9);
        // A point interval is evaluated at any magnitude; a wide huge one gives [−1, 1].
        let p = Interval::point(1e300).expect("finite").sin();
        assert!(p.contains(1e300f64.sin()) && p.width() < 1e-15);
        assert_eq!(iv(1e300, 1e300 * 2.0).sin(), Interval::UNIT);
        assert_eq!(iv(0.0, 7.0).cos(), Interval::UNIT);
        assert_eq!(iv(f64::NEG_INFINITY, 0.0).sin(), Interval::UNIT);
        // A bound equal to the double nearest π/2 (just below it) does not contain the pole/max.
        let s = iv(1.0, std::f64::consts::FRAC_PI_2).sin();
        assert!(s.hi() == 1.0 && s.lo() < 1.0f64.sin());
    }

    #[test]
    fn tan_rejects_poles_and_unbounded_input() {
        for x in
            [iv(1.0, 2.0), iv(-2.0, -1.5), iv(0.0, 4.0), iv(0.0, f64::INFINITY), iv(1e300, 2e300)]
        {
            assert_eq!(
                x.tan(),
                Err(IntervalError::OutOfDomain {
                    op: "tan",
                    input: x,
                    domain: "an interval strictly between two consecutive poles (k + 1/2)π",
                }),
                "{x}"
            );
        }
        let t = iv(0.0, std::f64::consts::FRAC_PI_2).tan().expect("below the pole");
        assert!(t.hi() > 1e16);
        let t = iv(3.0, 3.5).tan().expect("inside (π/2, 3π/2)");
        assert!(t.contains(3f64.tan()) && t.contains(3.5f64.tan()));
    }

    #[test]
    fn asin_acos_check_their_domain() {
        let x = iv(0.5, 1.5);
        assert_eq!(
            x.asin(),
            Err(IntervalError::OutOfDomain { op: "asin", input: x, domain: "[-1, 1]" })
        );
        assert_eq!(
            x.acos(),
            Err(IntervalError::OutOfDomain { op: "acos", input: x, domain: "[-1, 1]" })
        );
        let a = Interval::UNIT.asin().expect("in domain");
        assert!(a.lo() >= -HALF_PI_HI && a.hi() <= HALF_PI_HI && a.contains(-FRAC_PI_2_F64));
        let t = Interval::ENTIRE.atan();
        assert_eq!(t.bounds(), (-HALF_PI_HI, HALF_PI_HI));
    }

    const FRAC_PI_2_F64: f64 = std::f64::consts::FRAC_PI_2;

    /// `x` moved by `d` floating-point numbers (through 0 as well).
    fn nudge(x: f64, d: i64) -> f64 {
        // The doubles in order, as integers: negative ones below 0 mirrored.
        let ord = |v: f64| {
            #[expect(clippy::cast_possible_wrap, reason = "magnitude bits < 2^63")]
            let b = (v.to_bits() & !(1 << 63)) as i64;
            if v.is_sign_negative() { -b } else { b }
        };
        let n = ord(x) + d;
        let mag = f64::from_bits(n.unsigned_abs());
        if n < 0 { -mag } else { mag }
    }

    /// An interval of `width` starting (`side`) or ending at the `k·scale`-th multiple of π/2
    /// moved by `d` ulps.
    fn near_multiple((k, scale, d): (i64, f64, i64), width: f64, side: bool) -> (f64, f64) {
        #[expect(clippy::cast_precision_loss, reason = "the rounding only moves m")]
        let m = nudge(k as f64 * scale * FRAC_PI_2_F64, d);
        if side { (m, m + width) } else { (m - width, m) }
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(20_000))]
        /// The quadrant fast path never skips an extremum the exact scan finds: whenever it
        /// answers "one quadrant", the scan finds no multiple of π/2 of either parity. The
        /// intervals start or end within ±20,000 ulps of a multiple, on both sides of the
        /// fast path's pad (2⁻⁴⁰ relative, about 4,096 ulps), or span one.
        #[test]
        fn the_quadrant_fast_path_agrees_with_the_scan(
            k in -100_000i64..100_000, d in -20_000i64..=20_000, w in 0.0..2.0f64,
            e in -50i32..1, side in proptest::bool::ANY,
            scale in proptest::sample::select(vec![1.0, 1e3, 1e9]),
        ) {
            let (lo, hi) = near_multiple((k, scale, d), w * 2f64.powi(e), side);
            if inside_one_quadrant(lo, hi) {
                proptest::prop_assert_eq!(scan_extrema(lo, hi, 0), (false, false), "{} {}", lo, hi);
                proptest::prop_assert_eq!(scan_extrema(lo, hi, 1), (false, false), "{} {}", lo, hi);
            }
        }
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(20_000))]
        /// The one-pass scan of `sin_cos` finds exactly the extrema of the two per-function
        /// scans, its candidate range is the `floor`/`ceil` one, and `sin_cos` is bound for
        /// bound `(sin, cos)`, on intervals that start or end within ±20,000 ulps of a multiple
        /// of π/2 and span up to several of them.
        #[test]
        fn the_joint_scan_agrees_with_the_scans(
            k in -100_000i64..100_000, d in -20_000i64..=20_000, w in 0.0..2.0f64,
            e in -50i32..3, side in proptest::bool::ANY,
            scale in proptest::sample::select(vec![1.0, 1e3, 1e9]),
        ) {
            let (lo, hi) = near_multiple((k, scale, d), w * 2f64.powi(e), side);
            let hit = scan_quadrants(lo, hi);
            proptest::prop_assert_eq!(scan_extrema(lo, hi, 0), (hit[0], hit[2]), "{} {}", lo, hi);
            proptest::prop_assert_eq!(scan_extrema(lo, hi, 1), (hit[1], hit[3]), "{} {}", lo, hi);
            #[expect(clippy::cast_possible_truncation, reason = "|x·2/π| < 2^48")]
            let want = (
                (lo * std::f64::consts::FRAC_2_PI).floor() as i64 - 1,
                (hi * std::f64::consts::FRAC_2_PI).ceil() as i64 + 1,
            );
            proptest::prop_assert_eq!(candidates(lo, hi), want);
            let x = Interval::new(lo, hi).expect("ordered");
            proptest::prop_assert_eq!(x.sin_cos(), (x.sin(), x.cos()), "{}", x);
        }
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(20_000))]
        /// `floor_int` is `floor` on the range the quadrant test uses (and beyond), integers
        /// and their neighbours included.
        #[test]
        fn floor_int_is_floor(k in -(1i64 << 52)..(1i64 << 52), d in -3i64..=3, f in -1.0..1.0f64) {
            #[expect(clippy::cast_precision_loss, reason = "|k| < 2^52 is exact")]
            let base = k as f64;
            for x in [base, nudge(base, d), base + f] {
                #[expect(clippy::cast_possible_truncation, reason = "|x| < 2^53")]
                let want = x.floor() as i64;
                proptest::prop_assert_eq!(floor_int(x), want, "{}", x);
            }
        }
    }

    #[test]
    fn the_quadrant_fast_path_takes_narrow_intervals_and_leaves_multiples_to_the_scan() {
        assert!(inside_one_quadrant(0.1, 0.2));
        assert!(inside_one_quadrant(-3.0, -2.0));
        assert!(!inside_one_quadrant(0.0, 0.1));
        assert!(!inside_one_quadrant(-0.1, 0.1));
        assert!(!inside_one_quadrant(1.5, 1.6));
        assert!(!inside_one_quadrant(FRAC_PI_2_F64, 1.6));
        assert!(!inside_one_quadrant(1.0, FRAC_PI_2_F64));
        // Within the pad (2^-40 relative ≈ 4,096 ulps) of a multiple: left to the scan;
        // beyond it: taken.
        let m = 1e6 * FRAC_PI_2_F64;
        assert!(!inside_one_quadrant(nudge(m, 100), nudge(m, 200)));
        assert!(inside_one_quadrant(nudge(m, 10_000), nudge(m, 20_000)));
        assert!(inside_one_quadrant(nudge(m, -20_000), nudge(m, -10_000)));
    }

    #[test]
    fn monotone_helpers_report_their_errors() {
        let dom = iv(0.0, f64::INFINITY);
        let x = iv(-1.0, 1.0);
        assert_eq!(
            x.map_increasing("ln", dom, LIBM_ULPS, f64::ln),
            Err(IntervalError::NotInDomain { op: "ln", input: x, domain: dom })
        );
        assert_eq!(
            x.map_increasing("nan", Interval::ENTIRE, 1, |_| f64::NAN),
            Err(IntervalError::NanResult { op: "nan", x: -1.0, domain: Interval::ENTIRE })
        );
        // A function that is not increasing is caught by the order check.
        assert!(matches!(
            x.map_increasing("neg", Interval::ENTIRE, 0, |v| -v),
            Err(IntervalError::NotMonotone { .. })
        ));
        let r = x.map_decreasing("neg", Interval::ENTIRE, 0, |v| -v).expect("decreasing");
        assert_eq!(r, x);
        let msg = x.map_increasing("ln", dom, 1, f64::ln).unwrap_err().to_string();
        assert!(msg.contains("ln") && msg.contains("[-1, 1]") && msg.contains("[0, inf]"), "{msg}");
    }
}
