//! Vehicles: the kinematic bicycle (per profile), the controlled vehicle's speed and steering
//! laws with a pursuit point, the ego's meta-actions and speed grid, and the paper's linear
//! vehicle's laws (highway-env `vehicle/kinematics.py`, `Vehicle`; `vehicle/controller.py`,
//! `ControlledVehicle` and `MDPVehicle`; `vehicle/behavior.py`, `IDMVehicle` and
//! `LinearVehicle`).

use glam::DVec2;

use crate::lane::{not_zero, wrap_to_pi};
use crate::network::{LaneIndex, RoadNetwork, Route};
use crate::profile::{DriverParams, LinearParams, Profile};

/// Vehicle length L, metres.
pub const LENGTH: f64 = 5.0;
/// Vehicle width W, metres.
pub const WIDTH: f64 = 2.0;
/// Speed saturation of the 1.12.1 kinematics, m/s.
pub const MAX_SPEED: f64 = 40.0;

/// The ego's five meta-actions, numbered as highway-env's `DiscreteMetaAction`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub enum MetaAction {
    /// 0: target the lane of lower id.
    LaneLeft,
    /// 1: keep the set-points.
    Idle,
    /// 2: target the lane of higher id.
    LaneRight,
    /// 3: next speed of the grid.
    Faster,
    /// 4: previous speed of the grid.
    Slower,
}

impl MetaAction {
    /// All five in index order.
    pub const ALL: [Self; 5] =
        [Self::LaneLeft, Self::Idle, Self::LaneRight, Self::Faster, Self::Slower];

    /// From highway-env's action index.
    #[must_use]
    pub fn from_index(i: u64) -> Option<Self> {
        Self::ALL.get(usize::try_from(i).ok()?).copied()
    }

    /// highway-env's action index.
    #[must_use]
    pub fn index(self) -> usize {
        self as usize
    }

    /// Whether the reward counts it as a lane change (indices 0 and 2, whether or not it happened).
    #[must_use]
    pub fn is_lane_change(self) -> bool {
        matches!(self, Self::LaneLeft | Self::LaneRight)
    }
}

/// The ego's target-speed grid (uniform).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SpeedGrid {
    speeds: [f64; 8],
    len: u8,
}

impl Default for SpeedGrid {
    /// highway-env's default grid [20, 25, 30].
    fn default() -> Self {
        Self { speeds: [20.0, 25.0, 30.0, 0.0, 0.0, 0.0, 0.0, 0.0], len: 3 }
    }
}

impl SpeedGrid {
    /// A grid from explicit speeds (1.12.1's `target_speeds`). At most 8, at least 2, finite and
    /// increasing.
    #[must_use]
    pub fn new(speeds: &[f64]) -> Option<Self> {
        if speeds.len() < 2
            || speeds.len() > 8
            || speeds.iter().any(|s| !s.is_finite())
            || speeds.windows(2).any(|w| w[0] >= w[1])
        {
            return None;
        }
        let mut s = [0.0; 8];
        s[..speeds.len()].copy_from_slice(speeds);
        Some(Self { speeds: s, len: speeds.len() as u8 })
    }

    /// The 2018 class-level grid: `min + i·(max − min)/(count − 1)`.
    #[must_use]
    pub fn uniform(min: f64, max: f64, count: usize) -> Option<Self> {
        if !(2..=8).contains(&count) {
            return None;
        }
        let mut s = [0.0; 8];
        for (i, v) in s.iter_mut().enumerate().take(count) {
            *v = min + i as f64 * (max - min) / (count - 1) as f64;
        }
        Self::new(&s[..count])
    }

    /// The speeds.
    #[must_use]
    pub fn speeds(&self) -> &[f64] {
        &self.speeds[..usize::from(self.len)]
    }

    /// Number of speeds.
    #[must_use]
    pub fn len(&self) -> usize {
        usize::from(self.len)
    }

    /// Never empty (at least two speeds).
    #[must_use]
    pub fn is_empty(&self) -> bool {
        false
    }

    /// `speed_to_index`: clip(round_half_even((u − min)/(max − min)·(n − 1)), 0, n − 1).
    #[must_use]
    pub fn index_of(&self, u: f64) -> usize {
        let n = self.len();
        let (lo, hi) = (self.speeds[0], self.speeds[n - 1]);
        let x = (u - lo) / (hi - lo);
        let i = (x * (n - 1) as f64).round_ties_even();
        if i.is_nan() || i <= 0.0 {
            0
        } else if i >= (n - 1) as f64 {
            n - 1
        } else {
            i as usize
        }
    }
}

/// What drives a vehicle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Behavior {
    /// The controlled ego (MDPVehicle) with its speed index on the scene's grid.
    Ego {
        /// Index into the grid.
        speed_index: u8,
    },
    /// IDM longitudinal law and MOBIL lane changes, controlled-vehicle steering.
    Idm,
    /// The paper's linear laws (θ_a, θ_b), MOBIL lane changes with IDM constants.
    Linear(LinearParams),
}

/// One vehicle. `Copy` and about 300 bytes: a scene is a `Vec` of these plus an `Arc` network.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Vehicle {
    /// Position (centre), m.
    pub position: DVec2,
    /// Heading, rad.
    pub heading: f64,
    /// Speed, m/s.
    pub speed: f64,
    /// Steering command integrated by the last step (after clipping), rad.
    pub steering: f64,
    /// Acceleration command integrated by the last step (after clipping), m/s².
    pub acceleration: f64,
    /// Collision flag.
    pub crashed: bool,
    /// 1.12.1 pending impact displacement (applied at the next step, which also sets `crashed`).
    pub impact: Option<DVec2>,
    /// Closest lane.
    pub lane: LaneIndex,
    /// Lane being followed.
    pub target_lane: LaneIndex,
    /// Speed set-point, m/s.
    pub target_speed: f64,
    /// Remaining route.
    pub route: Route,
    /// Lane-change timer, s.
    pub timer: f64,
    /// Behaviour.
    pub behavior: Behavior,
    /// IDM/MOBIL constants.
    pub params: DriverParams,
    /// Whether MOBIL may change lanes.
    pub enable_lane_change: bool,
}

impl Vehicle {
    /// A vehicle at rest on `lane` with no command, target = current speed and lane, and the
    /// default timer `(x + y)·π mod 1`.
    #[must_use]
    pub fn new(
        network: &RoadNetwork,
        profile: Profile,
        position: DVec2,
        heading: f64,
        speed: f64,
        behavior: Behavior,
    ) -> Self {
        let lane = network.closest_lane(position, closest_heading(profile, heading), None);
        let params = match behavior {
            Behavior::Linear(_) => DriverParams::linear(profile),
            _ => DriverParams::idm(profile),
        };
        let timer =
            ((position.x + position.y) * std::f64::consts::PI).rem_euclid(params.lane_change_delay);
        Self {
            position,
            heading,
            speed,
            steering: 0.0,
            acceleration: 0.0,
            crashed: false,
            impact: None,
            lane,
            target_lane: lane,
            target_speed: speed,
            route: Route::default(),
            timer,
            behavior,
            params,
            enable_lane_change: true,
        }
    }

    /// Whether the vehicle is the ego.
    #[must_use]
    pub fn is_ego(&self) -> bool {
        matches!(self.behavior, Behavior::Ego { .. })
    }

    /// Unit heading vector.
    #[must_use]
    pub fn direction(&self) -> DVec2 {
        DVec2::new(self.heading.cos(), self.heading.sin())
    }

    /// Velocity `v·(cos ψ, sin ψ)` (no slip).
    #[must_use]
    pub fn velocity(&self) -> DVec2 {
        self.speed * self.direction()
    }

    /// Longitudinal distance from `self` to `other` measured on `self`'s current lane.
    #[must_use]
    pub fn lane_distance_to(&self, other: &Self, network: &RoadNetwork) -> f64 {
        let lane = network.lane(self.lane);
        lane.local_coordinates(other.position).0 - lane.local_coordinates(self.position).0
    }

    /// Whether the vehicle is on its current lane (margin 0).
    #[must_use]
    pub fn on_road(&self, network: &RoadNetwork) -> bool {
        network.lane(self.lane).on_lane(self.position, 0.0)
    }

    /// Integrates one step of the kinematics of `profile` with the stored command, then
    /// recomputes the closest lane (highway-env `vehicle/kinematics.py`, `Vehicle.step`).
    pub fn step(&mut self, dt: f64, network: &RoadNetwork, profile: Profile) {
        let _ = self.step_local(dt, network, profile);
    }

    /// [`Vehicle::step`], returning the local coordinates of the new position on the new lane
    /// when the closest-lane search computed them (the lane did not change): exactly
    /// [`crate::Lane::local_coordinates`]'s values, which the next decision reuses.
    pub(crate) fn step_local(
        &mut self,
        dt: f64,
        network: &RoadNetwork,
        profile: Profile,
    ) -> Option<(f64, f64)> {
        self.integrate(dt, profile);
        self.relocate(network, profile)
    }

    /// The kinematic half of [`Vehicle::step`] (everything but the closest-lane update).
    #[inline(always)]
    pub(crate) fn integrate(&mut self, dt: f64, profile: Profile) {
        self.integrate_begin(dt, profile);
        match profile {
            Profile::V1_12 => {
                let beta = (0.5 * self.steering.tan()).atan();
                self.integrate_end_1_12(dt, beta);
            }
            Profile::V2018 => {
                // 2018 quirk: no slip angle, full length in the yaw rate, no speed clipping.
                self.position.x += self.speed * self.heading.cos() * dt;
                self.position.y += self.speed * self.heading.sin() * dt;
                self.heading += self.speed * self.steering.tan() / LENGTH * dt;
                self.speed += self.acceleration * dt;
            }
        }
    }

    /// The commands' bookkeeping that precedes the kinematics: lane-change timer, a crashed
    /// vehicle's commands, 1.12.1's speed saturation.
    pub(crate) fn integrate_begin(&mut self, dt: f64, profile: Profile) {
        if !self.is_ego() {
            self.timer += dt;
        }
        if self.crashed {
            self.steering = 0.0;
            self.acceleration = -self.speed;
        }
        if profile == Profile::V1_12 {
            if self.speed > MAX_SPEED {
                self.acceleration = self.acceleration.min(MAX_SPEED - self.speed);
            } else if self.speed < -MAX_SPEED {
                self.acceleration = self.acceleration.max(-MAX_SPEED - self.speed);
            }
        }
    }

    /// 1.12.1's kinematics once the slip angle `beta = atan(tan(steering) / 2)` is known.
    pub(crate) fn integrate_end_1_12(&mut self, dt: f64, beta: f64) {
        let a = self.heading + beta;
        self.position.x += self.speed * a.cos() * dt;
        self.position.y += self.speed * a.sin() * dt;
        if let Some(impact) = self.impact.take() {
            self.position += impact;
            self.crashed = true;
        }
        self.heading += self.speed * beta.sin() / (LENGTH / 2.0) * dt;
        self.speed += self.acceleration * dt;
    }

    /// The closest-lane half of [`Vehicle::step`], returning the new lane's local coordinates
    /// when the lane stayed (see [`Vehicle::step_local`]).
    pub(crate) fn relocate(
        &mut self,
        network: &RoadNetwork,
        profile: Profile,
    ) -> Option<(f64, f64)> {
        let metric = self.relocate_begin(network, profile);
        self.relocate_end(network, profile, metric)
    }

    /// The first part of [`Vehicle::relocate`]: the current lane's coordinates and metric.
    pub(crate) fn relocate_begin(
        &self,
        network: &RoadNetwork,
        profile: Profile,
    ) -> ((f64, f64), f64) {
        network.hint_metric(self.position, closest_heading(profile, self.heading), self.lane)
    }

    /// The rest of [`Vehicle::relocate`], from [`Vehicle::relocate_begin`]'s result.
    #[inline(always)]
    pub(crate) fn relocate_end(
        &mut self,
        network: &RoadNetwork,
        profile: Profile,
        (local, metric): ((f64, f64), f64),
    ) -> Option<(f64, f64)> {
        let previous = self.lane;
        let lane = network.closest_lane_scan(
            self.position,
            closest_heading(profile, self.heading),
            Some(previous),
            Some(metric),
        );
        self.lane = lane;
        (lane == previous).then_some(local)
    }

    /// The controlled vehicle's steering law towards `lane` (highway-env
    /// `vehicle/controller.py`, `ControlledVehicle.steering_control`), clipped.
    #[must_use]
    pub fn steering_control(
        &self,
        lane: LaneIndex,
        network: &RoadNetwork,
        profile: Profile,
    ) -> f64 {
        let lane = network.lane(lane);
        let (s, r) = lane.local_coordinates(self.position);
        self.steering_control_at(lane, s, r, profile)
    }

    /// [`Vehicle::steering_control`] from the local coordinates `(s, r)` on `lane`.
    pub(crate) fn steering_control_at(
        &self,
        lane: &crate::Lane,
        s: f64,
        r: f64,
        profile: Profile,
    ) -> f64 {
        let c = profile.control();
        let psi_l = lane.heading_at(s + self.speed * c.pursuit_tau);
        let zero_pos = profile == Profile::V1_12;
        let lateral_speed = -c.kp_lateral * r;
        let heading_command =
            (lateral_speed / not_zero(self.speed, zero_pos)).clamp(-1.0, 1.0).asin();
        let heading_ref = psi_l
            + heading_command.clamp(-std::f64::consts::FRAC_PI_4, std::f64::consts::FRAC_PI_4);
        let rate = c.kp_heading * wrap_to_pi(heading_ref - self.heading);
        let steering = match profile {
            Profile::V1_12 => {
                let slip =
                    (LENGTH / 2.0 / not_zero(self.speed, true) * rate).clamp(-1.0, 1.0).asin();
                (2.0 * slip.tan()).atan()
            }
            Profile::V2018 => LENGTH / not_zero(self.speed, false) * rate.atan(),
        };
        steering.clamp(-c.max_steering, c.max_steering)
    }

    /// The linear vehicle's steering law θ_b·φ_b towards `lane` (highway-env
    /// `vehicle/behavior.py`, `LinearVehicle.steering_control`), clipped.
    #[must_use]
    pub fn linear_steering(
        &self,
        theta_b: [f64; 2],
        lane: LaneIndex,
        network: &RoadNetwork,
        profile: Profile,
    ) -> f64 {
        let lane = network.lane(lane);
        let (s, r) = lane.local_coordinates(self.position);
        self.linear_steering_at(theta_b, lane, s, r, profile)
    }

    /// [`Vehicle::linear_steering`] from the local coordinates `(s, r)` on `lane`.
    #[inline(always)]
    pub(crate) fn linear_steering_at(
        &self,
        theta_b: [f64; 2],
        lane: &crate::Lane,
        s: f64,
        r: f64,
        profile: Profile,
    ) -> f64 {
        let c = profile.control();
        let psi_l = lane.heading_at(s + self.speed * c.pursuit_tau);
        let nz = not_zero(self.speed, profile == Profile::V1_12);
        let f0 = wrap_to_pi(psi_l - self.heading) * LENGTH / nz;
        let f1 = -r * LENGTH / (nz * nz);
        (theta_b[0] * f0 + theta_b[1] * f1).clamp(-c.max_steering, c.max_steering)
    }
}

/// The closest-lane metric of each profile: 2018 uses the position only.
pub(crate) fn closest_heading(profile: Profile, heading: f64) -> Option<f64> {
    match profile {
        Profile::V2018 => None,
        Profile::V1_12 => Some(heading),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn speed_index_rounds_half_to_even_and_clips() {
        let g = SpeedGrid::new(&[0.0, 8.0, 16.0]).unwrap();
        assert_eq!(g.index_of(4.0), 0); // 0.5 rounds to 0
        assert_eq!(g.index_of(12.0), 2); // 1.5 rounds to 2
        assert_eq!(g.index_of(-3.0), 0);
        assert_eq!(g.index_of(99.0), 2);
        let g = SpeedGrid::uniform(0.0, 15.0, 4).unwrap();
        assert_eq!(g.speeds(), [0.0, 5.0, 10.0, 15.0]);
        assert!(SpeedGrid::new(&[1.0]).is_none());
        assert!(SpeedGrid::new(&[2.0, 1.0]).is_none());
    }

    #[test]
    fn meta_action_indices() {
        for (i, a) in MetaAction::ALL.iter().enumerate() {
            assert_eq!(MetaAction::from_index(i as u64), Some(*a));
            assert_eq!(a.index(), i);
        }
        assert_eq!(MetaAction::from_index(5), None);
    }
}
