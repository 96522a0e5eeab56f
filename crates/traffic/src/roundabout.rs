//! The roundabout scenario (highway-env `envs/roundabout_env.py`, `RoundaboutEnv`; the decision
//! loop of `envs/common/abstract.py`, `AbstractEnv.step`): geometry and spawning per profile, the decision
//! loop (15 frames at 15 Hz per 1 Hz decision), reward and termination, the
//! [`mdp::DeterministicMdp`] implementation, and the ambiguity hooks of the paper's experiments.

use std::f64::consts::PI;
use std::sync::Arc;

use glam::DVec2;
use mdp::{DeterministicMdp, Outcome};

use crate::TrafficError;
use crate::lane::{Lane, LineType, Shape, lmap};
use crate::network::{LaneIndex, RoadNetwork, Route};
use crate::profile::{DriverParams, LinearParams, ParamBox, Profile};
use crate::scene::{Scene, SceneRng, below, check_dt, normal, unit};
use crate::vehicle::{Behavior, MetaAction, SpeedGrid, Vehicle};

/// Simulation step: 15 Hz.
pub const DT: f64 = 1.0 / 15.0;
/// Frames per decision: 15 Hz simulation, 1 Hz decisions.
pub const FRAMES_PER_DECISION: u32 = 15;
/// Destinations of the other vehicles, in the env's order.
pub const DESTINATIONS: [&str; 3] = ["exr", "sxr", "nxr"];

/// Geometry constants of one profile's roundabout.
struct Geometry {
    radius: f64,
    alpha: f64,
    access: f64,
    dev: f64,
    west: bool,
    speed_limit: Option<f64>,
}

impl Geometry {
    fn of(profile: Profile) -> Self {
        match profile {
            Profile::V2018 => Self {
                radius: 30.0,
                alpha: 20.0,
                access: 200.0,
                dev: 120.0,
                west: false,
                speed_limit: None,
            },
            Profile::V1_12 => Self {
                radius: 20.0,
                alpha: 24.0,
                access: 170.0,
                dev: 85.0,
                west: true,
                speed_limit: Some(20.0),
            },
        }
    }
}

/// Builds the roundabout network of a profile, in the env's insertion order.
#[must_use]
pub fn roundabout_network(profile: Profile) -> RoadNetwork {
    use LineType::{Continuous as C, None as N, Striped as S};
    let g = Geometry::of(profile);
    let mut net = RoadNetwork::new();
    let a = g.alpha;
    let arcs: [(&str, &str, f64, f64); 8] = [
        ("se", "ex", 90.0 - a, a),
        ("ex", "ee", a, -a),
        ("ee", "nx", -a, -90.0 + a),
        ("nx", "ne", -90.0 + a, -90.0 - a),
        ("ne", "wx", -90.0 - a, -180.0 + a),
        ("wx", "we", -180.0 + a, -180.0 - a),
        ("we", "sx", 180.0 - a, 90.0 + a),
        ("sx", "se", 90.0 + a, 90.0 - a),
    ];
    let ring_lines = [[C, S], [N, C]];
    for (lane, lines) in ring_lines.iter().enumerate() {
        let radius = g.radius + 4.0 * lane as f64;
        for (f, t, p0, p1) in arcs {
            let shape = Shape::Circular {
                center: DVec2::ZERO,
                radius,
                start_phase: f64::to_radians(p0),
                end_phase: f64::to_radians(p1),
                direction: -1.0,
            };
            net.add_lane(f, t, Lane::new(shape, 4.0, g.speed_limit, false, *lines));
        }
    }
    let (access, dev, amp) = (g.access, g.dev, 5.0);
    let delta_st = 0.2 * dev;
    let delta_en = dev - delta_st;
    let w = 2.0 * PI / dev;
    let straight = |s: [f64; 2], e: [f64; 2], lines: [LineType; 2]| {
        Lane::new(
            Shape::Straight { start: DVec2::from(s), end: DVec2::from(e) },
            4.0,
            g.speed_limit,
            false,
            lines,
        )
    };
    let sine = |s: [f64; 2], e: [f64; 2], phase: f64| {
        let shape = Shape::Sine {
            start: DVec2::from(s),
            end: DVec2::from(e),
            amplitude: amp,
            pulsation: w,
            phase,
        };
        Lane::new(shape, 4.0, g.speed_limit, false, [C, C])
    };
    let entry = -PI / 2.0;
    let exit = -PI / 2.0 + w * delta_en;
    let h = dev / 2.0;
    let mut roads: Vec<(&str, &str, Lane)> = vec![
        ("ser", "ses", straight([2.0, access], [2.0, h], [S, C])),
        ("ses", "se", sine([2.0 + amp, h], [2.0 + amp, h - delta_st], entry)),
        ("sx", "sxs", sine([-2.0 - amp, -h + delta_en], [-2.0 - amp, h], exit)),
        ("sxs", "sxr", straight([-2.0, h], [-2.0, access], [N, C])),
        ("eer", "ees", straight([access, -2.0], [h, -2.0], [S, C])),
        ("ees", "ee", sine([h, -2.0 - amp], [h - delta_st, -2.0 - amp], entry)),
        ("ex", "exs", sine([-h + delta_en, 2.0 + amp], [h, 2.0 + amp], exit)),
        ("exs", "exr", straight([h, 2.0], [access, 2.0], [N, C])),
        ("ner", "nes", straight([-2.0, -access], [-2.0, -h], [S, C])),
        ("nes", "ne", sine([-2.0 - amp, -h], [-2.0 - amp, -h + delta_st], entry)),
        ("nx", "nxs", sine([2.0 + amp, h - delta_en], [2.0 + amp, -h], exit)),
        ("nxs", "nxr", straight([2.0, -h], [2.0, -access], [N, C])),
    ];
    if g.west {
        roads.extend([
            ("wer", "wes", straight([-access, 2.0], [-h, 2.0], [S, C])),
            ("wes", "we", sine([-h, 2.0 + amp], [-h + delta_st, 2.0 + amp], entry)),
            ("wx", "wxs", sine([h - delta_en, -2.0 - amp], [-h, -2.0 - amp], exit)),
            ("wxs", "wxr", straight([-h, -2.0], [-access, -2.0], [N, C])),
        ]);
    }
    for (f, t, lane) in roads {
        net.add_lane(f, t, lane);
    }
    net
}

/// Which model drives the other vehicles.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum OtherVehicles {
    /// IDM + MOBIL (the env's default).
    Idm,
    /// The paper's linear vehicle (the paper's experiments).
    Linear,
}

/// Roundabout configuration.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RoundaboutConfig {
    /// Simulator profile.
    pub profile: Profile,
    /// Model of the other vehicles.
    pub other_vehicles: OtherVehicles,
    /// Destination of the incoming vehicle (index into [`DESTINATIONS`]), random if `None`.
    pub incoming_destination: Option<usize>,
    /// Episode length in decisions (11).
    pub duration: u32,
    /// How the reward is mapped to \[0, 1\].
    pub reward: RewardScale,
}

impl RoundaboutConfig {
    /// The paper's setting in a profile: linear vehicles, random destinations, 11 decisions,
    /// and a reward in \[0, 1\] ([`RewardScale::Normalised`], which in 2018 is the code's own).
    #[must_use]
    pub fn paper(profile: Profile) -> Self {
        Self {
            profile,
            other_vehicles: OtherVehicles::Linear,
            incoming_destination: None,
            duration: 11,
            reward: RewardScale::Normalised,
        }
    }
}

/// How the roundabout's reward is mapped to \[0, 1\].
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum RewardScale {
    /// As the profile's code computes it. 1.12.1 maps \[−1, 0.2\] to \[0, 1\], so a crash during
    /// a lane change earns −0.04, which the authors' planners (and ours) refuse.
    Reference,
    /// The 2018 mapping of \[−1.05, 0.2\] (collision + lane change, high speed) to \[0, 1\], then
    /// × on_road in 1.12.1: always in \[0, 1\]. In 2018 it is the code's own reward; for
    /// 1.12.1 it is the patch ("P2") with which the authors' planners were measured there.
    Normalised,
}

/// The reward of each profile (highway-env `envs/roundabout_env.py`, `RoundaboutEnv._reward`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RewardModel {
    profile: Profile,
    scale: RewardScale,
}

impl RewardModel {
    /// The profile's reward, as its code computes it ([`RewardScale::Reference`]).
    #[must_use]
    pub fn of(profile: Profile) -> Self {
        Self { profile, scale: RewardScale::Reference }
    }

    /// The profile's reward with the given scale.
    #[must_use]
    pub fn new(profile: Profile, scale: RewardScale) -> Self {
        Self { profile, scale }
    }

    /// Reward after a decision taking `action`. 2018: lmap(−crashed + 0.2·index/3 − 0.05·lc,
    /// [−1.05, 0.2], [0, 1]), always in [0, 1]. 1.12.1: lmap(−crashed + 0.2·index/2 − 0.05·lc,
    /// [−1, 0.2], [0, 1])·on_road (the /2 is the size of the *default* grid minus one), which can
    /// be slightly negative.
    #[must_use]
    pub fn reward(&self, scene: &Scene, action: MetaAction) -> f64 {
        let Some(ego) = scene.ego() else { return 0.0 };
        let crashed = if ego.crashed { 1.0 } else { 0.0 };
        let lane_change = if action.is_lane_change() { 1.0 } else { 0.0 };
        let index = match ego.behavior {
            Behavior::Ego { speed_index } => f64::from(speed_index),
            _ => 0.0,
        };
        match self.profile {
            Profile::V2018 => {
                let r = -crashed + 0.2 * index / 3.0 + -0.05 * lane_change;
                lmap(r, [-1.05, 0.2], [0.0, 1.0])
            }
            Profile::V1_12 => {
                let r = -crashed + 0.2 * (index / 2.0) + -0.05 * lane_change;
                let on_road = if ego.on_road(scene.network()) { 1.0 } else { 0.0 };
                let low = match self.scale {
                    RewardScale::Reference => -1.0,
                    RewardScale::Normalised => -1.05,
                };
                lmap(r, [low, 0.2], [0.0, 1.0]) * on_road
            }
        }
    }
}

/// One decision of the env: the ego's meta-action, then `frames` frames of act + step, calling
/// `on_frame` after each. 1.12.1 always simulates every frame; the 2018 loop stops as soon as the
/// episode is terminal (ego crashed, or the decision counter — incremented *before* simulating —
/// has reached `duration`, so the last decision simulates a single frame). Returns whether the
/// episode is terminal (2018: crash or duration; 1.12.1: crash only — time-outs are truncations).
///
/// # Errors
/// [`TrafficError::BadConfig`] naming `dt` unless it is finite and positive (checked once, before
/// anything changes).
pub fn simulate_decision(
    scene: &mut Scene,
    action: MetaAction,
    frames: u32,
    dt: f64,
    duration: u32,
    on_frame: impl FnMut(&Scene),
) -> Result<bool, TrafficError> {
    check_dt(dt)?;
    Ok(run_decision(scene, action, frames, dt, duration, on_frame))
}

/// [`simulate_decision`] for a `dt` already checked (a constant, or a parsed recording's).
pub(crate) fn run_decision(
    scene: &mut Scene,
    action: MetaAction,
    frames: u32,
    dt: f64,
    duration: u32,
    mut on_frame: impl FnMut(&Scene),
) -> bool {
    scene.decisions += 1;
    let crashed = |s: &Scene| s.ego().is_some_and(|e| e.crashed);
    match scene.profile() {
        Profile::V1_12 => {
            for f in 0..frames {
                if f == 0 {
                    scene.ego_act(action);
                }
                scene.act();
                scene.step_unchecked(dt);
                on_frame(scene);
            }
            crashed(scene)
        }
        Profile::V2018 => {
            scene.ego_act(action);
            for _ in 0..frames {
                scene.act();
                scene.step_unchecked(dt);
                on_frame(scene);
                if crashed(scene) || scene.decisions >= duration {
                    break;
                }
            }
            crashed(scene) || scene.decisions >= duration
        }
    }
}

/// The roundabout as a deterministic MDP: state = [`Scene`], action = [`MetaAction`].
#[derive(Clone, Debug)]
pub struct Roundabout {
    config: RoundaboutConfig,
    network: Arc<RoadNetwork>,
    reward: RewardModel,
}

impl Roundabout {
    /// The roundabout for a configuration.
    ///
    /// # Errors
    /// [`TrafficError::BadConfig`] for a zero duration or an incoming destination beyond 2.
    pub fn new(config: RoundaboutConfig) -> Result<Self, TrafficError> {
        if config.duration == 0 {
            return Err(TrafficError::BadConfig {
                field: "duration",
                value: "0".into(),
                expected: "at least one decision",
            });
        }
        if let Some(d) = config.incoming_destination
            && d >= DESTINATIONS.len()
        {
            return Err(TrafficError::BadConfig {
                field: "incoming_destination",
                value: d.to_string(),
                expected: "0 (exr), 1 (sxr) or 2 (nxr)",
            });
        }
        Ok(Self {
            config,
            network: Arc::new(roundabout_network(config.profile)),
            reward: RewardModel::new(config.profile, config.reward),
        })
    }

    /// The configuration.
    #[must_use]
    pub fn config(&self) -> &RoundaboutConfig {
        &self.config
    }

    /// The reward model.
    #[must_use]
    pub fn reward_model(&self) -> RewardModel {
        self.reward
    }

    /// The shared network.
    #[must_use]
    pub fn network(&self) -> &Arc<RoadNetwork> {
        &self.network
    }

    /// The ego's speed grid: 2018 [0, 5, 10, 15]; 1.12.1 [0, 8, 16].
    #[must_use]
    pub fn grid(&self) -> SpeedGrid {
        match self.config.profile {
            Profile::V2018 => SpeedGrid::uniform(0.0, 15.0, 4),
            Profile::V1_12 => SpeedGrid::new(&[0.0, 8.0, 16.0]),
        }
        .unwrap_or_default()
    }

    fn lane(&self, from: &str, to: &str, id: usize) -> LaneIndex {
        // The names are this module's own geometry: a miss is a bug, caught by the tests.
        self.network.lane_index(from, to, id).unwrap_or_default()
    }

    /// A fresh episode: ego plus four vehicles spawned with the env's distributions, drawn from
    /// a ChaCha8 stream seeded with `seed` (the same draw order as highway-env, not its numbers).
    #[must_use]
    pub fn reset(&self, seed: u64) -> Scene {
        let profile = self.config.profile;
        let net = &*self.network;
        let mut scene = Scene::new(self.network.clone(), profile, self.grid(), seed);
        let ego_lane = self.lane("ser", "ses", 0);
        let (s0, speed) = match profile {
            Profile::V2018 => (140.0, 5.0),
            Profile::V1_12 => (125.0, 8.0),
        };
        let lane = net.lane(ego_lane);
        let mut ego = Vehicle::new(
            net,
            profile,
            lane.position(s0, 0.0),
            lane.heading_at(140.0),
            speed,
            Behavior::Ego { speed_index: 0 },
        );
        let grid = self.grid();
        let index = grid.index_of(speed);
        ego.behavior = Behavior::Ego { speed_index: index as u8 };
        ego.target_speed = grid.speeds()[index];
        if let Some(goal) = net.node("nxs") {
            ego.route = Route::new(&net.plan_route(ego.lane, goal)).unwrap_or_default();
        }
        scene.push_trusted(ego);
        let spawns: [(LaneIndex, f64, bool); 4] = [
            (self.lane("we", "sx", 1), 5.0, true),
            (self.lane("we", "sx", 0), 20.0, false),
            (self.lane("we", "sx", 0), -20.0, false),
            (self.lane("eer", "ees", 0), 50.0, false),
        ];
        let mut rng = *scene.rng_mut();
        for (lane_index, s_mean, incoming) in spawns {
            let (s, speed, dest, draws) = rng.with(|r| {
                let s = s_mean + normal(r) * 2.0;
                let speed = 16.0 + normal(r) * 2.0;
                let dest = match (incoming, self.config.incoming_destination) {
                    (true, Some(d)) => d,
                    _ => below(r, DESTINATIONS.len()),
                };
                let draws = [unit(r), unit(r), unit(r), unit(r), unit(r), unit(r)];
                (s, speed, dest, draws)
            });
            let lane = net.lane(lane_index);
            let behavior = match self.config.other_vehicles {
                OtherVehicles::Idm => Behavior::Idm,
                OtherVehicles::Linear => Behavior::Linear(LinearParams::nominal(profile)),
            };
            let mut v = Vehicle::new(
                net,
                profile,
                lane.position(s, 0.0),
                lane.heading_at(s),
                speed,
                behavior,
            );
            if let Some(goal) = net.node(DESTINATIONS[dest]) {
                v.route = Route::new(&net.plan_route(v.lane, goal)).unwrap_or_default();
            }
            randomize_behavior(&mut v, profile, draws);
            scene.push_trusted(v);
        }
        *scene.rng_mut() = rng;
        scene
    }

    /// The ego's available actions in the env's order: IDLE, LANE_LEFT / LANE_RIGHT if that side
    /// lane of the ego's current lane is reachable, FASTER unless at the top speed, SLOWER unless
    /// at the bottom.
    ///
    /// Lanes are looked up in the scene's own network ([`Scene::network`]), so a scene whose
    /// roads are numbered differently from this roundabout's (one parsed with
    /// [`crate::Recording::parse`], say) gets the action set of its own geometry.
    pub fn available_actions(&self, scene: &Scene, out: &mut Vec<MetaAction>) {
        out.push(MetaAction::Idle);
        let Some(ego) = scene.ego() else { return };
        let network = scene.network();
        let (sides, n) = network.side_lanes(ego.lane);
        for &side in &sides[..n] {
            if network.lane(side).is_reachable_from(ego.position) {
                out.push(if side.id < ego.lane.id {
                    MetaAction::LaneLeft
                } else {
                    MetaAction::LaneRight
                });
            }
        }
        let index = match ego.behavior {
            Behavior::Ego { speed_index } => usize::from(speed_index),
            _ => 0,
        };
        if index + 1 < scene.grid().len() {
            out.push(MetaAction::Faster);
        }
        if index > 0 {
            out.push(MetaAction::Slower);
        }
    }

    /// Whether the episode has run out of time (1.12.1's truncation; in 2018 it is terminal).
    #[must_use]
    pub fn is_truncated(&self, scene: &Scene) -> bool {
        scene.decisions() >= self.config.duration
    }
}

impl DeterministicMdp for Roundabout {
    type State = Scene;
    type Action = MetaAction;

    fn actions(&self, state: &Scene, out: &mut Vec<MetaAction>) {
        self.available_actions(state, out);
    }

    fn step(&self, state: &mut Scene, action: MetaAction) -> Outcome {
        let terminal =
            run_decision(state, action, FRAMES_PER_DECISION, DT, self.config.duration, |_| {});
        Outcome { reward: self.reward.reward(state, action), terminal }
    }
}

/// `randomize_behavior` with pre-drawn unit uniforms: 1.12.1 IDM draws δ ∈ [3.5, 4.5]; the
/// linear vehicle draws θ_a (3) then θ_b (2) uniformly in the box, then δ (1.12.1); the 2018
/// IDM does nothing.
fn randomize_behavior(v: &mut Vehicle, profile: Profile, u: [f64; 6]) {
    match v.behavior {
        Behavior::Idm => {
            if profile == Profile::V1_12 {
                v.params.delta = 3.5 + u[0] * (4.5 - 3.5);
            }
        }
        Behavior::Linear(_) => {
            let p = ParamBox::nominal(profile).at([u[0], u[1], u[2], u[3], u[4]]);
            v.behavior = Behavior::Linear(p);
            if profile == Profile::V1_12 {
                v.params.delta = 3.5 + u[5] * (4.5 - 3.5);
            }
        }
        Behavior::Ego { .. } => {}
    }
}

impl Scene {
    /// The authors' route model `k` (M = 2): a copy in which every other vehicle's route is set
    /// to branch `k` at its next intersection (0 = stay in the ring, 1 = take the exit). `k` is
    /// taken modulo the intersection's number of outgoing roads (highway-env's rule, see
    /// [`RoadNetwork::set_route_at_intersection`]), so any `k` gives a scene that
    /// [`Scene::validate`] accepts.
    #[must_use]
    pub fn with_route_branch(&self, branch: usize) -> Self {
        let mut s = self.clone();
        let net = s.network().clone();
        for v in s.vehicles_mut().iter_mut().filter(|v| !v.is_ego()) {
            net.set_route_at_intersection(&mut v.route, branch);
        }
        s
    }

    /// The nominal agent's model: a copy in which every other vehicle's branch at its next
    /// intersection is drawn uniformly from `rng`.
    #[must_use]
    pub fn with_random_routes(&self, rng: &mut SceneRng) -> Self {
        let mut s = self.clone();
        let net = s.network().clone();
        for v in s.vehicles_mut().iter_mut().filter(|v| !v.is_ego()) {
            let n = net.branches_at_next_intersection(&v.route);
            if n > 0 {
                let k = rng.with(|r| below(r, n));
                net.set_route_at_intersection(&mut v.route, k);
            }
        }
        s
    }

    /// The continuous nominal agent's model: a copy in which every linear vehicle's parameters
    /// are redrawn uniformly in `bounds`.
    ///
    /// # Errors
    /// [`TrafficError::InvalidParameterBox`] if a component of `bounds` is not finite with
    /// `lo <= hi` (the draws would give non-finite parameters, and then positions); `rng` is not
    /// advanced then.
    pub fn with_resampled_behaviors(
        &self,
        rng: &mut SceneRng,
        bounds: &ParamBox,
    ) -> Result<Self, TrafficError> {
        if let Some((component, lo, hi)) = bounds.invalid_component() {
            return Err(TrafficError::InvalidParameterBox { component, lo, hi });
        }
        let mut s = self.clone();
        for v in s.vehicles_mut() {
            if let Behavior::Linear(_) = v.behavior {
                let u = rng.with(|r| [unit(r), unit(r), unit(r), unit(r), unit(r)]);
                v.behavior = Behavior::Linear(bounds.at(u));
            }
        }
        Ok(s)
    }

    /// The true parameters of each vehicle (for the oracle): `Some` for linear vehicles.
    #[must_use]
    pub fn true_parameters(&self) -> Vec<Option<LinearParams>> {
        self.vehicles()
            .iter()
            .map(|v| match v.behavior {
                Behavior::Linear(p) => Some(p),
                _ => None,
            })
            .collect()
    }

    /// A copy with every linear vehicle's parameters replaced by `params` (e.g. the nominal ones).
    #[must_use]
    pub fn with_parameters(&self, params: LinearParams) -> Self {
        let mut s = self.clone();
        for v in s.vehicles_mut() {
            if let Behavior::Linear(_) = v.behavior {
                v.behavior = Behavior::Linear(params);
            }
        }
        s
    }
}

/// IDM constants a freshly spawned vehicle gets (exposed for tests).
#[must_use]
pub fn default_params(profile: Profile, other: OtherVehicles) -> DriverParams {
    match other {
        OtherVehicles::Idm => DriverParams::idm(profile),
        OtherVehicles::Linear => DriverParams::linear(profile),
    }
}
