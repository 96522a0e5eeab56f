//! The surrogate objective v̂(π) = Σ_t γ^t min over the predicted hull of the reward.

use crate::{HullPolicy, IntervalSystem, IrcError};

/// Discount and horizon of the surrogate objective, validated.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SurrogateConfig {
    gamma: f64,
    horizon: usize,
}

impl SurrogateConfig {
    /// A discount `gamma` in (0, 1) and a horizon of `horizon ≥ 1` decision steps.
    ///
    /// # Errors
    /// [`IrcError::InvalidDiscount`] or [`IrcError::ZeroHorizon`].
    pub fn new(gamma: f64, horizon: usize) -> Result<Self, IrcError> {
        if !(gamma > 0.0 && gamma < 1.0) {
            return Err(IrcError::InvalidDiscount { gamma });
        }
        if horizon == 0 {
            return Err(IrcError::ZeroHorizon);
        }
        Ok(Self { gamma, horizon })
    }

    /// The discount factor.
    pub fn gamma(&self) -> f64 {
        self.gamma
    }

    /// The horizon, in decision steps.
    pub fn horizon(&self) -> usize {
        self.horizon
    }
}

/// The result of evaluating one policy on the predicted hulls.
#[derive(Clone, Debug, PartialEq)]
pub struct Evaluation {
    /// v̂(π): the discounted sum of the per-step reward lower bounds (first step undiscounted),
    /// with every step after a possibly terminal one counted as 0.
    pub value: f64,
    /// The per-step lower bounds, as the predictor returned them, up to the first possibly
    /// terminal step included.
    pub lower_bounds: Vec<f64>,
}

/// Evaluates the surrogate objective of `policy` from `initial` (Algorithm 2's `evaluate`).
///
/// By Property 1 of the paper, if the system's predictor is sound, the value is a lower bound of
/// the return of `policy` under every θ ∈ Θ over the same horizon.
///
/// # Errors
/// [`IrcError::RewardBoundOutOfRange`] if the predictor returns a bound outside \[0, 1\].
pub fn evaluate<S, P>(
    system: &S,
    initial: &S::Hull,
    policy: &P,
    config: SurrogateConfig,
) -> Result<Evaluation, IrcError>
where
    S: IntervalSystem + ?Sized,
    P: HullPolicy<S> + ?Sized,
{
    let mut lower_bounds = Vec::with_capacity(config.horizon.min(crate::PREALLOCATED));
    let value = evaluate_into(system, initial, policy, config, &mut lower_bounds)?;
    Ok(Evaluation { value, lower_bounds })
}

/// [`evaluate`] without allocation: clears `lower_bounds`, fills it and returns v̂(π).
///
/// # Errors
/// As [`evaluate`].
pub fn evaluate_into<S, P>(
    system: &S,
    initial: &S::Hull,
    policy: &P,
    config: SurrogateConfig,
    lower_bounds: &mut Vec<f64>,
) -> Result<f64, IrcError>
where
    S: IntervalSystem + ?Sized,
    P: HullPolicy<S> + ?Sized,
{
    lower_bounds.clear();
    let mut hull = initial.clone();
    // Both the discount and the running sum are rounded downward (to the largest double below
    // the exact result), so `value` never exceeds the exact Σ γ^t r_t: Property 1 holds bit for
    // bit, not up to a tolerance.
    let mut value = 0.0_f64;
    let mut discount = 1.0_f64;
    for t in 0..config.horizon {
        let action = policy.act(&hull, t);
        let bound = system.predict(&mut hull, action);
        if !(0.0..=1.0).contains(&bound.reward_lower) {
            return Err(IrcError::RewardBoundOutOfRange { step: t, reward: bound.reward_lower });
        }
        lower_bounds.push(bound.reward_lower);
        value = add_down(value, mul_down(discount, bound.reward_lower));
        discount = mul_down(discount, config.gamma);
        if bound.maybe_terminal {
            break;
        }
    }
    Ok(value)
}

/// The largest double ≤ `a · b` for non-negative `a`, `b` (exact products, like `1 · r`, stay
/// exact): Dekker's error-free product tells whether the rounded product is above the exact one.
/// Near the underflow range, where that test is not exact, one step down instead.
fn mul_down(a: f64, b: f64) -> f64 {
    let p = a * b;
    if p <= 0.0 {
        return 0.0;
    }
    if p < 1e-280 || !p.is_finite() {
        return p.next_down();
    }
    let split = |x: f64| {
        let c = 134_217_729.0 * x;
        let hi = c - (c - x);
        (hi, x - hi)
    };
    let ((ah, al), (bh, bl)) = (split(a), split(b));
    let err = ((ah * bh - p) + ah * bl + al * bh) + al * bl;
    if err < 0.0 { p.next_down() } else { p }
}

/// The largest double ≤ `a + b` for non-negative `a`, `b` (exact sums stay exact): Knuth's
/// error-free sum tells whether the rounded sum is above the exact one.
fn add_down(a: f64, b: f64) -> f64 {
    let s = a + b;
    let bb = s - a;
    let err = (a - (s - bb)) + (b - bb);
    if err < 0.0 { s.next_down().max(a) } else { s }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rounding_helpers_bound_from_below() {
        assert!(mul_down(0.9, 0.7) <= 0.9 * 0.7);
        assert!(mul_down(0.9, 0.7) > 0.0);
        assert_eq!(mul_down(0.5, 0.0), 0.0);
        assert!(add_down(0.1, 0.2) <= 0.1 + 0.2);
        assert_eq!(add_down(0.3, 0.0), 0.3);
        // Exact results stay exact; inexact ones are the double just below.
        assert_eq!(add_down(0.0, 0.5), 0.5);
        assert_eq!(mul_down(1.0, 0.7), 0.7);
        assert_eq!(mul_down(0.5, 0.5), 0.25);
        assert!(add_down(0.1, 0.2) < 0.1 + 0.2);
        // Near underflow: still below, and positive products stay positive.
        let tiny = mul_down(1e-300, 1e-10);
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
            let d = mul_down(a, b);
            proptest::prop_assert!(cmp(parts(d), product) != Greater, "{a} {b} {d}");
            proptest::prop_assert!(cmp(parts(d.next_up()), product) == Greater, "{a} {b} {d}");
            let e = ea.min(eb);
            let sum = ((ma << (ea - e)) + (mb << (eb - e)), e);
            let d = add_down(a, b);
            proptest::prop_assert!(cmp(parts(d), sum) != Greater, "{a} {b} {d}");
            proptest::prop_assert!(cmp(parts(d.next_up()), sum) == Greater, "{a} {b} {d}");
        }
    }

    #[test]
    fn config_rejects_bad_discounts_and_horizons() {
        for gamma in [0.0, 1.0, -0.5, 1.5, f64::NAN] {
            assert!(matches!(
                SurrogateConfig::new(gamma, 3),
                Err(IrcError::InvalidDiscount { .. })
            ));
        }
        assert_eq!(SurrogateConfig::new(0.9, 0), Err(IrcError::ZeroHorizon));
        let c = SurrogateConfig::new(0.9, 4).expect("valid");
        assert_eq!((c.gamma(), c.horizon()), (0.9, 4));
    }
}
