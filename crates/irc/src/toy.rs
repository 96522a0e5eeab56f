//! A small system with an uncertain gain, where the exact robust value is known.
//!
//! The state is a scalar position x; the action pushes it by θ·u with u ∈ {−1, 0, +1} and an
//! unknown constant gain θ ∈ \[θ̲, θ̄\] (θ̲ > 0):
//!
//! ```text
//! x_{t+1} = x_t + θ u_t,        r(x) = max(0, 1 − |x − x*| / tol) ∈ [0, 1]
//! ```
//!
//! The reward of a transition is r at the state it reaches. Under an open-loop sequence,
//! x_t = x_0 + θ S_t with S_t the sum of the first t pushes, so the return is piecewise linear in
//! θ and its minimum over the box is attained at a bound or a breakpoint (where x_t crosses
//! x* − tol, x* or x* + tol): [`UncertainGain::exact_robust_return`] evaluates exactly those
//! candidates. The interval predictor is the region-based one, `[x] ← [x] + [θ]·u`, sound under
//! outward rounding; the reward lower bound over `[x]` is taken at its farthest point from x*.

use interval::Interval;

use crate::{FiniteActions, IntervalSystem, IrcError, StepBound};

/// A push: the sign of the control input.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Push {
    /// u = −1.
    Back,
    /// u = 0.
    Hold,
    /// u = +1.
    Forward,
}

impl Push {
    /// All pushes, in the order the system offers them.
    pub const ALL: [Self; 3] = [Self::Back, Self::Hold, Self::Forward];

    /// The control input u.
    pub fn input(self) -> f64 {
        match self {
            Self::Back => -1.0,
            Self::Hold => 0.0,
            Self::Forward => 1.0,
        }
    }
}

/// The uncertain-gain system. See the [module documentation](self).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UncertainGain {
    gain: Interval,
    target: f64,
    tolerance: f64,
}

impl UncertainGain {
    /// A system with gain box `[gain_lo, gain_hi]` (0 < lo ≤ hi), target x* and tolerance tol > 0.
    ///
    /// # Errors
    /// [`IrcError::InvalidSetting`] naming the offending value.
    pub fn new(gain_lo: f64, gain_hi: f64, target: f64, tolerance: f64) -> Result<Self, IrcError> {
        let bad = |field, value: f64, expected| {
            Err(IrcError::InvalidSetting { field, value: value.to_string(), expected })
        };
        if !(gain_lo > 0.0 && gain_lo.is_finite()) {
            return bad("gain_lo", gain_lo, "a finite value > 0");
        }
        if !(gain_hi >= gain_lo && gain_hi.is_finite()) {
            return bad("gain_hi", gain_hi, "a finite value ≥ gain_lo");
        }
        if !target.is_finite() {
            return bad("target", target, "a finite value");
        }
        if !(tolerance > 0.0 && tolerance.is_finite()) {
            return bad("tolerance", tolerance, "a finite value > 0");
        }
        let gain = Interval::new(gain_lo, gain_hi).map_err(|_| IrcError::InvalidSetting {
            field: "gain",
            value: format!("[{gain_lo}, {gain_hi}]"),
            expected: "a valid interval",
        })?;
        Ok(Self { gain, target, tolerance })
    }

    /// The gain box Θ.
    pub fn gain(&self) -> Interval {
        self.gain
    }

    /// The reward at position `x` (a point evaluation, in \[0, 1\]).
    pub fn reward(&self, x: f64) -> f64 {
        (1.0 - (x - self.target).abs() / self.tolerance).max(0.0)
    }

    /// The point dynamics under a known gain `theta`.
    pub fn step_point(theta: f64, x: f64, push: Push) -> f64 {
        x + theta * push.input()
    }

    /// The return Σ_t γ^t r(x_{t+1}) of `pushes` from `x0` under gain `theta` (first reward
    /// undiscounted), simulated in floating point exactly as a trajectory would be.
    pub fn return_under(&self, theta: f64, x0: f64, pushes: &[Push], gamma: f64) -> f64 {
        let (mut x, mut value, mut discount) = (x0, 0.0, 1.0);
        for &p in pushes {
            x = Self::step_point(theta, x, p);
            value += discount * self.reward(x);
            discount *= gamma;
        }
        value
    }

    /// The exact robust return min over θ ∈ Θ of [`return_under`](Self::return_under): the
    /// return is piecewise linear in θ, so the minimum is among the bounds of Θ and the
    /// breakpoints where some x_t crosses x* − tol, x* or x* + tol.
    pub fn exact_robust_return(&self, x0: f64, pushes: &[Push], gamma: f64) -> f64 {
        let (lo, hi) = self.gain.bounds();
        let mut candidates = vec![lo, hi];
        let mut sum = 0.0;
        for &p in pushes {
            sum += p.input();
            if sum != 0.0 {
                for c in [self.target - self.tolerance, self.target, self.target + self.tolerance] {
                    let theta = (c - x0) / sum;
                    if theta > lo && theta < hi {
                        candidates.push(theta);
                    }
                }
            }
        }
        candidates
            .into_iter()
            .map(|t| self.return_under(t, x0, pushes, gamma))
            .fold(f64::INFINITY, f64::min)
    }

    /// A rigorous lower bound of the reward over every position in `x`.
    pub fn reward_lower(&self, x: Interval) -> f64 {
        // The farthest point of [x] from x*, rounded up, then 1 − d / tol rounded down.
        let far = (x.lo() - self.target).abs().max((x.hi() - self.target).abs()).next_up();
        let ratio = (far / self.tolerance).next_up();
        (1.0_f64 - ratio).next_down().max(0.0)
    }
}

impl IntervalSystem for UncertainGain {
    type Hull = Interval;
    type Action = Push;

    fn predict(&self, hull: &mut Interval, action: Push) -> StepBound {
        *hull += self.gain * action.input();
        StepBound { reward_lower: self.reward_lower(*hull), maybe_terminal: false }
    }
}

impl FiniteActions for UncertainGain {
    fn actions(&self, _hull: &Interval, out: &mut Vec<Push>) {
        out.extend(Push::ALL);
    }
}
