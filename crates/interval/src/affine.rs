//! Affine arithmetic with a fixed number of shared noise symbols: see [`Affine`].

use crate::round::{ru, sum_down, two_product_err};
use crate::{Interval, IntervalError};

/// The unit roundoff `2⁻⁵³` of round-to-nearest.
const U: f64 = f64::EPSILON / 2.0;

/// `a + b` for non-negative bounds, rounded up (exact sums stay exact; NaN propagates).
#[inline]
fn up_sum(a: f64, b: f64) -> f64 {
    let (s, r) = sum_err(a, b);
    if r == 0.0 { s } else { ru(s) }
}

/// `a · b` for non-negative bounds, rounded up (exact products stay exact, 0 times anything is
/// 0).
#[inline]
fn up_mul(a: f64, b: f64) -> f64 {
    let (p, r) = prod_err(a, b);
    if r == 0.0 { p } else { ru(p) }
}

/// A bound on the total rounding error of `n` round-to-nearest sums or differences whose
/// magnitudes add up, in floating point, to `abs_sum`: each result `r` is within
/// `u/(1 − u)·|r|` of its exact value (`u = 2⁻⁵³`; a sum in the subnormal range is exact), and
/// the float sum of the `n` magnitudes is at least their exact sum divided by
/// `1 + n·u/(1 − n·u)`. The factor `1 + 2(n + 4)·u` covers both for `n·u ≤ 1/4` (the callers'
/// `n` is a few times `M`), and the product rounds up. Exact zeros stay exact.
#[inline]
fn sum_bound(abs_sum: f64, n: usize) -> f64 {
    if abs_sum == 0.0 {
        return 0.0;
    }
    ru(abs_sum * (U * (1.0 + 2.0 * (n as f64 + 4.0) * U)))
}

/// An upper bound of the exact sum of `n` non-negative numbers whose floating-point sum is `s`
/// (relative error at most `n·u/(1 − n·u)`, covered by `2(n + 4)·u` as in [`sum_bound`]); 0 for
/// 0.
#[inline]
fn sum_up(s: f64, n: usize) -> f64 {
    if s == 0.0 {
        return 0.0;
    }
    ru(s * (1.0 + 2.0 * (n as f64 + 4.0) * U))
}

/// [`sum_bound`] for `n` results among which products: a product may also lose up to half
/// the smallest subnormal to underflow, once per result.
#[inline]
fn product_bound(abs_sum: f64, n: usize) -> f64 {
    ru(sum_bound(abs_sum, n) + n as f64 * f64::from_bits(1))
}

/// `fl(a + b)` and the magnitude of its rounding error, exactly (TwoSum). On overflow the
/// error is NaN, which makes the result [`Affine::ENTIRE`].
#[inline]
fn sum_err(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    let bb = s - a;
    let err = (a - (s - bb)) + (b - bb);
    (s, err.abs())
}

/// `fl(a · b)` and a bound on the magnitude of its rounding error: exact (Dekker's product)
/// where no intermediate result can overflow or underflow, else `u·|fl(a·b)|` rounded up, which
/// bounds the error of a round-to-nearest product in the normal range and, through the upward
/// step of at least half a subnormal spacing, in the subnormal range too.
#[inline]
fn prod_err(a: f64, b: f64) -> (f64, f64) {
    if a == 0.0 || b == 0.0 {
        return (0.0, 0.0);
    }
    let p = a * b;
    let ap = p.abs();
    if (1e-280..=1e300).contains(&ap) && a.abs() <= 1e300 && b.abs() <= 1e300 {
        (p, two_product_err(a, b, p).abs())
    } else {
        (p, ru(ap * U))
    }
}

/// The curvature of a function on an interval, for [`Affine::map_convex`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Curvature {
    /// `f'' ≥ 0`.
    Convex,
    /// `f'' ≤ 0`.
    Concave,
}

impl Curvature {
    /// The curvature whose `f''` has the sign of the interval `second` (an enclosure of `f''`
    /// over the range), if it has one.
    #[must_use]
    pub fn of_sign(second: Interval) -> Option<Self> {
        if second.lo() >= 0.0 {
            Some(Self::Convex)
        } else if second.hi() <= 0.0 {
            Some(Self::Concave)
        } else {
            None
        }
    }
}

/// An affine form in `M` shared noise symbols `ε ∈ [−1, 1]^M`:
/// `x̂(ε) = c + Σᵢ aᵢ·εᵢ ± e`.
///
/// # Meaning
///
/// A form stands for the set of reals `{ c + Σ aᵢ·εᵢ + t : |t| ≤ e }` at each point `ε` of the
/// unit box; `e ≥ 0` is an error term private to the form (independent of everything else).
/// A form *encloses* a quantity `q(ε)` (a function of the symbols) if `q(ε)` lies in that set
/// for every `ε` in the box. Every operation maps enclosures of its operands to an enclosure of
/// the exact real result, pointwise in `ε`, with all floating-point rounding of the coefficients
/// bounded into `e`. Two forms that share a symbol (both have a non-zero coefficient on it) are
/// correlated through it: `x − x` is exactly 0 and a linear map acts exactly on the
/// coefficients, so no wrapping effect arises where an interval box would grow.
///
/// [`Affine::promote`] is the one operation that needs a weaker reading, the usual invariant of
/// affine arithmetic for a family of forms sharing symbols: for every value of the parameter
/// symbols there are values of the other symbols under which each form holds its quantity. It is
/// only sound when the caller guarantees that the symbol is unused by every form of the family.
///
/// # Invariant and overflow
///
/// All fields are finite and `e ≥ 0`, except for [`Affine::ENTIRE`] (`c = 0`, every `aᵢ = 0`,
/// `e = +inf`), the whole real line. An operation whose result would not be finite (overflow)
/// returns [`Affine::ENTIRE`], whose [`Affine::range`] is [`Interval::ENTIRE`]: a sound, if
/// useless, saturation. Operations defined on part of the real line only (`recip`, `div`,
/// `sqrt`, `tan`) return an [`IntervalError`] when the form's range leaves their domain.
///
/// # Rounding
///
/// Sums of coefficients are bounded exactly (TwoSum), products by Dekker's error-free product
/// (or half an ulp where that could underflow), and every bound is accumulated into `e`
/// rounded upwards: a coefficient's error `δ` multiplies a symbol with `|εᵢ| ≤ 1`, so `|δ|`
/// bounds its effect everywhere in the box.
///
/// Non-linear functions use a mean-value linearisation over the form's range
/// `X = [lo, hi]`: for `x ∈ X`, `f(x) ∈ α·x + f(m) − α·m + (f'(X) − α)·(X − m)` with `m` the
/// midpoint and `α` the midpoint of the derivative enclosure `f'(X)`, all in interval
/// arithmetic; the result is `α·x̂` plus that interval as an independent term (see
/// [`Affine::map`]).
///
/// ```
/// use interval::{Affine, Interval};
///
/// // A point of a box [0.5, 1.5] × [−0.25, 0.25] rotated 40 times by 0.3 rad.
/// let (s, c) = 0.3f64.sin_cos();
/// let mut x = Affine::<2>::symbol(0, Interval::new(0.5, 1.5)?)?;
/// let mut y = Affine::<2>::symbol(1, Interval::new(-0.25, 0.25)?)?;
/// let (mut bx, mut by) = (x.range(), y.range());
/// for _ in 0..40 {
///     (x, y) = (x.scale(c).sub(&y.scale(s)), x.scale(s).add(&y.scale(c)));
///     (bx, by) = (bx * c - by * s, bx * s + by * c);
/// }
/// // The forms keep the rotated box (width ≤ 2·(0.5 + 0.25)); the interval box wraps.
/// assert!(x.range().width() < 1.5 + 1e-12 && bx.width() > 1000.0);
/// // The real image of the corner (1.5, 0.25) lies in the form at the corner ε = (1, 1).
/// let (mut px, mut py) = (1.5f64, 0.25f64);
/// for _ in 0..40 {
///     (px, py) = (c * px - s * py, s * px + c * py);
/// }
/// assert!(x.eval(&[1.0, 1.0])?.inflate(1e-13)?.contains(px));
/// # Ok::<(), interval::IntervalError>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Affine<const M: usize> {
    c: f64,
    a: [f64; M],
    e: f64,
}

impl<const M: usize> Affine<M> {
    /// The whole real line: `c = 0`, no symbols, `e = +inf`. Overflowing operations saturate
    /// to it.
    pub const ENTIRE: Self = Self { c: 0.0, a: [0.0; M], e: f64::INFINITY };

    /// Checks the invariant of a computed form; anything non-finite (or a NaN error bound)
    /// becomes [`Affine::ENTIRE`].
    #[inline]
    fn finish(c: f64, a: [f64; M], e: f64) -> Self {
        if e.is_finite() && c.is_finite() && a.iter().all(|x| x.is_finite()) {
            Self { c, a, e }
        } else {
            Self::ENTIRE
        }
    }

    /// The interval `x` as a form, or [`Affine::ENTIRE`] for an unbounded one.
    fn enclose(x: Interval) -> Self {
        Self::from_interval(x).unwrap_or(Self::ENTIRE)
    }

    /// The constant `x` (exact, no error term).
    ///
    /// # Errors
    /// [`IntervalError::InvalidBounds`] (`lo = hi = x`) for a NaN or infinite `x`.
    pub fn constant(x: f64) -> Result<Self, IntervalError> {
        if !x.is_finite() {
            return Err(IntervalError::InvalidBounds { lo: x, hi: x });
        }
        Ok(Self { c: x, a: [0.0; M], e: 0.0 })
    }

    /// The interval `x` as a form in no symbol: `c` its midpoint, `e` its radius rounded up, so
    /// that `[c − e, c + e] ⊇ x`.
    ///
    /// # Errors
    /// [`IntervalError::InvalidBounds`] for an unbounded `x` or one too wide for a finite radius.
    pub fn from_interval(x: Interval) -> Result<Self, IntervalError> {
        let (c, e) = (x.mid(), x.rad());
        if !x.is_bounded() || !e.is_finite() {
            return Err(IntervalError::InvalidBounds { lo: x.lo(), hi: x.hi() });
        }
        Ok(Self { c, a: [0.0; M], e })
    }

    /// Symbol `i` spanning `range`: `θ = c + aᵢ·εᵢ` exactly, with `c` the midpoint of the range
    /// and `aᵢ` its radius rounded up, so that every `θ` in the range is the form at
    /// `εᵢ = (θ − c)/aᵢ ∈ [−1, 1]` (a point range gives the constant, `aᵢ = 0`). Read `c` and
    /// `aᵢ` back with [`Affine::center`] and [`Affine::coeffs`] to map a parameter value to its
    /// symbol value.
    ///
    /// # Errors
    /// [`IntervalError::SymbolOutOfRange`] for `i ≥ M`; [`IntervalError::InvalidBounds`] for an
    /// unbounded range or one too wide for a finite radius.
    pub fn symbol(i: usize, range: Interval) -> Result<Self, IntervalError> {
        if i >= M {
            return Err(IntervalError::SymbolOutOfRange { index: i, capacity: M });
        }
        let mut form = Self::from_interval(range)?;
        form.a[i] = form.e;
        form.e = 0.0;
        Ok(form)
    }

    /// The central value `c`.
    #[must_use]
    pub fn center(&self) -> f64 {
        self.c
    }

    /// The symbols' coefficients `aᵢ`.
    #[must_use]
    pub fn coeffs(&self) -> &[f64; M] {
        &self.a
    }

    /// The private error bound `e` (`+inf` only for [`Affine::ENTIRE`]).
    #[must_use]
    pub fn error(&self) -> f64 {
        self.e
    }

    /// Whether this is [`Affine::ENTIRE`] (the only form with an infinite error term).
    #[must_use]
    pub fn is_entire(&self) -> bool {
        self.e == f64::INFINITY
    }

    /// An upper bound of `Σ |aᵢ| + e` (rounded up; `+inf` for [`Affine::ENTIRE`]): the form's
    /// largest deviation from its centre.
    #[must_use]
    pub fn radius(&self) -> f64 {
        // Four partial sums (any order: the bound below holds for every summation order); a
        // sum of at most one non-zero term is exact, otherwise the float sum of the M + 1
        // non-negative terms is within a relative (M + 1)·u/(1 − (M + 1)·u) of the exact one,
        // which `sum_up` covers.
        let mut lanes = [0.0f64; 4];
        let mut nonzero = usize::from(self.e != 0.0);
        for (k, a) in self.a.iter().enumerate() {
            lanes[k % 4] += a.abs();
            nonzero += usize::from(*a != 0.0);
        }
        let s = (lanes[0] + lanes[1]) + (lanes[2] + lanes[3]) + self.e;
        if nonzero <= 1 || s == f64::INFINITY {
            return s;
        }
        sum_up(s, M + 1)
    }

    /// An upper bound of `|c| + radius`: the largest magnitude of the form's values.
    #[must_use]
    pub fn mag(&self) -> f64 {
        up_sum(self.c.abs(), self.radius())
    }

    /// The form with `r ≥ 0` more error (rounded up): it encloses every function within `r` of
    /// one the form encloses. A negative or NaN `r` gives [`Affine::ENTIRE`].
    #[must_use]
    pub fn widen(&self, r: f64) -> Self {
        let e = up_sum(self.e, r);
        // (Only e changes: c and the coefficients are finite already.)
        if r.is_nan() || r < 0.0 || e == f64::INFINITY {
            return Self::ENTIRE;
        }
        Self { e, ..*self }
    }

    /// An interval containing the form's values over the whole box: `c ± radius`, rounded
    /// outwards ([`Interval::ENTIRE`] for [`Affine::ENTIRE`]).
    #[must_use]
    pub fn range(&self) -> Interval {
        let r = self.radius();
        if r == 0.0 {
            return Interval::new_unchecked(self.c, self.c);
        }
        // c is finite, r ≥ 0 (possibly +inf): both bounds are valid (exact directed sums).
        Interval::new_unchecked(sum_down(self.c, -r), -sum_down(-self.c, -r))
    }

    /// An interval containing the form's set at the point `eps` of the box,
    /// `c + Σ aᵢ·epsᵢ ± e`, evaluated in interval arithmetic.
    ///
    /// # Errors
    /// [`IntervalError::InvalidBounds`] for a NaN coordinate; a coordinate outside `[−1, 1]` is
    /// not a point of the box: [`IntervalError::OutOfDomain`].
    pub fn eval(&self, eps: &[f64; M]) -> Result<Interval, IntervalError> {
        let mut acc = Interval::point(self.c)?;
        for (&a, &x) in self.a.iter().zip(eps) {
            let p = Interval::point(x)?;
            if !Interval::UNIT.contains(x) {
                return Err(IntervalError::OutOfDomain {
                    op: "Affine::eval",
                    input: p,
                    domain: "[-1, 1]",
                });
            }
            if a != 0.0 && x != 0.0 {
                acc += Interval::new_unchecked(a, a) * x;
            }
        }
        if self.e > 0.0 {
            acc += Interval::new_unchecked(-self.e, self.e);
        }
        Ok(acc)
    }

    /// `−self` (exact).
    #[must_use]
    pub fn neg(&self) -> Self {
        Self { c: -self.c, a: self.a.map(|a| -a), e: self.e }
    }

    /// `self + other`, symbol by symbol; the error terms add, with the exact rounding error of
    /// every sum (TwoSum), accumulated and rounded up once.
    #[must_use]
    pub fn add(&self, other: &Self) -> Self {
        let (c, mut err) = sum_err(self.c, other.c);
        let mut a = [0.0; M];
        for (ai, (x, y)) in a.iter_mut().zip(self.a.iter().zip(&other.a)) {
            let (v, r) = sum_err(*x, *y);
            *ai = v;
            err += r;
        }
        let e = up_sum(up_sum(self.e, other.e), sum_up(err, M + 1));
        Self::finish(c, a, e)
    }

    /// `self − other`.
    #[must_use]
    pub fn sub(&self, other: &Self) -> Self {
        self.add(&other.neg())
    }

    /// `s · self` for a finite scalar `s` (exactly 0 for `s = 0`); a NaN or infinite `s` gives
    /// [`Affine::ENTIRE`].
    #[must_use]
    pub fn scale(&self, s: f64) -> Self {
        if !s.is_finite() {
            return Self::ENTIRE;
        }
        if s == 0.0 {
            return Self { c: 0.0, a: [0.0; M], e: 0.0 };
        }
        let c = s * self.c;
        let mut abs = c.abs();
        let mut a = [0.0; M];
        for (ai, x) in a.iter_mut().zip(&self.a) {
            *ai = s * x;
            abs += ai.abs();
        }
        let e = up_sum(up_mul(s.abs(), self.e), product_bound(abs, M + 1));
        Self::finish(c, a, e)
    }

    /// `self + s` for a finite scalar `s`; a NaN or infinite `s` gives [`Affine::ENTIRE`].
    #[must_use]
    pub fn shift(&self, s: f64) -> Self {
        if !s.is_finite() {
            return Self::ENTIRE;
        }
        let (c, r) = sum_err(self.c, s);
        Self::finish(c, self.a, up_sum(self.e, r))
    }

    /// `self + y` for a `y` anywhere in `x`, independently of the symbols: the midpoint of `x`
    /// joins `c`, its radius `e`. An unbounded `x` gives [`Affine::ENTIRE`].
    #[must_use]
    pub fn add_interval(&self, x: Interval) -> Self {
        if !x.is_bounded() {
            return Self::ENTIRE;
        }
        let (c, r) = sum_err(self.c, x.mid());
        Self::finish(c, self.a, up_sum(up_sum(self.e, r), x.rad()))
    }

    /// `self · other`: `c₁c₂ + c₁·A₂ + c₂·A₁` in the symbols, and
    /// `|c₁|·e₂ + |c₂|·e₁ + radius₁·radius₂` plus every rounding error in `e` (see
    /// the bulk bound of every result's rounding, `u·|result|` each).
    #[must_use]
    pub fn mul(&self, other: &Self) -> Self {
        let c = self.c * other.c;
        let mut abs = c.abs();
        let mut a = [0.0; M];
        for (ai, (x, y)) in a.iter_mut().zip(self.a.iter().zip(&other.a)) {
            let (p, q) = (self.c * y, other.c * x);
            *ai = p + q;
            abs += p.abs() + q.abs() + ai.abs();
        }
        let cross = up_sum(up_mul(self.c.abs(), other.e), up_mul(other.c.abs(), self.e));
        let quad = up_mul(self.radius(), other.radius());
        let e = up_sum(up_sum(cross, quad), product_bound(abs, 3 * M + 1));
        Self::finish(c, a, e)
    }

    /// `self · y` for a `y` anywhere in `x`, independently of the symbols:
    /// `mid(x)·self` plus `rad(x)·max|range(self)|` in `e`. An unbounded `x` gives
    /// [`Affine::ENTIRE`].
    #[must_use]
    pub fn mul_interval(&self, x: Interval) -> Self {
        if !x.is_bounded() {
            return Self::ENTIRE;
        }
        let out = self.scale(x.mid());
        let extra = up_mul(x.rad(), self.range().mag());
        Self::finish(out.c, out.a, up_sum(out.e, extra))
    }

    /// `self²`, tighter than `self.mul(self)`: with `self = c + u`, `|u| ≤ radius`,
    /// `self² = c² + 2c·A + 2c·t + u²` where `|t| ≤ e` and `u² ∈ [0, radius²]`, so the
    /// quadratic part is centred at `radius²/2` instead of 0.
    #[must_use]
    pub fn sqr(&self) -> Self {
        let rad = self.radius();
        let q = up_mul(rad, rad);
        // h ≥ q/2, so [0, q] ⊆ [h − h, h + h].
        let h = up_mul(q, 0.5);
        let (c2, r0) = prod_err(self.c, self.c);
        let (c, r1) = sum_err(c2, h);
        let twice = 2.0 * self.c;
        let mut e = up_sum(up_sum(up_sum(h, r0), r1), up_mul(twice.abs(), self.e));
        let mut a = [0.0; M];
        for (ai, x) in a.iter_mut().zip(&self.a) {
            let (p, r) = prod_err(twice, *x);
            *ai = p;
            e = up_sum(e, r);
        }
        Self::finish(c, a, e)
    }

    /// `1 / self` by [`Affine::map`].
    ///
    /// # Errors
    /// [`IntervalError::DivisionByZero`] (naming the range) if the range contains 0.
    pub fn recip(&self) -> Result<Self, IntervalError> {
        self.map(Interval::recip, |x| Ok(-x.recip()?.sqr()))
    }

    /// `self / other = self · (1 / other)`.
    ///
    /// # Errors
    /// [`IntervalError::DivisionByZero`] (naming the divisor's range) if that range contains 0.
    pub fn div(&self, other: &Self) -> Result<Self, IntervalError> {
        Ok(self.mul(&other.recip()?))
    }

    /// `√self` by [`Affine::map`]; a range touching 0 (where the derivative is unbounded) gives
    /// the interval form of `√range`.
    ///
    /// # Errors
    /// [`IntervalError::OutOfDomain`] if the range has a negative part.
    pub fn sqrt(&self) -> Result<Self, IntervalError> {
        self.map(Interval::sqrt, |x| {
            if x.lo() > 0.0 { Ok(x.sqrt()?.recip()?.scale(0.5)) } else { Ok(Interval::ENTIRE) }
        })
    }

    /// `sin self`: by [`Affine::map_convex`] where `sin` has one curvature sign over the range
    /// (`sin'' = −sin`), else by [`Affine::map`] (derivative `cos`).
    #[must_use]
    pub fn sin(&self) -> Self {
        let x = self.range();
        let s = x.sin();
        let f = |x: Interval| Ok(x.sin());
        let df = |x: Interval| Ok(x.cos());
        let out = match Curvature::of_sign(-s) {
            Some(c) => self.map_convex(f, df, c, |_| x.mid()),
            None => self.map(f, df),
        };
        out.unwrap_or(Self::ENTIRE)
    }

    /// `cos self`: by [`Affine::map_convex`] where `cos` has one curvature sign over the range
    /// (`cos'' = −cos`), else by [`Affine::map`] (derivative `−sin`).
    #[must_use]
    pub fn cos(&self) -> Self {
        let x = self.range();
        let c = x.cos();
        let f = |x: Interval| Ok(x.cos());
        let df = |x: Interval| Ok(-x.sin());
        let out = match Curvature::of_sign(-c) {
            Some(k) => self.map_convex(f, df, k, |_| x.mid()),
            None => self.map(f, df),
        };
        out.unwrap_or(Self::ENTIRE)
    }

    /// `tan self`: by [`Affine::map_convex`] on a range inside `[0, π/2)` (convex) or
    /// `(−π/2, 0]` (concave), with the tangent point `±atan(√(α − 1))` where `tan' = α`; else by
    /// [`Affine::map`] (derivative `1 + tan²`).
    ///
    /// # Errors
    /// [`IntervalError::OutOfDomain`] if the range is unbounded or may contain a pole
    /// `(k + ½)π` (see [`Interval::tan`]).
    pub fn tan(&self) -> Result<Self, IntervalError> {
        let x = self.range();
        let df = |x: Interval| Ok(x.tan()?.sqr() + 1.0);
        let half_pi = std::f64::consts::FRAC_PI_2;
        let crit = |alpha: f64, sign: f64| sign * (alpha - 1.0).max(0.0).sqrt().atan();
        if x.lo() >= 0.0 && x.hi() < half_pi {
            x.tan()?;
            self.map_convex(Interval::tan, df, Curvature::Convex, |a| crit(a, 1.0))
        } else if x.hi() <= 0.0 && x.lo() > -half_pi {
            x.tan()?;
            self.map_convex(Interval::tan, df, Curvature::Concave, |a| crit(a, -1.0))
        } else {
            self.map(Interval::tan, df)
        }
    }

    /// `atan self`: by [`Affine::map_convex`] on a range of one sign (concave on `[0, ∞)`,
    /// convex on `(−∞, 0]`), with the tangent point `±√(1/α − 1)` where `atan' = α`; else by
    /// [`Affine::map`] (derivative `1 / (1 + x²)`).
    #[must_use]
    pub fn atan(&self) -> Self {
        let x = self.range();
        let f = |x: Interval| Ok(x.atan());
        let df = |x: Interval| (x.sqr() + 1.0).recip();
        let crit = |alpha: f64, sign: f64| {
            if alpha > 0.0 { sign * (1.0 / alpha - 1.0).max(0.0).sqrt() } else { x.mid() }
        };
        let out = if x.lo() >= 0.0 {
            self.map_convex(f, df, Curvature::Concave, |a| crit(a, 1.0))
        } else if x.hi() <= 0.0 {
            self.map_convex(f, df, Curvature::Convex, |a| crit(a, -1.0))
        } else {
            self.map(f, df)
        };
        out.unwrap_or(Self::ENTIRE)
    }

    /// `f(self)` for a function `f` that is convex (or concave) on the range `X = [l, h]`, by
    /// its min-range (Chebyshev) linearisation: the secant slope `α = (f(h) − f(l))/(h − l)` (any
    /// float: only the bounds below need rigour), and the range of `g(x) = f(x) − α·x` over `X`
    /// enclosed without the mean-value theorem's loss on wide ranges:
    ///
    /// * convex `g`: its maximum is at an end, so `sup g ≤ max(sup g(l), sup g(h))`; every
    ///   tangent lies below it, so for any point `t ∈ X`,
    ///   `g(x) ≥ g(t) + g'(t)·(x − t) ≥ inf(g(t) + g'(t)·(X − t))` — tight at the tangent point
    ///   where `f'(t) = α`, which `tangent(α)` suggests (any value is sound; it is clamped
    ///   into `X`);
    /// * concave: the same with the roles of the bounds exchanged.
    ///
    /// The result is `α·self + [inf g, sup g]` in interval arithmetic (`g` and `g'` at the
    /// points `l`, `h`, `t` evaluated with `f` and `df` on point intervals). Falls back to
    /// [`Affine::map`] when `X` is a point or unbounded, and to the interval form of `f(X)` as
    /// `map` does when the linear form's error is not below half that interval form's radius.
    ///
    /// Contract (the caller's): `f` has the stated curvature on `X`, `f(Y)` encloses `f` on
    /// `Y` (`X` and point intervals of `X`), `df` encloses `f'`.
    ///
    /// # Errors
    /// Whatever `f` or `df` return.
    pub fn map_convex<F, D>(
        &self,
        f: F,
        df: D,
        curvature: Curvature,
        tangent: impl Fn(f64) -> f64,
    ) -> Result<Self, IntervalError>
    where
        F: Fn(Interval) -> Result<Interval, IntervalError>,
        D: Fn(Interval) -> Result<Interval, IntervalError>,
    {
        let x = self.range();
        if !x.is_bounded() || x.is_point() {
            return self.map(f, df);
        }
        let (l, h) = (Interval::point(x.lo())?, Interval::point(x.hi())?);
        let (fl, fh) = (f(l)?, f(h)?);
        let alpha = (fh.mid() - fl.mid()) / (x.hi() - x.lo());
        let hull = || Ok(Self::enclose(f(x)?));
        if !alpha.is_finite() {
            return hull();
        }
        let g = |p: Interval, fp: Interval| fp - p * alpha;
        let ends = g(l, fl).hull(g(h, fh));
        let t = tangent(alpha);
        let t = if t.is_finite() { t.clamp(x.lo(), x.hi()) } else { x.mid() };
        let tp = Interval::point(t)?;
        let tangent_bound = g(tp, f(tp)?) + (df(tp)? - alpha) * (x - tp);
        let range = match curvature {
            Curvature::Convex => Interval::new(tangent_bound.lo(), ends.hi()),
            Curvature::Concave => Interval::new(ends.lo(), tangent_bound.hi()),
        };
        let Ok(range) = range else { return hull() };
        if !range.is_bounded() {
            return hull();
        }
        let lin = self.scale(alpha).add_interval(range);
        // The interval form of f(X) is evaluated only when the linear form's error is large
        // enough to consider it (its radius is at most the linear form's).
        if 2.0 * lin.error() < lin.radius() - lin.error() {
            return Ok(lin);
        }
        let hull = hull()?;
        Ok(if 2.0 * lin.error() < hull.radius() { lin } else { hull })
    }

    /// `f(self)` for a function `f` given by two interval enclosures, by the mean-value theorem
    /// over the range `X`.
    ///
    /// Contract (the caller's): `f(Y) ⊇ {f(y) : y ∈ Y}` for `Y = X` and for the point interval
    /// of `X`'s midpoint, with an error for a `Y` outside `f`'s domain; `f` is continuous on `X`
    /// and `df(X)` encloses `f'` on `X`'s interior (or, for a Lipschitz `f`, Clarke's
    /// generalised gradient there, by Lebourg's mean-value theorem). An unbounded `df(X)`
    /// stands for "no useful derivative".
    ///
    /// Result: with `m` the midpoint of `X` and `α` the midpoint of `df(X)`, every `x ∈ X` has
    /// `f(x) = α·x + (f(m) − α·m) + (f'(ξ) − α)·(x − m)` for a `ξ` between `m` and `x`, so
    /// `f(x) ∈ α·x + T` with `T = (f(m) − α·m) + (df(X) − α)·(X − m)` in interval arithmetic;
    /// the result is `self.scale(α).add_interval(T)`. When `X` is unbounded or a point, `df(X)`
    /// or `T` is unbounded, or the linearisation's error term is not below half the radius of
    /// the interval form of `f(X)` (the range is too wide for the linear part to carry most of
    /// the result), the interval form of `f(X)` is returned instead (or [`Affine::ENTIRE`] if
    /// `f(X)` is unbounded).
    ///
    /// # Errors
    /// Whatever `f` or `df` return.
    ///
    /// ```
    /// use interval::{Affine, Interval};
    /// let x = Affine::<1>::symbol(0, Interval::new(0.0, 0.2)?)?;
    /// let y = x.map(|v| Ok(v.exp()), |v| Ok(v.exp()))?;
    /// for t in [-1.0, 0.0, 1.0] {
    ///     assert!(y.eval(&[t])?.contains((0.1 + 0.1 * t).exp()));
    /// }
    /// # Ok::<(), interval::IntervalError>(())
    /// ```
    pub fn map<F, D>(&self, f: F, df: D) -> Result<Self, IntervalError>
    where
        F: Fn(Interval) -> Result<Interval, IntervalError>,
        D: Fn(Interval) -> Result<Interval, IntervalError>,
    {
        let x = self.range();
        let hull = Self::enclose(f(x)?);
        if !x.is_bounded() || x.is_point() {
            return Ok(hull);
        }
        let dx = df(x)?;
        if !dx.is_bounded() {
            return Ok(hull);
        }
        let alpha = dx.mid();
        let m = Interval::point(x.mid())?;
        let t = (f(m)? - m * alpha) + (dx - alpha) * (x - m);
        if !t.is_bounded() {
            return Ok(hull);
        }
        let lin = self.scale(alpha).add_interval(t);
        Ok(if 2.0 * lin.error() < hull.radius() { lin } else { hull })
    }

    /// `clamp(self, lo, hi)` (`lo` may be `−inf` and `hi` `+inf`, for a one-sided clamp).
    ///
    /// `self` when the range lies in `[lo, hi]`, the constant `lo` (`hi`) when it lies at or
    /// below `lo` (at or above `hi`). Otherwise a linear enclosure `α·self + T`, with `α` the
    /// slope of the secant through the clamped ends of the range (in `[0, 1]`) and `T` the hull
    /// of `clamp(p) − α·p` over the range's ends and the kinks `lo`, `hi` inside it (this
    /// function of `p` is piecewise linear with kinks only there, so those points bound it on
    /// the range). The interval form of the clamped range replaces it where the linear
    /// enclosure's error term is not below half that interval form's radius (as in
    /// [`Affine::map`]), or where the range is unbounded.
    ///
    /// # Errors
    /// [`IntervalError::InvalidBounds`] if `lo > hi`, a bound is NaN, or both are the same
    /// infinity.
    pub fn clamp(&self, lo: f64, hi: f64) -> Result<Self, IntervalError> {
        let bounds = Interval::new(lo, hi)?;
        let x = self.range();
        if bounds.contains_interval(x) {
            return Ok(*self);
        }
        // (A valid range has hi > −inf and lo < +inf, so these constants are finite.)
        if x.hi() <= lo {
            return Self::constant(lo);
        }
        if x.lo() >= hi {
            return Self::constant(hi);
        }
        let hull = Self::enclose(x.clamp(bounds));
        if !x.is_bounded() {
            return Ok(hull);
        }
        // The range is not a point here (a point is inside or outside [lo, hi]). Any finite
        // slope is sound; the secant is the tight choice for a one-sided clamp.
        let (fl, fh) = (x.lo().clamp(lo, hi), x.hi().clamp(lo, hi));
        let alpha = ((fh - fl) / (x.hi() - x.lo())).clamp(0.0, 1.0);
        let g = |p: f64| {
            let q = p.clamp(lo, hi);
            Interval::new_unchecked(q, q) - Interval::new_unchecked(p, p) * alpha
        };
        let mut t = g(x.lo()).hull(g(x.hi()));
        for k in [lo, hi] {
            if x.contains(k) {
                t = t.hull(g(k));
            }
        }
        let lin = self.scale(alpha).add_interval(t);
        Ok(if 2.0 * lin.error() < hull.radius() { lin } else { hull })
    }

    /// `min(self, x)`: [`Affine::clamp`] to `[−inf, x]`.
    ///
    /// # Errors
    /// [`IntervalError::InvalidBounds`] for a NaN `x` or `x = −inf`.
    pub fn min_scalar(&self, x: f64) -> Result<Self, IntervalError> {
        self.clamp(f64::NEG_INFINITY, x)
    }

    /// `max(self, x)`: [`Affine::clamp`] to `[x, +inf]`.
    ///
    /// # Errors
    /// [`IntervalError::InvalidBounds`] for a NaN `x` or `x = +inf`.
    pub fn max_scalar(&self, x: f64) -> Result<Self, IntervalError> {
        self.clamp(x, f64::INFINITY)
    }

    /// A form enclosing both: at every `ε`, every value of `self`'s set and of `other`'s.
    ///
    /// The narrower (by [`Affine::radius`]) of `(self + other)/2 ± max|range((other − self)/2)|`
    /// (each value is the mean plus or minus half the difference) and
    /// `self + hull(0, range(other − self))`.
    #[must_use]
    pub fn hull(&self, other: &Self) -> Self {
        if self == other {
            return *self;
        }
        let diff = other.sub(self);
        let half = diff.scale(0.5).range().mag();
        let mean = self.add(other).scale(0.5);
        let centred = mean.add_interval(Interval::new(-half, half).unwrap_or(Interval::ENTIRE));
        let offset = self.add_interval(Interval::ZERO.hull(diff.range()));
        if offset.radius() < centred.radius() { offset } else { centred }
    }

    /// A form enclosing the part of the set inside `x`: at every `ε`, every value of `self`'s
    /// set that lies in `x` is in the result's set. `None` if the range and `x` are disjoint;
    /// `self` if the range lies in `x`; otherwise the narrower of `self` and
    /// [`Affine::clamp`]`(x.lo(), x.hi())` (clamping leaves the values inside `x` unchanged).
    #[must_use]
    pub fn intersect_interval(&self, x: Interval) -> Option<Self> {
        let r = self.range();
        r.intersect(x)?;
        if x.contains_interval(r) {
            return Some(*self);
        }
        let clamped = self.clamp(x.lo(), x.hi()).unwrap_or(*self);
        Some(if clamped.radius() < self.radius() { clamped } else { *self })
    }

    /// Moves the error term into the unused symbol `i` (`aᵢ = e`, then `e = 0`), so that later
    /// operations keep its correlation; [`Affine::ENTIRE`] is left unchanged.
    ///
    /// Sound only under the family reading of the type docs, and only if **the caller
    /// guarantees that symbol `i` is unused by every other form of the family** (see
    /// [`Affine::free_symbol`]): the symbol then takes whatever value reproduces this form's
    /// error.
    ///
    /// # Errors
    /// [`IntervalError::SymbolOutOfRange`] for `i ≥ M`; [`IntervalError::SymbolInUse`] if
    /// `aᵢ ≠ 0`.
    pub fn promote(&mut self, i: usize) -> Result<(), IntervalError> {
        let Some(&coeff) = self.a.get(i) else {
            return Err(IntervalError::SymbolOutOfRange { index: i, capacity: M });
        };
        if coeff != 0.0 {
            return Err(IntervalError::SymbolInUse { index: i, coeff });
        }
        if !self.is_entire() {
            self.a[i] = self.e;
            self.e = 0.0;
        }
        Ok(())
    }

    /// The two halves of the form over `εᵢ ∈ [−1, 0]` and `εᵢ ∈ [0, 1]`, each read over a new
    /// `εᵢ' ∈ [−1, 1]` with `εᵢ = (εᵢ' ∓ 1)/2`: `c ∓ aᵢ/2 + (aᵢ/2)·εᵢ' + …`. At every `ε`
    /// whose `εᵢ ≤ 0` (`≥ 0`) the first (second) half's set at `εᵢ' = 2εᵢ ± 1` contains the
    /// form's set at `ε` (the shifted centre's rounding, and a halving that underflows, join
    /// `e`). Splitting every form of a family on the same symbol keeps their correlation: the
    /// family's set is the union of the two halves' sets. [`Affine::ENTIRE`] gives itself twice.
    ///
    /// # Errors
    /// [`IntervalError::SymbolOutOfRange`] for `i ≥ M`.
    pub fn split(&self, i: usize) -> Result<[Self; 2], IntervalError> {
        let Some(&a) = self.a.get(i) else {
            return Err(IntervalError::SymbolOutOfRange { index: i, capacity: M });
        };
        if self.is_entire() || a == 0.0 {
            return Ok([*self; 2]);
        }
        let h = a * 0.5;
        // Halving is exact when the half is normal; below, it is off by at most 2⁻¹⁰⁷⁵: with
        // `ε' − 1` of magnitude ≤ 2, and the centre's shift, < the smallest normal.
        let under = if a.abs() >= 2.0 * f64::MIN_POSITIVE { 0.0 } else { f64::MIN_POSITIVE };
        let mut coeffs = self.a;
        coeffs[i] = h;
        Ok([-h, h].map(|s| {
            let (c, r) = sum_err(self.c, s);
            Self::finish(c, coeffs, up_sum(up_sum(self.e, r), under))
        }))
    }

    /// The first symbol index `≥ from` whose coefficient is 0 in every form, if any.
    #[must_use]
    pub fn free_symbol(forms: &[Self], from: usize) -> Option<usize> {
        (from..M).find(|&j| forms.iter().all(|f| f.a[j] == 0.0))
    }

    /// Girard's order reduction of a family of forms sharing symbols: among the symbols with
    /// index `≥ protected` used by some form, keeps the `keep` most important and boxes the
    /// others, moving `|a_kj|` into form `k`'s error term and zeroing `a_kj`. Symbols below
    /// `protected` are never touched.
    ///
    /// A symbol's importance is `Σ_k |a_kj| − max_k |a_kj|` (0 for a symbol acting on one form
    /// only, where boxing it loses no correlation), then `Σ_k |a_kj|`; the least important are
    /// boxed first. Boxing only widens each form's set at every `ε`
    /// (`|a_kj·ε_j| ≤ |a_kj|`), so every form keeps enclosing its quantity. A form whose error
    /// overflows becomes [`Affine::ENTIRE`].
    pub fn reduce(forms: &mut [Self], protected: usize, keep: usize) {
        let mut idx = [0usize; M];
        let mut score = [(0.0f64, 0.0f64); M];
        let mut n = 0;
        for (j, slot) in score.iter_mut().enumerate().skip(protected) {
            let (mut sum, mut max) = (0.0f64, 0.0f64);
            for f in forms.iter() {
                let v = f.a[j].abs();
                sum += v;
                max = max.max(v);
            }
            if max > 0.0 {
                idx[n] = j;
                *slot = (sum - max, sum);
                n += 1;
            }
        }
        if n <= keep {
            return;
        }
        let candidates = &mut idx[..n];
        // Only which n − keep are the least important matters, not their order.
        candidates.select_nth_unstable_by(n - keep - 1, |&x, &y| {
            let ((sx, tx), (sy, ty)) = (score[x], score[y]);
            sx.total_cmp(&sy).then(tx.total_cmp(&ty)).then(x.cmp(&y))
        });
        for f in forms.iter_mut() {
            for &j in &candidates[..n - keep] {
                f.e = up_sum(f.e, f.a[j].abs());
                f.a[j] = 0.0;
            }
            if !f.e.is_finite() {
                *f = Self::ENTIRE;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::float_cmp, reason = "exact values are what is tested")]

    use super::*;

    fn iv(lo: f64, hi: f64) -> Interval {
        Interval::new(lo, hi).expect("valid test interval")
    }

    fn sym(i: usize, lo: f64, hi: f64) -> Affine<4> {
        Affine::symbol(i, iv(lo, hi)).expect("valid symbol")
    }

    #[test]
    fn constructors_check_their_input() {
        assert!(matches!(
            Affine::<2>::constant(f64::NAN),
            Err(IntervalError::InvalidBounds { .. })
        ));
        assert_eq!(
            Affine::<2>::constant(f64::INFINITY),
            Err(IntervalError::InvalidBounds { lo: f64::INFINITY, hi: f64::INFINITY })
        );
        assert!(Affine::<2>::from_interval(iv(0.0, f64::INFINITY)).is_err());
        assert_eq!(
            Affine::<2>::symbol(2, Interval::UNIT),
            Err(IntervalError::SymbolOutOfRange { index: 2, capacity: 2 })
        );
        let msg = IntervalError::SymbolOutOfRange { index: 7, capacity: 5 }.to_string();
        assert!(msg.contains('7') && msg.contains("below the capacity 5"), "{msg}");
        let s = sym(1, 2.0, 4.0);
        assert_eq!((s.center(), s.coeffs(), s.error()), (3.0, &[0.0, 1.0, 0.0, 0.0], 0.0));
        assert_eq!(s.range(), iv(2.0, 4.0));
        let p = Affine::<2>::symbol(0, iv(5.0, 5.0)).expect("point");
        assert_eq!((p.center(), p.coeffs(), p.range()), (5.0, &[0.0, 0.0], iv(5.0, 5.0)));
        let f = Affine::<2>::from_interval(iv(0.1, 0.3)).expect("bounded");
        assert!(f.range().contains_interval(iv(0.1, 0.3)));
    }

    #[test]
    fn split_halves_exactly_and_covers_underflow() {
        let f = sym(1, 2.0, 4.0).shift(0.5);
        let [lo, hi] = f.split(1).expect("in range");
        assert_eq!((lo.center(), lo.coeffs()[1], lo.error()), (3.0, 0.5, 0.0));
        assert_eq!((hi.center(), hi.coeffs()[1], hi.error()), (4.0, 0.5, 0.0));
        assert_eq!(f.split(0).expect("unused symbol"), [f; 2]);
        assert_eq!(f.split(4), Err(IntervalError::SymbolOutOfRange { index: 4, capacity: 4 }));
        // The smallest subnormal coefficient: its half rounds, and the error term covers it.
        let tiny = Affine::<4>::finish(1.0, [f64::from_bits(1), 0.0, 0.0, 0.0], 0.0);
        for half in tiny.split(0).expect("in range") {
            assert!(half.error() >= f64::MIN_POSITIVE);
        }
        assert_eq!(Affine::<4>::ENTIRE.split(2).expect("in range"), [Affine::ENTIRE; 2]);
    }

    #[test]
    fn eval_checks_the_point() {
        let s = sym(0, -1.0, 1.0);
        assert!(matches!(
            s.eval(&[1.5, 0.0, 0.0, 0.0]),
            Err(IntervalError::OutOfDomain { op: "Affine::eval", .. })
        ));
        assert!(s.eval(&[f64::NAN, 0.0, 0.0, 0.0]).is_err());
        let at = s.eval(&[0.5, 0.0, 0.0, 0.0]).expect("in the box");
        assert!(at.contains(0.5) && at.width() < 1e-15);
    }

    #[test]
    fn linear_operations_keep_correlation_exactly() {
        let x = sym(0, 1.0, 3.0);
        let y = sym(1, -1.0, 1.0);
        let zero = x.sub(&x);
        assert_eq!((zero.center(), zero.coeffs(), zero.error()), (0.0, &[0.0; 4], 0.0));
        let z = x.add(&y).scale(2.0).shift(1.0).sub(&y.scale(2.0));
        // 2x + 1: sums are exact (TwoSum), products carry their bulk rounding bound, a few
        // ulps of the results' magnitudes.
        assert_eq!((z.center(), z.coeffs()), (5.0, &[2.0, 0.0, 0.0, 0.0]));
        assert!(z.error() <= 32.0 * f64::EPSILON, "{}", z.error());
        assert_eq!(x.scale(0.0), Affine::constant(0.0).expect("finite"));
        // Rounded coefficients go into e.
        let t = sym(0, 0.0, 0.2).scale(1.0 / 3.0);
        assert!(t.error() > 0.0 && t.error() < 1e-17);
        assert_eq!(x.scale(f64::NAN), Affine::ENTIRE);
        assert_eq!(x.shift(f64::INFINITY).range(), Interval::ENTIRE);
        let w = x.add_interval(iv(-0.5, 0.5));
        assert_eq!((w.center(), w.error()), (2.0, 0.5));
        assert_eq!(x.add_interval(Interval::ENTIRE), Affine::ENTIRE);
    }

    #[test]
    fn overflow_saturates_to_the_entire_line() {
        let big = Affine::<4>::constant(f64::MAX).expect("finite");
        let s = big.add(&big);
        assert!(s.is_entire() && s.range() == Interval::ENTIRE);
        assert!(big.mul(&big).is_entire());
        assert!(big.scale(2.0).is_entire());
        assert!(Affine::<4>::ENTIRE.sin().range().is_subset(iv(-1.0, 1.0)));
        assert!(Affine::<4>::ENTIRE.recip().is_err());
        assert!(Affine::<4>::ENTIRE.clamp(0.0, 1.0).is_ok_and(|c| c.range() == iv(0.0, 1.0)));
    }

    #[test]
    fn products_bound_the_quadratic_part() {
        let x = sym(0, -1.0, 1.0);
        let y = sym(1, 1.0, 3.0);
        let p = x.mul(&y); // εx·(2 + εy) = 2εx + εxεy
        assert_eq!((p.center(), p.coeffs()), (0.0, &[2.0, 0.0, 0.0, 0.0]));
        // The quadratic part, plus the products' bulk rounding bound (a few ulps).
        assert!((1.0..=1.0 + 32.0 * f64::EPSILON).contains(&p.error()), "{}", p.error());
        // x² = εx² ∈ [0, 1]: sqr centres it, mul cannot.
        let q = x.sqr();
        assert_eq!((q.center(), q.error(), q.coeffs()), (0.5, 0.5, &[0.0; 4]));
        assert!((1.0..=1.0 + 32.0 * f64::EPSILON).contains(&x.mul(&x).error()));
        let xi = x.mul_interval(iv(1.0, 3.0));
        assert_eq!(xi.coeffs()[0], 2.0);
        assert!((1.0..=1.0 + 32.0 * f64::EPSILON).contains(&xi.error()));
    }

    #[test]
    fn domain_errors_name_the_range() {
        let x = sym(0, -1.0, 1.0);
        assert_eq!(x.recip(), Err(IntervalError::DivisionByZero { divisor: x.range() }));
        assert!(matches!(sym(1, 1.0, 2.0).div(&x), Err(IntervalError::DivisionByZero { .. })));
        assert!(matches!(x.sqrt(), Err(IntervalError::OutOfDomain { op: "sqrt", .. })));
        let wide = sym(0, 1.0, 2.0);
        assert!(matches!(wide.tan(), Err(IntervalError::OutOfDomain { .. })));
        assert!(sym(0, -1.5, 1.5).tan().is_ok());
    }

    #[test]
    fn functions_keep_the_linear_dependence() {
        let x = sym(0, 0.9, 1.1);
        for (y, f) in [
            (x.sin(), f64::sin as fn(f64) -> f64),
            (x.cos(), f64::cos),
            (x.tan().expect("no pole"), f64::tan),
            (x.atan(), f64::atan),
            (x.sqrt().expect("positive"), f64::sqrt),
            (x.recip().expect("positive"), f64::recip),
        ] {
            // The linear part carries most of the result.
            assert!(y.coeffs()[0] != 0.0 && y.error() < y.radius() / 3.0, "{y:?}");
            for t in [-1.0, -0.3, 0.0, 0.6, 1.0] {
                let v = f(1.0 + 0.1 * t);
                assert!(y.eval(&[t, 0.0, 0.0, 0.0]).expect("in the box").contains(v), "{y:?}");
            }
        }
        // sin x − x·(its slope) cancels the linear part.
        let s = x.sin();
        let d = s.sub(&x.scale(s.coeffs()[0] / x.coeffs()[0]));
        assert!(d.coeffs()[0].abs() < 1e-15);
    }

    #[test]
    fn sqrt_at_zero_falls_back_to_the_hull() {
        let x = sym(0, 0.0, 4.0);
        let r = x.sqrt().expect("non-negative");
        assert_eq!(r.coeffs(), &[0.0; 4]);
        assert!(r.range().contains_interval(iv(0.0, 2.0)) && r.range().hi() < 2.0 + 1e-12);
        // A range too wide for the linearisation falls back too.
        let w = sym(0, -20.0, 20.0).sin();
        assert_eq!(w.coeffs(), &[0.0; 4]);
        assert!(w.range().contains_interval(Interval::UNIT));
    }

    #[test]
    fn clamp_regimes() {
        let x = sym(0, 1.0, 3.0);
        assert_eq!(x.clamp(0.0, 5.0), Ok(x));
        assert_eq!(x.clamp(3.0, 5.0), Affine::constant(3.0));
        assert_eq!(x.clamp(-2.0, 1.0), Affine::constant(1.0));
        assert!(matches!(x.clamp(2.0, 1.0), Err(IntervalError::InvalidBounds { .. })));
        assert!(x.clamp(f64::NAN, 1.0).is_err());
        assert!(x.min_scalar(f64::NEG_INFINITY).is_err());
        // One-sided: max(x, 1.5) on [1, 3] with the secant slope 3/4.
        let m = x.max_scalar(1.5).expect("valid");
        assert_eq!(m.coeffs()[0], 0.75);
        for t in [-1.0f64, -0.5, 0.0, 0.5, 1.0] {
            let v = (2.0 + t).max(1.5);
            assert!(m.eval(&[t, 0.0, 0.0, 0.0]).expect("in the box").contains(v));
        }
        assert!(m.range().is_subset(iv(1.1, 3.01)));
        // A deeper saturation: the interval form of the clamped range.
        let h = x.max_scalar(2.0).expect("valid");
        assert_eq!((h.coeffs(), h.range()), (&[0.0; 4], iv(2.0, 3.0)));
        let n = x.min_scalar(2.5).expect("valid");
        for t in [-1.0f64, -0.5, 0.0, 0.5, 1.0] {
            assert!(n.eval(&[t, 0.0, 0.0, 0.0]).expect("in the box").contains((2.0 + t).min(2.5)));
        }
        // Two-sided on a wide range: the interval hull of the clamped range.
        let w = sym(0, -10.0, 10.0).clamp(-1.0, 1.0).expect("valid");
        assert!(w.range().contains_interval(Interval::UNIT) && w.range().width() < 2.0 + 1e-12);
    }

    #[test]
    fn hull_encloses_both_and_keeps_shared_symbols() {
        let x = sym(0, 1.0, 3.0);
        let y = x.shift(0.5);
        let h = x.hull(&y);
        assert_eq!(h.coeffs()[0], 1.0);
        for t in [-1.0, 0.0, 1.0] {
            let at = h.eval(&[t, 0.0, 0.0, 0.0]).expect("in the box");
            assert!(at.contains(2.0 + t) && at.contains(2.5 + t), "{h:?}");
        }
        assert!(h.error() <= 0.25 + 1e-15);
        assert_eq!(x.hull(&x), x);
        let other = sym(1, -5.0, -4.0);
        let g = x.hull(&other);
        assert!(g.range().contains_interval(iv(-5.0, 3.0)));
    }

    #[test]
    fn intersect_interval_regimes() {
        let x = sym(0, 1.0, 3.0);
        assert_eq!(x.intersect_interval(iv(0.0, 4.0)), Some(x));
        assert_eq!(x.intersect_interval(iv(4.0, 5.0)), None);
        let cut = x.intersect_interval(iv(2.0, 10.0)).expect("overlapping");
        assert!(cut.radius() < x.radius());
        for t in [0.0, 0.5, 1.0] {
            assert!(cut.eval(&[t, 0.0, 0.0, 0.0]).expect("in the box").contains(2.0 + t));
        }
        assert_eq!(x.intersect_interval(iv(3.0, 4.0)), Some(Affine::constant(3.0).expect("f")));
    }

    #[test]
    fn promote_and_free_symbols() {
        let mut x = sym(0, 1.0, 3.0).add_interval(iv(-0.5, 0.5));
        assert_eq!(x.promote(0), Err(IntervalError::SymbolInUse { index: 0, coeff: 1.0 }));
        assert_eq!(x.promote(4), Err(IntervalError::SymbolOutOfRange { index: 4, capacity: 4 }));
        let msg = IntervalError::SymbolInUse { index: 0, coeff: 1.0 }.to_string();
        assert!(msg.contains("symbol 0") && msg.contains("coefficient 1"), "{msg}");
        let y = sym(1, 0.0, 1.0);
        assert_eq!(Affine::free_symbol(&[x, y], 0), Some(2));
        assert_eq!(Affine::free_symbol(&[x, y], 3), Some(3));
        assert_eq!(Affine::free_symbol(&[x, y], 4), None);
        assert_eq!(x.promote(2), Ok(()));
        assert_eq!((x.coeffs(), x.error()), (&[1.0, 0.0, 0.5, 0.0], 0.0));
        // Promotion keeps the range (up to the radius's bulk rounding bound, a few ulps).
        let r = x.range();
        assert!(r.contains_interval(iv(0.5, 3.5)) && r.width() < 3.0 + 1e-14, "{r}");
        let mut e = Affine::<4>::ENTIRE;
        assert_eq!(e.promote(1), Ok(()));
        assert!(e.is_entire());
    }

    #[test]
    fn reduce_boxes_the_least_important_symbols_only() {
        // Symbol 0 is a parameter; 1, 2, 3 are error symbols.
        let mk = |c: f64, a: [f64; 4], e: f64| Affine::<4> { c, a, e };
        let mut forms =
            [mk(1.0, [0.5, 0.25, 1.0, 0.125], 0.0), mk(2.0, [0.5, 0.25, 0.0, -2.0], 0.5)];
        let before = forms;
        // Importances: symbol 1: 0.25, symbol 2: 0, symbol 3: 0.125; keep one.
        Affine::reduce(&mut forms, 1, 1);
        assert_eq!(forms[0].coeffs(), &[0.5, 0.25, 0.0, 0.0]);
        assert_eq!(forms[1].coeffs(), &[0.5, 0.25, 0.0, 0.0]);
        assert_eq!((forms[0].error(), forms[1].error()), (1.125, 2.5));
        // Every form's set at these points contains the original set there (the sums are
        // exact in f64 for these dyadic coefficients).
        for t in [[1.0, -1.0, 1.0, -1.0], [-1.0, 1.0, -1.0, 1.0], [0.0, 0.5, 1.0, -0.5]] {
            for (b, f) in before.iter().zip(&forms) {
                let v = b.c + b.a.iter().zip(&t).map(|(a, x)| a * x).sum::<f64>();
                let set = iv(v - b.e, v + b.e);
                assert!(f.eval(&t).expect("box").contains_interval(set), "{f:?} at {t:?}");
            }
        }
        // The parameter symbol is never boxed, even with keep = 0.
        Affine::reduce(&mut forms, 1, 0);
        assert_eq!(forms[0].coeffs(), &[0.5, 0.0, 0.0, 0.0]);
        assert_eq!(forms[1].error(), 2.75);
        // Nothing to do when few symbols are in use; an unused symbol never counts.
        let mut single = [mk(0.0, [0.0, 1.0, 0.0, 0.0], 0.0)];
        Affine::reduce(&mut single, 0, 1);
        assert_eq!(single[0].coeffs()[1], 1.0);
        // A single form boxes its smallest coefficients first.
        let mut one = [mk(0.0, [4.0, 1.0, 3.0, 2.0], 0.0)];
        Affine::reduce(&mut one, 0, 2);
        assert_eq!((one[0].coeffs(), one[0].error()), (&[4.0, 0.0, 3.0, 0.0], 3.0));
    }
}
