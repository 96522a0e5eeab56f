//! Integration tests of `mdp`: the reward contract, and `checked_step` on a small MDP.

#![allow(clippy::float_cmp)]

use mdp::{DeterministicMdp, MdpError, Outcome, check_reward, checked_step};
use proptest::prelude::*;

/// Pays `scale × state` and counts up: rewards leave [0, 1] once the state is large enough.
struct Counter {
    scale: f64,
}

impl DeterministicMdp for Counter {
    type State = u32;
    type Action = ();

    fn actions(&self, _: &u32, out: &mut Vec<()>) {
        out.push(());
    }

    fn step(&self, state: &mut u32, (): ()) -> Outcome {
        *state += 1;
        Outcome { reward: self.scale * f64::from(*state), terminal: false }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    /// `check_reward` accepts exactly the rewards in [0, 1], and returns them unchanged.
    #[test]
    fn check_reward_accepts_exactly_the_unit_interval(r in prop_oneof![
        -2.0..3.0_f64,
        Just(0.0), Just(1.0), Just(-0.0),
        Just(1.0_f64.next_up()), Just(0.0_f64.next_down()),
        Just(f64::NAN), Just(f64::INFINITY), Just(f64::NEG_INFINITY),
    ]) {
        match check_reward(r) {
            Ok(v) => prop_assert!((0.0..=1.0).contains(&r) && v.to_bits() == r.to_bits()),
            Err(MdpError::RewardOutOfRange { reward }) => {
                prop_assert!(!(0.0..=1.0).contains(&r));
                prop_assert_eq!(reward.to_bits(), r.to_bits());
            }
            Err(other) => prop_assert!(false, "unexpected error {other:?}"),
        }
    }

    /// `checked_step` steps the state whatever the reward, and reports an out-of-range one.
    #[test]
    fn checked_step_steps_and_reports(scale in 0.0..1.0_f64, steps in 1_u32..20) {
        let mdp = Counter { scale };
        let mut state = 0;
        for k in 1..=steps {
            let result = checked_step(&mdp, &mut state, ());
            prop_assert_eq!(state, k);
            let reward = scale * f64::from(k);
            if reward <= 1.0 {
                prop_assert_eq!(result, Ok(Outcome { reward, terminal: false }));
            } else {
                prop_assert_eq!(result, Err(MdpError::RewardOutOfRange { reward }));
            }
        }
    }
}
