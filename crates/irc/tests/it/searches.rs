//! The two policy searches: optimistic planning over sequences (reusing `drop`) and the
//! cross-entropy method over a parametrised family, checked against brute force.

use drop::{Budget, PlannerConfig, TerminalLeaves};
use interval::Interval;
use irc::toy::{Push, UncertainGain};
use irc::{
    ActionSequence, CemConfig, CrossEntropy, OptimisticSearch, PolicySearch, SurrogateConfig,
    evaluate,
};
use proptest::prelude::*;

use crate::support::{Finite, TowardsTarget, all_sequences, induced_actions, systems};

/// The best surrogate value over every sequence of length `h`, by brute force.
fn brute_force_best(system: &Finite, start: &(Interval, usize), gamma: f64) -> f64 {
    let config = SurrogateConfig::new(gamma, system.horizon).expect("valid");
    all_sequences(system.horizon)
        .into_iter()
        .map(|s| {
            evaluate(system, start, &ActionSequence::new(s).expect("non-empty"), config)
                .expect("ok")
                .value
        })
        .fold(f64::NEG_INFINITY, f64::max)
}

fn full_tree_search(horizon: usize, gamma: f64) -> OptimisticSearch<(Interval, usize), Push> {
    // Expanding every non-terminal node of a ternary tree of depth `horizon` takes
    // (3^h − 1) / 2 expansions.
    let expansions = (3_usize.pow(u32::try_from(horizon).expect("small")) - 1) / 2;
    OptimisticSearch::with_config(
        PlannerConfig::new(gamma, Budget::Expansions(expansions))
            .with_terminal_leaves(TerminalLeaves::Skip),
    )
    .expect("valid")
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]

    /// With a budget that covers the whole finite tree, optimistic planning on the interval MDP
    /// finds the sequence with the best surrogate value, and that value is below the sequence's
    /// exact robust return (Property 1).
    #[test]
    fn optimistic_search_finds_the_best_surrogate(
        inner in systems(),
        x0 in -4.0..4.0_f64,
        gamma in 0.3..0.95_f64,
        horizon in 1_usize..=5,
    ) {
        let system = Finite { inner, horizon };
        let start = (Interval::point(x0).expect("finite"), 0);
        let found = full_tree_search(horizon, gamma).search(&system, &start).expect("plans");
        let best = brute_force_best(&system, &start, gamma);
        prop_assert_eq!(found.surrogate, best);
        prop_assert_eq!(found.policy.actions().len(), horizon);
        let exact = inner.exact_robust_return(x0, found.policy.actions(), gamma);
        prop_assert!(found.surrogate <= exact);
    }
}

#[test]
fn optimistic_search_on_the_doc_example_pushes_forward_then_holds() {
    let system =
        Finite { inner: UncertainGain::new(0.8, 1.2, 3.0, 2.0).expect("valid"), horizon: 5 };
    let start = (Interval::point(0.0).expect("finite"), 0);
    let found = full_tree_search(5, 0.9).search(&system, &start).expect("plans");
    // Three pushes reach [2.4, 3.6] ∋ 3; a fourth would overshoot the uncertain box.
    assert_eq!(&found.policy.actions()[..3], &[Push::Forward; 3]);
    assert_eq!(found.surrogate, brute_force_best(&system, &start, 0.9));
}

/// One search object reused across searches (its planner keeps its buffers) finds what fresh
/// ones find, whatever the previous search was.
#[test]
fn a_reused_optimistic_search_matches_fresh_ones() {
    let system =
        Finite { inner: UncertainGain::new(0.8, 1.2, 3.0, 2.0).expect("valid"), horizon: 5 };
    let mut reused = full_tree_search(5, 0.9);
    for x in [0.0, 2.5, -1.0, 0.0, 4.0] {
        let start = (Interval::point(x).expect("finite"), 0);
        let a = reused.search(&system, &start).expect("plans");
        let b = full_tree_search(5, 0.9).search(&system, &start).expect("plans");
        assert_eq!(a.policy.actions(), b.policy.actions(), "from {x}");
        assert_eq!(a.surrogate, b.surrogate);
        assert_eq!(a.evaluations, b.evaluations);
    }
}

fn cem(seed: u64) -> CrossEntropy<TowardsTarget> {
    CrossEntropy::new(
        TowardsTarget { target: 3.0 },
        2,
        CemConfig {
            population: 32,
            elites: 6,
            iterations: 8,
            initial_mean: vec![0.0, 0.0],
            initial_std: vec![2.0, 2.0],
            min_std: 0.05,
            seed,
        },
        SurrogateConfig::new(0.9, 6).expect("valid"),
    )
    .expect("valid settings")
}

#[test]
fn cross_entropy_is_deterministic_for_a_seed_and_counts_its_evaluations() {
    let system = UncertainGain::new(0.8, 1.2, 3.0, 2.0).expect("valid");
    let start = Interval::point(0.0).expect("finite");
    let a = cem(7).search(&system, &start).expect("searches");
    let b = cem(7).search(&system, &start).expect("searches");
    assert_eq!(a, b);
    assert_eq!(a.evaluations, 32 * 8);
}

#[test]
fn cross_entropy_finds_a_near_optimal_feedback_policy() {
    let inner = UncertainGain::new(0.8, 1.2, 3.0, 2.0).expect("valid");
    let start = Interval::point(0.0).expect("finite");
    let finite = Finite { inner, horizon: 6 };
    let best_open_loop = brute_force_best(&finite, &(start, 0), 0.9);
    for seed in 0..5 {
        let found = cem(seed).search(&inner, &start).expect("searches");
        // A hull-feedback policy induces one action sequence, so it cannot beat the best one...
        assert!(
            found.surrogate <= best_open_loop,
            "seed {seed}: {} > {best_open_loop}",
            found.surrogate
        );
        // ...and the family contains "push while below the target", which is optimal here: CEM
        // finds it, and its value is the same computation as the best sequence's, bit for bit.
        assert_eq!(found.surrogate, best_open_loop, "seed {seed}");
        // Property 1 for the policy found, against the exact robust return of what it does.
        let family = TowardsTarget { target: 3.0 };
        let policy = irc::Parametrised { family: &family, params: &found.policy };
        let seq = induced_actions(&inner, &start, &policy, 6);
        assert!(found.surrogate <= inner.exact_robust_return(0.0, &seq, 0.9));
    }
}
