//! Algorithm 2 robust over several initial hulls (the parts of a partition of Θ): the minimum
//! over the parts stays a lower bound of the return under every θ in Θ, and is never looser
//! than the whole box's surrogate.

use interval::Interval;
use irc::{
    ActionSequence, IrcError, OptimisticSearch, SurrogateConfig, evaluate, robust_control,
    robust_value,
};
use proptest::prelude::*;

use crate::support::{GainInHull, partition, pushes, systems, theta_in};

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    /// For a sequence: whole-box surrogate ≤ minimum over the parts ≤ R_θ for every θ ∈ Θ, and
    /// ≤ the exact robust return.
    #[test]
    fn the_minimum_over_parts_is_a_tighter_lower_bound(
        toy in systems(),
        parts in 1_usize..6,
        seq in pushes(10),
        x0 in -6.0..6.0_f64,
        gamma in 0.05..0.99_f64,
        pick in any::<u8>(),
        frac in 0.0..=1.0_f64,
    ) {
        let start = Interval::point(x0).expect("finite");
        let gain = toy.gain();
        let system = GainInHull { toy };
        let hulls: Vec<_> = partition(gain, parts).into_iter().map(|g| (g, start)).collect();
        let config = SurrogateConfig::new(gamma, seq.len()).expect("valid");
        let policy = ActionSequence::new(seq.clone()).expect("non-empty");
        let mut scratch = Vec::new();
        let over_parts = robust_value(&system, &hulls, &policy, config, &mut scratch)
            .expect("in range");
        let whole = evaluate(&system, &(gain, start), &policy, config).expect("in range").value;
        prop_assert!(whole <= over_parts, "whole {whole} > parts {over_parts}");
        let theta = theta_in(gain, pick, frac);
        let ret = system.toy.return_under(theta, x0, &seq, gamma);
        prop_assert!(over_parts <= ret, "parts {over_parts} > R(θ = {theta}) = {ret}");
        let robust = system.toy.exact_robust_return(x0, &seq, gamma);
        prop_assert!(over_parts <= robust, "parts {over_parts} > v^r = {robust}");
    }

    /// Optimistic planning over the parts: the plan's surrogate is the minimum over the parts,
    /// below the plan's exact robust return.
    #[test]
    fn optimistic_planning_over_parts_is_robust(
        toy in systems(),
        parts in 1_usize..5,
        x0 in -6.0..6.0_f64,
        gamma in 0.5..0.95_f64,
    ) {
        let start = Interval::point(x0).expect("finite");
        let gain = toy.gain();
        let system = GainInHull { toy };
        let hulls: Vec<_> = partition(gain, parts).into_iter().map(|g| (g, start)).collect();
        let mut search = OptimisticSearch::new(gamma, 40).expect("valid");
        let found = robust_control(&system, &hulls, &mut search).expect("plans");
        let plan = found.policy.actions();
        let config = SurrogateConfig::new(gamma, plan.len()).expect("valid");
        let mut scratch = Vec::new();
        let again = robust_value(&system, &hulls, &found.policy, config, &mut scratch)
            .expect("in range");
        prop_assert_eq!(found.surrogate, again);
        let robust = system.toy.exact_robust_return(x0, plan, gamma);
        prop_assert!(found.surrogate <= robust, "{} > v^r = {robust}", found.surrogate);
    }
}

#[test]
fn no_initial_hull_is_an_error() {
    let toy = crate::support::GainInHull {
        toy: irc::toy::UncertainGain::new(0.8, 1.2, 3.0, 2.0).expect("valid"),
    };
    let mut search = OptimisticSearch::new(0.9, 10).expect("valid");
    let e = robust_control(&toy, &[], &mut search).expect_err("no hull");
    assert_eq!(e, IrcError::NoInitialHulls);
    assert!(e.to_string().contains("at least one hull"), "{e}");
}
