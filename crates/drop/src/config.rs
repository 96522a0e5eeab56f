//! Planner settings: discount, budget, leaf-selection rule and terminal-leaf policy.

use crate::PlanError;

/// How much search one decision may use.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Budget {
    /// A number of node expansions, the root's included (the paper's `n`).
    ///
    /// One expansion steps every model once per available action: K × M transitions.
    Expansions(usize),
    /// The authors' budget (rl-agents' `budget`), converted to `budget / n_actions` expansions
    /// with integer division, whatever the number of actions actually available: with 5
    /// actions, budget 50 is 10 expansions, 75 is 15 and 100 is 20.
    Authors {
        /// The authors' budget.
        budget: usize,
        /// The size of the action space it is divided by (5 in the roundabout experiment).
        n_actions: usize,
    },
}

impl Budget {
    /// The number of expansions this budget allows.
    ///
    /// # Errors
    /// [`PlanError::ZeroBudget`] for `Expansions(0)`, [`PlanError::ZeroActionCount`] for an
    /// authors' budget with `n_actions = 0`, and [`PlanError::BudgetBelowActionCount`] when the
    /// integer division gives 0.
    ///
    /// ```
    /// use drop::Budget;
    /// assert_eq!(Budget::Authors { budget: 50, n_actions: 5 }.expansions()?, 10);
    /// assert_eq!(Budget::Authors { budget: 54, n_actions: 5 }.expansions()?, 10);
    /// assert_eq!(Budget::Expansions(7).expansions()?, 7);
    /// assert!(Budget::Authors { budget: 4, n_actions: 5 }.expansions().is_err());
    /// # Ok::<(), drop::PlanError>(())
    /// ```
    pub fn expansions(self) -> Result<usize, PlanError> {
        match self {
            Self::Expansions(0) => Err(PlanError::ZeroBudget { expansions: 0 }),
            Self::Expansions(n) => Ok(n),
            Self::Authors { budget, n_actions: 0 } => Err(PlanError::ZeroActionCount { budget }),
            Self::Authors { budget, n_actions } => match budget / n_actions {
                0 => Err(PlanError::BudgetBelowActionCount { budget, n_actions }),
                n => Ok(n),
            },
        }
    }
}

/// How the leaf to expand is found among those with the largest robust b-value.
///
/// Both rules break ties the same way, towards the **oldest leaf** (the one created first, i.e.
/// the lowest node index), and therefore always expand the same leaves in the same order. They
/// differ only in cost.
///
/// Why "oldest" and "lowest index" are the same rule: the authors keep a list of leaves that
/// starts as `[root]`; an expansion removes the expanded leaf (the others keep their order) and
/// appends its children in action order. Children are also given the next free indices in the
/// arena, so every appended leaf has a larger index than every leaf already in the list: the list
/// is always sorted by index, and its first maximiser is the maximiser with the lowest index.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum LeafSelection {
    /// A binary heap keyed by (b, lowest index first): O(log L) per expansion. The default.
    #[default]
    Heap,
    /// The authors' literal rule: a list of leaves in creation order scanned for the first
    /// maximiser of b (Python's `max`), O(L) per expansion. Kept as an executable reference.
    Scan,
}

/// What to do with a leaf that is terminal in every model.
///
/// In both cases a model is **absorbing** once terminal: the planner stops stepping it, and the
/// rest of that path earns 0 under that model (its b-value carries no optimism bonus, exactly as
/// in rl-agents, where `b = u` for a terminal leaf). This keeps u ≤ v ≤ b and the monotonicity
/// of the paper's lemma true whatever rewards the MDP would report after a terminal state.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum TerminalLeaves {
    /// The authors' behaviour (rl-agents at paper time and at HEAD): a terminal leaf stays a
    /// candidate and is expanded when its b = u is the largest, its children being terminal too
    /// and worth the same. It spends expansions on a part of the tree whose value is already
    /// known, but it is what the published numbers were produced with. The default.
    #[default]
    Expand,
    /// A leaf that is terminal in every model is never expanded (its value is exact). If every
    /// leaf is closed, the planner stops before the budget is spent; [`crate::Decision`] reports
    /// the expansions actually made. The regret bound still holds (see the crate docs).
    Skip,
}

/// The planner's settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlannerConfig {
    /// Discount factor γ, in (0, 1).
    pub gamma: f64,
    /// Search budget per decision.
    pub budget: Budget,
    /// How the leaf to expand is found (both rules give the same tree).
    pub leaf_selection: LeafSelection,
    /// What to do with leaves that are terminal in every model.
    pub terminal_leaves: TerminalLeaves,
}

impl PlannerConfig {
    /// Settings with the given discount and budget, a heap for leaf selection and the authors'
    /// terminal-leaf behaviour.
    #[must_use]
    pub fn new(gamma: f64, budget: Budget) -> Self {
        Self {
            gamma,
            budget,
            leaf_selection: LeafSelection::default(),
            terminal_leaves: TerminalLeaves::default(),
        }
    }

    /// The same settings with another leaf-selection rule.
    #[must_use]
    pub fn with_leaf_selection(mut self, leaf_selection: LeafSelection) -> Self {
        self.leaf_selection = leaf_selection;
        self
    }

    /// The same settings with another terminal-leaf policy.
    #[must_use]
    pub fn with_terminal_leaves(mut self, terminal_leaves: TerminalLeaves) -> Self {
        self.terminal_leaves = terminal_leaves;
        self
    }

    /// Checks γ and the budget; returns the number of expansions.
    ///
    /// # Errors
    /// [`PlanError::InvalidDiscount`] if γ is not in (0, 1) or is NaN, and the budget errors of
    /// [`Budget::expansions`].
    pub fn validate(&self) -> Result<usize, PlanError> {
        if !(self.gamma > 0.0 && self.gamma < 1.0) {
            return Err(PlanError::InvalidDiscount { gamma: self.gamma });
        }
        self.budget.expansions()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn authors_budget_is_integer_divided_by_the_action_count() {
        let authors = |budget, n_actions| Budget::Authors { budget, n_actions }.expansions();
        assert_eq!(authors(50, 5), Ok(10));
        assert_eq!(authors(75, 5), Ok(15));
        assert_eq!(authors(100, 5), Ok(20));
        assert_eq!(authors(1000, 5), Ok(200));
        assert_eq!(authors(9, 5), Ok(1));
        assert_eq!(
            authors(4, 5),
            Err(PlanError::BudgetBelowActionCount { budget: 4, n_actions: 5 })
        );
        assert_eq!(authors(50, 0), Err(PlanError::ZeroActionCount { budget: 50 }));
        assert_eq!(
            Budget::Expansions(0).expansions(),
            Err(PlanError::ZeroBudget { expansions: 0 })
        );
    }

    #[test]
    fn discount_must_be_strictly_between_zero_and_one() {
        let check = |gamma| PlannerConfig::new(gamma, Budget::Expansions(1)).validate();
        assert_eq!(check(0.5), Ok(1));
        for gamma in [0.0, 1.0, -0.1, 1.5, f64::INFINITY] {
            assert_eq!(check(gamma), Err(PlanError::InvalidDiscount { gamma }));
        }
        assert!(
            matches!(check(f64::NAN), Err(PlanError::InvalidDiscount { gamma }) if gamma.is_nan())
        );
    }

    #[test]
    fn messages_name_the_offending_values() {
        let msg = PlanError::InvalidDiscount { gamma: 1.25 }.to_string();
        assert!(msg.contains("1.25") && msg.contains("(0, 1)"), "{msg}");
        let msg = PlanError::BudgetBelowActionCount { budget: 3, n_actions: 5 }.to_string();
        assert!(msg.contains("3 / 5"), "{msg}");
    }
}
