//! The systems IRC plans on: interval predictors that bound the reward from below.

use std::fmt::Debug;

use crate::IrcError;

/// What an interval prediction step guarantees about the rewards of every trajectory it encloses.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepBound {
    /// A lower bound, in \[0, 1\], of this step's reward over every state of the predicted hull
    /// (so of every trajectory the hull encloses).
    pub reward_lower: f64,
    /// Whether some enclosed trajectory may have reached a terminal state. The surrogate
    /// objective then counts every later reward as 0, which keeps it a lower bound because
    /// rewards are non-negative.
    pub maybe_terminal: bool,
}

/// A system whose reachable set under an uncertain parameter θ ∈ Θ can be enclosed, step by step.
///
/// `Hull` is the enclosure (typically a box of states, plus whatever is known exactly). The
/// contract, which Property 1 of the paper rests on, is **soundness**: if every state reachable
/// at time t under some θ ∈ Θ lies in `hull`, then after `predict(hull, a)` every state reachable
/// at time t + 1 by applying `a` lies in the new `hull`, and `reward_lower` is at most the reward
/// any of those transitions collects.
pub trait IntervalSystem {
    /// The enclosure of the reachable set.
    type Hull: Clone;
    /// An action (a control input, discrete or continuous).
    type Action: Copy + Debug;

    /// Advances `hull` by one decision step under `action`, in place.
    fn predict(&self, hull: &mut Self::Hull, action: Self::Action) -> StepBound;
}

/// An [`IntervalSystem`] with a finite action set, which tree-search policy searches need.
pub trait FiniteActions: IntervalSystem {
    /// Appends the actions available at `hull` to `out` (the caller clears it), in a fixed order.
    fn actions(&self, hull: &Self::Hull, out: &mut Vec<Self::Action>);
}

/// A policy that IRC can evaluate: it picks the action from the predicted hull and the time.
///
/// Deciding from the hull (common knowledge, computed deterministically) rather than from the
/// unknown true state is what makes the predicted hulls enclose the true closed-loop
/// trajectories: every θ sees the same actions. Open-loop action sequences are the special case
/// that ignores the hull.
pub trait HullPolicy<S: IntervalSystem + ?Sized> {
    /// The action at step `t` (0-based) given the predicted hull at that step.
    fn act(&self, hull: &S::Hull, t: usize) -> S::Action;
}

/// An open-loop policy: a fixed, non-empty action sequence whose last action repeats past its end.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ActionSequence<A> {
    actions: Vec<A>,
}

impl<A> ActionSequence<A> {
    /// Wraps a non-empty action sequence.
    ///
    /// # Errors
    /// [`IrcError::EmptySequence`] if `actions` is empty.
    pub fn new(actions: Vec<A>) -> Result<Self, IrcError> {
        if actions.is_empty() { Err(IrcError::EmptySequence) } else { Ok(Self { actions }) }
    }

    /// The actions, in order.
    pub fn actions(&self) -> &[A] {
        &self.actions
    }
}

impl<S: IntervalSystem + ?Sized> HullPolicy<S> for ActionSequence<S::Action> {
    fn act(&self, _hull: &S::Hull, t: usize) -> S::Action {
        // Non-empty by construction.
        self.actions[t.min(self.actions.len() - 1)]
    }
}
