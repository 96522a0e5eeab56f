//! The paper's Remark (figure "min-max order"): the minimum over models must be taken at the
//! leaves, over whole paths, not over per-model backed-up u-values.

use drop::{Budget, NodeRef, Planner, PlannerConfig, TerminalLeaves};

use crate::common::{Case, TableMdp, exact_value, internal_size};

/// Per-model u-value of a node, backed up with a max within that model alone: `u^m_i`.
fn per_model_u(node: NodeRef<'_, usize>, m: usize) -> f64 {
    if node.is_leaf() {
        node.model_sum(m).expect("model exists")
    } else {
        node.children().map(|c| per_model_u(c, m)).fold(f64::NEG_INFINITY, f64::max)
    }
}

/// Two actions, two steps. Going left, model 0 pays on the left branch and model 1 on the right
/// one, so each model alone has a left path worth γ; going right pays 0.6·γ whatever the model.
fn two_models() -> Case {
    let table = |ll: f64, lr: f64| TableMdp {
        k: 2,
        horizon: 2,
        // Nodes: 0 root, 1 L, 2 R, 3 LL, 4 LR, 5 RL, 6 RR.
        rewards: vec![0.0, 0.0, 0.0, ll, lr, 0.6, 0.6],
        terminal: vec![false; 7],
        terminal_at_horizon: true,
    };
    Case {
        k: 2,
        horizon: 2,
        gamma: 0.9,
        budget: internal_size(2, 2),
        mdps: vec![table(1.0, 0.0), table(0.0, 1.0)],
        terminal_leaves: TerminalLeaves::Skip,
    }
}

#[test]
fn remark_min_max_order_counterexample() {
    let case = two_models();
    let config = PlannerConfig::new(case.gamma, Budget::Expansions(case.budget))
        .with_terminal_leaves(case.terminal_leaves);
    let mut planner = Planner::new(config).expect("valid config");
    let decision = planner.plan(&case.models()).expect("plans");
    let tree = planner.tree();
    assert_eq!(decision.expansions, 3, "the whole tree is expanded");

    // Naive robust u: min over models of each model's own backed-up u.
    let root = tree.root().expect("root");
    let naive: Vec<f64> = root
        .children()
        .map(|c| (0..2).map(|m| per_model_u(c, m)).fold(f64::INFINITY, f64::min))
        .collect();
    assert_eq!(naive, [0.9, 0.9 * 0.6]);
    let naive_action = if naive[1] > naive[0] { 1 } else { 0 };

    // DROP's robust u: min over models at the leaves, then max.
    let robust: Vec<f64> = root.children().map(|c| c.u()).collect();
    assert_eq!(robust, [0.0, 0.9 * 0.6]);

    // Exact robust values by brute force: going right is the robust optimum.
    let exact: Vec<f64> = (0..2).map(|a| exact_value(&case, &[a])).collect();
    assert_eq!(exact, [0.0, 0.9 * 0.6]);
    assert_eq!(naive_action, 0);
    assert_eq!(decision.action, 1);
    assert_ne!(naive_action, decision.action);
    assert_eq!(decision.sequence.len(), 2);
    assert_eq!(decision.sequence[0], 1);
    assert_eq!(decision.u, exact_value(&case, &[]));
}
