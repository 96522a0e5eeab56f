//! The roundabout as an `irc` interval system: Table 1's IRC rows run the `irc` crate's
//! robust control (Algorithm 2 with the optimistic search) on it.

use irc::{FiniteActions, IntervalSystem, StepBound};
use traffic::{IntervalRoundabout, IntervalScene, MetaAction};

/// [`IntervalRoundabout`] seen by `irc`: the hull is an [`IntervalScene`] (the exact ego, the
/// other vehicles' interval states and the sets of their discrete decisions), an action is one
/// decision's meta-action, and a step's bound is the decision's reward lower bound over the
/// interval state. Soundness (the contract of [`IntervalSystem`]) holds for the sound predictor
/// ([`IntervalRoundabout::sound`]); the authors' observer is not an enclosure.
#[derive(Clone, Debug)]
pub struct RoundaboutSystem {
    mdp: IntervalRoundabout,
}

impl RoundaboutSystem {
    /// Wraps the interval roundabout.
    #[must_use]
    pub fn new(mdp: IntervalRoundabout) -> Self {
        Self { mdp }
    }

    /// The interval roundabout.
    #[must_use]
    pub fn roundabout(&self) -> &IntervalRoundabout {
        &self.mdp
    }
}

impl IntervalSystem for RoundaboutSystem {
    type Hull = IntervalScene;
    type Action = MetaAction;

    fn predict(&self, hull: &mut IntervalScene, action: MetaAction) -> StepBound {
        let step = self.mdp.predict(hull, action);
        StepBound { reward_lower: step.reward_lower, maybe_terminal: step.maybe_terminal }
    }
}

impl FiniteActions for RoundaboutSystem {
    fn actions(&self, hull: &IntervalScene, out: &mut Vec<MetaAction>) {
        self.mdp.actions(hull, out);
    }
}
