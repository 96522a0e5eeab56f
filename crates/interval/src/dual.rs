//! Interval forward-mode derivatives, for centred (mean-value) forms: see [`Dual`].

use std::ops::{Add, Div, Mul, Neg, Sub};

use crate::{Interval, IntervalError};

/// `[0, 1]`: Clarke's gradient of a clamp at its kinks.
const ZERO_TO_ONE: Interval = match Interval::new(0.0, 1.0) {
    Ok(i) => i,
    Err(_) => Interval::UNIT,
};

/// An enclosure of a function's value and gradient (with respect to `N` variables) over a box,
/// for centred (mean-value) forms.
///
/// Evaluating a formula on duals built with [`Dual::variable`] (the variables' intervals) and
/// [`Dual::constant`] (every other input) gives, for the function `f` the formula computes in
/// real arithmetic:
///
/// * `value ⊇ f(X)`, exactly as plain interval evaluation;
/// * `grad ⊇ ∂f(ξ)` for every `ξ` in the box, where `∂f` is the gradient where `f` is
///   differentiable and Clarke's generalized gradient at the kinks of [`Dual::clamp`] (every
///   operation here is locally Lipschitz on its domain, and the chain rule holds for Clarke
///   gradients as an inclusion, which the interval products enclose).
///
/// By the mean-value theorem (Lebourg's, for Lipschitz functions, on the segment from `c` to
/// `x`, which stays in the box), `f(x) ∈ f(c) + grad · (x − c)` for every `x`, `c` in the box:
/// [`centred`] evaluates that bound. Unlike the plain interval evaluation, whose width grows
/// with every repeated occurrence of a variable (the dependency problem), the centred form's
/// width is `Σ |∂f/∂xᵢ|·wᵢ` plus second-order terms: a formula in which a variable appears
/// several times with cancelling effects (a feedback law and the state it feeds back) keeps
/// that cancellation.
///
/// ```
/// use interval::{Dual, Interval, centred};
///
/// // f(x) = x − x²/4 on [0.9, 1.1]: the plain evaluation forgets that both terms are the
/// // same x.
/// let x = Interval::new(0.9, 1.1)?;
/// let f = |x: Dual<1>| x - x.sqr() * 0.25;
/// let plain = f(Dual::variable(x, 0)).value;
/// let c = 1.0;
/// let at_c = f(Dual::constant(Interval::point(c)?)).value;
/// let tight = centred(at_c, &f(Dual::variable(x, 0)).grad, &[x], &[c])?;
/// assert!(tight.width() < plain.width() / 2.0);
/// for k in 0..=10 {
///     let p = 0.9 + 0.02 * f64::from(k);
///     assert!(tight.contains(p - p * p / 4.0));
/// }
/// # Ok::<(), interval::IntervalError>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Dual<const N: usize> {
    /// Encloses the function's values over the box.
    pub value: Interval,
    /// Encloses its gradient (Clarke's, at kinks) over the box.
    pub grad: [Interval; N],
}

impl<const N: usize> Dual<N> {
    /// An input that does not depend on the variables (gradient 0).
    #[must_use]
    pub const fn constant(value: Interval) -> Self {
        Self { value, grad: [Interval::ZERO; N] }
    }

    /// Variable number `index` ranging over `value` (gradient the `index`-th unit vector).
    /// An `index ≥ N` gives a constant.
    #[must_use]
    pub fn variable(value: Interval, index: usize) -> Self {
        let mut grad = [Interval::ZERO; N];
        if let Some(g) = grad.get_mut(index) {
            *g = Interval::ONE;
        }
        Self { value, grad }
    }

    /// The chain rule: `g(self)` for a Lipschitz function `g`, given `value ⊇ g(range)` and
    /// `slope` enclosing every (Clarke) derivative of `g` over the range, where `range` is
    /// `self.value`. The operations below are this with their own enclosures; a caller with a
    /// cheaper sound enclosure of `g` on its range (a monotone function evaluated at the
    /// endpoints, say) uses it directly. The result is only as sound as those two enclosures.
    #[must_use]
    pub fn chain(self, value: Interval, slope: Interval) -> Self {
        let mut grad = self.grad;
        for g in &mut grad {
            *g = (*g * slope).flush_tiny();
        }
        Self { value: value.flush_tiny(), grad }
    }

    /// `self²`.
    #[must_use]
    pub fn sqr(self) -> Self {
        self.chain(self.value.sqr(), self.value * 2.0)
    }

    /// `√self`.
    ///
    /// # Errors
    /// As [`Interval::sqrt`] if the value may be negative; [`IntervalError::DivisionByZero`]
    /// if it may be 0 (√ is not Lipschitz there).
    pub fn sqrt(self) -> Result<Self, IntervalError> {
        let root = self.value.sqrt()?;
        let slope = (0.5 / root)?;
        Ok(self.chain(root, slope))
    }

    /// `1/self`.
    ///
    /// # Errors
    /// [`IntervalError::DivisionByZero`] if the value may be 0.
    pub fn recip(self) -> Result<Self, IntervalError> {
        let r = self.value.recip()?;
        Ok(self.chain(r, -r.sqr()))
    }

    /// `sin` and `cos` of `self`.
    #[must_use]
    pub fn sin_cos(self) -> (Self, Self) {
        let (s, c) = self.value.sin_cos();
        (self.chain(s, c), self.chain(c, -s))
    }

    /// `tan self`.
    ///
    /// # Errors
    /// As [`Interval::tan`] (a pole in the range).
    pub fn tan(self) -> Result<Self, IntervalError> {
        let t = self.value.tan()?;
        Ok(self.chain(t, t.sqr() + 1.0))
    }

    /// `atan self`.
    #[must_use]
    pub fn atan(self) -> Self {
        let slope = (1.0 / (self.value.sqr() + 1.0)).unwrap_or(Interval::UNIT);
        self.chain(self.value.atan(), slope)
    }

    /// `self` clamped to `bounds`: slope 1 strictly inside, 0 strictly outside, and Clarke's
    /// `[0, 1]` when the range reaches a bound.
    #[must_use]
    pub fn clamp(self, bounds: Interval) -> Self {
        let v = self.value;
        let value = v.clamp(bounds);
        let slope = if v.hi() < bounds.lo() || v.lo() > bounds.hi() {
            Interval::ZERO
        } else if bounds.lo() < v.lo() && v.hi() < bounds.hi() {
            Interval::ONE
        } else {
            ZERO_TO_ONE
        };
        self.chain(value, slope)
    }

    /// `self + s` for a constant interval `s`.
    #[must_use]
    pub fn shift(self, s: Interval) -> Self {
        Self { value: self.value + s, grad: self.grad }
    }

    /// `s · self` for a constant interval `s`.
    #[must_use]
    pub fn times(self, s: Interval) -> Self {
        self.chain(self.value * s, s)
    }
}

impl<const N: usize> Add for Dual<N> {
    type Output = Self;
    fn add(self, rhs: Self) -> Self {
        let mut grad = self.grad;
        for (g, r) in grad.iter_mut().zip(rhs.grad) {
            *g += r;
        }
        Self { value: self.value + rhs.value, grad }
    }
}

impl<const N: usize> Sub for Dual<N> {
    type Output = Self;
    fn sub(self, rhs: Self) -> Self {
        self + (-rhs)
    }
}

impl<const N: usize> Neg for Dual<N> {
    type Output = Self;
    fn neg(self) -> Self {
        let mut grad = self.grad;
        for g in &mut grad {
            *g = -*g;
        }
        Self { value: -self.value, grad }
    }
}

impl<const N: usize> Mul for Dual<N> {
    type Output = Self;
    fn mul(self, rhs: Self) -> Self {
        let mut grad = self.grad;
        for (g, r) in grad.iter_mut().zip(rhs.grad) {
            *g = *g * rhs.value + self.value * r;
        }
        Self { value: self.value * rhs.value, grad }
    }
}

impl<const N: usize> Div for Dual<N> {
    type Output = Result<Self, IntervalError>;

    /// `self / rhs`.
    ///
    /// # Errors
    /// [`IntervalError::DivisionByZero`] if `rhs` may be 0.
    fn div(self, rhs: Self) -> Result<Self, IntervalError> {
        // (u/v)′ = (u′ − (u/v)·v′)/v.
        let q = (self.value / rhs.value)?;
        let mut grad = self.grad;
        for (g, r) in grad.iter_mut().zip(rhs.grad) {
            *g = ((*g - q * r) / rhs.value)?;
        }
        Ok(Self { value: q, grad })
    }
}

impl<const N: usize> Add<f64> for Dual<N> {
    type Output = Self;
    fn add(self, rhs: f64) -> Self {
        Self { value: self.value + rhs, grad: self.grad }
    }
}

impl<const N: usize> Mul<f64> for Dual<N> {
    type Output = Self;
    fn mul(self, rhs: f64) -> Self {
        let mut grad = self.grad;
        for g in &mut grad {
            *g = g.scale(rhs);
        }
        Self { value: self.value.scale(rhs), grad }
    }
}

/// The centred form `f(c) + Σ gradᵢ · (Xᵢ − cᵢ)`: with `at_centre ⊇ f(c)` and `grad` the
/// gradient enclosure of `f` over the box `x` (which must contain the centre `c`), it encloses
/// `f` over the box (see [`Dual`]).
///
/// # Errors
/// [`IntervalError::CentreOutside`] if a centre is NaN or outside its interval.
pub fn centred<const N: usize>(
    at_centre: Interval,
    grad: &[Interval; N],
    x: &[Interval; N],
    c: &[f64; N],
) -> Result<Interval, IntervalError> {
    let mut sum = at_centre;
    for (index, ((g, xi), &ci)) in grad.iter().zip(x).zip(c).enumerate() {
        if !xi.contains(ci) {
            return Err(IntervalError::CentreOutside { index, centre: ci, interval: *xi });
        }
        sum += (*g * (*xi - ci).flush_tiny()).flush_tiny();
    }
    Ok(sum)
}

#[cfg(test)]
mod tests {
    use proptest::prelude::*;

    use super::*;

    fn iv(a: f64, b: f64) -> Interval {
        Interval::new(a.min(b), a.max(b)).expect("valid")
    }

    fn pt(x: f64) -> Interval {
        Interval::point(x).expect("finite")
    }

    /// The unary operations under test, on duals; `None` where the operation refuses.
    fn unary(op: usize, x: Dual<1>) -> Option<Dual<1>> {
        let k = Dual::constant(iv(0.3, 0.7));
        match op {
            0 => Some(x.sqr()),
            1 => x.sqrt().ok(),
            2 => x.recip().ok(),
            3 => Some(x.sin_cos().0),
            4 => Some(x.sin_cos().1),
            5 => x.tan().ok(),
            6 => Some(x.atan()),
            7 => Some(x.clamp(iv(-0.5, 0.8))),
            8 => Some(x * x * 3.0 + 1.0 - x),
            9 => (x / (x.sqr() + 1.0)).ok(),
            10 => Some((x * k).sin_cos().0 + x.times(iv(-1.0, 2.0))),
            _ => Some(-x.shift(iv(1.0, 2.0)) - k),
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(4000))]

        /// The mean-value inclusion for every operation: f(x) ∈ f(c) + f′(X)·(x − c) for x, c
        /// in X, checked as an overlap with the point enclosures of f(x) (the real value lies in
        /// both).
        #[test]
        fn the_gradient_encloses_every_difference_quotient(
            op in 0usize..12, a in -3.0..3.0f64, w in 0.0..2.0f64, u in 0.0..1.0f64,
            v in 0.0..1.0f64,
        ) {
            let x = iv(a, a + w);
            let (p, c) = (x.lo() + u * x.width(), x.lo() + v * x.width());
            prop_assume!(x.contains(p) && x.contains(c));
            let Some(over) = unary(op, Dual::variable(x, 0)) else { return Ok(()) };
            let (Some(fp), Some(fc)) =
                (unary(op, Dual::constant(pt(p))), unary(op, Dual::constant(pt(c))))
            else {
                return Ok(());
            };
            prop_assert!(over.value.contains_interval(fp.value), "value {op} {x} {p}");
            let bound = fc.value + over.grad[0] * (pt(p) - c);
            prop_assert!(bound.overlaps(fp.value), "op {op} X {x} p {p} c {c}: {bound} vs {}", fp.value);
        }

        /// A two-variable feedback formula (the shape of a steering law fed into a kinematic
        /// step): the centred form over the box encloses point evaluations.
        #[test]
        fn the_centred_form_encloses_a_feedback_law(
            a in -0.5..0.5f64, b in -2.0..2.0f64, wa in 0.0..0.3f64, wb in 0.0..1.0f64,
            k in 1.0..10.0f64, u in 0.0..1.0f64, v in 0.0..1.0f64,
        ) {
            let (xa, xb) = (iv(a, a + wa), iv(b, b + wb));
            let gain = iv(k, k * 1.2);
            let f = |psi: Dual<2>, r: Dual<2>| {
                let d = (psi.times(-gain) - r * 0.3).clamp(iv(-1.0, 1.0));
                let beta = (d.tan().expect("|d| ≤ 1") * 0.5).atan();
                let (s, c) = (psi + beta).sin_cos();
                (r + s * 1.5, c)
            };
            let (ca, cb) = (xa.mid(), xb.mid());
            let over = f(Dual::variable(xa, 0), Dual::variable(xb, 1));
            let at = f(Dual::constant(pt(ca)), Dual::constant(pt(cb)));
            let (pa, pb) = (xa.lo() + u * xa.width(), xb.lo() + v * xb.width());
            prop_assume!(xa.contains(pa) && xb.contains(pb));
            let point = f(Dual::constant(pt(pa)), Dual::constant(pt(pb)));
            for (o, (at, point)) in [(over.0, (at.0, point.0)), (over.1, (at.1, point.1))] {
                let bound = centred(at.value, &o.grad, &[xa, xb], &[ca, cb]).expect("inside");
                prop_assert!(bound.overlaps(point.value), "{bound} vs {}", point.value);
                prop_assert!(o.value.overlaps(point.value));
            }
        }
    }

    #[test]
    fn the_centred_form_beats_the_plain_one_on_a_cancelling_formula() {
        // g(ψ) = ψ − 0.3·ψ (a heading step with feedback): plain width 1.3·w, centred 0.7·w.
        let x = iv(0.1, 0.3);
        let g = |p: Dual<1>| p - p * 0.3;
        let plain = g(Dual::variable(x, 0)).value;
        let at = g(Dual::constant(pt(0.2))).value;
        let tight = centred(at, &g(Dual::variable(x, 0)).grad, &[x], &[0.2]).expect("inside");
        assert!((plain.width() - 0.26).abs() < 1e-12, "{plain}");
        assert!((tight.width() - 0.14).abs() < 1e-12, "{tight}");
    }

    #[test]
    fn a_centre_outside_the_box_is_an_error() {
        let x = iv(0.0, 1.0);
        let e = centred(pt(0.0), &[Interval::ONE], &[x], &[2.0]).expect_err("outside");
        assert_eq!(e, IntervalError::CentreOutside { index: 0, centre: 2.0, interval: x });
        assert!(e.to_string().contains("centre 2") && e.to_string().contains("[0, 1]"), "{e}");
        assert!(matches!(
            centred(pt(0.0), &[Interval::ONE], &[x], &[f64::NAN]),
            Err(IntervalError::CentreOutside { index: 0, .. })
        ));
        assert_eq!(Dual::<1>::variable(x, 3).grad, [Interval::ZERO]);
    }
}
