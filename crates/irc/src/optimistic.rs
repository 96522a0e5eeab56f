//! Optimistic planning over action sequences on the interval system: what the authors ran.
//!
//! [`IntervalMdp`] views an [`IntervalSystem`] with finite actions as a deterministic MDP whose
//! state is the predicted hull and whose reward is the reward lower bound over it. A
//! possibly-terminal hull is terminal. With absorbing terminal states
//! ([`TerminalLeaves::Absorb`], what [`OptimisticSearch::new`] uses) every path's discounted sum
//! is the surrogate value of that action sequence. With the authors' rule
//! ([`TerminalLeaves::Step`], the planner's default, which the harness's IRC agent uses as rl-agents
//! does) a terminal hull is predicted further and its rewards still count, so path sums can exceed
//! the surrogate; the returned [`SearchOutcome::surrogate`] is re-evaluated in either case.
//! OPD on that MDP (the `drop` planner with one model) is then a policy search over open-loop
//! sequences: its robust u-value at the root is the best surrogate value found. With several
//! initial hulls (the pieces of the uncertainty), each hull is one of DROP's models, and the
//! minimum over models of a path's discounted sum is the robust surrogate of that sequence.

use drop::{Budget, Model, Planner, PlannerConfig, TerminalLeaves};
use mdp::{DeterministicMdp, Outcome};

use crate::{
    ActionSequence, FiniteActions, IrcError, PolicySearch, SearchOutcome, SurrogateConfig,
    robust_value,
};

/// An [`IntervalSystem`](crate::IntervalSystem) with finite actions, seen as a deterministic MDP
/// on hulls.
#[derive(Debug)]
pub struct IntervalMdp<'a, S> {
    system: &'a S,
}

impl<'a, S> IntervalMdp<'a, S> {
    /// Wraps `system`.
    pub fn new(system: &'a S) -> Self {
        Self { system }
    }
}

impl<S> DeterministicMdp for IntervalMdp<'_, S>
where
    S: FiniteActions,
    S::Action: Eq,
{
    type State = S::Hull;
    type Action = S::Action;

    fn actions(&self, hull: &S::Hull, out: &mut Vec<S::Action>) {
        self.system.actions(hull, out);
    }

    fn step(&self, hull: &mut S::Hull, action: S::Action) -> Outcome {
        let bound = self.system.predict(hull, action);
        Outcome { reward: bound.reward_lower, terminal: bound.maybe_terminal }
    }
}

/// Optimistic planning (OPD, Hren & Munos 2008) on the interval MDP, as a [`PolicySearch`].
///
/// The returned policy is the planner's best action sequence (the max-u path), and its
/// surrogate value (the minimum over the initial hulls) is re-evaluated with
/// [`robust_value`](crate::robust_value), so that it carries the downward rounding that makes
/// Property 1 exact. The search owns its planner (hull type `H`, action type `A`),
/// so its tree's buffers are reused from one search to the next.
pub struct OptimisticSearch<H, A> {
    planner: Planner<H, A>,
}

impl<H: Clone, A: Copy + Eq + std::fmt::Debug> OptimisticSearch<H, A> {
    /// Optimistic planning with discount `gamma`, `expansions` node expansions and absorbing
    /// terminal states ([`TerminalLeaves::Absorb`]), so that the planner's path sums are
    /// surrogate values.
    ///
    /// # Errors
    /// [`IrcError::Planner`] if `gamma` is outside (0, 1) or `expansions` is 0.
    pub fn new(gamma: f64, expansions: usize) -> Result<Self, IrcError> {
        Self::with_config(
            PlannerConfig::new(gamma, Budget::Expansions(expansions))
                .with_terminal_leaves(TerminalLeaves::Absorb),
        )
    }

    /// Optimistic planning with a full planner configuration (authors' budget, tie-breaking, …).
    ///
    /// # Errors
    /// [`IrcError::Planner`] if the configuration is invalid.
    pub fn with_config(config: PlannerConfig) -> Result<Self, IrcError> {
        Ok(Self { planner: Planner::new(config)? })
    }

    /// The planner configuration.
    pub fn config(&self) -> &PlannerConfig {
        self.planner.config()
    }
}

impl<H, A> std::fmt::Debug for OptimisticSearch<H, A> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("OptimisticSearch").finish_non_exhaustive()
    }
}

impl<S> PolicySearch<S> for OptimisticSearch<S::Hull, S::Action>
where
    S: FiniteActions,
    S::Action: Eq,
{
    type Policy = ActionSequence<S::Action>;

    fn search_over(
        &mut self,
        system: &S,
        initials: &[S::Hull],
    ) -> Result<SearchOutcome<Self::Policy>, IrcError> {
        if initials.is_empty() {
            return Err(IrcError::NoInitialHulls);
        }
        let mdp = IntervalMdp::new(system);
        let models: Vec<Model<'_, IntervalMdp<'_, S>>> =
            initials.iter().map(|h| Model::new(&mdp, h)).collect();
        let decision = self.planner.plan(&models).map_err(|e| match e {
            // (The planner's models are the system from each initial hull.)
            drop::PlanError::NoActions { depth: 0, .. } => IrcError::NoActions,
            e => IrcError::Planner(e),
        })?;
        let policy = ActionSequence::new(decision.sequence).map_err(|_| IrcError::NoActions)?;
        let gamma = self.planner.config().gamma;
        let config = SurrogateConfig::new(gamma, policy.actions().len())?;
        let mut scratch = Vec::with_capacity(policy.actions().len());
        let surrogate = robust_value(system, initials, &policy, config, &mut scratch)?;
        Ok(SearchOutcome { policy, surrogate, evaluations: decision.expansions })
    }
}
