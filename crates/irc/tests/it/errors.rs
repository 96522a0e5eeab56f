//! Every invalid input returns the documented error.

use interval::Interval;
use irc::toy::{Push, UncertainGain};
use irc::{
    ActionSequence, CemConfig, CrossEntropy, IntervalSystem, IrcError, OptimisticSearch, PolicySet,
    SetSearch, StepBound, SurrogateConfig, evaluate, robust_control,
};

use crate::support::TowardsTarget;

fn cem_config() -> CemConfig {
    CemConfig {
        population: 8,
        elites: 2,
        iterations: 2,
        initial_mean: vec![0.0, 0.0],
        initial_std: vec![1.0, 1.0],
        min_std: 0.0,
        seed: 1,
    }
}

fn cem_error(config: CemConfig) -> IrcError {
    let surrogate = SurrogateConfig::new(0.9, 3).expect("valid");
    CrossEntropy::new(TowardsTarget { target: 0.0 }, 2, config, surrogate).expect_err("invalid")
}

#[test]
fn cem_settings_are_validated() {
    let field = |e: IrcError| match e {
        IrcError::InvalidSetting { field, .. } => field,
        IrcError::DimensionMismatch { what, .. } => what,
        other => panic!("unexpected error {other:?}"),
    };
    assert_eq!(field(cem_error(CemConfig { population: 0, ..cem_config() })), "population");
    assert_eq!(field(cem_error(CemConfig { elites: 0, ..cem_config() })), "elites");
    assert_eq!(field(cem_error(CemConfig { elites: 9, ..cem_config() })), "elites");
    assert_eq!(field(cem_error(CemConfig { iterations: 0, ..cem_config() })), "iterations");
    assert_eq!(field(cem_error(CemConfig { min_std: -1.0, ..cem_config() })), "min_std");
    assert_eq!(
        field(cem_error(CemConfig { initial_mean: vec![0.0], ..cem_config() })),
        "initial_mean"
    );
    assert_eq!(
        field(cem_error(CemConfig { initial_std: vec![1.0, 0.0], ..cem_config() })),
        "initial_std"
    );
    assert_eq!(
        field(cem_error(CemConfig { initial_mean: vec![f64::NAN, 0.0], ..cem_config() })),
        "initial_mean"
    );
    let msg = cem_error(CemConfig { elites: 9, ..cem_config() }).to_string();
    assert!(msg.contains("elites") && msg.contains('9'), "{msg}");
}

#[test]
fn surrogate_settings_are_validated() {
    assert_eq!(SurrogateConfig::new(1.0, 3), Err(IrcError::InvalidDiscount { gamma: 1.0 }));
    assert_eq!(SurrogateConfig::new(0.5, 0), Err(IrcError::ZeroHorizon));
}

#[test]
fn optimistic_search_settings_are_validated() {
    type Search = OptimisticSearch<(), ()>;
    assert!(matches!(Search::new(1.5, 10), Err(IrcError::Planner(_))));
    assert!(matches!(Search::new(0.9, 0), Err(IrcError::Planner(_))));
    let msg = Search::new(1.5, 10).expect_err("invalid").to_string();
    assert!(msg.contains("1.5"), "{msg}");
}

#[test]
fn toy_settings_are_validated() {
    for (args, field) in [
        ((0.0, 1.0, 0.0, 1.0), "gain_lo"),
        ((1.0, 0.5, 0.0, 1.0), "gain_hi"),
        ((1.0, 2.0, f64::NAN, 1.0), "target"),
        ((1.0, 2.0, 0.0, 0.0), "tolerance"),
    ] {
        match UncertainGain::new(args.0, args.1, args.2, args.3) {
            Err(IrcError::InvalidSetting { field: f, .. }) => assert_eq!(f, field),
            other => panic!("{args:?}: expected an error on {field}, got {other:?}"),
        }
    }
}

#[test]
fn empty_action_sequences_are_rejected() {
    assert_eq!(ActionSequence::<Push>::new(vec![]), Err(IrcError::EmptySequence));
}

/// A predictor that breaks its contract by returning a reward bound above 1.
struct Broken;

impl IntervalSystem for Broken {
    type Hull = ();
    type Action = ();

    fn predict(&self, _hull: &mut (), _action: ()) -> StepBound {
        StepBound { reward_lower: 1.5, maybe_terminal: false }
    }
}

#[test]
fn reward_bounds_outside_the_unit_interval_are_reported() {
    let config = SurrogateConfig::new(0.9, 3).expect("valid");
    let seq = ActionSequence::new(vec![()]).expect("non-empty");
    assert_eq!(
        evaluate(&Broken, &(), &seq, config),
        Err(IrcError::RewardBoundOutOfRange { step: 0, reward: 1.5 })
    );
}

/// A policy set that proposes nothing.
struct Nothing;

impl PolicySet<UncertainGain> for Nothing {
    type Member = ActionSequence<Push>;

    fn policy<'a>(&'a self, member: &'a Self::Member) -> impl irc::HullPolicy<UncertainGain> + 'a {
        member.clone()
    }

    fn initial(&mut self) -> Vec<Self::Member> {
        Vec::new()
    }

    fn update(&mut self, _: &mut Vec<Self::Member>, _: &[f64]) -> bool {
        false
    }
}

#[test]
fn an_empty_initial_policy_set_is_rejected() {
    let system = UncertainGain::new(1.0, 1.0, 0.0, 1.0).expect("valid");
    let config = SurrogateConfig::new(0.9, 3).expect("valid");
    let start = Interval::point(0.0).expect("finite");
    assert!(matches!(
        robust_control(&system, &[start], &mut SetSearch::new(Nothing, config)),
        Err(IrcError::InvalidSetting { field: "initial policy set", .. })
    ));
}

/// A system with no action at all.
struct Stuck;

impl IntervalSystem for Stuck {
    type Hull = ();
    type Action = ();

    fn predict(&self, _hull: &mut (), _action: ()) -> StepBound {
        StepBound { reward_lower: 0.0, maybe_terminal: false }
    }
}

impl irc::FiniteActions for Stuck {
    fn actions(&self, _hull: &(), _out: &mut Vec<()>) {}
}

#[test]
fn a_system_without_actions_is_reported_as_such() {
    let mut search = OptimisticSearch::new(0.9, 3).expect("valid");
    let e = irc::PolicySearch::search(&mut search, &Stuck, &()).expect_err("no action");
    assert_eq!(e, IrcError::NoActions);
    assert_eq!(e.to_string(), "the system offers no action at the initial state");
}

#[test]
fn a_huge_horizon_costs_only_what_it_uses() {
    // A horizon far beyond memory: the evaluation stops at the first possibly terminal step
    // (here the toy never is, so use a terminal system) without allocating the horizon.
    struct EndsAtOnce;
    impl IntervalSystem for EndsAtOnce {
        type Hull = ();
        type Action = ();
        fn predict(&self, _hull: &mut (), _action: ()) -> StepBound {
            StepBound { reward_lower: 0.5, maybe_terminal: true }
        }
    }
    let policy = ActionSequence::new(vec![()]).expect("one action");
    for horizon in [usize::MAX, 1 << 40] {
        let config = SurrogateConfig::new(0.9, horizon).expect("valid");
        let e = evaluate(&EndsAtOnce, &(), &policy, config).expect("evaluates");
        assert_eq!(e.lower_bounds.len(), 1);
    }
}

#[test]
fn the_cem_constructor_gives_valid_defaults() {
    let config = CemConfig::new(vec![0.0, 0.0], vec![1.0, 1.0]);
    assert_eq!((config.population, config.elites, config.iterations), (32, 8, 10));
    let surrogate = SurrogateConfig::new(0.9, 3).expect("valid");
    let mut cem = CrossEntropy::new(TowardsTarget { target: 0.0 }, 2, config, surrogate)
        .expect("the defaults are valid");
    let system = UncertainGain::new(0.8, 1.2, 0.0, 0.1).expect("toy");
    let out = irc::PolicySearch::search(&mut cem, &system, &Interval::point(1.0).expect("point"))
        .expect("searches");
    assert_eq!(out.evaluations, 32 * 10);
}
