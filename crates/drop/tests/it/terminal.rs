//! Terminal states by hand: a tiny MDP in which a crash is unavoidable, planned with each
//! terminal rule, node values against values computed by hand.

use drop::{Budget, Model, Planner, PlannerConfig, PlannerFor, TerminalLeaves};
use mdp::{DeterministicMdp, Outcome};

/// Two roads, both ending in a crash at the first step: `Left` crashes at reward 0.2 (the
/// normalised roundabout's collision reward at the lowest speed), `Right` at reward 0. A crash
/// persists, as in highway-env: every later step reports the collision reward 0.2 and a terminal
/// state again.
struct Wall;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Road {
    Left,
    Right,
}

impl DeterministicMdp for Wall {
    /// Whether the car has crashed.
    type State = bool;
    type Action = Road;
    fn actions(&self, _: &bool, out: &mut Vec<Road>) {
        out.extend([Road::Left, Road::Right]);
    }
    fn step(&self, crashed: &mut bool, road: Road) -> Outcome {
        let reward = if *crashed || road == Road::Left { 0.2 } else { 0.0 };
        *crashed = true;
        Outcome { reward, terminal: true }
    }
}

const GAMMA: f64 = 0.9;

fn planner(expansions: usize, rule: TerminalLeaves) -> PlannerFor<Wall> {
    let config =
        PlannerConfig::new(GAMMA, Budget::Expansions(expansions)).with_terminal_leaves(rule);
    Planner::new(config).expect("valid config")
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-12
}

/// (path, u, b) of every node, in index order.
fn nodes(planner: &PlannerFor<Wall>) -> Vec<(Vec<Road>, f64, f64)> {
    planner.tree().nodes().map(|n| (n.path(), n.u(), n.b())).collect()
}

fn assert_nodes(found: &[(Vec<Road>, f64, f64)], expected: &[(&[Road], f64)]) {
    assert_eq!(found.len(), expected.len(), "{found:?}");
    for ((path, u, b), (want_path, want)) in found.iter().zip(expected) {
        assert_eq!(path.as_slice(), *want_path, "{found:?}");
        // Every node below the root is terminal: b = u, no optimism bonus.
        assert!(close(*u, *want) && close(*b, *want), "{path:?}: u {u}, b {b}, expected {want}");
    }
}

#[test]
fn the_authors_rule_steps_a_crashed_leaf_and_earns_the_collision_reward_again() {
    use Road::{Left as L, Right as R};
    // rl-agents with budget 3 expansions:
    // 1. root → L (u = b = 0.2), R (u = b = 0);
    // 2. the largest b is L's: its children are stepped, u = 0.2 + 0.9 · 0.2 = 0.38 each;
    // 3. leaves [R 0, LL 0.38, LR 0.38]: LL, the oldest maximiser: u = 0.38 + 0.81 · 0.2 = 0.542.
    let mut p = planner(3, TerminalLeaves::Step);
    let d = p.plan(&[Model::new(&Wall, &false)]).expect("plans");
    assert_nodes(
        &nodes(&p),
        &[
            (&[], 0.542),
            (&[L], 0.542),
            (&[R], 0.0),
            (&[L, L], 0.542),
            (&[L, R], 0.38),
            (&[L, L, L], 0.542),
            (&[L, L, R], 0.542),
        ],
    );
    assert_eq!((d.action, d.expansions, d.depth), (L, 3, 2));
    assert!(p.tree().nodes().skip(1).all(|n| n.is_terminal()));
}

#[test]
fn the_absorbing_rule_freezes_a_crashed_leaf() {
    use Road::{Left as L, Right as R};
    // Same expansions, but the crashed model is not stepped again: every child repeats 0.2.
    let mut p = planner(3, TerminalLeaves::Absorb);
    let d = p.plan(&[Model::new(&Wall, &false)]).expect("plans");
    assert_nodes(
        &nodes(&p),
        &[
            (&[], 0.2),
            (&[L], 0.2),
            (&[R], 0.0),
            (&[L, L], 0.2),
            (&[L, R], 0.2),
            (&[L, L, L], 0.2),
            (&[L, L, R], 0.2),
        ],
    );
    assert_eq!((d.action, d.expansions), (L, 3));
    // Skip closes both crashed children after the root's expansion.
    let d = planner(3, TerminalLeaves::Skip).plan(&[Model::new(&Wall, &false)]).expect("plans");
    assert_eq!((d.expansions, d.nodes, d.u, d.b), (1, 3, 0.2, 0.2));
}

#[test]
fn fifteen_levels_of_crash_are_worth_1_588_under_the_authors_rule() {
    // The authors' budget 75 with 5 actions: 15 expansions. The oldest maximiser is always the
    // first child of the last expanded node, so the tree goes 15 levels deep along Left, Left, …
    let budget = Budget::Authors { budget: 75, n_actions: 5 };
    let plan = |rule| {
        let config = PlannerConfig::new(GAMMA, budget).with_terminal_leaves(rule);
        let mut p: PlannerFor<Wall> = Planner::new(config).expect("valid");
        p.plan(&[Model::new(&Wall, &false)]).expect("plans")
    };
    let stepped = plan(TerminalLeaves::Step);
    // 0.2 · (1 + 0.9 + … + 0.9^14) = 2 · (1 − 0.9^15).
    let expected = 0.2 * (0..15).map(|d| drop::discount(GAMMA, d)).sum::<f64>();
    assert!(close(stepped.u, expected) && close(stepped.b, expected), "{stepped:?}");
    assert!(close(expected, 2.0 * (1.0 - drop::discount(GAMMA, 15))));
    assert_eq!(format!("{:.3}", stepped.u), "1.588");
    assert_eq!((stepped.expansions, stepped.depth), (15, 14));
    assert_eq!(stepped.sequence, [Road::Left; 15]);
    let absorbed = plan(TerminalLeaves::Absorb);
    assert!(close(absorbed.u, 0.2) && close(absorbed.b, 0.2), "{absorbed:?}");
}

#[test]
fn the_default_is_the_authors_rule() {
    let config = PlannerConfig::new(GAMMA, Budget::Expansions(1));
    assert_eq!(config.terminal_leaves, TerminalLeaves::Step);
    assert!(!TerminalLeaves::Step.is_absorbing());
    assert!(TerminalLeaves::Absorb.is_absorbing() && TerminalLeaves::Skip.is_absorbing());
}
