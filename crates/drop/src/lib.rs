//! Deterministic Robust Optimistic Planning (DROP, Algorithm 1 of Leurent et al. 2018), with
//! optimistic planning for deterministic systems (OPD, Hren & Munos 2008) as its one-model case.
//!
//! # The idea
//!
//! The dynamics are uncertain but known to be one of M deterministic **models** (each an MDP and
//! a current state, see [`Model`]). The planner grows one look-ahead tree over action sequences
//! and simulates every node under all M models. Every node therefore carries M discounted reward
//! sums, one per model, along the path from the root:
//!
//! * a child at depth d adds `γ^(d−1) · r` to its parent's sum (the first transition is
//!   undiscounted, as in rl-agents);
//! * the **robust u-value** of a leaf is the *worst* model's sum, `u = min_m sum_m`;
//! * its **robust b-value** adds to each model's sum the largest return still possible,
//!   `γ^d / (1 − γ)` since rewards lie in \[0, 1\], or nothing for a model in which the path is
//!   already terminal, and takes the worst: `b = min_m (sum_m + bonus_m)`;
//! * an internal node takes the max of its children's u and b ("max back-ups", done along the
//!   path to the root after each expansion).
//!
//! The minimum over models is taken **only at leaves**, over whole paths: the worst model is
//! chosen after the action sequence is fixed, as in the robust objective
//! `max_π min_m R^m_π`. Taking the min of per-model backed-up values instead (`min_m u^m_i`)
//! is wrong (the paper's Remark; `tests/it/remark.rs` has the counterexample). With these
//! values and absorbing terminal states, `u_i ≤ v_i ≤ b_i` for every node, where `v_i` is the
//! exact robust value of the best continuation of `i`; u only grows and b only shrinks as the
//! tree grows (see [Terminal states](#terminal-states) for the authors' rule, the default).
//!
//! Each round expands the leaf with the largest robust b-value; when the budget is spent, the
//! planner plays the root child with the largest robust u-value. With absorbing terminals, its
//! simple regret `v − v_a` is at most `γ^{d_n} / (1 − γ)`, `d_n` the largest depth of an
//! expanded node.
//!
//! With M = 1 every min is over one value, and the planner is exactly OPD.
//!
//! # Example
//!
//! Two roads: `Safe` pays 0.6 per step under every hypothesis, `Risky` pays 1 if the other
//! drivers yield and 0 if they do not. OPD with the optimistic hypothesis alone takes the risk;
//! DROP with both hypotheses does not.
//!
//! ```
//! use drop::{Budget, Model, Planner, PlannerConfig};
//! use mdp::{DeterministicMdp, Outcome};
//!
//! #[derive(Clone, Copy, Debug, PartialEq, Eq)]
//! enum Road { Safe, Risky }
//!
//! struct Drivers { yield_to_us: bool }
//!
//! impl DeterministicMdp for Drivers {
//!     type State = ();
//!     type Action = Road;
//!     fn actions(&self, _: &(), out: &mut Vec<Road>) {
//!         out.extend([Road::Safe, Road::Risky]);
//!     }
//!     fn step(&self, _: &mut (), road: Road) -> Outcome {
//!         let reward = match road {
//!             Road::Safe => 0.6,
//!             Road::Risky if self.yield_to_us => 1.0,
//!             Road::Risky => 0.0,
//!         };
//!         Outcome { reward, terminal: false }
//!     }
//! }
//!
//! let (polite, rude) = (Drivers { yield_to_us: true }, Drivers { yield_to_us: false });
//! // The authors' budget 50 with 5 actions is 10 expansions; here 2 actions, 20 expansions.
//! let config = PlannerConfig::new(0.9, Budget::Authors { budget: 40, n_actions: 2 });
//! let mut planner = Planner::new(config)?;
//!
//! let opd = planner.plan(&[Model::new(&polite, &())])?;
//! assert_eq!(opd.action, Road::Risky);
//!
//! let robust = planner.plan(&[Model::new(&polite, &()), Model::new(&rude, &())])?;
//! assert_eq!(robust.action, Road::Safe);
//! assert_eq!(robust.expansions, 20);
//! // The robust value of always driving safely is 0.6 / (1 − 0.9) = 6: it lies in [u, b].
//! assert!(robust.u <= 6.0 && 6.0 <= robust.b);
//! assert_eq!(robust.sequence[0], Road::Safe);
//!
//! // The tree can be inspected after planning.
//! let tree = planner.tree();
//! assert_eq!(tree.len(), robust.nodes);
//! let deepest = tree.nodes().max_by_key(|n| n.depth()).expect("non-empty");
//! assert_eq!(deepest.path().len(), deepest.depth());
//! # Ok::<(), drop::PlanError>(())
//! ```
//!
//! # Budget
//!
//! [`Budget::Expansions`]`(n)` allows n expansions, the root's included; one expansion costs
//! K × M transitions. [`Budget::Authors`] converts rl-agents' `budget` the way they do,
//! `budget / n_actions` with integer division and `n_actions` the size of the action space
//! (5 in the roundabout experiment: budget 50 → 10 expansions, 75 → 15, 100 → 20).
//!
//! # Tie-breaking (deterministic)
//!
//! * **Expansion:** among leaves with the largest b, the **oldest** (lowest node index) is
//!   expanded. This is the authors' rule: their leaves list starts as `[root]`, loses the
//!   expanded leaf and gains its children at the end in action order, and Python's `max` returns
//!   its first maximiser; since children get the next free indices, that list is always sorted by
//!   index. [`LeafSelection::Heap`] (default, O(log L)) and [`LeafSelection::Scan`] (the
//!   authors' literal list scan, O(L)) implement the same rule and grow identical trees.
//! * **Children order** is the order in which the MDP lists its actions (rl-agents' DROP lists
//!   them in ascending action index, its OPD in the environment's order).
//! * **Returned action and best sequence:** at each level, the child with the largest u; among
//!   exact ties, the first in action order. [`Planner::decide_with`] takes any other rule, for
//!   instance a seeded random choice like the authors'.
//!
//! # Terminal states
//!
//! A node terminal in a model gets no optimism bonus from it (`b = u` under that model, as in
//! rl-agents). What happens below it is [`TerminalLeaves`]:
//!
//! * [`TerminalLeaves::Step`] (default, the authors' rule and the one Table 1 uses): a terminal
//!   state is expanded like any other. A terminal leaf with the largest b is expanded, its
//!   children are stepped by the MDP from the terminal state and earn the rewards it reports.
//!   Then `u ≤ v⁺` (the robust value when every reward past a terminal state counts), `v ≤ b`
//!   (the robust value with absorbing terminals) and u only grows; b may grow, and `u ≤ v ≤ b`
//!   and the regret bound no longer hold.
//! * [`TerminalLeaves::Absorb`]: a model is absorbing once terminal, it is not stepped further
//!   and earns nothing more, so `u ≤ v ≤ b` holds whatever the MDP would report past a terminal
//!   state. A leaf terminal in every model is still expanded, its children repeating its value.
//! * [`TerminalLeaves::Skip`]: absorbing, and a leaf terminal in every model is never expanded.
//!
//! The regret bound holds for both absorbing rules: if a closed leaf has the largest b, then
//! the root's b equals its u and the returned action is exactly optimal.
//!
//! # Cost and memory
//!
//! Nodes live in an append-only arena (a `Vec` with `u32` index links; siblings are
//! contiguous). The M per-model states, path sums and terminal flags of node `i` sit at
//! `i * M .. (i + 1) * M` in flat vectors; a node's states are dropped once it is expanded (its
//! last child takes them over instead of cloning). One expansion costs K × M transitions plus
//! O(depth × K) back-up and an O(log L) heap update. The [`Planner`] keeps its buffers between
//! decisions. `benches/planner.rs` measures time per expansion and bytes per node.
//!
//! # Errors
//!
//! [`PlanError`] reports zero models, zero budgets, γ outside (0, 1), models whose action sets
//! differ (at the root or deeper), non-terminal states without actions and rewards outside
//! \[0, 1\], each naming the offending value.

mod config;
mod error;
mod planner;
mod tree;

pub use config::{Budget, LeafSelection, PlannerConfig, TerminalLeaves};
pub use error::PlanError;
pub use planner::{Decision, Model, Planner, PlannerFor, discount};
pub use tree::{NodeRef, Tree};
