//! The planner against a naive reference of the authors' algorithm: M = 1 is OPD, M > 1 is DROP,
//! and M copies of one model are OPD on that model.

use drop::{Budget, Planner, PlannerConfig, PlannerFor};
use proptest::prelude::*;

use crate::common::{Case, TableMdp, cases, reference_plan};

fn plan(
    case: &Case,
    models: &[drop::Model<'_, TableMdp>],
) -> (drop::Decision<usize>, PlannerFor<TableMdp>) {
    let config = PlannerConfig::new(case.gamma, Budget::Expansions(case.budget))
        .with_terminal_leaves(case.terminal_leaves);
    let mut planner = Planner::new(config).expect("valid config");
    let decision = planner.plan(models).expect("plans");
    (decision, planner)
}

fn check_against_reference(case: &Case) -> Result<(), TestCaseError> {
    let (decision, planner) = plan(case, &case.models());
    let reference = reference_plan(case);
    prop_assert_eq!(decision.action, reference.action);
    prop_assert_eq!((decision.u, decision.b), (reference.u, reference.b));
    prop_assert_eq!((decision.depth, decision.expansions), (reference.depth, reference.expansions));
    // The leaves in index order are the authors' leaves list: "oldest first" is what it says.
    let leaves: Vec<Vec<usize>> = planner.tree().leaves().map(|n| n.path()).collect();
    prop_assert_eq!(leaves, reference.leaves);
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(1500))]

    /// M = 1: the planner is OPD, as implemented naively in the test.
    #[test]
    fn one_model_is_opd(case in cases(1, 60)) {
        check_against_reference(&case)?;
    }

    /// M > 1: the planner is the naive DROP (min over models of whole-path sums at leaves).
    #[test]
    fn several_models_are_naive_drop(case in cases(4, 60)) {
        check_against_reference(&case)?;
    }

    /// M copies of one model give exactly OPD on that model: same decision, same tree.
    #[test]
    fn copies_of_one_model_are_opd(case in cases(1, 60), copies in 2usize..=8) {
        let one = case.models();
        let many: Vec<_> = std::iter::repeat_n(one[0], copies).collect();
        let (opd, opd_planner) = plan(&case, &one);
        let (drop, drop_planner) = plan(&case, &many);
        prop_assert_eq!(&opd, &drop);
        let nodes = |p: &PlannerFor<TableMdp>| p.tree().nodes().map(|n| (n.path(), n.u(), n.b())).collect::<Vec<_>>();
        prop_assert_eq!(nodes(&opd_planner), nodes(&drop_planner));
    }

    /// The default action rule is the first maximiser of u in action order, at every level of
    /// the returned sequence; `decide_with` picks among exact ties by position.
    #[test]
    fn returned_sequence_follows_max_u_first_in_order(case in cases(4, 40), pick in 0usize..8) {
        let (decision, planner) = plan(&case, &case.models());
        let tree = planner.tree();
        let mut node = tree.root().expect("root");
        for &action in &decision.sequence {
            let best = node.children().map(|c| c.u()).fold(f64::NEG_INFINITY, f64::max);
            let first = node.children().find(|c| c.u() == best).expect("a child");
            prop_assert_eq!(first.action(), Some(action));
            node = first;
        }
        prop_assert!(node.is_leaf());
        let tied = tree.root().expect("root").children().filter(|c| c.u() == decision.u).count();
        let other = planner.decide_with(|t| pick % t).expect("planned");
        let chosen = tree.root().expect("root").children().filter(|c| c.u() == decision.u).nth(pick % tied);
        prop_assert_eq!(Some(other.action), chosen.and_then(|c| c.action()));
        prop_assert_eq!((other.u, other.b, other.depth), (decision.u, decision.b, decision.depth));
    }
}
