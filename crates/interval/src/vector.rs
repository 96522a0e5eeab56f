//! Interval vectors in struct-of-arrays layout, point matrices, and the operations an interval
//! predictor needs (point-matrix × interval-vector in the exact p/n form, dot products,
//! element-wise hull), with conversions to and from glam's `DVec2`/`DVec3`/`DVec4`.

use std::ops::{Add, Mul, Neg, Sub};

use glam::{DMat2, DMat3, DMat4, DVec2, DVec3, DVec4};

use crate::interval::valid_bounds;
use crate::round::{mul0, rd, ru};
use crate::{Interval, IntervalError};

/// A box `[lo₀, hi₀] × … × [lo_{N−1}, hi_{N−1}]` stored as two arrays (struct of arrays), so that
/// bound-wise loops vectorise.
///
/// Invariant: every component satisfies the [`Interval`] invariant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IntervalVec<const N: usize> {
    lo: [f64; N],
    hi: [f64; N],
}

/// A 2-D box (e.g. a position box).
pub type IntervalVec2 = IntervalVec<2>;
/// A 3-D box.
pub type IntervalVec3 = IntervalVec<3>;
/// A 4-D box (e.g. the longitudinal LPV state).
pub type IntervalVec4 = IntervalVec<4>;

impl<const N: usize> IntervalVec<N> {
    /// The box with lower corner `lo` and upper corner `hi`.
    ///
    /// # Errors
    /// [`IntervalError::InvalidComponent`] naming the first component whose bounds are invalid.
    pub fn new(lo: [f64; N], hi: [f64; N]) -> Result<Self, IntervalError> {
        for index in 0..N {
            if !valid_bounds(lo[index], hi[index]) {
                return Err(IntervalError::InvalidComponent {
                    index,
                    lo: lo[index],
                    hi: hi[index],
                });
            }
        }
        Ok(Self { lo, hi })
    }

    /// The degenerate box `{x}`.
    ///
    /// # Errors
    /// [`IntervalError::InvalidComponent`] if a component is NaN or infinite.
    pub fn point(x: [f64; N]) -> Result<Self, IntervalError> {
        Self::new(x, x)
    }

    /// The box with the given components.
    #[must_use]
    pub fn from_intervals(xs: [Interval; N]) -> Self {
        Self { lo: xs.map(Interval::lo), hi: xs.map(Interval::hi) }
    }

    /// Every component equal to `x`.
    #[must_use]
    pub const fn splat(x: Interval) -> Self {
        Self { lo: [x.lo(); N], hi: [x.hi(); N] }
    }

    /// The lower corner.
    #[must_use]
    pub const fn lo(&self) -> &[f64; N] {
        &self.lo
    }

    /// The upper corner.
    #[must_use]
    pub const fn hi(&self) -> &[f64; N] {
        &self.hi
    }

    /// Component `i`, or `None` past the end.
    #[must_use]
    pub fn get(&self, i: usize) -> Option<Interval> {
        (i < N).then(|| Interval::new_unchecked(self.lo[i], self.hi[i]))
    }

    /// Replaces component `i`.
    ///
    /// # Errors
    /// [`IntervalError::IndexOutOfBounds`] if `i >= N`.
    pub fn set(&mut self, i: usize, x: Interval) -> Result<(), IntervalError> {
        if i >= N {
            return Err(IntervalError::IndexOutOfBounds { index: i, len: N });
        }
        self.lo[i] = x.lo();
        self.hi[i] = x.hi();
        Ok(())
    }

    /// The components as intervals.
    #[must_use]
    pub fn to_intervals(&self) -> [Interval; N] {
        std::array::from_fn(|i| Interval::new_unchecked(self.lo[i], self.hi[i]))
    }

    /// Applies `f` to every component.
    #[must_use]
    pub fn map(&self, f: impl Fn(Interval) -> Interval) -> Self {
        Self::from_intervals(self.to_intervals().map(f))
    }

    /// Whether the point `x` lies in the box.
    #[must_use]
    pub fn contains(&self, x: &[f64; N]) -> bool {
        (0..N).all(|i| self.lo[i] <= x[i] && x[i] <= self.hi[i])
    }

    /// Whether `other` is a subset of `self`.
    #[must_use]
    pub fn contains_box(&self, other: &Self) -> bool {
        (0..N).all(|i| self.lo[i] <= other.lo[i] && other.hi[i] <= self.hi[i])
    }

    /// Element-wise convex hull (exact).
    #[must_use]
    pub fn hull(&self, other: &Self) -> Self {
        Self {
            lo: std::array::from_fn(|i| self.lo[i].min(other.lo[i])),
            hi: std::array::from_fn(|i| self.hi[i].max(other.hi[i])),
        }
    }

    /// Element-wise intersection, or `None` if some component is empty (exact).
    #[must_use]
    pub fn intersect(&self, other: &Self) -> Option<Self> {
        let lo: [f64; N] = std::array::from_fn(|i| self.lo[i].max(other.lo[i]));
        let hi: [f64; N] = std::array::from_fn(|i| self.hi[i].min(other.hi[i]));
        (0..N).all(|i| lo[i] <= hi[i]).then_some(Self { lo, hi })
    }

    /// Every component inflated by `eps` (see [`Interval::inflate`]).
    ///
    /// # Errors
    /// [`IntervalError::InvalidRadius`] if `eps` is negative or NaN.
    pub fn inflate(&self, eps: f64) -> Result<Self, IntervalError> {
        let mut out = *self;
        for i in 0..N {
            let x = Interval::new_unchecked(self.lo[i], self.hi[i]).inflate(eps)?;
            out.lo[i] = x.lo();
            out.hi[i] = x.hi();
        }
        Ok(out)
    }

    /// Every component times the scalar `s` (see [`Interval::scale`]).
    #[must_use]
    pub fn scale(&self, s: f64) -> Self {
        self.map(|x| x.scale(s))
    }

    /// The interval dot product `Σ selfᵢ · otherᵢ` (tight products, sums rounded outwards).
    #[must_use]
    pub fn dot(&self, other: &Self) -> Interval {
        dot(&self.to_intervals(), &other.to_intervals())
    }

    /// Element-wise positive part `p(x) = max(x, 0)` (exact).
    #[must_use]
    pub fn pos_part(&self) -> Self {
        self.map(Interval::pos_part)
    }

    /// Element-wise negative part `n(x) = max(−x, 0)` (exact).
    #[must_use]
    pub fn neg_part(&self) -> Self {
        self.map(Interval::neg_part)
    }

    /// Element-wise upper bounds of the widths.
    #[must_use]
    pub fn width(&self) -> [f64; N] {
        self.to_intervals().map(Interval::width)
    }

    /// A point of the box near its centre.
    #[must_use]
    pub fn mid(&self) -> [f64; N] {
        self.to_intervals().map(Interval::mid)
    }
}

impl<const N: usize> Add for IntervalVec<N> {
    type Output = Self;

    /// Element-wise sum, rounded outwards.
    #[inline]
    fn add(self, rhs: Self) -> Self {
        Self {
            lo: std::array::from_fn(|i| rd(self.lo[i] + rhs.lo[i])),
            hi: std::array::from_fn(|i| ru(self.hi[i] + rhs.hi[i])),
        }
    }
}

impl<const N: usize> Sub for IntervalVec<N> {
    type Output = Self;

    /// Element-wise difference, rounded outwards.
    #[inline]
    fn sub(self, rhs: Self) -> Self {
        Self {
            lo: std::array::from_fn(|i| rd(self.lo[i] - rhs.hi[i])),
            hi: std::array::from_fn(|i| ru(self.hi[i] - rhs.lo[i])),
        }
    }
}

impl<const N: usize> Neg for IntervalVec<N> {
    type Output = Self;

    /// Element-wise negation (exact).
    #[inline]
    fn neg(self) -> Self {
        Self { lo: self.hi.map(|h| -h), hi: self.lo.map(|l| -l) }
    }
}

impl<const N: usize> Mul<f64> for IntervalVec<N> {
    type Output = Self;

    /// Element-wise scaling (see [`Interval::scale`]).
    #[inline]
    fn mul(self, s: f64) -> Self {
        self.scale(s)
    }
}

impl<const N: usize> Mul<Interval> for IntervalVec<N> {
    type Output = Self;

    /// Element-wise tight product with one interval.
    #[inline]
    fn mul(self, s: Interval) -> Self {
        self.map(|x| x * s)
    }
}

/// The interval dot product `Σ aᵢ · bᵢ` of two slices (tight products, sums rounded outwards;
/// extra elements of the longer slice are ignored, the empty sum is `[0, 0]`).
#[must_use]
pub fn dot(a: &[Interval], b: &[Interval]) -> Interval {
    a.iter().zip(b).map(|(&x, &y)| x * y).sum()
}

/// A point (real) `M × N` matrix with finite entries, stored row-major.
///
/// Multiplying it by an [`IntervalVec`] uses the exact per-row p/n form of Lemma 1(1) of the
/// CDC-2019 paper, `A⁺x̲ − A⁻x̄ ≤ Ax ≤ A⁺x̄ − A⁻x̲` (with `A⁺ = max(A, 0)`, `A⁻ = A⁺ − A`):
/// each entry picks the bound matching its sign, so the result is the exact interval hull of
/// `{Ax : x ∈ box}` up to rounding, which is outward (one step after every product and sum).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PointMatrix<const M: usize, const N: usize> {
    rows: [[f64; N]; M],
}

impl<const M: usize, const N: usize> PointMatrix<M, N> {
    /// The matrix with the given rows.
    ///
    /// # Errors
    /// [`IntervalError::NonFiniteMatrixEntry`] naming the first NaN or infinite entry.
    pub fn from_rows(rows: [[f64; N]; M]) -> Result<Self, IntervalError> {
        for (row, r) in rows.iter().enumerate() {
            for (col, &value) in r.iter().enumerate() {
                if !value.is_finite() {
                    return Err(IntervalError::NonFiniteMatrixEntry { row, col, value });
                }
            }
        }
        Ok(Self { rows })
    }

    /// The rows.
    #[must_use]
    pub const fn rows(&self) -> &[[f64; N]; M] {
        &self.rows
    }

    /// The hull of `{A x : x ∈ v}`, rounded outwards.
    ///
    /// ```
    /// use interval::{IntervalVec, PointMatrix};
    /// let a = PointMatrix::from_rows([[1.0, -2.0], [0.5, 0.0]])?;
    /// let x = IntervalVec::new([0.0, -1.0], [1.0, 1.0])?;
    /// let y = a.mul_vec(&x);
    /// // Row 0: x₀ − 2x₁ ranges over [0 − 2, 1 + 2] = [−2, 3].
    /// assert!(y.lo()[0] <= -2.0 && y.hi()[0] >= 3.0 && y.lo()[0] > -2.0 - 1e-12);
    /// # Ok::<(), interval::IntervalError>(())
    /// ```
    #[must_use]
    pub fn mul_vec(&self, v: &IntervalVec<N>) -> IntervalVec<M> {
        let mut lo = [0.0; M];
        let mut hi = [0.0; M];
        for (i, row) in self.rows.iter().enumerate() {
            let (mut sl, mut sh) = (0.0, 0.0);
            for (j, &a) in row.iter().enumerate() {
                // A⁺x̲ − A⁻x̄ for the lower bound, A⁺x̄ − A⁻x̲ for the upper one.
                let (xl, xh) = if a >= 0.0 { (v.lo[j], v.hi[j]) } else { (v.hi[j], v.lo[j]) };
                let (tl, th) = (rd(mul0(a, xl)), ru(mul0(a, xh)));
                if j == 0 {
                    (sl, sh) = (tl, th);
                } else {
                    (sl, sh) = (rd(sl + tl), ru(sh + th));
                }
            }
            lo[i] = sl;
            hi[i] = sh;
        }
        IntervalVec { lo, hi }
    }
}

impl<const M: usize, const N: usize> Mul<&IntervalVec<N>> for &PointMatrix<M, N> {
    type Output = IntervalVec<M>;

    /// See [`PointMatrix::mul_vec`].
    #[inline]
    fn mul(self, v: &IntervalVec<N>) -> IntervalVec<M> {
        self.mul_vec(v)
    }
}

macro_rules! glam_conversions {
    ($n:literal, $vec:ident, $mat:ident) => {
        impl IntervalVec<$n> {
            #[doc = concat!("The box with corners `lo` and `hi` (a `", stringify!($vec), "` pair).")]
            ///
            /// # Errors
            /// [`IntervalError::InvalidComponent`] naming the first invalid component.
            pub fn from_corners(lo: $vec, hi: $vec) -> Result<Self, IntervalError> {
                Self::new(lo.to_array(), hi.to_array())
            }

            /// The lower and upper corners.
            #[must_use]
            pub fn corners(&self) -> ($vec, $vec) {
                ($vec::from_array(self.lo), $vec::from_array(self.hi))
            }

            /// The lower corner.
            #[must_use]
            pub fn lo_corner(&self) -> $vec {
                $vec::from_array(self.lo)
            }

            /// The upper corner.
            #[must_use]
            pub fn hi_corner(&self) -> $vec {
                $vec::from_array(self.hi)
            }
        }

        impl TryFrom<$vec> for IntervalVec<$n> {
            type Error = IntervalError;

            /// The degenerate box at a point.
            fn try_from(v: $vec) -> Result<Self, IntervalError> {
                Self::point(v.to_array())
            }
        }

        impl TryFrom<$mat> for PointMatrix<$n, $n> {
            type Error = IntervalError;

            /// Converts glam's column-major matrix to rows.
            fn try_from(m: $mat) -> Result<Self, IntervalError> {
                Self::from_rows(std::array::from_fn(|i| m.row(i).to_array()))
            }
        }
    };
}

glam_conversions!(2, DVec2, DMat2);
glam_conversions!(3, DVec3, DMat3);
glam_conversions!(4, DVec4, DMat4);
