//! The surrogate objective v̂(π) = Σ_t γ^t min over the predicted hull of the reward.

use interval::{product_down, sum_down};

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
        value = sum_down(value, product_down(discount, bound.reward_lower));
        discount = product_down(discount, config.gamma);
        if bound.maybe_terminal {
            break;
        }
    }
    Ok(value)
}

#[cfg(test)]
mod tests {
    use super::*;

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
