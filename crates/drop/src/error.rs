//! What a caller of the planner can get wrong, as one error enum.

/// An error from configuring or running the planner.
///
/// Actions are rendered with their `Debug` form so that the error type does not depend on the
/// MDP's action type.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum PlanError {
    /// The planner was given no model: DROP needs M ≥ 1 (M = 1 is OPD).
    #[error("no model given: the planner needs at least one (MDP, initial state) model")]
    NoModels,

    /// The budget allows no expansion at all.
    #[error(
        "budget of {expansions} expansions: at least 1 is needed (the root is always expanded)"
    )]
    ZeroBudget {
        /// The number of expansions the budget amounts to.
        expansions: usize,
    },

    /// An authors' budget converts to zero expansions (`budget / n_actions` rounds down to 0).
    #[error(
        "authors' budget {budget} with {n_actions} actions gives {budget} / {n_actions} = 0 \
         expansions: the budget must be at least the number of actions"
    )]
    BudgetBelowActionCount {
        /// The authors' budget (a number of simulated transitions).
        budget: usize,
        /// The number of actions it is divided by.
        n_actions: usize,
    },

    /// An authors' budget was given with zero actions to divide it by.
    #[error(
        "authors' budget {budget} with n_actions = 0: the number of actions must be at least 1"
    )]
    ZeroActionCount {
        /// The authors' budget.
        budget: usize,
    },

    /// The discount factor is not in the open interval (0, 1) (or is NaN).
    #[error(
        "discount factor γ = {gamma} is outside (0, 1): the bounds γ^d / (1 − γ) need 0 < γ < 1"
    )]
    InvalidDiscount {
        /// The offending discount factor.
        gamma: f64,
    },

    /// Two models offer different action sets in the same node of the tree.
    #[error(
        "model {model} offers actions {found} at depth {depth} but model {reference_model} \
         offers {expected}: every model must offer the same action set in every node"
    )]
    ActionSetMismatch {
        /// The model whose action set differs.
        model: usize,
        /// The model whose action set was taken as the reference.
        reference_model: usize,
        /// Depth of the node (0 = root).
        depth: usize,
        /// The reference action set, `Debug`-formatted.
        expected: String,
        /// The differing action set, `Debug`-formatted.
        found: String,
    },

    /// A non-terminal state offers no action, so the tree cannot be grown below it.
    #[error(
        "model {model} offers no action in a non-terminal state at depth {depth}: a state that \
         is not terminal needs at least one action"
    )]
    NoActions {
        /// The model whose state has no action.
        model: usize,
        /// Depth of the node (0 = root).
        depth: usize,
    },

    /// A transition's reward is outside \[0, 1\] (or NaN).
    #[error(
        "model {model} returned reward {reward} for action {action} into depth {depth}: rewards \
         must lie in [0, 1]"
    )]
    RewardOutOfRange {
        /// The model that produced the reward.
        model: usize,
        /// Depth of the node the transition leads to (1 = a child of the root).
        depth: usize,
        /// The action, `Debug`-formatted.
        action: String,
        /// The offending reward.
        reward: f64,
    },

    /// The tree would exceed the arena's index range (2³² − 1 nodes).
    #[error("the tree would exceed {limit} nodes: lower the budget")]
    TreeTooLarge {
        /// The largest number of nodes the arena can index.
        limit: usize,
    },
}
