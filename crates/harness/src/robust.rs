//! The roundabout as an `irc` interval system: Table 1's IRC rows run the `irc` crate's
//! robust control (Algorithm 2 with the optimistic search) on it.

use std::marker::PhantomData;

use irc::{FiniteActions, IntervalSystem, StepBound};
use traffic::{IntervalRoundabout, IntervalScene, IntervalStep, MetaAction, RefinedScene};

/// [`IntervalRoundabout`] seen by `irc`: the hull is an [`IntervalScene`] (the exact ego, the
/// other vehicles' interval states and the sets of their discrete decisions) or, for
/// `RoundaboutSystem<RefinedScene>`, a [`RefinedScene`] (per-vehicle refined pieces); an
/// action is one decision's meta-action, and a step's bound is the decision's reward lower
/// bound over the interval state. Soundness (the contract of [`IntervalSystem`]) holds for the
/// sound predictor ([`IntervalRoundabout::sound`]); the authors' observer is not an enclosure.
#[derive(Debug)]
pub struct RoundaboutSystem<H = IntervalScene> {
    mdp: IntervalRoundabout,
    hull: PhantomData<fn() -> H>,
}

impl<H> Clone for RoundaboutSystem<H> {
    fn clone(&self) -> Self {
        Self { mdp: self.mdp.clone(), hull: PhantomData }
    }
}

impl<H> RoundaboutSystem<H> {
    /// Wraps the interval roundabout.
    #[must_use]
    pub fn new(mdp: IntervalRoundabout) -> Self {
        Self { mdp, hull: PhantomData }
    }

    /// The interval roundabout.
    #[must_use]
    pub fn roundabout(&self) -> &IntervalRoundabout {
        &self.mdp
    }
}

fn bound(step: IntervalStep) -> StepBound {
    StepBound { reward_lower: step.reward_lower, maybe_terminal: step.maybe_terminal }
}

impl IntervalSystem for RoundaboutSystem<IntervalScene> {
    type Hull = IntervalScene;
    type Action = MetaAction;

    fn predict(&self, hull: &mut IntervalScene, action: MetaAction) -> StepBound {
        bound(self.mdp.predict(hull, action))
    }
}

impl FiniteActions for RoundaboutSystem<IntervalScene> {
    fn actions(&self, hull: &IntervalScene, out: &mut Vec<MetaAction>) {
        self.mdp.actions(hull, out);
    }
}

impl IntervalSystem for RoundaboutSystem<RefinedScene> {
    type Hull = RefinedScene;
    type Action = MetaAction;

    fn predict(&self, hull: &mut RefinedScene, action: MetaAction) -> StepBound {
        bound(self.mdp.predict_refined(hull, action))
    }
}

impl FiniteActions for RoundaboutSystem<RefinedScene> {
    fn actions(&self, hull: &RefinedScene, out: &mut Vec<MetaAction>) {
        // (Every piece has the same exact ego.)
        self.mdp.actions(hull.base(), out);
    }
}
