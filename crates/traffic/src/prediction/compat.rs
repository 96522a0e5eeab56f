//! The compatibility observer: highway-env's `partial_observer_step` ("partial" mode, spec
//! §12.2; 2018 differences in §14), in plain round-to-nearest arithmetic on raw bound pairs
//! that may invert, with the paper's p/n product and cos/sin rules.
//!
//! Not an enclosure (see the module docs of `prediction`): it propagates only the two corner
//! boxes, uses the linearised heading model and the paper's cos/sin rules, and measures the
//! lane geometry at the nominal state.

use std::f64::consts::PI;

use glam::DVec2;
use interval::{n, p};

use super::interval_scene::{FramePredictor, IntervalScene, VehicleModel};
use super::lpv::{LpvInputs, LpvPair};
use super::{FrameDecision, StateBounds};
use crate::lane::{Lane, wrap_to_pi};
use crate::profile::{DriverParams, ParamBox, Profile};
use crate::vehicle::{LENGTH, Vehicle};

/// A raw bound pair `[lo, hi]` (may be inverted).
type Pair = [f64; 2];

/// The appendix product of two pairs.
fn product(a: Pair, b: Pair) -> Pair {
    [
        p(a[0]) * p(b[0]) - p(a[1]) * n(b[0]) - n(a[0]) * p(b[1]) + n(a[1]) * n(b[1]),
        p(a[1]) * p(b[1]) - p(a[0]) * n(b[1]) - n(a[1]) * p(b[0]) + n(a[0]) * n(b[0]),
    ]
}

/// The appendix product of an interval vector of parameters with an interval vector of
/// features (`np.dot` of the p/n parts, summed left to right).
fn dot_product<const N: usize>(theta: ([f64; N], [f64; N]), phi: ([f64; N], [f64; N])) -> Pair {
    let (tl, th) = theta;
    let (fl, fh) = phi;
    let dot = |f: fn(f64) -> f64, a: &[f64; N], g: fn(f64) -> f64, b: &[f64; N]| {
        a.iter().zip(b).fold(0.0, |acc, (x, y)| acc + f(*x) * g(*y))
    };
    [
        dot(p, &tl, p, &fl) - dot(p, &th, n, &fl) - dot(n, &tl, p, &fh) + dot(n, &th, n, &fh),
        dot(p, &th, p, &fh) - dot(p, &tl, n, &fh) - dot(n, &th, p, &fl) + dot(n, &tl, n, &fl),
    ]
}

/// highway-env's `integrator_interval(x, k)`: a face-wise bound of `−k·x`.
fn integrator(x: Pair, k: Pair) -> Pair {
    let gain = if x[0] >= 0.0 {
        [-k[1], -k[0]]
    } else if x[1] <= 0.0 {
        [-k[0], -k[1]]
    } else {
        [-k[0], -k[0]]
    };
    [gain[0] * x[0], gain[1] * x[1]]
}

/// The paper's cos rule (no wrapping: only 0 and π are looked at).
fn paper_cos(psi: Pair) -> Pair {
    let within = |c: f64| psi[0] <= c && c <= psi[1];
    let (c0, c1) = (psi[0].cos(), psi[1].cos());
    [if within(PI) { -1.0 } else { c0.min(c1) }, if within(0.0) { 1.0 } else { c0.max(c1) }]
}

/// The paper's sin rule (only ±π/2 are looked at).
fn paper_sin(psi: Pair) -> Pair {
    let within = |c: f64| psi[0] <= c && c <= psi[1];
    let (s0, s1) = (psi[0].sin(), psi[1].sin());
    [
        if within(-PI / 2.0) { -1.0 } else { s0.min(s1) },
        if within(PI / 2.0) { 1.0 } else { s0.max(s1) },
    ]
}

/// Corners of a position box in highway-env's order.
fn corners(b: &StateBounds) -> [DVec2; 4] {
    [
        DVec2::new(b.x[0], b.y[0]),
        DVec2::new(b.x[0], b.y[1]),
        DVec2::new(b.x[1], b.y[0]),
        DVec2::new(b.x[1], b.y[1]),
    ]
}

/// `interval_absolute_to_local`: min/max of the corners' local coordinates.
pub(crate) fn absolute_to_local(b: &StateBounds, lane: &Lane) -> (Pair, Pair) {
    let mut s = [f64::INFINITY, f64::NEG_INFINITY];
    let mut r = s;
    for c in corners(b) {
        let (cs, cr) = lane.local_coordinates(c);
        s = [s[0].min(cs), s[1].max(cs)];
        r = [r[0].min(cr), r[1].max(cr)];
    }
    (s, r)
}

/// What the observer step of one corner clone reads from the road.
pub(crate) struct ObserverInputs<'a> {
    /// The nominal vehicle (position, speed, lanes, target speed).
    pub(crate) nominal: &'a Vehicle,
    /// Its current lane.
    pub(crate) lane: &'a Lane,
    /// The lane it follows.
    pub(crate) target: &'a Lane,
    /// The front vehicle's bounds (its interval, or a point box), if any.
    pub(crate) front: Option<StateBounds>,
    /// Parameter box.
    pub(crate) theta: &'a ParamBox,
    /// Its constants.
    pub(crate) params: &'a DriverParams,
}

/// `observer_step(dt)` of one clone whose state bounds are `b`.
fn observer_step(
    b: &StateBounds,
    input: &ObserverInputs<'_>,
    dt: f64,
    profile: Profile,
) -> StateBounds {
    let nominal = input.nominal;
    let theta = input.theta;
    let v = b.speed;
    // Acceleration features (columns 0, 1, 2; rows lo, hi).
    let mut phi_a = ([0.0; 3], [0.0; 3]);
    if let Some(front) = &input.front {
        let dv = [front.speed[0] - v[1], front.speed[1] - v[0]];
        phi_a.0[1] = dv[0].min(0.0);
        phi_a.1[1] = dv[1].min(0.0);
        let lane_psi = input.lane.heading_at(input.lane.local_coordinates(nominal.position).0);
        let u = DVec2::new(lane_psi.cos(), lane_psi.sin());
        let diff = StateBounds {
            x: [front.x[0] - b.x[1], front.x[1] - b.x[0]],
            y: [front.y[0] - b.y[1], front.y[1] - b.y[0]],
            ..*b
        };
        let mut d = [f64::INFINITY, f64::NEG_INFINITY];
        for c in corners(&diff) {
            let x = c.x * u.x + c.y * u.y;
            d = [d[0].min(x), d[1].max(x)];
        }
        let p = input.params;
        let d_safe = match profile {
            Profile::V1_12 => {
                [p.distance_wanted + p.time_wanted * v[0], p.distance_wanted + p.time_wanted * v[1]]
            }
            Profile::V2018 => [
                p.distance_wanted + LENGTH + p.time_wanted * v[0],
                p.distance_wanted + LENGTH + p.time_wanted * v[1],
            ],
        };
        phi_a.0[2] = (d[0] - d_safe[1]).min(0.0);
        phi_a.1[2] = (d[1] - d_safe[0]).min(0.0);
    }
    // Steering features on the followed (target) lane.
    let c = profile.control();
    let target = input.target;
    let pursuit = target.local_coordinates(nominal.position).0 + nominal.speed * c.pursuit_tau;
    let lane_psi = target.heading_at(pursuit);
    let (_, lateral) = absolute_to_local(b, target);
    let lateral = [-lateral[1], -lateral[0]];
    let inv_v = [1.0 / v[1], 1.0 / v[0]];
    let f1 = product(lateral, inv_v);
    let phi_b = ([0.0, f1[0]], [0.0, f1[1]]);
    let a = dot_product((theta.lo.theta_a, theta.hi.theta_a), phi_a);
    let bb = dot_product((theta.lo.theta_b, theta.hi.theta_b), phi_b);
    let k_a = [theta.lo.theta_a[0], theta.hi.theta_a[0]];
    let k_b = [theta.lo.theta_b[0], theta.hi.theta_b[0]];
    let dv = match profile {
        Profile::V1_12 => product(k_a, [nominal.target_speed - v[1], nominal.target_speed - v[0]]),
        Profile::V2018 => {
            integrator([v[0] - nominal.target_speed, v[1] - nominal.target_speed], k_a)
        }
    };
    let acc_max = input.params.acc_max;
    let dv = [(dv[0] + a[0]).clamp(-acc_max, acc_max), (dv[1] + a[1]).clamp(-acc_max, acc_max)];
    let psi = b.heading;
    let delta_psi = [wrap_to_pi(psi[0] - lane_psi), wrap_to_pi(psi[1] - lane_psi)];
    let dpsi = integrator(delta_psi, k_b);
    let dpsi = [dpsi[0] + bb[0], dpsi[1] + bb[1]];
    let dx = product(v, paper_cos(psi));
    let dy = product(v, paper_sin(psi));
    let noise = match profile {
        Profile::V1_12 => 0.3 * dt,
        Profile::V2018 => 0.0,
    };
    StateBounds {
        x: [b.x[0] + dx[0] * dt - noise, b.x[1] + dx[1] * dt + noise],
        y: [b.y[0] + dy[0] * dt - noise, b.y[1] + dy[1] * dt + noise],
        heading: [psi[0] + dpsi[0] * dt - noise, psi[1] + dpsi[1] * dt + noise],
        speed: [v[0] + dv[0] * dt, v[1] + dv[1] * dt],
    }
}

/// `partial_observer_step(dt)` with α = 0: step the lower-corner and upper-corner boxes and
/// merge them (2018: heading bounds taken directly from the two corners).
pub(crate) fn partial_step(
    b: &StateBounds,
    input: &ObserverInputs<'_>,
    dt: f64,
    profile: Profile,
) -> StateBounds {
    let lower = StateBounds {
        x: [b.x[0]; 2],
        y: [b.y[0]; 2],
        heading: [b.heading[0]; 2],
        speed: [b.speed[0]; 2],
    };
    let upper = StateBounds {
        x: [b.x[1]; 2],
        y: [b.y[1]; 2],
        heading: [b.heading[1]; 2],
        speed: [b.speed[1]; 2],
    };
    let lo = observer_step(&lower, input, dt, profile);
    let hi = observer_step(&upper, input, dt, profile);
    let heading = match profile {
        Profile::V1_12 => [lo.heading[0].min(hi.heading[0]), lo.heading[1].max(hi.heading[1])],
        Profile::V2018 => [lo.heading[0], hi.heading[1]],
    };
    StateBounds {
        x: [lo.x[0], hi.x[1]],
        y: [lo.y[0], hi.y[1]],
        heading,
        speed: [lo.speed[0], hi.speed[1]],
    }
}

/// highway-env's observers' frame (partial and LPV, [`FramePredictor`]).
pub(super) struct ObserverFrame;

impl FramePredictor for ObserverFrame {
    fn frame(scene: &mut IntervalScene, dt: f64) {
        scene.nominal.act();
        scene.compat_frame(dt);
    }
}

impl IntervalScene {
    pub(super) fn compat_frame(&mut self, dt: f64) {
        let profile = self.nominal.profile();
        let net = self.nominal.network().clone();
        // The road as each interval vehicle sees it when it steps: the vehicles before it in
        // the list have already stepped (`Road.step` steps them in order).
        let mut view = self.nominal.clone();
        for i in 0..view.vehicles().len() {
            if let Some(k) = self.tracked.iter().position(|t| t.index == i) {
                let v = view.vehicles()[i];
                let (t_bounds, t_theta) = (self.tracked[k].bounds, self.tracked[k].theta);
                let front = view.neighbours_unchecked(i, v.lane).0;
                let front_bounds = front.map(|j| {
                    self.tracked_bounds(j)
                        .unwrap_or_else(|| StateBounds::point(&view.vehicles()[j]))
                });
                let bounds = if v.crashed {
                    StateBounds::point(&v)
                } else if let VehicleModel::Lpv(lpv) = &mut self.tracked[k].model {
                    if lpv.as_ref().is_none_or(|l| l.target() != v.target_lane) {
                        let input = LpvInputs {
                            nominal: &v,
                            lane: net.lane(v.lane),
                            target: net.lane(v.target_lane),
                            front: front
                                .zip(front_bounds)
                                .map(|(j, b)| (b, view.vehicles()[j].speed)),
                            theta: &t_theta,
                        };
                        *lpv = Some(Box::new(LpvPair::new(&t_bounds, &input)));
                    }
                    lpv.as_mut().map_or(t_bounds, |l| l.step(dt, net.lane(v.target_lane)))
                } else {
                    let input = ObserverInputs {
                        nominal: &v,
                        lane: net.lane(v.lane),
                        target: net.lane(v.target_lane),
                        front: front_bounds,
                        theta: &t_theta,
                        params: &v.params,
                    };
                    partial_step(&t_bounds, &input, dt, profile)
                };
                let tr = &mut self.tracked[k];
                tr.bounds = bounds;
                tr.decision = FrameDecision::nominal(&v);
            }
            let v = &mut view.vehicles_mut()[i];
            v.step(dt, &net, profile);
        }
        self.nominal.step_unchecked(dt);
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::float_cmp)]
    use super::*;

    #[test]
    fn helpers_follow_the_reference_formulas() {
        assert_eq!(product([-1.0, 2.0], [-3.0, 4.0]), [-10.0, 11.0]);
        assert_eq!(integrator([1.0, 2.0], [3.0, 4.0]), [-4.0, -6.0]);
        assert_eq!(integrator([-1.0, 2.0], [3.0, 4.0]), [3.0, -6.0]);
        // The paper's rule misses −π.
        let c = paper_cos([-3.3, -3.0]);
        assert!(c[0] > -1.0);
        assert_eq!(paper_sin([0.0, 2.0])[1], 1.0);
        let d = dot_product(([1.0, 1.0], [2.0, 2.0]), ([-1.0, 1.0], [1.0, 2.0]));
        assert_eq!(d, [-2.0 + 1.0, 2.0 + 4.0]);
    }
}
