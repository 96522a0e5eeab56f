//! Shared test systems and strategies.

use interval::Interval;
use irc::toy::{Push, UncertainGain};
use irc::{FiniteActions, HullPolicy, IntervalSystem, PolicyFamily, StepBound};
use proptest::prelude::*;

/// An uncertain-gain system with random box, target and tolerance.
pub(crate) fn systems() -> impl Strategy<Value = UncertainGain> {
    (0.05..2.0_f64, 0.0..1.5_f64, -5.0..5.0_f64, 0.2..4.0_f64).prop_map(
        |(lo, extra, target, tol)| {
            UncertainGain::new(lo, lo + extra, target, tol).expect("valid by construction")
        },
    )
}

pub(crate) fn pushes(max_len: usize) -> impl Strategy<Value = Vec<Push>> {
    prop::collection::vec(prop::sample::select(Push::ALL.to_vec()), 1..=max_len)
}

/// A θ in the box: a vertex (often) or an interior point.
pub(crate) fn theta_in(gain: Interval, pick: u8, frac: f64) -> f64 {
    match pick % 4 {
        0 => gain.lo(),
        1 => gain.hi(),
        _ => gain.lo() + frac * (gain.hi() - gain.lo()),
    }
    .clamp(gain.lo(), gain.hi())
}

/// A hull-feedback policy family for the toy: push towards x* from the hull's midpoint, with a
/// dead zone: u = sign(w0 + w1 · (x* − mid)) if |·| > 0.5, else hold.
#[derive(Debug)]
pub(crate) struct TowardsTarget {
    pub(crate) target: f64,
}

impl PolicyFamily<UncertainGain> for TowardsTarget {
    fn dim(&self) -> usize {
        2
    }

    fn act(&self, params: &[f64], hull: &Interval, _t: usize) -> Push {
        let s = params[0] + params[1] * (self.target - hull.mid());
        if s > 0.5 {
            Push::Forward
        } else if s < -0.5 {
            Push::Back
        } else {
            Push::Hold
        }
    }
}

/// The action sequence a hull policy produces over `horizon` steps (what every θ sees).
pub(crate) fn induced_actions<S, P>(
    system: &S,
    initial: &S::Hull,
    policy: &P,
    horizon: usize,
) -> Vec<S::Action>
where
    S: IntervalSystem,
    P: HullPolicy<S>,
{
    let mut hull = initial.clone();
    (0..horizon)
        .map(|t| {
            let a = policy.act(&hull, t);
            system.predict(&mut hull, a);
            a
        })
        .collect()
}

/// The toy with a finite horizon: every hull is terminal after `horizon` steps, so exact
/// optima over sequences can be found by brute force.
pub(crate) struct Finite {
    pub(crate) inner: UncertainGain,
    pub(crate) horizon: usize,
}

impl IntervalSystem for Finite {
    type Hull = (Interval, usize);
    type Action = Push;

    fn predict(&self, hull: &mut (Interval, usize), action: Push) -> StepBound {
        let bound = self.inner.predict(&mut hull.0, action);
        hull.1 += 1;
        StepBound { reward_lower: bound.reward_lower, maybe_terminal: hull.1 >= self.horizon }
    }
}

impl FiniteActions for Finite {
    fn actions(&self, _hull: &(Interval, usize), out: &mut Vec<Push>) {
        out.extend(Push::ALL);
    }
}

/// Every push sequence of length `len`, in lexicographic order of `Push::ALL`.
pub(crate) fn all_sequences(len: usize) -> Vec<Vec<Push>> {
    let mut out = vec![Vec::new()];
    for _ in 0..len {
        out = out
            .into_iter()
            .flat_map(|s| {
                Push::ALL.into_iter().map(move |p| {
                    let mut s = s.clone();
                    s.push(p);
                    s
                })
            })
            .collect();
    }
    out
}

/// The toy with its gain carried in the hull, `(gain, x)`, so that the parts of a partition of
/// Θ are initial hulls of one system.
#[derive(Debug)]
pub(crate) struct GainInHull {
    pub(crate) toy: UncertainGain,
}

impl IntervalSystem for GainInHull {
    type Hull = (Interval, Interval);
    type Action = Push;

    fn predict(&self, hull: &mut (Interval, Interval), action: Push) -> StepBound {
        hull.1 += hull.0 * action.input();
        StepBound { reward_lower: self.toy.reward_lower(hull.1), maybe_terminal: false }
    }
}

impl FiniteActions for GainInHull {
    fn actions(&self, _hull: &(Interval, Interval), out: &mut Vec<Push>) {
        out.extend(Push::ALL);
    }
}

/// `gain` cut into `parts` intervals covering it (adjacent parts share a bound).
pub(crate) fn partition(gain: Interval, parts: usize) -> Vec<Interval> {
    let (lo, hi) = gain.bounds();
    let at = |k: usize| {
        if k == parts { hi } else { (lo + (hi - lo) * (k as f64 / parts as f64)).clamp(lo, hi) }
    };
    (0..parts).map(|k| Interval::new(at(k), at(k + 1)).expect("ordered")).collect()
}
