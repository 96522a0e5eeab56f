//! The planner: grows the robust optimistic tree and picks the action to play.

use std::cmp::Ordering;
use std::collections::BinaryHeap;

use mdp::DeterministicMdp;

use crate::tree::{Arena, NO_PARENT, Node, NodeRef, Tree};
use crate::{LeafSelection, PlanError, PlannerConfig, TerminalLeaves};

/// Invariant: a leaf that can be selected for expansion still owns its per-model states.
const OPEN_LEAF: &str = "invariant: a leaf that can be expanded keeps its states";

/// One dynamics hypothesis: an MDP and the current state under it.
///
/// All models of one planning call share the MDP type `P`; they may differ in their MDP value
/// (say, a different route assumption) and in their initial state.
pub struct Model<'a, P: DeterministicMdp> {
    /// The dynamics.
    pub mdp: &'a P,
    /// The current (root) state under these dynamics. The planner clones it and never steps it.
    pub state: &'a P::State,
}

impl<'a, P: DeterministicMdp> Model<'a, P> {
    /// Pairs an MDP with its current state.
    #[must_use]
    pub fn new(mdp: &'a P, state: &'a P::State) -> Self {
        Self { mdp, state }
    }
}

impl<P: DeterministicMdp> Clone for Model<'_, P> {
    fn clone(&self) -> Self {
        *self
    }
}

impl<P: DeterministicMdp> Copy for Model<'_, P> {}

/// What one planning call decided.
#[derive(Clone, Debug, PartialEq)]
pub struct Decision<A> {
    /// The action to play: the first step of [`Decision::sequence`], i.e. the root child with the
    /// largest robust u-value (`argmax_a u^r_a(n)`, Algorithm 1's return value).
    pub action: A,
    /// The root's robust u-value: a lower bound of the robust value of the chosen action.
    pub u: f64,
    /// The root's robust b-value: an upper bound of the robust value of the current state.
    pub b: f64,
    /// The largest depth of an expanded node (`d_n` in the regret bound
    /// `v^r − v^r_a ≤ γ^{d_n} / (1 − γ)`); the deepest leaves are one level below.
    pub depth: usize,
    /// The number of expansions made, the root's included (the budget, unless every leaf was
    /// closed earlier, see [`TerminalLeaves::Skip`]).
    pub expansions: usize,
    /// The number of nodes in the tree.
    pub nodes: usize,
    /// The best action sequence: from the root, repeatedly the child with the largest u, down to
    /// a leaf.
    pub sequence: Vec<A>,
}

/// A leaf waiting for expansion, ordered by b and then by lowest index (the oldest leaf).
#[derive(Clone, Copy, Debug)]
struct Candidate {
    b: f64,
    index: u32,
}

impl Ord for Candidate {
    fn cmp(&self, other: &Self) -> Ordering {
        self.b.total_cmp(&other.b).then_with(|| other.index.cmp(&self.index))
    }
}

impl PartialOrd for Candidate {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

impl PartialEq for Candidate {
    fn eq(&self, other: &Self) -> bool {
        self.cmp(other).is_eq()
    }
}

impl Eq for Candidate {}

/// Same actions, possibly in another order (the fast path is the same order).
fn same_action_set<A: PartialEq>(reference: &[A], other: &[A]) -> bool {
    reference.len() == other.len()
        && (reference == other
            || (reference.iter().all(|a| other.contains(a))
                && other.iter().all(|a| reference.contains(a))))
}

/// `γ^d` by repeated multiplication. `f64::powi` is documented as not deterministic across
/// platforms and compiler versions; a product of IEEE multiplications is, so the tree (and its
/// tie-breaking) is the same everywhere. Depths are small, so the loop costs nothing.
pub fn discount(gamma: f64, depth: usize) -> f64 {
    let mut d = 1.0;
    for _ in 0..depth {
        d *= gamma;
        if d == 0.0 {
            break;
        }
    }
    d
}

/// DROP (OPD when given one model), owning its tree so that buffers are reused across decisions.
///
/// See the crate documentation for the algorithm, its values and its tie-breaking rules.
///
/// It is generic over the state and action types rather than over the MDP, so that one planner
/// (and its buffers) serves every MDP with those types, including MDPs that borrow data and
/// only live for one planning call.
pub struct Planner<S, A> {
    config: PlannerConfig,
    budget: usize,
    arena: Arena<S, A>,
    heap: BinaryHeap<Candidate>,
    leaves: Vec<u32>,
    actions: Vec<A>,
    other_actions: Vec<A>,
    expanded: usize,
    max_depth: usize,
}

/// The planner for an MDP type's states and actions.
pub type PlannerFor<P> = Planner<<P as DeterministicMdp>::State, <P as DeterministicMdp>::Action>;

impl<S: Clone, A: Copy + Eq + std::fmt::Debug> Planner<S, A> {
    /// A planner with the given settings.
    ///
    /// # Errors
    /// [`PlanError::InvalidDiscount`] or a budget error, see [`PlannerConfig::validate`].
    pub fn new(config: PlannerConfig) -> Result<Self, PlanError> {
        let budget = config.validate()?;
        Ok(Self {
            config,
            budget,
            arena: Arena::new(),
            heap: BinaryHeap::new(),
            leaves: Vec::new(),
            actions: Vec::new(),
            other_actions: Vec::new(),
            expanded: 0,
            max_depth: 0,
        })
    }

    /// The settings.
    #[must_use]
    pub fn config(&self) -> &PlannerConfig {
        &self.config
    }

    /// The number of expansions per decision that the budget converts to.
    #[must_use]
    pub fn expansions_per_decision(&self) -> usize {
        self.budget
    }

    /// The tree grown by the last planning call (empty before the first). After a call that
    /// returned an error, the tree is partial and only good for debugging.
    #[must_use]
    pub fn tree(&self) -> Tree<'_, A> {
        self.arena.view()
    }

    /// Bytes held by the tree's buffers (their capacity), not counting heap memory owned by the
    /// states themselves. Divide by [`Tree::len`] for bytes per node.
    #[must_use]
    pub fn tree_bytes(&self) -> usize {
        self.arena.bytes()
            + self.heap.capacity() * size_of::<Candidate>()
            + self.leaves.capacity() * size_of::<u32>()
    }

    /// Plans from the models' current states and returns the decision.
    ///
    /// Ties among root children with the same u go to the first in action order (see
    /// [`Planner::decide_with`] for other rules).
    ///
    /// # Errors
    /// [`PlanError::NoModels`] for an empty slice; [`PlanError::ActionSetMismatch`] if two
    /// models offer different action sets in a node (checked at every expansion, among the
    /// models that are not terminal there); [`PlanError::NoActions`] for a non-terminal state
    /// without actions; [`PlanError::RewardOutOfRange`] for a reward outside \[0, 1\];
    /// [`PlanError::TreeTooLarge`] past 2³² − 1 nodes.
    pub fn plan<P: DeterministicMdp<State = S, Action = A>>(
        &mut self,
        models: &[Model<'_, P>],
    ) -> Result<Decision<A>, PlanError> {
        self.plan_observed(models, |_| {})
    }

    /// [`Planner::plan`], calling `observe` with the tree after every expansion (the root's
    /// included), for instance to record how the values evolve.
    ///
    /// # Errors
    /// As [`Planner::plan`].
    pub fn plan_observed<P, F>(
        &mut self,
        models: &[Model<'_, P>],
        mut observe: F,
    ) -> Result<Decision<A>, PlanError>
    where
        P: DeterministicMdp<State = S, Action = A>,
        F: FnMut(&Tree<'_, A>),
    {
        if models.is_empty() {
            return Err(PlanError::NoModels);
        }
        self.reset(models);
        while self.expanded < self.budget {
            let Some(leaf) = self.pop_candidate() else { break };
            if self.expand(leaf, models)? {
                self.expanded += 1;
                observe(&self.arena.view());
            }
        }
        // The root is not terminal, so it was expanded or an error was returned.
        self.decide_with(|_| 0).ok_or(PlanError::NoActions { model: 0, depth: 0 })
    }

    /// The decision for the current tree, with ties among children of equal u broken by `pick`.
    ///
    /// At every level of the best sequence, if `t > 1` children share the largest u (exactly),
    /// `pick(t)` chooses among them by position in action order (taken modulo `t`). `|_| 0` is
    /// the default rule (first in action order); a seeded random rule like the authors' is
    /// `|t| rng.random_range(0..t)` with the caller's generator. `None` before the first
    /// successful planning call.
    pub fn decide_with(&self, mut pick: impl FnMut(usize) -> usize) -> Option<Decision<A>> {
        let tree = self.arena.view();
        let root = tree.root()?;
        let mut sequence = Vec::with_capacity(self.max_depth + 1);
        let mut node = root;
        while !node.is_leaf() {
            node = best_child(node, &mut pick)?;
            sequence.push(node.action()?);
        }
        Some(Decision {
            action: *sequence.first()?,
            u: root.u(),
            b: root.b(),
            depth: self.max_depth,
            expansions: self.expanded,
            nodes: tree.len(),
            sequence,
        })
    }

    /// Clears the tree (keeping its buffers) and puts the root in it.
    fn reset<P: DeterministicMdp<State = S, Action = A>>(&mut self, models: &[Model<'_, P>]) {
        self.arena.clear(models.len());
        self.heap.clear();
        self.leaves.clear();
        self.expanded = 0;
        self.max_depth = 0;
        let b = 1.0 / (1.0 - self.config.gamma);
        self.arena.nodes.push(Node {
            parent: NO_PARENT,
            first_child: 0,
            n_children: 0,
            depth: 0,
            u: 0.0,
            b,
            action: None,
            terminal: false,
        });
        for model in models {
            self.arena.states.push(Some(model.state.clone()));
            self.arena.sums.push(0.0);
            self.arena.terminal.push(false);
        }
        self.push_candidate(0);
    }

    fn push_candidate(&mut self, index: usize) {
        let node = &self.arena.nodes[index];
        if node.terminal && self.config.terminal_leaves == TerminalLeaves::Skip {
            return;
        }
        // Indices fit in u32: `expand` refuses to grow the arena past `NO_PARENT`.
        let index = index as u32;
        match self.config.leaf_selection {
            LeafSelection::Heap => self.heap.push(Candidate { b: node.b, index }),
            LeafSelection::Scan => self.leaves.push(index),
        }
    }

    /// Removes and returns the leaf with the largest b, the oldest one on ties.
    fn pop_candidate(&mut self) -> Option<usize> {
        match self.config.leaf_selection {
            LeafSelection::Heap => self.heap.pop().map(|c| c.index as usize),
            LeafSelection::Scan => {
                let nodes = &self.arena.nodes;
                let mut best: Option<(usize, f64)> = None;
                for (position, &index) in self.leaves.iter().enumerate() {
                    let b = nodes[index as usize].b;
                    if best.is_none_or(|(_, best_b)| b.total_cmp(&best_b).is_gt()) {
                        best = Some((position, b));
                    }
                }
                best.map(|(position, _)| self.leaves.remove(position) as usize)
            }
        }
    }

    /// Expands `leaf` under every model and backs the values up to the root. Returns false if the
    /// leaf, terminal in every model, has no action and was closed instead.
    fn expand<P: DeterministicMdp<State = S, Action = A>>(
        &mut self,
        leaf: usize,
        models: &[Model<'_, P>],
    ) -> Result<bool, PlanError> {
        let m_count = models.len();
        let depth = self.arena.nodes[leaf].depth as usize;
        let base = leaf * m_count;

        // The action set, from the models that are not terminal here; they must agree.
        self.actions.clear();
        let mut reference = None;
        for (m, model) in models.iter().enumerate() {
            if self.arena.terminal[base + m] {
                continue;
            }
            let state = self.arena.states[base + m].as_ref().expect(OPEN_LEAF);
            match reference {
                None => {
                    model.mdp.actions(state, &mut self.actions);
                    if self.actions.is_empty() {
                        return Err(PlanError::NoActions { model: m, depth });
                    }
                    reference = Some(m);
                }
                Some(reference_model) => {
                    self.other_actions.clear();
                    model.mdp.actions(state, &mut self.other_actions);
                    if !same_action_set(&self.actions, &self.other_actions) {
                        return Err(PlanError::ActionSetMismatch {
                            model: m,
                            reference_model,
                            depth,
                            expected: format!("{:?}", self.actions),
                            found: format!("{:?}", self.other_actions),
                        });
                    }
                }
            }
        }
        if reference.is_none() {
            // Terminal in every model: the children's actions are model 0's; with none, the leaf
            // is closed. (Absorbing, the children only repeat this node's values.)
            let state = self.arena.states[base].as_ref().expect(OPEN_LEAF);
            models[0].mdp.actions(state, &mut self.actions);
            if self.actions.is_empty() {
                return Ok(false);
            }
        }

        let k_count = self.actions.len();
        let first = self.arena.nodes.len();
        if first + k_count > NO_PARENT as usize {
            return Err(PlanError::TreeTooLarge { limit: NO_PARENT as usize });
        }
        let gamma = self.config.gamma;
        // Child depth is depth + 1: its reward is discounted by γ^depth (the first transition is
        // undiscounted) and its optimism bonus is γ^(depth + 1) / (1 − γ).
        let discount = self::discount(gamma, depth);
        let bonus = self::discount(gamma, depth + 1) / (1.0 - gamma);
        let drop_closed_states = self.config.terminal_leaves == TerminalLeaves::Skip;
        let absorbing = self.config.terminal_leaves.is_absorbing();
        let child_depth = self.arena.nodes[leaf].depth + 1;
        for (k, &action) in self.actions.iter().enumerate() {
            let last = k + 1 == k_count;
            let (mut u, mut b, mut all_terminal) = (f64::INFINITY, f64::INFINITY, true);
            for (m, model) in models.iter().enumerate() {
                let p = base + m;
                let parent_sum = self.arena.sums[p];
                let parent_terminal = self.arena.terminal[p];
                // The last child takes the parent's state, which is no longer needed.
                let mut state =
                    if last { self.arena.states[p].take() } else { self.arena.states[p].clone() };
                let (sum, terminal) = if parent_terminal && absorbing {
                    (parent_sum, true)
                } else {
                    let s = state.as_mut().expect(OPEN_LEAF);
                    let outcome = model.mdp.step(s, action);
                    if mdp::check_reward(outcome.reward).is_err() {
                        return Err(PlanError::RewardOutOfRange {
                            model: m,
                            depth: depth + 1,
                            action: format!("{action:?}"),
                            reward: outcome.reward,
                        });
                    }
                    (parent_sum + discount * outcome.reward, outcome.terminal)
                };
                self.arena.states.push(state);
                self.arena.sums.push(sum);
                self.arena.terminal.push(terminal);
                u = u.min(sum);
                b = b.min(if terminal { sum } else { sum + bonus });
                all_terminal &= terminal;
            }
            if drop_closed_states && all_terminal {
                let start = (first + k) * m_count;
                self.arena.states[start..].iter_mut().for_each(|s| *s = None);
            }
            self.arena.nodes.push(Node {
                parent: leaf as u32,
                first_child: 0,
                n_children: 0,
                depth: child_depth,
                u,
                b,
                action: Some(action),
                terminal: all_terminal,
            });
        }
        let node = &mut self.arena.nodes[leaf];
        node.first_child = first as u32;
        node.n_children = k_count as u32;
        self.backup(leaf);
        self.max_depth = self.max_depth.max(depth);
        for child in first..first + k_count {
            self.push_candidate(child);
        }
        Ok(true)
    }

    /// Max back-ups of u and b from a freshly expanded node to the root: O(depth × K).
    fn backup(&mut self, from: usize) {
        let nodes = &mut self.arena.nodes;
        let mut j = from;
        loop {
            let first = nodes[j].first_child as usize;
            let n = nodes[j].n_children as usize;
            let (u, b) = nodes[first..first + n]
                .iter()
                .fold((f64::NEG_INFINITY, f64::NEG_INFINITY), |(u, b), c| (u.max(c.u), b.max(c.b)));
            let node = &mut nodes[j];
            node.u = u;
            node.b = b;
            if node.parent == NO_PARENT {
                break;
            }
            j = node.parent as usize;
        }
    }
}

/// The child of `node` with the largest u; among `t > 1` exact ties, the `pick(t) % t`-th.
fn best_child<'p, A: Copy>(
    node: NodeRef<'p, A>,
    pick: &mut impl FnMut(usize) -> usize,
) -> Option<NodeRef<'p, A>> {
    let best = node.children().map(|c| c.u()).fold(f64::NEG_INFINITY, f64::max);
    let is_best = |c: &NodeRef<'p, A>| c.u().total_cmp(&best).is_eq();
    let ties = node.children().filter(is_best).count();
    let chosen = if ties > 1 { pick(ties) % ties } else { 0 };
    node.children().filter(is_best).nth(chosen)
}

#[cfg(test)]
mod tests {
    #![allow(clippy::float_cmp)]

    use super::*;
    use crate::Budget;
    use mdp::Outcome;

    /// Two actions; action 1 pays `pay`, action 0 pays 0.5; terminal after `horizon` steps.
    struct Toy {
        pay: f64,
        horizon: u32,
    }

    impl DeterministicMdp for Toy {
        type State = u32;
        type Action = u8;
        fn actions(&self, _: &u32, out: &mut Vec<u8>) {
            out.extend([0, 1]);
        }
        fn step(&self, s: &mut u32, a: u8) -> Outcome {
            *s += 1;
            Outcome { reward: if a == 1 { self.pay } else { 0.5 }, terminal: *s >= self.horizon }
        }
    }

    fn planner(n: usize) -> PlannerFor<Toy> {
        Planner::new(PlannerConfig::new(0.5, Budget::Expansions(n))).expect("valid config")
    }

    #[test]
    fn first_expansion_creates_undiscounted_children_with_bonus() {
        let toy = Toy { pay: 1.0, horizon: 10 };
        let mut p = planner(1);
        let d = p.plan(&[Model::new(&toy, &0)]).expect("plans");
        let tree = p.tree();
        let children: Vec<_> =
            tree.root().expect("root").children().map(|c| (c.u(), c.b())).collect();
        // u = r (undiscounted first step), b = u + γ/(1 − γ) = u + 1.
        assert_eq!(children, [(0.5, 1.5), (1.0, 2.0)]);
        assert_eq!((d.action, d.u, d.b, d.depth, d.expansions, d.nodes), (1, 1.0, 2.0, 0, 1, 3));
        assert_eq!(d.sequence, [1]);
    }

    #[test]
    fn robust_values_take_the_minimum_over_models_at_leaves() {
        let (a, b) = (Toy { pay: 1.0, horizon: 10 }, Toy { pay: 0.0, horizon: 10 });
        let mut p = planner(1);
        let d = p.plan(&[Model::new(&a, &0), Model::new(&b, &0)]).expect("plans");
        let tree = p.tree();
        let risky = tree.node(2).expect("second child");
        assert_eq!(
            (risky.model_sum(0), risky.model_sum(1), risky.u()),
            (Some(1.0), Some(0.0), 0.0)
        );
        assert_eq!(d.action, 0);
    }

    #[test]
    fn absorbed_terminal_children_keep_no_bonus_and_stop_earning() {
        let toy = Toy { pay: 1.0, horizon: 1 };
        let config = PlannerConfig::new(0.5, Budget::Expansions(3))
            .with_terminal_leaves(TerminalLeaves::Absorb);
        let mut p = Planner::new(config).expect("valid");
        p.plan(&[Model::new(&toy, &0)]).expect("plans");
        let tree = p.tree();
        for node in tree.nodes().skip(1) {
            assert!(node.is_terminal());
            assert_eq!(node.u(), node.b());
        }
        // The best terminal leaf was expanded again: its children repeat its value.
        let grandchildren: Vec<_> =
            tree.node(2).expect("child").children().map(|c| c.u()).collect();
        assert_eq!(grandchildren, [1.0, 1.0]);
    }

    #[test]
    fn stepped_terminal_children_keep_no_bonus_and_earn_again() {
        let toy = Toy { pay: 1.0, horizon: 1 };
        let mut p = planner(2);
        assert_eq!(p.config().terminal_leaves, TerminalLeaves::Step);
        p.plan(&[Model::new(&toy, &0)]).expect("plans");
        let tree = p.tree();
        for node in tree.nodes().skip(1) {
            assert!(node.is_terminal());
            assert_eq!(node.u(), node.b());
        }
        // The best terminal leaf (u = 1) was stepped again: 1 + γ · 0.5 and 1 + γ · 1.
        let grandchildren: Vec<_> =
            tree.node(2).expect("child").children().map(|c| c.u()).collect();
        assert_eq!(grandchildren, [1.25, 1.5]);
    }

    #[test]
    fn skipping_terminal_leaves_stops_when_every_leaf_is_closed() {
        let toy = Toy { pay: 1.0, horizon: 2 };
        let config = PlannerConfig::new(0.5, Budget::Expansions(100))
            .with_terminal_leaves(TerminalLeaves::Skip);
        let mut p = Planner::new(config).expect("valid");
        let d = p.plan(&[Model::new(&toy, &0)]).expect("plans");
        // Root and its two children: the four grandchildren are terminal.
        assert_eq!((d.expansions, d.nodes, d.depth), (3, 7, 1));
        assert_eq!((d.u, d.b), (1.5, 1.5));
        assert_eq!(d.sequence, [1, 1]);
    }

    #[test]
    fn buffers_are_reused_across_decisions() {
        let toy = Toy { pay: 1.0, horizon: 100 };
        let mut p = planner(50);
        p.plan(&[Model::new(&toy, &0)]).expect("plans");
        let bytes = p.tree_bytes();
        p.plan(&[Model::new(&toy, &0)]).expect("plans");
        assert_eq!(p.tree_bytes(), bytes);
    }

    #[test]
    fn action_sets_may_differ_in_order_only() {
        assert!(same_action_set(&[1, 2, 3], &[3, 1, 2]));
        assert!(!same_action_set(&[1, 2, 3], &[1, 2]));
        assert!(!same_action_set(&[1, 2, 3], &[1, 2, 4]));
    }

    #[test]
    fn heap_candidates_prefer_larger_b_then_lower_index() {
        let mut heap = BinaryHeap::new();
        for (b, index) in [(1.0, 5), (2.0, 7), (2.0, 3), (0.5, 0)] {
            heap.push(Candidate { b, index });
        }
        let order: Vec<u32> = std::iter::from_fn(|| heap.pop().map(|c| c.index)).collect();
        assert_eq!(order, [3, 7, 5, 0]);
    }
}
