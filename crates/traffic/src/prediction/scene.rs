//! The interval scene: the ego and any point vehicles exact, the other vehicles as interval
//! vehicles around their nominal trajectories; frame and decision stepping, and the
//! deterministic MDP a robust planner runs on.

use interval::Interval;
use mdp::{DeterministicMdp, Outcome};

use super::collision::{CollisionTest, possible_collision, worst_case_collision};
use super::compat::{ObserverInputs, partial_step};
use super::geometry;
use super::local::{self, Local};
use super::lpv::{LpvInputs, LpvPair};
use super::sound::{self, SoundBox, ThetaBox};
use super::{FrameDecision, PredictionError, Predictor, StateBounds};
use crate::lane::VEHICLE_LENGTH;
use crate::network::LaneIndex;
use crate::profile::{DriverParams, LinearParams, ParamBox, Profile};
use crate::roundabout::{DT, FRAMES_PER_DECISION, RewardModel, Roundabout};
use crate::scene::Scene;
use crate::vehicle::{Behavior, MetaAction, Vehicle};

/// One interval vehicle: its index in the nominal scene, its bounds and what the last frame
/// decided.
#[derive(Clone, Debug)]
struct Tracked {
    index: usize,
    bounds: StateBounds,
    /// The bounds before the current frame's step.
    pre_bounds: StateBounds,
    theta: ParamBox,
    theta_box: ThetaBox,
    /// A road-previous target lane some trajectories may still follow.
    prev_target: Option<LaneIndex>,
    /// The nominal's previous current lane, while some of the box may still be closest to it.
    prev_lane: Option<LaneIndex>,
    decision: FrameDecision,
    steering: Interval,
    acceleration: Interval,
    /// The next heading by monotonicity in the heading (see [`sound::heading_step`]), when
    /// established for every candidate target lane.
    heading: Option<Interval>,
    /// Local coordinates on the nominal's current lane, when it is circular (see `local`).
    local: Option<Local>,
    /// The LPVs of the compatibility LPV predictor, once created.
    lpv: Option<Box<LpvPair>>,
}

/// Encloses the closest-lane metric of the profile over the box: the L1 lane distance, plus
/// the heading difference in 1.12.1.
fn lane_distance(
    lane: &crate::lane::Lane,
    (s, r): (Interval, Interval),
    b: &SoundBox,
    profile: Profile,
) -> Interval {
    let d = r.abs() + (s - lane.length()).max(Interval::ZERO) + (-s).max(Interval::ZERO);
    match profile {
        Profile::V2018 => d,
        Profile::V1_12 => d + geometry::wrap(b.heading - geometry::heading_at(lane, s)).abs(),
    }
}

/// The local coordinates of one box on the few lanes a frame evaluates it on.
struct LocalCache {
    me: SoundBox,
    entries: [(LaneIndex, Interval, Interval); 6],
    len: usize,
}

impl LocalCache {
    fn new(me: SoundBox) -> Self {
        Self { me, entries: [(LaneIndex::default(), Interval::ZERO, Interval::ZERO); 6], len: 0 }
    }

    /// Records `(s, r)` on `lane` (already intersected with the box-derived values).
    fn seed(&mut self, lane: LaneIndex, s: Interval, r: Interval) {
        self.entries[0] = (lane, s, r);
        self.len = 1;
    }

    fn get(&mut self, net: &crate::network::RoadNetwork, lane: LaneIndex) -> (Interval, Interval) {
        if let Some(e) = self.entries[..self.len].iter().find(|e| e.0 == lane) {
            return (e.1, e.2);
        }
        let (s, r) = geometry::local_coordinates(net.lane(lane), self.me.position());
        if self.len < self.entries.len() {
            self.entries[self.len] = (lane, s, r);
            self.len += 1;
        }
        (s, r)
    }
}

/// A traffic scene whose other vehicles are interval vehicles (see the `prediction` module
/// docs). Cloning copies the nominal scene and a few hundred bytes per interval vehicle.
#[derive(Clone, Debug)]
pub struct IntervalScene {
    nominal: Scene,
    tracked: Vec<Tracked>,
    predictor: Predictor,
    collision: CollisionTest,
    possibly_crashed: bool,
}

fn check_box(b: &ParamBox) -> Result<(), PredictionError> {
    const NAMES: [&str; 5] = ["theta_a[0]", "theta_a[1]", "theta_a[2]", "theta_b[0]", "theta_b[1]"];
    let lo = [b.lo.theta_a[0], b.lo.theta_a[1], b.lo.theta_a[2], b.lo.theta_b[0], b.lo.theta_b[1]];
    let hi = [b.hi.theta_a[0], b.hi.theta_a[1], b.hi.theta_a[2], b.hi.theta_b[0], b.hi.theta_b[1]];
    for k in 0..5 {
        if !(lo[k].is_finite() && hi[k].is_finite() && lo[k] <= hi[k]) {
            return Err(PredictionError::InvalidParameterBox {
                component: NAMES[k],
                lo: lo[k],
                hi: hi[k],
            });
        }
    }
    Ok(())
}

fn theta_box(b: &ParamBox) -> ThetaBox {
    let iv = |lo: f64, hi: f64| Interval::new(lo, hi).unwrap_or(Interval::ENTIRE);
    ThetaBox {
        a: [0, 1, 2].map(|k| iv(b.lo.theta_a[k], b.hi.theta_a[k])),
        b: [0, 1].map(|k| iv(b.lo.theta_b[k], b.hi.theta_b[k])),
    }
}

fn sound_box(b: &StateBounds) -> SoundBox {
    let iv = |p: [f64; 2]| Interval::new(p[0], p[1]).unwrap_or(Interval::ENTIRE);
    SoundBox { x: iv(b.x), y: iv(b.y), heading: iv(b.heading), speed: iv(b.speed) }
}

fn bounds_of(b: &SoundBox) -> StateBounds {
    StateBounds {
        x: [b.x.lo(), b.x.hi()],
        y: [b.y.lo(), b.y.hi()],
        heading: [b.heading.lo(), b.heading.hi()],
        speed: [b.speed.lo(), b.speed.hi()],
    }
}

fn kind(b: &Behavior) -> &'static str {
    match b {
        Behavior::Ego { .. } => "the ego",
        Behavior::Idm => "an IDM vehicle",
        Behavior::Linear(_) => "a linear vehicle",
    }
}

impl IntervalScene {
    /// highway-env's `change_vehicles(IntervalVehicle)`: every non-ego vehicle of `scene`
    /// becomes an interval vehicle, a linear vehicle with the profile's **nominal** θ and
    /// linear-vehicle constants (its state, set-points, route and timer are kept, its own θ is
    /// not), with parameters in `theta`.
    ///
    /// # Errors
    /// [`PredictionError::InvalidParameterBox`] if a component of `theta` is not a finite
    /// `lo ≤ hi` pair.
    pub fn new(
        scene: &Scene,
        theta: ParamBox,
        predictor: Predictor,
        collision: CollisionTest,
    ) -> Result<Self, PredictionError> {
        check_box(&theta)?;
        let profile = scene.profile();
        let mut nominal = scene.clone();
        let mut indices = Vec::with_capacity(nominal.vehicles().len());
        for (i, v) in nominal.vehicles_mut().iter_mut().enumerate() {
            if !v.is_ego() {
                v.behavior = Behavior::Linear(LinearParams::nominal(profile));
                let enable = v.enable_lane_change;
                v.params = DriverParams::linear(profile);
                v.enable_lane_change = enable;
                indices.push(i);
            }
        }
        Self::build(nominal, &indices, theta, predictor, collision)
    }

    /// An interval scene in which only the listed vehicles (which must be linear vehicles,
    /// whose own θ is the nominal one) are interval vehicles; every other vehicle is simulated
    /// exactly as a point, as highway-env does for non-interval vehicles.
    ///
    /// # Errors
    /// [`PredictionError::NoSuchVehicle`], [`PredictionError::NotLinear`], or
    /// [`PredictionError::InvalidParameterBox`].
    pub fn with_interval_vehicles(
        scene: &Scene,
        indices: &[usize],
        theta: ParamBox,
        predictor: Predictor,
        collision: CollisionTest,
    ) -> Result<Self, PredictionError> {
        check_box(&theta)?;
        let count = scene.vehicles().len();
        for &index in indices {
            let v = scene
                .vehicles()
                .get(index)
                .ok_or(PredictionError::NoSuchVehicle { index, count })?;
            if !matches!(v.behavior, Behavior::Linear(_)) {
                return Err(PredictionError::NotLinear { index, found: kind(&v.behavior) });
            }
        }
        Self::build(scene.clone(), indices, theta, predictor, collision)
    }

    fn build(
        nominal: Scene,
        indices: &[usize],
        theta: ParamBox,
        predictor: Predictor,
        collision: CollisionTest,
    ) -> Result<Self, PredictionError> {
        let tracked = indices
            .iter()
            .map(|&index| {
                let v = &nominal.vehicles()[index];
                Tracked {
                    index,
                    bounds: StateBounds::point(v),
                    pre_bounds: StateBounds::point(v),
                    theta,
                    theta_box: theta_box(&theta),
                    prev_target: None,
                    prev_lane: None,
                    decision: FrameDecision::nominal(v),
                    steering: Interval::ZERO,
                    acceleration: Interval::ZERO,
                    heading: None,
                    local: None,
                    lpv: None,
                }
            })
            .collect();
        Ok(Self { nominal, tracked, predictor, collision, possibly_crashed: false })
    }

    /// The nominal scene (nominal θ for the interval vehicles; the ego's `crashed` flag is
    /// also set when the worst-case test fired).
    #[must_use]
    pub fn nominal(&self) -> &Scene {
        &self.nominal
    }

    /// The predictor in use.
    #[must_use]
    pub fn predictor(&self) -> Predictor {
        self.predictor
    }

    /// Whether the worst-case test has fired (or the nominal ego crashed).
    #[must_use]
    pub fn possibly_crashed(&self) -> bool {
        self.possibly_crashed || self.nominal.ego().is_some_and(|e| e.crashed)
    }

    /// Indices (into the nominal scene's vehicles) of the interval vehicles.
    pub fn interval_vehicles(&self) -> impl Iterator<Item = usize> + '_ {
        self.tracked.iter().map(|t| t.index)
    }

    /// The state bounds of vehicle `index`, if it is an interval vehicle.
    #[must_use]
    pub fn bounds(&self, index: usize) -> Option<StateBounds> {
        self.tracked.iter().find(|t| t.index == index).map(|t| t.bounds)
    }

    /// The discrete decisions the last frame's prediction of vehicle `index` assumed.
    #[must_use]
    pub fn decision(&self, index: usize) -> Option<FrameDecision> {
        self.tracked.iter().find(|t| t.index == index).map(|t| t.decision)
    }

    fn tracked_bounds(&self, j: usize) -> Option<StateBounds> {
        self.tracked.iter().find(|t| t.index == j).map(|t| t.bounds)
    }

    /// One simulation frame: `act()` of the nominal scene, the interval update of every
    /// interval vehicle, the nominal `step(dt)`, then the worst-case collision test.
    pub fn step_frame(&mut self, dt: f64) {
        self.nominal.act();
        for t in &mut self.tracked {
            t.pre_bounds = t.bounds;
        }
        match self.predictor {
            Predictor::Sound => self.sound_frame(dt),
            Predictor::Compat | Predictor::CompatLpv => self.compat_frame(dt),
        }
        self.collide(dt);
    }

    fn box_of(&self, j: usize) -> SoundBox {
        self.tracked_bounds(j).map_or_else(
            || sound_box(&StateBounds::point(&self.nominal.vehicles()[j])),
            |b| sound_box(&b),
        )
    }

    /// The carried local coordinates of tracked vehicle `k` on its nominal's current lane
    /// (transferred from the previous lane of the same circle, else derived from the box when
    /// the lane is circular), intersected with the box-derived ones.
    fn local_of(&self, k: usize, me: &SoundBox) -> Option<Local> {
        let t = &self.tracked[k];
        let net = self.nominal.network();
        let lane_ix = self.nominal.vehicles()[t.index].lane;
        let lane = net.lane(lane_ix);
        if !local::is_circular(lane) {
            return None;
        }
        let (gs, gr) = geometry::local_coordinates(lane, me.position());
        let carried = t.local.and_then(|l| {
            if l.lane == lane_ix {
                Some(l)
            } else {
                local::transfer(net.lane(l.lane), lane, l.s, l.r)
            }
        });
        let (s, r) = match carried {
            Some(l) => (l.s.intersect(gs).unwrap_or(l.s), l.r.intersect(gr).unwrap_or(l.r)),
            None if gs.is_bounded() && gr.is_bounded() => (gs, gr),
            None => return None,
        };
        // (The position box was cut to the polar box of these coordinates at the end of the
        // previous frame; a transfer re-expresses the same positions.)
        Some(Local { lane: lane_ix, s, r })
    }

    fn sound_frame(&mut self, dt: f64) {
        let profile = self.nominal.profile();
        let net = self.nominal.network().clone();
        for k in 0..self.tracked.len() {
            let t = &self.tracked[k];
            let i = t.index;
            let v = &self.nominal.vehicles()[i];
            let me = sound_box(&t.bounds);
            let theta = t.theta_box;
            let local = self.local_of(k, &me);
            // Road-previous targets stay candidates while some of the box has not reached the
            // switching point of `follow_road`.
            let mut prev = t.prev_target;
            if let Some(last) = t.decision.targets[0]
                && last.road != v.target_lane.road
            {
                prev = Some(last);
            }
            let switch_at = |lane: LaneIndex| net.lane(lane).length() - VEHICLE_LENGTH / 2.0;
            // The box's local coordinates on each lane it is evaluated on, computed once.
            let mut cache = LocalCache::new(me);
            if let Some(l) = local {
                cache.seed(l.lane, l.s, l.r);
            }
            let mut s_on = |lane: LaneIndex| cache.get(&net, lane).0;
            prev = prev.filter(|&l| l != v.target_lane && s_on(l).lo() <= switch_at(l));
            let mut targets = [Some(v.target_lane), prev, None];
            if s_on(v.target_lane).hi() > switch_at(v.target_lane) {
                let mut route = v.route;
                let next =
                    net.next_lane(v.target_lane, &mut route, v.position, profile, &mut |_| 0);
                if next != v.target_lane && Some(next) != prev {
                    targets[2] = Some(next);
                }
            }
            // Candidate current (closest) lanes: from a small pool (the nominal lane, the
            // nominal's previous lane and the candidate targets), those whose distance to the
            // box may be the smallest.
            let mut prev_lane = t.prev_lane;
            if t.decision.lanes[0] != Some(v.lane) {
                prev_lane = t.decision.lanes[0];
            }
            let mut pool = [Some(v.lane), prev_lane, targets[0], targets[1], targets[2]];
            for a in 1..pool.len() {
                if pool[..a].contains(&pool[a]) {
                    pool[a] = None;
                }
            }
            let mut lanes = [Some(v.lane), None, None];
            if pool[1..].iter().any(Option::is_some) {
                let mut dist = [Interval::ENTIRE; 5];
                let mut best = f64::INFINITY;
                for (d, l) in dist.iter_mut().zip(&pool) {
                    if let Some(l) = *l {
                        *d = lane_distance(net.lane(l), cache.get(&net, l), &me, profile);
                        best = best.min(d.hi());
                    }
                }
                let mut n_lanes = 1;
                for (d, l) in dist.iter().zip(&pool).skip(1) {
                    if l.is_some() && d.lo() <= best && n_lanes < lanes.len() {
                        lanes[n_lanes] = *l;
                        n_lanes += 1;
                    }
                }
            }
            prev_lane = prev_lane.filter(|p| lanes.contains(&Some(*p)));
            let mut fronts = [None; 3];
            let mut target_fronts = [None; 3];
            let mut heading = None;
            let (steering, acceleration) = if v.crashed {
                (Interval::ZERO, -me.speed)
            } else {
                let mut steering: Option<Interval> = None;
                for c in targets.iter().flatten() {
                    let d =
                        sound::steering(&me, &theta, net.lane(*c), cache.get(&net, *c), profile);
                    steering = Some(steering.map_or(d, |s| s.hull(d)));
                }
                // Each candidate target's monotone heading bound; their hull covers every
                // trajectory following one of them.
                if let Some(d) = steering {
                    for c in targets.iter().flatten() {
                        let sr = cache.get(&net, *c);
                        let n = sound::heading_step(&me, &theta, net.lane(*c), sr, d, dt, profile);
                        let Some(n) = n else {
                            heading = None;
                            break;
                        };
                        heading = Some(heading.map_or(n, |h: Interval| h.hull(n)));
                    }
                }
                let law = |s_me: Interval, lane: LaneIndex, f: Option<usize>| {
                    let fb = f.map(|j| self.box_of(j));
                    let front = fb
                        .as_ref()
                        .map(|b| (b, geometry::local_coordinates(net.lane(lane), b.position()).0));
                    sound::acceleration(
                        &me,
                        s_me,
                        v.target_speed,
                        front,
                        &theta,
                        &v.params,
                        profile,
                    )
                };
                if profile == Profile::V1_12 {
                    for (m, c) in targets.iter().enumerate() {
                        if let Some(c) = *c
                            && lanes.iter().any(|l| l.is_some_and(|l| l != c))
                        {
                            target_fronts[m] = self.nominal.neighbours(i, Some(c)).0;
                        }
                    }
                }
                let mut acc: Option<Interval> = None;
                for (n, l) in lanes.iter().enumerate() {
                    let Some(l) = *l else { continue };
                    let front = self.nominal.neighbours(i, Some(l)).0;
                    fronts[n] = front;
                    let s_me = cache.get(&net, l).0;
                    let a_lane = law(s_me, l, front);
                    for (m, c) in targets.iter().enumerate() {
                        let Some(c) = *c else { continue };
                        let a = if profile == Profile::V2018 || c == l {
                            a_lane
                        } else {
                            a_lane.min(law(s_me, l, target_fronts[m]))
                        };
                        acc = Some(acc.map_or(a, |x| x.hull(a)));
                    }
                }
                (
                    steering.unwrap_or(Interval::ZERO),
                    sound::clip_acceleration(acc.unwrap_or(Interval::ENTIRE), &v.params),
                )
            };
            let tr = &mut self.tracked[k];
            tr.prev_target = prev;
            tr.prev_lane = prev_lane;
            tr.decision = FrameDecision { lanes, fronts, targets, target_fronts };
            tr.steering = steering;
            tr.acceleration = acceleration;
            tr.heading = heading;
            tr.local = local;
        }
        for t in &mut self.tracked {
            let old = sound_box(&t.bounds);
            let mut b = sound::kinematics(&old, t.steering, t.acceleration, dt, profile);
            // The carried local coordinates, one step on; the position box is cut to their
            // polar box (both enclose the position).
            t.local = t.local.and_then(|l| {
                let lane = net.lane(l.lane);
                let (s, r) =
                    local::step(lane, l.s, l.r, old.heading, old.speed, t.steering, dt, profile)?;
                Some(Local { lane: l.lane, s, r })
            });
            if let Some(l) = t.local
                && let Some(p) = local::position_box(net.lane(l.lane), l.s, l.r)
            {
                b.x = b.x.intersect(p.x).unwrap_or(b.x);
                b.y = b.y.intersect(p.y).unwrap_or(b.y);
            }
            // Both enclose the next heading: so does their intersection.
            if let Some(h) = t.heading.and_then(|h| h.intersect(b.heading)) {
                b.heading = h;
            }
            t.bounds = bounds_of(&b);
        }
        self.nominal.step(dt);
    }

    fn compat_frame(&mut self, dt: f64) {
        let profile = self.nominal.profile();
        let net = self.nominal.network().clone();
        // The road as each interval vehicle sees it when it steps: the vehicles before it in
        // the list have already stepped (`Road.step` steps them in order).
        let mut view = self.nominal.clone();
        for i in 0..view.vehicles().len() {
            if let Some(k) = self.tracked.iter().position(|t| t.index == i) {
                let v = view.vehicles()[i];
                let (t_bounds, t_theta) = (self.tracked[k].bounds, self.tracked[k].theta);
                let front = view.neighbours(i, Some(v.lane)).0;
                let front_bounds = front.map(|j| {
                    self.tracked_bounds(j)
                        .unwrap_or_else(|| StateBounds::point(&view.vehicles()[j]))
                });
                let bounds = if v.crashed {
                    StateBounds::point(&v)
                } else if self.predictor == Predictor::CompatLpv {
                    let tr = &mut self.tracked[k];
                    if tr.lpv.as_ref().is_none_or(|l| l.target() != v.target_lane) {
                        let input = LpvInputs {
                            nominal: &v,
                            lane: net.lane(v.lane),
                            target: net.lane(v.target_lane),
                            front: front
                                .zip(front_bounds)
                                .map(|(j, b)| (b, view.vehicles()[j].speed)),
                            theta: &t_theta,
                        };
                        tr.lpv = Some(Box::new(LpvPair::new(&t_bounds, &input)));
                    }
                    tr.lpv.as_mut().map_or(t_bounds, |l| l.step(dt, net.lane(v.target_lane)))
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
        self.nominal.step(dt);
    }

    fn collide(&mut self, dt: f64) {
        let profile = self.nominal.profile();
        let Some(e) = self.nominal.vehicles().iter().position(Vehicle::is_ego) else { return };
        for k in 0..self.tracked.len() {
            let t = &self.tracked[k];
            let (index, bounds, pre_bounds) = (t.index, t.bounds, t.pre_bounds);
            let ego = self.nominal.vehicles()[e];
            let other = self.nominal.vehicles()[index];
            let hit = match self.collision {
                CollisionTest::Off => false,
                CollisionTest::Reference => {
                    !other.crashed && worst_case_collision(&ego, &bounds, other.heading, profile)
                }
                CollisionTest::Sound => {
                    // 2018 checks each vehicle right after it steps, against vehicles that may
                    // not have stepped yet: cover the pre-step box too.
                    let b = match profile {
                        Profile::V2018 => pre_bounds.hull(&bounds),
                        Profile::V1_12 => bounds,
                    };
                    possible_collision(&ego, &b, profile, dt)
                }
            };
            if hit {
                self.possibly_crashed = true;
                let speed = ego.speed.min(other.speed);
                let vs = self.nominal.vehicles_mut();
                vs[e].speed = speed;
                vs[e].crashed = true;
                vs[index].speed = speed;
                vs[index].crashed = true;
            }
        }
    }

    /// One decision of the roundabout loop (the same frame loop as
    /// [`crate::simulate_decision`]): the ego's meta-action, then `frames` frames; 2018 stops
    /// at a crash or at `duration` decisions. Returns whether the state is terminal (possibly
    /// crashed, or 2018's duration reached).
    pub fn step_decision(
        &mut self,
        action: MetaAction,
        frames: u32,
        dt: f64,
        duration: u32,
    ) -> bool {
        self.step_decision_with(action, frames, dt, duration, |_| {})
    }

    /// [`IntervalScene::step_decision`], calling `on_frame` after every frame.
    pub fn step_decision_with(
        &mut self,
        action: MetaAction,
        frames: u32,
        dt: f64,
        duration: u32,
        mut on_frame: impl FnMut(&Self),
    ) -> bool {
        self.nominal.decisions += 1;
        match self.nominal.profile() {
            Profile::V1_12 => {
                for f in 0..frames {
                    if f == 0 {
                        self.nominal.ego_act(action);
                    }
                    self.step_frame(dt);
                    on_frame(self);
                }
                self.possibly_crashed()
            }
            Profile::V2018 => {
                self.nominal.ego_act(action);
                for _ in 0..frames {
                    self.step_frame(dt);
                    on_frame(self);
                    if self.possibly_crashed() || self.nominal.decisions >= duration {
                        break;
                    }
                }
                self.possibly_crashed() || self.nominal.decisions >= duration
            }
        }
    }
}

/// The roundabout as a deterministic MDP on interval scenes: what the authors' interval robust
/// planner ran (their deterministic planner on `change_vehicles(IntervalVehicle)` copies).
///
/// The reward is a lower bound of the point reward over the interval state: the ego is
/// counted as crashed as soon as the worst-case test fires; it is clamped to \[0, 1\] (1.12.1's
/// reward can dip below 0; clamping is monotone, so it stays a lower bound of the clamped
/// point reward). Terminal = possibly crashed (or, in 2018, the duration reached).
#[derive(Clone, Debug)]
pub struct IntervalRoundabout {
    env: Roundabout,
    theta: ParamBox,
    predictor: Predictor,
    collision: CollisionTest,
}

impl IntervalRoundabout {
    /// The interval MDP over `env`, with parameter box `theta`, predictor and collision test.
    ///
    /// # Errors
    /// [`PredictionError::InvalidParameterBox`].
    pub fn new(
        env: Roundabout,
        theta: ParamBox,
        predictor: Predictor,
        collision: CollisionTest,
    ) -> Result<Self, PredictionError> {
        check_box(&theta)?;
        Ok(Self { env, theta, predictor, collision })
    }

    /// The point environment.
    #[must_use]
    pub fn env(&self) -> &Roundabout {
        &self.env
    }

    /// The interval state of a point scene (`change_vehicles`).
    ///
    /// # Errors
    /// Never for a box accepted by [`IntervalRoundabout::new`]; kept fallible for symmetry.
    pub fn interval_state(&self, scene: &Scene) -> Result<IntervalScene, PredictionError> {
        IntervalScene::new(scene, self.theta, self.predictor, self.collision)
    }

    /// The reward lower bound of the state reached by `action`, clamped to \[0, 1\].
    #[must_use]
    pub fn reward_lower_bound(&self, state: &IntervalScene, action: MetaAction) -> f64 {
        RewardModel::of(self.env.config().profile).reward(state.nominal(), action).clamp(0.0, 1.0)
    }
}

impl DeterministicMdp for IntervalRoundabout {
    type State = IntervalScene;
    type Action = MetaAction;

    fn actions(&self, state: &IntervalScene, out: &mut Vec<MetaAction>) {
        self.env.available_actions(state.nominal(), out);
    }

    fn step(&self, state: &mut IntervalScene, action: MetaAction) -> Outcome {
        let terminal =
            state.step_decision(action, FRAMES_PER_DECISION, DT, self.env.config().duration);
        Outcome { reward: self.reward_lower_bound(state, action), terminal }
    }
}
