//! Taylor models: a polynomial in `N` symbols `u ∈ [−1, 1]^N` plus an interval remainder, the
//! set representation of Berz & Makino (and of Flow*, TaylorModels.jl) that keeps the
//! dependence of a result on uncertain parameters where an interval forgets it.
//!
//! A [`TaylorModel`] `(p, R)` *encloses* a function `f` of the symbols if `f(u) ∈ p(u) + R` for
//! every `u` in the unit box. Every operation here maps enclosures of its operands to an
//! enclosure of the result, rounding outwards:
//!
//! * each new coefficient is computed as an [`Interval`] from its exact inputs; the model keeps
//!   the coefficient's midpoint and adds the interval's radius to the remainder (every monomial
//!   lies in `[−1, 1]` on the unit box, so that bounds the coefficient's rounding);
//! * a product's terms above the model's degree are bounded over the unit box (a monomial with
//!   only even exponents in `[0, 1]`, any other in `[−1, 1]`) and moved into the remainder;
//! * a remainder is multiplied as an interval by the range of the other factor.
//!
//! For a parameter `θ ∈ [a, b]`, [`TaylorModel::symbol`] is `θ = mid + rad·u`. A linear
//! recurrence with coefficients in θ, `x' = A(θ)·x`, evaluated on Taylor models of degree `d`,
//! keeps every θ-dependence up to degree `d` exactly: where an interval evaluation of a
//! rotating (oscillating) loop wraps and grows every step, the model's width follows the true
//! spread of the trajectories until the truncated terms add up.
//!
//! ```
//! use interval::{Interval, TaylorModel};
//!
//! // x = θ − θ²/4 for θ ∈ [0.9, 1.1]: the interval evaluation forgets that both terms are the
//! // same θ (width 0.3); the Taylor model of degree 2 is the exact polynomial
//! // 0.75 + 0.05·u − 0.0025·u², whose bound is 0.1025 wide (the true range: 0.1).
//! let theta = Interval::new(0.9, 1.1)?;
//! let t = TaylorModel::<1>::symbol(0, theta, 2)?;
//! let x = t.sub(&t.mul(&t).scale(0.25));
//! let plain = theta - theta.sqr() * 0.25;
//! assert!(x.bound().width() < 0.1026 && plain.width() > 0.29);
//! // It encloses the function at every point of the box.
//! for u in [-1.0, -0.5, 0.0, 0.7, 1.0] {
//!     let th = 1.0 + 0.1 * u;
//!     // (th carries one rounding of the symbol's point: allow for it.)
//!     assert!(x.eval([u])?.inflate(1e-15)?.contains(th - th * th / 4.0));
//! }
//! # Ok::<(), interval::IntervalError>(())
//! ```

use crate::{Interval, IntervalError};

/// The highest degree a model may have.
pub const MAX_DEGREE: u8 = 12;

/// A polynomial in `N` symbols on the unit box plus an interval remainder (see the module
/// docs). Terms are kept sorted by exponents, without zero coefficients.
#[derive(Clone, Debug, PartialEq)]
pub struct TaylorModel<const N: usize> {
    terms: Vec<([u8; N], f64)>,
    remainder: Interval,
    degree: u8,
}

/// The range of `u^α` on the unit box: 1 for the constant, `[0, 1]` when every exponent is even,
/// else `[−1, 1]`.
fn monomial_range<const N: usize>(e: &[u8; N]) -> Interval {
    if e.iter().all(|&k| k == 0) {
        Interval::ONE
    } else if e.iter().all(|k| k % 2 == 0) {
        Interval::new(0.0, 1.0).unwrap_or(Interval::UNIT)
    } else {
        Interval::UNIT
    }
}

fn order<const N: usize>(e: &[u8; N]) -> u32 {
    e.iter().map(|&k| u32::from(k)).sum()
}

/// Keeps the midpoint of `c` as the coefficient and returns it with the rounding radius (0 for
/// a point: the coefficient is then exact).
fn split(c: Interval) -> (f64, f64) {
    let m = c.mid();
    let r = (m - c.lo()).max(c.hi() - m);
    if r == 0.0 { (m, 0.0) } else { (m, r.next_up()) }
}

impl<const N: usize> TaylorModel<N> {
    fn check_degree(degree: u8) -> Result<(), IntervalError> {
        if degree > MAX_DEGREE {
            return Err(IntervalError::DegreeTooHigh { degree, max: MAX_DEGREE });
        }
        Ok(())
    }

    /// The constant `c` (finite).
    ///
    /// # Errors
    /// [`IntervalError::InvalidBounds`] for a non-finite `c`, [`IntervalError::DegreeTooHigh`].
    pub fn constant(c: f64, degree: u8) -> Result<Self, IntervalError> {
        Self::check_degree(degree)?;
        if !c.is_finite() {
            return Err(IntervalError::InvalidBounds { lo: c, hi: c });
        }
        let terms = if c == 0.0 { Vec::new() } else { vec![([0; N], c)] };
        Ok(Self { terms, remainder: Interval::ZERO, degree })
    }

    /// The interval `x` as a constant: its midpoint, with its radius as the remainder.
    ///
    /// # Errors
    /// [`IntervalError::InvalidBounds`] for an unbounded `x`, [`IntervalError::DegreeTooHigh`].
    pub fn from_interval(x: Interval, degree: u8) -> Result<Self, IntervalError> {
        Self::check_degree(degree)?;
        if !x.is_bounded() {
            return Err(IntervalError::InvalidBounds { lo: x.lo(), hi: x.hi() });
        }
        let (m, r) = split(x);
        let terms = if m == 0.0 { Vec::new() } else { vec![([0; N], m)] };
        Ok(Self { terms, remainder: Interval::new(-r, r)?, degree })
    }

    /// Symbol `i` spanning `range`: `mid + rad·u_i`, so that `u_i ∈ [−1, 1]` sweeps the range
    /// (and slightly more: `rad` is rounded up). Read `mid` and `rad` back from
    /// [`TaylorModel::terms`] to map a parameter value to its `u`.
    ///
    /// # Errors
    /// [`IntervalError::IndexOutOfBounds`] for `i ≥ N`, [`IntervalError::InvalidBounds`] for an
    /// unbounded range or one too wide for a finite radius, [`IntervalError::DegreeTooHigh`].
    pub fn symbol(i: usize, range: Interval, degree: u8) -> Result<Self, IntervalError> {
        Self::check_degree(degree)?;
        if i >= N {
            return Err(IntervalError::IndexOutOfBounds { index: i, len: N });
        }
        if !range.is_bounded() {
            return Err(IntervalError::InvalidBounds { lo: range.lo(), hi: range.hi() });
        }
        // mid + rad·u must cover [lo, hi] for u in [−1, 1]: with mid a double inside the range,
        // a radius rounded up past both distances does.
        let mid = range.mid();
        let rad = ((mid - range.lo()).max(range.hi() - mid)).next_up();
        if !rad.is_finite() {
            return Err(IntervalError::InvalidBounds { lo: range.lo(), hi: range.hi() });
        }
        let mut model = Self { terms: Vec::new(), remainder: Interval::ZERO, degree };
        if mid != 0.0 {
            model.terms.push(([0; N], mid));
        }
        if degree >= 1 && rad > 0.0 {
            let mut e = [0; N];
            e[i] = 1;
            model.terms.push((e, rad));
        } else {
            model.remainder = Interval::new(-rad, rad)?;
        }
        model.terms.sort_by_key(|a| a.0);
        Ok(model)
    }

    /// The maximum degree of the polynomial part.
    #[must_use]
    pub fn degree(&self) -> u8 {
        self.degree
    }

    /// The remainder interval.
    #[must_use]
    pub fn remainder(&self) -> Interval {
        self.remainder
    }

    /// The polynomial's terms: exponents and coefficients, sorted by exponents.
    #[must_use]
    pub fn terms(&self) -> &[([u8; N], f64)] {
        &self.terms
    }

    /// A sound range of the model over the unit box.
    #[must_use]
    pub fn bound(&self) -> Interval {
        let mut acc = self.remainder;
        for (e, c) in &self.terms {
            acc += monomial_range(e) * *c;
        }
        acc
    }

    /// An enclosure of the modelled function at the point `u` of the unit box.
    ///
    /// # Errors
    /// [`IntervalError::InvalidBounds`] for a NaN coordinate; a point outside `[−1, 1]` is
    /// not in the model's domain: [`IntervalError::OutOfDomain`].
    pub fn eval(&self, u: [f64; N]) -> Result<Interval, IntervalError> {
        let mut pu = [Interval::ZERO; N];
        for (k, &x) in u.iter().enumerate() {
            let p = Interval::point(x)?;
            if !Interval::UNIT.contains(x) {
                return Err(IntervalError::OutOfDomain {
                    op: "TaylorModel::eval",
                    input: p,
                    domain: "[-1, 1]",
                });
            }
            pu[k] = p;
        }
        let mut acc = self.remainder;
        for (e, c) in &self.terms {
            let mut m = Interval::point(*c)?;
            for (k, &p) in e.iter().enumerate() {
                for _ in 0..p {
                    m *= pu[k];
                }
            }
            acc += m;
        }
        Ok(acc)
    }

    /// Builds a model from exact-interval coefficients (merged by exponents) and a remainder,
    /// moving every coefficient's rounding, and every term above `degree`, into the remainder.
    fn assemble(mut raw: Vec<([u8; N], Interval)>, mut remainder: Interval, degree: u8) -> Self {
        raw.sort_by_key(|a| a.0);
        let mut terms: Vec<([u8; N], f64)> = Vec::with_capacity(raw.len());
        let mut merged: Vec<([u8; N], Interval)> = Vec::with_capacity(raw.len());
        for (e, c) in raw {
            match merged.last_mut() {
                Some(last) if last.0 == e => last.1 += c,
                _ => merged.push((e, c)),
            }
        }
        let mut slack = Interval::ZERO;
        for (e, c) in merged {
            if order(&e) > u32::from(degree) {
                slack += c * monomial_range(&e);
                continue;
            }
            let (m, r) = split(c);
            if r > 0.0 {
                slack += Interval::new(-r, r).unwrap_or(Interval::ENTIRE);
            }
            if m != 0.0 {
                terms.push((e, m));
            }
        }
        remainder += slack;
        Self { terms, remainder, degree }
    }

    /// The terms times `s` (`None`: unscaled), each as an enclosing interval.
    fn exact_terms(&self, s: Option<f64>) -> impl Iterator<Item = ([u8; N], Interval)> + '_ {
        self.terms.iter().map(move |(e, c)| {
            let p = Interval::point(*c).unwrap_or(Interval::ENTIRE);
            (*e, s.map_or(p, |s| p * s))
        })
    }

    /// `self + other` (degrees: the smaller of the two).
    #[must_use]
    pub fn add(&self, other: &Self) -> Self {
        let raw = self.exact_terms(None).chain(other.exact_terms(None)).collect();
        Self::assemble(raw, self.remainder + other.remainder, self.degree.min(other.degree))
    }

    /// `self − other`.
    #[must_use]
    pub fn sub(&self, other: &Self) -> Self {
        self.add(&other.neg())
    }

    /// `−self` (exact).
    #[must_use]
    pub fn neg(&self) -> Self {
        Self {
            terms: self.terms.iter().map(|(e, c)| (*e, -c)).collect(),
            remainder: -self.remainder,
            degree: self.degree,
        }
    }

    /// `s · self` for a finite scalar `s` (a non-finite one gives an unbounded remainder).
    #[must_use]
    pub fn scale(&self, s: f64) -> Self {
        Self::assemble(self.exact_terms(Some(s)).collect(), self.remainder * s, self.degree)
    }

    /// `self + x` for an interval `x`: its midpoint joins the constant term, its radius the
    /// remainder.
    #[must_use]
    pub fn add_interval(&self, x: Interval) -> Self {
        let mut raw: Vec<_> = self.exact_terms(None).collect();
        raw.push(([0; N], Interval::point(x.mid()).unwrap_or(Interval::ENTIRE)));
        let off = x - x.mid();
        Self::assemble(raw, self.remainder + off, self.degree)
    }

    /// `self · other`, truncated at the smaller degree (the higher terms bounded into the
    /// remainder).
    #[must_use]
    pub fn mul(&self, other: &Self) -> Self {
        let degree = self.degree.min(other.degree);
        let mut raw = Vec::with_capacity(self.terms.len() * other.terms.len());
        let mut spill = Interval::ZERO;
        for (ea, ca) in &self.terms {
            for (eb, cb) in &other.terms {
                let mut e = [0u8; N];
                for k in 0..N {
                    e[k] = ea[k].saturating_add(eb[k]);
                }
                let c = Interval::point(*ca).unwrap_or(Interval::ENTIRE) * *cb;
                if order(&e) <= u32::from(degree) {
                    raw.push((e, c));
                } else {
                    spill += c * monomial_range(&e);
                }
            }
        }
        let pa = self.polynomial_bound();
        let pb = other.polynomial_bound();
        let remainder =
            spill + pa * other.remainder + self.remainder * pb + self.remainder * other.remainder;
        Self::assemble(raw, remainder, degree)
    }

    /// `self · x` for an interval `x`: the polynomial times `mid(x)`, plus its range times
    /// `x − mid(x)` and the remainder times `x`.
    #[must_use]
    pub fn mul_interval(&self, x: Interval) -> Self {
        let m = x.mid();
        let raw = self.exact_terms(Some(m)).collect();
        let remainder = self.polynomial_bound() * (x - m) + self.remainder * x;
        Self::assemble(raw, remainder, self.degree)
    }

    /// A range of the polynomial part alone over the unit box.
    fn polynomial_bound(&self) -> Interval {
        let mut acc = Interval::ZERO;
        for (e, c) in &self.terms {
            acc += monomial_range(e) * *c;
        }
        acc
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn symbols_cover_their_range_and_bad_input_is_an_error() {
        let r = Interval::new(2.5, 7.5).unwrap_or(Interval::ZERO);
        let t = TaylorModel::<2>::symbol(1, r, 4).expect("valid");
        assert!(t.bound().contains_interval(r));
        assert!(t.eval([0.0, 1.0]).expect("in the box").contains(7.5));
        assert!(t.eval([0.0, -1.0]).expect("in the box").contains(2.5));
        assert_eq!(
            TaylorModel::<2>::symbol(2, r, 4),
            Err(IntervalError::IndexOutOfBounds { index: 2, len: 2 })
        );
        assert_eq!(
            TaylorModel::<2>::symbol(0, r, 13),
            Err(IntervalError::DegreeTooHigh { degree: 13, max: MAX_DEGREE })
        );
        assert!(TaylorModel::<2>::constant(f64::NAN, 2).is_err());
        assert!(TaylorModel::<2>::from_interval(Interval::ENTIRE, 2).is_err());
        assert!(matches!(t.eval([2.0, 0.0]), Err(IntervalError::OutOfDomain { .. })));
    }

    #[test]
    fn truncated_products_move_into_the_remainder() {
        let r = Interval::new(-1.0, 1.0).unwrap_or(Interval::ZERO);
        let x = TaylorModel::<1>::symbol(0, r, 2).expect("valid");
        let x3 = x.mul(&x).mul(&x); // degree 3 > 2: u³ ∈ [−1, 1] goes to the remainder
        assert!(x3.terms().iter().all(|(e, _)| e[0] <= 2));
        assert!(x3.remainder().contains_interval(Interval::UNIT));
        for u in [-1.0, -0.3, 0.0, 0.8, 1.0] {
            assert!(x3.eval([u]).expect("in the box").contains(u * u * u));
        }
    }
}
