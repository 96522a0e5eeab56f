//! Shared test fixtures: random finite deterministic MDPs, brute-force robust values and a naive
//! reference implementation of OPD/DROP written independently of the crate.

use drop::{Model, TerminalLeaves};
use mdp::{DeterministicMdp, Outcome};
use proptest::prelude::*;

/// Rounding tolerance for comparing sums that are mathematically ordered but computed with
/// different roundings (b-values add the bonus to the sums, brute force does not).
pub(crate) const TOL: f64 = 1e-12;

/// A finite-horizon deterministic MDP on a complete K-ary tree of depth `horizon`.
///
/// The state is a node of that tree (children of node `i` are `i * K + 1 + a`). The transition
/// into node `j` pays `rewards[j]` and is terminal if `terminal[j]` (or, with
/// `terminal_at_horizon`, if `j` is at depth `horizon`). Past the horizon every transition pays 0,
/// so exact robust values are brute-forced over action sequences of length `horizon`.
#[derive(Clone, Debug)]
pub(crate) struct TableMdp {
    pub(crate) k: usize,
    pub(crate) horizon: usize,
    pub(crate) rewards: Vec<f64>,
    pub(crate) terminal: Vec<bool>,
    pub(crate) terminal_at_horizon: bool,
}

/// A node of the K-ary tree, and the depth (which keeps counting past the horizon).
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub(crate) struct Pos {
    pub(crate) index: usize,
    pub(crate) depth: usize,
}

impl DeterministicMdp for TableMdp {
    type State = Pos;
    type Action = usize;

    fn actions(&self, _state: &Pos, out: &mut Vec<usize>) {
        out.extend(0..self.k);
    }

    fn step(&self, state: &mut Pos, action: usize) -> Outcome {
        state.depth += 1;
        if state.depth > self.horizon {
            return Outcome { reward: 0.0, terminal: self.terminal_at_horizon };
        }
        state.index = state.index * self.k + 1 + action;
        let at_horizon = self.terminal_at_horizon && state.depth == self.horizon;
        Outcome {
            reward: self.rewards[state.index],
            terminal: self.terminal[state.index] || at_horizon,
        }
    }
}

/// Number of nodes of the complete K-ary tree of depth `d`.
pub(crate) fn table_size(k: usize, d: usize) -> usize {
    (0..=d).map(|i| k.pow(i as u32)).sum()
}

/// Number of nodes above depth `d`: the expansions needed to grow the full tree to depth `d`.
pub(crate) fn internal_size(k: usize, d: usize) -> usize {
    table_size(k, d) - k.pow(d as u32)
}

/// Deepest horizon per branching factor that keeps brute force cheap.
pub(crate) fn max_horizon(k: usize) -> usize {
    match k {
        2 => 8,
        3 => 6,
        4 => 5,
        _ => 4,
    }
}

/// One random planning problem: M models over the same K-ary action tree.
#[derive(Clone, Debug)]
pub(crate) struct Case {
    pub(crate) k: usize,
    pub(crate) horizon: usize,
    pub(crate) gamma: f64,
    pub(crate) budget: usize,
    pub(crate) mdps: Vec<TableMdp>,
    pub(crate) terminal_leaves: TerminalLeaves,
}

impl Case {
    pub(crate) fn models(&self) -> Vec<Model<'_, TableMdp>> {
        self.mdps.iter().map(|mdp| Model::new(mdp, &ROOT)).collect()
    }
}

pub(crate) static ROOT: Pos = Pos { index: 0, depth: 0 };

fn rewards(n: usize) -> impl Strategy<Value = Vec<f64>> {
    prop_oneof![
        // Few distinct values: many ties, which exercise the tie-breaking rules.
        proptest::collection::vec((0u8..=4).prop_map(|x| f64::from(x) / 4.0), n),
        proptest::collection::vec(0.0..=1.0f64, n),
    ]
}

fn terminals(n: usize) -> impl Strategy<Value = Vec<bool>> {
    prop_oneof![
        proptest::collection::vec(Just(false), n),
        proptest::collection::vec(proptest::bool::weighted(0.05), n),
        proptest::collection::vec(proptest::bool::weighted(0.25), n),
    ]
}

/// Random cases with 1..=`max_models` models and a budget of 1..=`max_budget` expansions.
pub(crate) fn cases(max_models: usize, max_budget: usize) -> impl Strategy<Value = Case> {
    (2usize..=5)
        .prop_flat_map(move |k| (Just(k), 1..=max_horizon(k), 1..=max_models, any::<bool>()))
        .prop_flat_map(move |(k, horizon, m, terminal_at_horizon)| {
            let n = table_size(k, horizon);
            let model = (rewards(n), terminals(n)).prop_map(move |(rewards, terminal)| TableMdp {
                k,
                horizon,
                rewards,
                terminal,
                terminal_at_horizon,
            });
            (
                proptest::collection::vec(model, m),
                prop_oneof![Just(0.5), Just(0.8), Just(0.9), 0.05..0.99f64],
                1..=max_budget,
                prop_oneof![
                    Just(TerminalLeaves::Step),
                    Just(TerminalLeaves::Absorb),
                    Just(TerminalLeaves::Skip)
                ],
            )
                .prop_map(move |(mdps, gamma, budget, terminal_leaves)| Case {
                    k,
                    horizon,
                    gamma,
                    budget,
                    mdps,
                    terminal_leaves,
                })
        })
}

/// Per-model sums and terminal flags after following `path` from the root, with absorbing
/// terminals (a terminal model is not stepped again) or, if not `absorbing`, stepping every model
/// at every step (the flag is then the last transition's).
fn follow(case: &Case, path: &[usize], absorbing: bool) -> (Vec<Pos>, Vec<f64>, Vec<bool>) {
    let m = case.mdps.len();
    let (mut states, mut sums, mut terms) = (vec![ROOT.clone(); m], vec![0.0; m], vec![false; m]);
    for (t, &a) in path.iter().enumerate() {
        advance(case, t, a, &mut states, &mut sums, &mut terms, absorbing);
    }
    (states, sums, terms)
}

fn advance(
    case: &Case,
    t: usize,
    a: usize,
    states: &mut [Pos],
    sums: &mut [f64],
    terms: &mut [bool],
    absorbing: bool,
) {
    let discount = drop::discount(case.gamma, t);
    for (i, mdp) in case.mdps.iter().enumerate() {
        if !(terms[i] && absorbing) {
            let outcome = mdp.step(&mut states[i], a);
            sums[i] += discount * outcome.reward;
            terms[i] = outcome.terminal;
        }
    }
}

fn min(values: &[f64]) -> f64 {
    values.iter().copied().fold(f64::INFINITY, f64::min)
}

/// The exact robust value `v` of the node `path` with absorbing terminals: the max over all
/// continuations of the min over models of the discounted return, by brute force over action
/// sequences up to the horizon.
pub(crate) fn exact_value(case: &Case, path: &[usize]) -> f64 {
    let (states, sums, terms) = follow(case, path, true);
    best(case, path.len(), &states, &sums, &terms, true)
}

/// The exact robust value `v⁺` of the node `path` when every model is stepped past its terminal
/// states and every reward counts ([`TerminalLeaves::Step`]'s sums). Past the horizon every
/// transition pays 0, so the horizon still bounds the search.
pub(crate) fn stepped_value(case: &Case, path: &[usize]) -> f64 {
    let (states, sums, terms) = follow(case, path, false);
    best(case, path.len(), &states, &sums, &terms, false)
}

fn best(
    case: &Case,
    depth: usize,
    states: &[Pos],
    sums: &[f64],
    terms: &[bool],
    absorbing: bool,
) -> f64 {
    if depth >= case.horizon || (absorbing && terms.iter().all(|&t| t)) {
        return min(sums);
    }
    (0..case.k)
        .map(|a| {
            let (mut s, mut u, mut t) = (states.to_vec(), sums.to_vec(), terms.to_vec());
            advance(case, depth, a, &mut s, &mut u, &mut t, absorbing);
            best(case, depth + 1, &s, &u, &t, absorbing)
        })
        .fold(f64::NEG_INFINITY, f64::max)
}

/// What the naive reference planner decided.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Reference {
    pub(crate) action: usize,
    pub(crate) u: f64,
    pub(crate) b: f64,
    pub(crate) depth: usize,
    pub(crate) expansions: usize,
    /// The leaves list at the end, in list order.
    pub(crate) leaves: Vec<Vec<usize>>,
}

/// The authors' algorithm written as naively as possible: a list of leaves as action sequences,
/// every value recomputed from scratch by simulating each path, the first maximiser of b in list
/// order expanded, children appended in action order, and the first root action with the largest
/// backed-up u returned (the u of a subtree is the max of its leaves' u).
pub(crate) fn reference_plan(case: &Case) -> Reference {
    let absorbing = case.terminal_leaves.is_absorbing();
    let values = |path: &[usize]| {
        let (_, sums, terms) = follow(case, path, absorbing);
        let bonus = drop::discount(case.gamma, path.len()) / (1.0 - case.gamma);
        let u = min(&sums);
        let b = min(&sums
            .iter()
            .zip(&terms)
            .map(|(&s, &t)| if t { s } else { s + bonus })
            .collect::<Vec<_>>());
        (u, b, terms.iter().all(|&t| t))
    };
    let mut leaves: Vec<Vec<usize>> = vec![Vec::new()];
    let (mut expansions, mut depth) = (0, 0);
    while expansions < case.budget {
        let mut chosen: Option<(usize, f64)> = None;
        for (position, path) in leaves.iter().enumerate() {
            let (_, b, terminal) = values(path);
            if terminal && case.terminal_leaves == TerminalLeaves::Skip {
                continue;
            }
            if chosen.is_none_or(|(_, best)| b > best) {
                chosen = Some((position, b));
            }
        }
        let Some((position, _)) = chosen else { break };
        let path = leaves.remove(position);
        depth = depth.max(path.len());
        expansions += 1;
        for a in 0..case.k {
            let mut child = path.clone();
            child.push(a);
            leaves.push(child);
        }
    }
    let subtree_u = |a: usize| {
        leaves.iter().filter(|p| p[0] == a).map(|p| values(p).0).fold(f64::NEG_INFINITY, f64::max)
    };
    let mut action = 0;
    for a in 1..case.k {
        if subtree_u(a) > subtree_u(action) {
            action = a;
        }
    }
    let u = leaves.iter().map(|p| values(p).0).fold(f64::NEG_INFINITY, f64::max);
    let b = leaves.iter().map(|p| values(p).1).fold(f64::NEG_INFINITY, f64::max);
    Reference { action, u, b, depth, expansions, leaves }
}
