//! The paper's Lemma (robust values ordering), Theorem (regret bound) and consistency, checked
//! against brute-force robust values on random finite deterministic MDPs, for each terminal rule:
//! the absorbing rules keep all of them; the authors' stepping rule keeps `u ≤ v⁺`, `v ≤ b` and
//! a growing u (see `drop::TerminalLeaves`).

use drop::{Budget, LeafSelection, Planner, PlannerConfig, PlannerFor, TerminalLeaves};
use proptest::prelude::*;

use crate::common::{Case, TOL, cases, exact_value, internal_size, stepped_value};

fn planner(case: &Case, budget: usize) -> PlannerFor<crate::common::TableMdp> {
    let config = PlannerConfig::new(case.gamma, Budget::Expansions(budget))
        .with_terminal_leaves(case.terminal_leaves);
    Planner::new(config).expect("valid config")
}

fn check_regret_bound(case: &Case) -> Result<(), TestCaseError> {
    let mut planner = planner(case, case.budget);
    let decision = planner.plan(&case.models()).expect("plans");
    prop_assert!(decision.depth < decision.expansions);
    let v = exact_value(case, &[]);
    if !case.terminal_leaves.is_absorbing() {
        // Stepping past terminal states, the bound is lost; the root's values still bracket.
        let v_plus_a = stepped_value(case, &[decision.action]);
        prop_assert!(decision.u <= v_plus_a + TOL && v <= decision.b + TOL);
        return Ok(());
    }
    let v_a = exact_value(case, &[decision.action]);
    let bound = drop::discount(case.gamma, decision.depth) / (1.0 - case.gamma);
    prop_assert!(
        v - v_a <= bound + TOL,
        "regret {} > bound {bound} (depth {})",
        v - v_a,
        decision.depth
    );
    prop_assert!(decision.u <= v_a + TOL && v <= decision.b + TOL);
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2500))]

    /// Lemma: for t < n and every node i of the tree at time t,
    /// u_i(t) ≤ u_i(n) ≤ v_i ≤ b_i(n) ≤ b_i(t), with v_i the brute-force robust value
    /// (absorbing terminals). Stepping past terminal states (the authors' rule), what remains is
    /// u_i(t) ≤ u_i(n) ≤ v⁺_i (every reward counted), v_i ≤ b_i(t) and u_i(t) ≤ b_i(t).
    #[test]
    fn lemma_robust_values_ordering(case in cases(4, 60)) {
        let mut planner = planner(&case, case.budget);
        let models = case.models();
        let mut snapshots: Vec<Vec<(f64, f64)>> = Vec::new();
        let decision = planner
            .plan_observed(&models, |tree| snapshots.push(tree.nodes().map(|n| (n.u(), n.b())).collect()))
            .expect("plans");
        prop_assert_eq!(snapshots.len(), decision.expansions);
        let tree = planner.tree();
        let absorbing = case.terminal_leaves.is_absorbing();
        let exact: Vec<f64> = tree.nodes().map(|n| exact_value(&case, &n.path())).collect();
        let stepped: Vec<f64> = tree.nodes().map(|n| stepped_value(&case, &n.path())).collect();
        for (t, snapshot) in snapshots.iter().enumerate() {
            for (i, &(u, b)) in snapshot.iter().enumerate() {
                let (v, v_plus) = (exact[i], stepped[i]);
                prop_assert!(v <= b + TOL && u <= b, "round {t}, node {i}: u {u}, v {v}, b {b}");
                if absorbing {
                    prop_assert!(u <= v + TOL, "round {t}, node {i}: u {u}, v {v}, b {b}");
                } else {
                    prop_assert!(u <= v_plus + TOL, "round {t}, node {i}: u {u}, v+ {v_plus}");
                }
                if let Some(next) = snapshots.get(t + 1) {
                    let (u_next, b_next) = next[i];
                    prop_assert!(u <= u_next, "round {t}, node {i}: u decreased {u} -> {u_next}");
                    if absorbing {
                        prop_assert!(b_next <= b + TOL, "round {t}, node {i}: b increased {b} -> {b_next}");
                    }
                }
            }
        }
        // The returned values are those of the last snapshot's root.
        let last = snapshots.last().expect("the root is expanded");
        prop_assert_eq!((decision.u, decision.b), last[0]);
    }

    /// Theorem: the simple regret v − v_a of the returned action is at most γ^{d_n} / (1 − γ).
    /// Small budgets, where the returned action is most often suboptimal.
    #[test]
    fn regret_is_bounded_by_the_depth_reached(case in cases(4, 12)) {
        check_regret_bound(&case)?;
    }

    /// The same with budgets up to 100 expansions (deeper trees, tighter bounds).
    #[test]
    fn regret_is_bounded_with_larger_budgets(case in cases(4, 100)) {
        check_regret_bound(&case)?;
    }

    /// Consistency (absorbing terminals): with the horizon terminal and a budget that can expand
    /// every non-terminal node, the returned action is exactly robust-optimal and u = v = b at
    /// the root.
    #[test]
    fn enough_budget_finds_the_robust_optimum(mut case in cases(4, 1)) {
        if !case.terminal_leaves.is_absorbing() {
            case.terminal_leaves = TerminalLeaves::Absorb;
        }
        for mdp in &mut case.mdps {
            mdp.terminal_at_horizon = true;
        }
        // Absorb mode needs one expansion more: a terminal leaf is only chosen once it has the
        // largest b, which makes the root exact.
        let budget = internal_size(case.k, case.horizon) + 1;
        let mut planner = planner(&case, budget);
        let decision = planner.plan(&case.models()).expect("plans");
        let v = exact_value(&case, &[]);
        let v_a = exact_value(&case, &[decision.action]);
        prop_assert!((v - v_a).abs() <= TOL, "regret {}", v - v_a);
        prop_assert!((decision.u - v).abs() <= TOL && (decision.b - v).abs() <= TOL);
        if case.terminal_leaves == TerminalLeaves::Skip {
            prop_assert!(decision.expansions < budget);
            prop_assert!(planner.tree().leaves().all(|leaf| leaf.is_terminal()));
        }
    }

    /// The regret bound shrinks with the budget: doubling it never makes the depth smaller, nor
    /// u, and with absorbing terminals it never makes b larger.
    #[test]
    fn depth_grows_with_the_budget(case in cases(3, 40)) {
        let small = planner(&case, case.budget).plan(&case.models()).expect("plans");
        let large = planner(&case, 2 * case.budget).plan(&case.models()).expect("plans");
        prop_assert!(large.depth >= small.depth);
        prop_assert!(large.u >= small.u, "{small:?} then {large:?}");
        if case.terminal_leaves.is_absorbing() {
            prop_assert!(large.b <= small.b + TOL, "{small:?} then {large:?}");
        }
    }

    /// The heap and the authors' list scan grow identical trees.
    #[test]
    fn heap_and_scan_grow_the_same_tree(case in cases(4, 40)) {
        let mut heap = planner(&case, case.budget);
        let config = *heap.config();
        let mut scan = Planner::new(config.with_leaf_selection(LeafSelection::Scan)).expect("valid");
        let (a, b) = (heap.plan(&case.models()).expect("plans"), scan.plan(&case.models()).expect("plans"));
        prop_assert_eq!(&a, &b);
        let nodes = |p: &Planner<_, _>| p.tree().nodes().map(|n| (n.path(), n.u(), n.b(), n.is_leaf())).collect::<Vec<_>>();
        prop_assert_eq!(nodes(&heap), nodes(&scan));
    }
}
