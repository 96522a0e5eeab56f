//! Generic traits for deterministic Markov decision processes with a finite action set.
//!
//! A planner such as `drop` needs very little from the system it plans on:
//!
//! * a **state** it can clone (one clone per tree node, so it must be cheap: share what does not
//!   change between states, such as a road network, behind an `Arc`);
//! * the **actions** available in a state, written into a caller-owned buffer so that no
//!   allocation happens per expansion;
//! * a deterministic **transition**, applied in place to a cloned state, that reports the reward
//!   of the transition (in \[0, 1\]) and whether the new state is terminal.
//!
//! That is the [`DeterministicMdp`] trait. Rewards must lie in \[0, 1\]: the optimistic planners'
//! bounds (`γ^d / (1 − γ)`) assume it, so a reward outside that range is reported as a
//! [`MdpError::RewardOutOfRange`] by [`checked_step`] instead of being clamped silently.
//!
//! This crate knows nothing about vehicles, intervals or planners.
//!
//! # Example
//!
//! A three-state chain: moving `Right` from the last state pays 1, everything else pays 0.
//!
//! ```
//! use mdp::{DeterministicMdp, Outcome, checked_step};
//!
//! #[derive(Clone, Copy, Debug, PartialEq, Eq)]
//! enum Move { Left, Right }
//!
//! struct Chain { len: u32 }
//!
//! impl DeterministicMdp for Chain {
//!     type State = u32;
//!     type Action = Move;
//!
//!     fn actions(&self, _state: &u32, out: &mut Vec<Move>) {
//!         out.extend([Move::Left, Move::Right]);
//!     }
//!
//!     fn step(&self, state: &mut u32, action: Move) -> Outcome {
//!         let at_end = *state + 1 == self.len;
//!         *state = match action {
//!             Move::Left => state.saturating_sub(1),
//!             Move::Right => (*state + 1).min(self.len - 1),
//!         };
//!         Outcome { reward: if at_end && action == Move::Right { 1.0 } else { 0.0 }, terminal: false }
//!     }
//! }
//!
//! let chain = Chain { len: 3 };
//! let mut s = 0;
//! let mut buf = Vec::new();
//! chain.actions(&s, &mut buf);
//! assert_eq!(buf, [Move::Left, Move::Right]);
//! let (r1, r2, r3) = (
//!     checked_step(&chain, &mut s, Move::Right)?.reward,
//!     checked_step(&chain, &mut s, Move::Right)?.reward,
//!     checked_step(&chain, &mut s, Move::Right)?.reward,
//! );
//! assert_eq!((s, r1, r2, r3), (2, 0.0, 0.0, 1.0));
//! # Ok::<(), mdp::MdpError>(())
//! ```

use std::fmt::Debug;

/// What one transition produced.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Outcome {
    /// Reward of the transition. Planners require it to lie in \[0, 1\].
    pub reward: f64,
    /// Whether the state reached is terminal (for example a crash).
    pub terminal: bool,
}

/// A deterministic system with a finite action set.
///
/// Implementations must be deterministic: the same state and action always give the same next
/// state and outcome. Randomness, if any, lives inside the state (a seeded generator that is
/// cloned along with it), so that clones replay identically.
pub trait DeterministicMdp {
    /// The state. Cloned once per tree node by planners, so keep it compact.
    type State: Clone;
    /// An action. Small and copyable (typically a fieldless enum or an index).
    type Action: Copy + Eq + Debug;

    /// Appends the actions available in `state` to `out`, in a fixed, documented order.
    ///
    /// The caller clears `out` beforehand; implementations only push.
    fn actions(&self, state: &Self::State, out: &mut Vec<Self::Action>);

    /// Applies `action` to `state` in place and reports the reward and terminal flag.
    fn step(&self, state: &mut Self::State, action: Self::Action) -> Outcome;
}

/// What a caller of an MDP can get wrong.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum MdpError {
    /// A transition returned a reward outside \[0, 1\] (or NaN).
    #[error("reward {reward} is outside [0, 1]: planners need rewards normalised to [0, 1]")]
    RewardOutOfRange {
        /// The offending reward.
        reward: f64,
    },
}

/// Checks that a reward lies in \[0, 1\] (NaN does not).
///
/// # Errors
/// [`MdpError::RewardOutOfRange`] naming the reward.
pub fn check_reward(reward: f64) -> Result<f64, MdpError> {
    if (0.0..=1.0).contains(&reward) {
        Ok(reward)
    } else {
        Err(MdpError::RewardOutOfRange { reward })
    }
}

/// [`DeterministicMdp::step`], with the reward checked to lie in \[0, 1\].
///
/// # Errors
/// [`MdpError::RewardOutOfRange`] if the transition's reward is outside \[0, 1\]. The state has
/// been stepped all the same.
pub fn checked_step<M: DeterministicMdp + ?Sized>(
    mdp: &M,
    state: &mut M::State,
    action: M::Action,
) -> Result<Outcome, MdpError> {
    let outcome = mdp.step(state, action);
    check_reward(outcome.reward)?;
    Ok(outcome)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn check_reward_accepts_the_unit_interval_and_rejects_the_rest() {
        assert_eq!(check_reward(0.0), Ok(0.0));
        assert_eq!(check_reward(1.0), Ok(1.0));
        assert_eq!(check_reward(0.25), Ok(0.25));
        assert_eq!(check_reward(1.5), Err(MdpError::RewardOutOfRange { reward: 1.5 }));
        assert_eq!(check_reward(-0.1), Err(MdpError::RewardOutOfRange { reward: -0.1 }));
        assert!(matches!(check_reward(f64::NAN), Err(MdpError::RewardOutOfRange { .. })));
    }

    #[test]
    fn error_message_names_the_value() {
        let msg = MdpError::RewardOutOfRange { reward: 2.5 }.to_string();
        assert!(msg.contains("2.5") && msg.contains("[0, 1]"), "{msg}");
    }
}
