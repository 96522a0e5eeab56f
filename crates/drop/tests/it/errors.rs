//! Every error a caller can cause is reported as a value naming what was wrong.

use drop::{Budget, Model, PlanError, Planner, PlannerConfig, PlannerFor, TerminalLeaves};
use mdp::{DeterministicMdp, Outcome};

/// Offers `shallow` actions above `switch` depth and `deep` ones from it on; pays `pay` on every
/// step at depth `pay_at`, 0.5 elsewhere; terminal from depth `terminal_at`.
#[derive(Clone)]
struct Scripted {
    shallow: Vec<u8>,
    deep: Vec<u8>,
    switch: u32,
    pay: f64,
    pay_at: u32,
    terminal_at: u32,
}

impl Scripted {
    fn plain() -> Self {
        Self {
            shallow: vec![0, 1],
            deep: vec![0, 1],
            switch: 0,
            pay: 0.5,
            pay_at: 0,
            terminal_at: u32::MAX,
        }
    }
}

impl DeterministicMdp for Scripted {
    type State = u32;
    type Action = u8;
    fn actions(&self, depth: &u32, out: &mut Vec<u8>) {
        out.extend(if *depth < self.switch { &self.shallow } else { &self.deep });
    }
    fn step(&self, depth: &mut u32, _: u8) -> Outcome {
        *depth += 1;
        let reward = if *depth == self.pay_at { self.pay } else { 0.5 };
        Outcome { reward, terminal: *depth >= self.terminal_at }
    }
}

fn planner(n: usize) -> PlannerFor<Scripted> {
    Planner::new(PlannerConfig::new(0.8, Budget::Expansions(n))).expect("valid config")
}

fn planner_with(n: usize, rule: TerminalLeaves) -> PlannerFor<Scripted> {
    let config = PlannerConfig::new(0.8, Budget::Expansions(n)).with_terminal_leaves(rule);
    Planner::new(config).expect("valid config")
}

#[test]
fn no_model_is_an_error() {
    assert_eq!(planner(5).plan::<Scripted>(&[]), Err(PlanError::NoModels));
}

#[test]
fn bad_configs_are_refused_with_the_value() {
    let new = |gamma, budget| PlannerFor::<Scripted>::new(PlannerConfig::new(gamma, budget)).err();
    assert_eq!(new(0.9, Budget::Expansions(0)), Some(PlanError::ZeroBudget { expansions: 0 }));
    assert_eq!(
        new(0.9, Budget::Authors { budget: 4, n_actions: 5 }),
        Some(PlanError::BudgetBelowActionCount { budget: 4, n_actions: 5 })
    );
    assert_eq!(
        new(0.9, Budget::Authors { budget: 4, n_actions: 0 }),
        Some(PlanError::ZeroActionCount { budget: 4 })
    );
    assert_eq!(new(1.0, Budget::Expansions(1)), Some(PlanError::InvalidDiscount { gamma: 1.0 }));
    assert_eq!(new(0.0, Budget::Expansions(1)), Some(PlanError::InvalidDiscount { gamma: 0.0 }));
    let nan = new(f64::NAN, Budget::Expansions(1));
    assert!(matches!(nan, Some(PlanError::InvalidDiscount { gamma }) if gamma.is_nan()), "{nan:?}");
    let msg = new(-0.5, Budget::Expansions(1)).expect("refused").to_string();
    assert!(msg.contains("-0.5"), "{msg}");
}

#[test]
fn action_sets_must_agree_at_the_root() {
    let a = Scripted::plain();
    let b = Scripted { deep: vec![0, 2], ..Scripted::plain() };
    let err = planner(3).plan(&[Model::new(&a, &0), Model::new(&b, &0)]).expect_err("mismatch");
    assert_eq!(
        err,
        PlanError::ActionSetMismatch {
            model: 1,
            reference_model: 0,
            depth: 0,
            expected: "[0, 1]".into(),
            found: "[0, 2]".into()
        }
    );
    let msg = err.to_string();
    assert!(msg.contains("model 1") && msg.contains("[0, 2]") && msg.contains("depth 0"), "{msg}");
}

#[test]
fn action_sets_must_agree_during_expansion() {
    let a = Scripted::plain();
    let b = Scripted { switch: 2, shallow: vec![0, 1], deep: vec![1], ..Scripted::plain() };
    let err = planner(50).plan(&[Model::new(&a, &0), Model::new(&b, &0)]).expect_err("mismatch");
    assert!(
        matches!(&err, PlanError::ActionSetMismatch { model: 1, depth: 2, found, .. } if found == "[1]"),
        "{err:?}"
    );
}

#[test]
fn the_same_actions_in_another_order_are_accepted_in_model_0_order() {
    let a = Scripted::plain();
    let b = Scripted { deep: vec![1, 0], ..Scripted::plain() };
    let mut p = planner(1);
    p.plan(&[Model::new(&a, &0), Model::new(&b, &0)]).expect("same set");
    let order: Vec<_> = p.tree().root().expect("root").children().map(|c| c.action()).collect();
    assert_eq!(order, [Some(0), Some(1)]);
}

#[test]
fn terminal_models_are_not_asked_for_actions() {
    // Model 1 is terminal from depth 1 and then offers other actions: under every terminal rule
    // the action set is model 0's, so no error.
    let a = Scripted::plain();
    let b = Scripted {
        switch: 1,
        shallow: vec![0, 1],
        deep: vec![7],
        terminal_at: 1,
        ..Scripted::plain()
    };
    let models = [Model::new(&a, &0), Model::new(&b, &0)];
    let mut p = planner_with(10, TerminalLeaves::Absorb);
    assert_eq!(p.plan(&models).expect("plans").expansions, 10);
    // Absorbing: model 1 earned only the first transition's 0.5 on every path.
    assert!(
        p.tree()
            .nodes()
            .skip(1)
            .all(|n| n.model_sum(1) == Some(0.5) && n.model_terminal(1) == Some(true))
    );
    // The authors' rule: model 1 is stepped with model 0's actions and earns 0.5 at every step,
    // like model 0.
    let mut p = planner_with(10, TerminalLeaves::Step);
    assert_eq!(p.plan(&models).expect("plans").expansions, 10);
    assert!(
        p.tree()
            .nodes()
            .skip(1)
            .all(|n| n.model_sum(1) == n.model_sum(0) && n.model_terminal(1) == Some(true))
    );
    assert!(p.tree().nodes().any(|n| n.model_sum(1) > Some(0.5)));
}

#[test]
fn rewards_outside_the_unit_interval_are_reported() {
    for bad in [1.5, -0.25, f64::NAN] {
        let a = Scripted { pay: bad, pay_at: 2, ..Scripted::plain() };
        let err = planner(20)
            .plan(&[Model::new(&Scripted::plain(), &0), Model::new(&a, &0)])
            .expect_err("bad");
        match &err {
            PlanError::RewardOutOfRange { model, depth, action, reward } => {
                assert_eq!((*model, *depth, action.as_str()), (1, 2, "0"));
                assert!(reward.to_bits() == bad.to_bits(), "{reward}");
            }
            other => panic!("unexpected error {other:?}"),
        }
        assert!(err.to_string().contains(&format!("{bad}")), "{err}");
    }
}

#[test]
fn a_non_terminal_state_without_actions_is_reported() {
    let a = Scripted { deep: vec![], ..Scripted::plain() };
    assert_eq!(
        planner(3).plan(&[Model::new(&a, &0)]),
        Err(PlanError::NoActions { model: 0, depth: 0 })
    );
}

#[test]
fn a_terminal_leaf_without_actions_is_closed_not_an_error() {
    // Everything is terminal after one step and has no action there: the planner stops.
    let a = Scripted {
        switch: 1,
        shallow: vec![0, 1],
        deep: vec![],
        terminal_at: 1,
        ..Scripted::plain()
    };
    let d = planner(10).plan(&[Model::new(&a, &0)]).expect("plans");
    assert_eq!((d.expansions, d.nodes, d.depth), (1, 3, 0));
    assert_eq!((d.u, d.b), (0.5, 0.5));
}
