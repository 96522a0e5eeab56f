//! Interval-based Robust Control: the paper's Algorithm 2, generic over interval-predictable
//! systems.
//!
//! When the dynamics parameter θ is only known to lie in a continuous box Θ, the robust value
//! of a policy, v^r(π) = min over θ ∈ Θ of its return, cannot be computed by enumerating models.
//! IRC replaces it by a **surrogate**: predict an interval hull enclosing every state reachable
//! under π for *some* θ ∈ Θ, and sum the discounted *worst* reward over each predicted hull:
//!
//! ```text
//! v̂(π) = Σ_t γ^t min over s ∈ □S(t, s0, π) of r(s, π(s))  ≤  v^r(π)      (Property 1)
//! ```
//!
//! Algorithm 2 then searches for the policy with the best surrogate: evaluate each policy of a
//! set Π, update Π by policy search, return the best.
//!
//! The pieces:
//!
//! * [`IntervalSystem`]: a system that advances a hull under an action and returns a
//!   [`StepBound`] (reward lower bound over the hull, and whether some enclosed state may be
//!   terminal). Its one contract is soundness. [`FiniteActions`] adds a finite action set.
//! * [`HullPolicy`]: a policy that decides from the predicted hull and the time, so that every θ
//!   sees the same actions ([`ActionSequence`] is the open-loop case).
//! * [`evaluate`]: the surrogate objective, summed with downward rounding, so that Property 1
//!   holds bit for bit against a floating-point simulation.
//! * [`robust_control`]: Algorithm 2, the best policy a [`PolicySearch`] finds, robust over one
//!   or several initial hulls (the pieces of the uncertainty: the parts of a partition of Θ, or
//!   the members of a finite model set, each with its interval of parameters);
//!   [`PolicySet`] and [`SetSearch`]: Algorithm 2's evaluate-and-update loop over a set Π.
//! * Two searches: [`CrossEntropy`], the cross-entropy method over a [`PolicyFamily`] of
//!   parametrised policies, and [`OptimisticSearch`], optimistic planning over action sequences
//!   on the interval system (the `drop` planner with one model, which is what the authors ran).
//! * [`toy::UncertainGain`]: a scalar system with an uncertain gain whose exact robust value is
//!   known, to test all of the above.
//!
//! Nothing here knows about vehicles: the traffic world implements [`IntervalSystem`] elsewhere.
//!
//! # Example
//!
//! Push a point towards x* = 3 when the push's gain is only known to lie in \[0.8, 1.2\]:
//!
//! ```
//! use irc::toy::{Push, UncertainGain};
//! use irc::{OptimisticSearch, SurrogateConfig, evaluate, robust_control};
//! use interval::Interval;
//!
//! let system = UncertainGain::new(0.8, 1.2, 3.0, 2.0)?;
//! let start = Interval::point(0.0).expect("finite");
//! let mut search = OptimisticSearch::new(0.9, 200)?;
//! let found = robust_control(&system, &[start], &mut search)?;
//! let plan = found.policy.actions();
//! assert_eq!(plan[0], Push::Forward);
//!
//! // Property 1: the surrogate is below the exact robust return of the plan it found.
//! let exact = system.exact_robust_return(0.0, plan, 0.9);
//! let config = SurrogateConfig::new(0.9, plan.len())?;
//! let surrogate = evaluate(&system, &start, &found.policy, config)?.value;
//! assert!(surrogate <= exact);
//! # Ok::<(), irc::IrcError>(())
//! ```

#![cfg_attr(test, allow(clippy::float_cmp))]

/// The most elements a buffer is given up front from a user's size (a horizon, a population):
/// beyond it, buffers grow as they fill, so a huge setting costs only what it uses.
const PREALLOCATED: usize = 1024;

mod cem;
mod error;
mod optimistic;
mod search;
mod surrogate;
mod system;
pub mod toy;

pub use cem::{CemConfig, CrossEntropy, Parametrised, PolicyFamily};
pub use error::IrcError;
pub use optimistic::{IntervalMdp, OptimisticSearch};
pub use search::{PolicySearch, PolicySet, SearchOutcome, SetSearch, robust_control, robust_value};
pub use surrogate::{Evaluation, SurrogateConfig, evaluate, evaluate_into};
pub use system::{ActionSequence, FiniteActions, HullPolicy, IntervalSystem, StepBound};
