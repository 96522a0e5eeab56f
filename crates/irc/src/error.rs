//! What a caller of `irc` can get wrong.

/// Errors of the `irc` crate. Each names the offending value and what was expected.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum IrcError {
    /// The discount factor is not in (0, 1).
    #[error("discount factor γ = {gamma} is outside (0, 1)")]
    InvalidDiscount {
        /// The offending discount.
        gamma: f64,
    },
    /// The prediction horizon is zero.
    #[error("horizon is 0: the surrogate objective needs at least one step")]
    ZeroHorizon,
    /// A predictor returned a reward lower bound outside \[0, 1\].
    #[error("step {step}: reward lower bound {reward} is outside [0, 1]")]
    RewardBoundOutOfRange {
        /// The step (0-based) at which it happened.
        step: usize,
        /// The offending bound.
        reward: f64,
    },
    /// A policy-search setting is invalid.
    #[error("invalid setting `{field}` = {value}: expected {expected}")]
    InvalidSetting {
        /// The setting's name.
        field: &'static str,
        /// Its value, as text.
        value: String,
        /// What was expected.
        expected: &'static str,
    },
    /// A parameter vector has the wrong length for the policy family.
    #[error("parameter vector `{what}` has {got} entries, the policy family has {expected}")]
    DimensionMismatch {
        /// Which vector.
        what: &'static str,
        /// The family's dimension.
        expected: usize,
        /// The vector's length.
        got: usize,
    },
    /// An open-loop policy was given no action.
    #[error("an action sequence must hold at least one action")]
    EmptySequence,
    /// Algorithm 2 was given no initial hull.
    #[error("no initial hull: expected at least one hull enclosing the initial states")]
    NoInitialHulls,
    /// The system offered no action at the initial hull.
    #[error("the system offers no action at the initial state")]
    NoActions,
    /// The optimistic planner refused its configuration or its system.
    #[error("optimistic planner: {0}")]
    Planner(#[from] drop::PlanError),
}
