//! Planner settings: discount, budget, leaf-selection rule and terminal rule.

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

/// How terminal states are treated: stepped again like any other (the authors' rule) or
/// absorbing, and in the absorbing case whether a leaf terminal in every model is still expanded.
///
/// In every mode a leaf's bound under a model whose last transition was terminal carries no
/// optimism bonus (`b = u` for that model, as in rl-agents), and the action set of a node is
/// the one its non-terminal models agree on (model 0's when every model is terminal there).
///
/// **Which properties hold.** Write `v` for the robust value of the best continuation when
/// terminal states are absorbing (the rest of the path earns 0), and `v⁺` for the same when the
/// MDP is stepped past terminal states and every reward counts.
/// * [`Absorb`](Self::Absorb) and [`Skip`](Self::Skip): `u ≤ v ≤ b` at every node, u only grows
///   and b only shrinks as the tree grows, and the regret bound of the crate docs holds.
/// * [`Step`](Self::Step): `u ≤ v⁺` and `v ≤ b` at every node, and u only grows. But b is no
///   upper bound of `v⁺` and can grow (a terminal leaf with b = u gets children that earn more),
///   so the ordering `u ≤ v ≤ b` and the regret bound are lost: the values of a path that went
///   through a crash keep adding the rewards the MDP reports after it.
///
/// Table 1 uses [`Step`](Self::Step), the default: the harness's agents are built with
/// [`PlannerConfig::new`], and `Step` is what the authors' code (rl-agents, at paper time and at
/// HEAD) does, so it is the rule under which the published numbers were produced.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum TerminalLeaves {
    /// The authors' rule (rl-agents): a terminal state is expanded like any other. A terminal leaf
    /// stays a candidate and is expanded when its b = u is the largest; its children are stepped
    /// by the MDP from the terminal state, whatever that returns, and earn their rewards (in
    /// highway-env a crash persists, so each child earns the collision reward again: 0.2 per step
    /// under the normalised roundabout reward, about 1.588 over 15 levels with γ = 0.9). In a node
    /// that is terminal in some models only, those models are stepped too. The default.
    #[default]
    Step,
    /// A model is absorbing once terminal: it is not stepped again and the rest of the path earns
    /// 0 under it. A leaf terminal in every model is still expanded when its b = u is the
    /// largest, and its children repeat its value; this spends expansions on a part of the tree
    /// whose value is already known.
    Absorb,
    /// Absorbing as [`Absorb`](Self::Absorb), and a leaf that is terminal in every model is never
    /// expanded (its value is exact). If every leaf is closed, the planner stops before the
    /// budget is spent; [`crate::Decision`] reports the expansions actually made.
    Skip,
}

impl TerminalLeaves {
    /// Whether a model stops being stepped once terminal ([`Absorb`](Self::Absorb) and
    /// [`Skip`](Self::Skip)).
    #[must_use]
    pub fn is_absorbing(self) -> bool {
        !matches!(self, Self::Step)
    }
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
    /// How terminal states are treated (stepped again or absorbing).
    pub terminal_leaves: TerminalLeaves,
}

impl PlannerConfig {
    /// Settings with the given discount and budget, a heap for leaf selection and the authors'
    /// terminal rule, [`TerminalLeaves::Step`].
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

    /// The same settings with another terminal rule.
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
