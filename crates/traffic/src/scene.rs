//! A scene: the shared road network, the vehicles in list order (ego first) and the scene's RNG;
//! decisions (IDM/MOBIL, linear laws, ego meta-actions), stepping in each profile's order, and
//! collisions (highway-env `road/road.py`, `Road.act` / `Road.step`; `vehicle/objects.py`,
//! `RoadObject.handle_collisions`; `utils.py`, `rotated_rectangles_intersect`;
//! `vehicle/behavior.py`, `IDMVehicle.act` / `change_lane_policy` / `mobil`; and the 2018
//! tree's `Vehicle.check_collision`).

use std::cell::Cell;
use std::sync::Arc;

use glam::DVec2;
use rand::rngs::ChaCha8Rng;
use rand::{Rng, SeedableRng};

use crate::TrafficError;
use crate::network::{LaneIndex, RoadNetwork};
use crate::profile::{DriverParams, Profile};
use crate::vehicle::{Behavior, LENGTH, MetaAction, SpeedGrid, Vehicle, WIDTH};

/// The largest absolute position coordinate a scene accepts, in metres (a million kilometres:
/// far beyond any road, and small enough that squared distances and the default timer
/// `(x + y)·π` of [`Vehicle::new`] stay finite).
pub const MAX_COORDINATE: f64 = 1e9;

/// A traffic scene. Cloning copies the vehicles and the RNG and shares the network.
#[derive(Clone, Debug)]
pub struct Scene {
    network: Arc<RoadNetwork>,
    profile: Profile,
    vehicles: Vec<Vehicle>,
    grid: SpeedGrid,
    rng: SceneRng,
    /// Decisions taken so far (the env's step counter).
    pub(crate) decisions: u32,
    /// Slot `j`: vehicle `j`'s local coordinates on its lane at its position, as the last step
    /// computed them (`Lane::local_coordinates`'s values), for the first [`CACHED_VEHICLES`]
    /// vehicles; `None` when that step changed its lane. Every slot is cleared when the
    /// vehicles are handed out for changes ([`Scene::vehicles_mut`]), and slots past the list
    /// stay empty (the list only grows), so a slot never outlives the position it was computed at.
    local_cache: [Option<Known>; CACHED_VEHICLES],
}

/// Vehicles whose lane coordinates a scene carries from one step to the next decision.
const CACHED_VEHICLES: usize = 8;

/// A clonable handle on a ChaCha8 stream (rand 0.10's `ChaCha8Rng` is not `Clone`): the seed
/// and the word position. Draws are rare (2018 next-road draws, hooks, spawning), so the
/// generator is rebuilt at the stored position for each batch of draws.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SceneRng {
    seed: [u8; 32],
    word_pos: u128,
}

impl SceneRng {
    /// The stream of `ChaCha8Rng::seed_from_u64(seed)`.
    #[must_use]
    pub fn seed_from_u64(seed: u64) -> Self {
        Self { seed: ChaCha8Rng::seed_from_u64(seed).get_seed(), word_pos: 0 }
    }

    /// Runs `f` on the generator at the current position and advances the position.
    pub fn with<R>(&mut self, f: impl FnOnce(&mut ChaCha8Rng) -> R) -> R {
        let mut rng = ChaCha8Rng::from_seed(self.seed);
        rng.set_word_pos(self.word_pos);
        let out = f(&mut rng);
        self.word_pos = rng.get_word_pos();
        out
    }
}

/// Uniform draw in [0, 1) with 53 random bits.
pub(crate) fn unit(rng: &mut ChaCha8Rng) -> f64 {
    (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// Uniform integer in 0..n (n ≥ 1).
pub(crate) fn below(rng: &mut ChaCha8Rng, n: usize) -> usize {
    ((unit(rng) * n as f64) as usize).min(n.saturating_sub(1))
}

/// Standard normal by the Box–Muller transform (two uniforms per draw).
pub(crate) fn normal(rng: &mut ChaCha8Rng) -> f64 {
    let u1 = 1.0 - unit(rng); // (0, 1]
    let u2 = unit(rng);
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

impl Scene {
    /// An empty scene on `network`.
    #[must_use]
    pub fn new(network: Arc<RoadNetwork>, profile: Profile, grid: SpeedGrid, seed: u64) -> Self {
        Self {
            network,
            profile,
            vehicles: Vec::with_capacity(8),
            grid,
            rng: SceneRng::seed_from_u64(seed),
            decisions: 0,
            local_cache: [None; CACHED_VEHICLES],
        }
    }

    /// The shared network.
    #[must_use]
    pub fn network(&self) -> &Arc<RoadNetwork> {
        &self.network
    }

    /// The profile.
    #[must_use]
    pub fn profile(&self) -> Profile {
        self.profile
    }

    /// The ego's speed grid.
    #[must_use]
    pub fn grid(&self) -> &SpeedGrid {
        &self.grid
    }

    /// Vehicles in list order.
    #[must_use]
    pub fn vehicles(&self) -> &[Vehicle] {
        &self.vehicles
    }

    /// Mutable vehicles (for hooks and tests). Changes are not checked: a lane, route or
    /// parameter that [`Scene::validate`] would reject may make a later step panic, so call it
    /// after changes that come from outside.
    pub fn vehicles_mut(&mut self) -> &mut [Vehicle] {
        // The caller may move vehicles or change their lanes: forget what the last step left.
        self.local_cache = [None; CACHED_VEHICLES];
        &mut self.vehicles
    }

    /// The scene's RNG (2018 next-road draws, route and behaviour redraws).
    pub fn rng_mut(&mut self) -> &mut SceneRng {
        &mut self.rng
    }

    /// Decisions taken so far.
    #[must_use]
    pub fn decisions(&self) -> u32 {
        self.decisions
    }

    /// Appends a vehicle (road.vehicles order), after checking it against the scene's network
    /// and grid ([`Scene::validate`] lists the checks).
    ///
    /// # Errors
    /// [`TrafficError::InvalidVehicle`] naming the vehicle's index, the field and the value.
    pub fn push(&mut self, vehicle: Vehicle) -> Result<(), TrafficError> {
        self.check_network()?;
        self.check_vehicle(self.vehicles.len(), &vehicle)?;
        self.vehicles.push(vehicle);
        Ok(())
    }

    /// Appends a vehicle built from this scene's network by the crate's own constructors.
    pub(crate) fn push_trusted(&mut self, vehicle: Vehicle) {
        debug_assert!(self.check_vehicle(self.vehicles.len(), &vehicle).is_ok());
        self.vehicles.push(vehicle);
    }

    /// Checks what stepping the scene relies on (after changes through
    /// [`Scene::vehicles_mut`], for instance): every lane's speed limit is finite and
    /// non-negative, or none; and for every vehicle, its `lane`, `target_lane` and route steps are
    /// of this network, its position is within ±[`MAX_COORDINATE`] on both axes, its other state
    /// (heading, speed, target speed, timer) and parameters are finite, its acceleration bound is
    /// non-negative, and an ego's speed index is on the grid. A scene that fails these may panic
    /// when stepped.
    ///
    /// # Errors
    /// The first failure: [`TrafficError::InvalidVehicle`] or, for a lane's speed limit,
    /// [`TrafficError::BadConfig`].
    pub fn validate(&self) -> Result<(), TrafficError> {
        self.check_network()?;
        self.vehicles.iter().enumerate().try_for_each(|(i, v)| self.check_vehicle(i, v))
    }

    fn check_network(&self) -> Result<(), TrafficError> {
        for &ix in self.network.lanes_in_order() {
            if let Some(limit) = self.network.lane(ix).speed_limit()
                && !(limit.is_finite() && limit >= 0.0)
            {
                let (from, to, id) = self.network.describe(ix);
                return Err(TrafficError::BadConfig {
                    field: "speed_limit",
                    value: format!("{limit} on lane ({from}, {to}, {id})"),
                    expected: "a finite speed limit of at least 0 m/s, or none",
                });
            }
        }
        Ok(())
    }

    fn check_vehicle(&self, index: usize, v: &Vehicle) -> Result<(), TrafficError> {
        let bad = |field: &'static str, value: String, expected: String| {
            Err(TrafficError::InvalidVehicle { index, field, value, expected })
        };
        let net = &self.network;
        let roads = net.road_count();
        for (field, lane) in [("lane", v.lane), ("target_lane", v.target_lane)] {
            if net.get_lane(lane).is_none() {
                return bad(
                    field,
                    format!("(road {}, lane {})", lane.road, lane.id),
                    format!("a lane of the scene's network ({roads} roads)"),
                );
            }
        }
        for (k, step) in v.route.steps().iter().enumerate() {
            let lanes = (usize::from(step.road) < roads).then(|| net.lane_count(step.road));
            let ok = lanes.is_some_and(|n| step.lane.is_none_or(|l| usize::from(l) < n));
            if !ok {
                return bad(
                    "route",
                    format!("step {k}: (road {}, lane {:?})", step.road, step.lane),
                    format!("roads and lanes of the scene's network ({roads} roads)"),
                );
            }
        }
        for (field, x) in [("position.x", v.position.x), ("position.y", v.position.y)] {
            // Checked first: beyond the bound, the timer's (x + y)·π of `Vehicle::new` and the
            // lane geometry's squared distances overflow, and the error would name those.
            if !(x.is_finite() && x.abs() <= MAX_COORDINATE) {
                return bad(
                    field,
                    x.to_string(),
                    format!("a finite coordinate within ±{MAX_COORDINATE:e} m"),
                );
            }
        }
        let state = [
            ("heading", v.heading),
            ("speed", v.speed),
            ("target_speed", v.target_speed),
            ("timer", v.timer),
        ];
        let p = &v.params;
        let params = [
            ("params.delta", p.delta),
            ("params.comfort_acc_max", p.comfort_acc_max),
            ("params.comfort_acc_min", p.comfort_acc_min),
            ("params.acc_max", p.acc_max),
            ("params.distance_wanted", p.distance_wanted),
            ("params.time_wanted", p.time_wanted),
            ("params.politeness", p.politeness),
            ("params.lane_change_min_acc_gain", p.lane_change_min_acc_gain),
            ("params.lane_change_max_braking_imposed", p.lane_change_max_braking_imposed),
            ("params.lane_change_delay", p.lane_change_delay),
        ];
        for (field, x) in state.into_iter().chain(params) {
            if !x.is_finite() {
                return bad(field, x.to_string(), "a finite number".to_owned());
            }
        }
        if p.acc_max < 0.0 {
            return bad("params.acc_max", p.acc_max.to_string(), "at least 0 m/s²".to_owned());
        }
        match v.behavior {
            Behavior::Ego { speed_index } if usize::from(speed_index) >= self.grid.len() => bad(
                "behavior.speed_index",
                speed_index.to_string(),
                format!("an index on the scene's {}-speed grid", self.grid.len()),
            ),
            Behavior::Linear(l) if !l.theta_a.iter().chain(&l.theta_b).all(|x| x.is_finite()) => {
                bad(
                    "behavior.theta",
                    format!("{:?} {:?}", l.theta_a, l.theta_b),
                    "finite parameters".to_owned(),
                )
            }
            _ => Ok(()),
        }
    }

    /// The ego: the first vehicle whose behaviour is [`Behavior::Ego`].
    #[must_use]
    pub fn ego(&self) -> Option<&Vehicle> {
        self.vehicles.iter().find(|v| v.is_ego())
    }

    /// The ego's high-level action (`MDPVehicle.act(name)`), applied to the first ego vehicle.
    pub fn ego_act(&mut self, action: MetaAction) {
        if let Some(i) = self.vehicles.iter().position(Vehicle::is_ego) {
            let world = World::new(&self.network, self.profile, &self.grid, &self.local_cache);
            world.mdp_act(i, &mut self.vehicles[i], Some(action), &mut self.rng);
            world.steer(i, &mut self.vehicles[i]);
        }
    }

    /// `Road.act()`: every vehicle decides in list order; later vehicles see the set-points of
    /// earlier ones.
    pub fn act(&mut self) {
        let world = World::new(&self.network, self.profile, &self.grid, &self.local_cache);
        for i in 0..self.vehicles.len() {
            // A decision never reads its own entry of the list, so the vehicle is decided in
            // place while the others are seen through the two slices around it.
            let (before, rest) = self.vehicles.split_at_mut(i);
            let Some((v, after)) = rest.split_first_mut() else { break };
            let others = Others { before, after };
            match v.behavior {
                Behavior::Ego { .. } => world.mdp_act(i, v, None, &mut self.rng),
                Behavior::Idm | Behavior::Linear(_) => world.idm_act(v, others, &mut self.rng),
            }
        }
        // The steering commands last: no decision reads another vehicle's steering, and each
        // depends only on that vehicle's state once decided (independent work to overlap).
        for (i, v) in self.vehicles.iter_mut().enumerate() {
            world.steer(i, v);
        }
    }

    /// `Road.step(dt)` in the profile's order: 1.12.1 steps every vehicle then checks pairs
    /// i < j with the swept SAT test; 2018 interleaves (vehicle i steps, then checks every other
    /// vehicle, stepped or not).
    ///
    /// # Errors
    /// [`TrafficError::BadConfig`] naming `dt` unless it is finite and positive; the scene is
    /// not changed then.
    pub fn step(&mut self, dt: f64) -> Result<(), TrafficError> {
        check_dt(dt)?;
        self.step_unchecked(dt);
        Ok(())
    }

    /// [`Scene::step`] for a `dt` the caller has checked with [`check_dt`] (or a constant).
    pub(crate) fn step_unchecked(&mut self, dt: f64) {
        match self.profile {
            Profile::V1_12 => {
                // Kinematics, then the closest lanes: each vehicle's step reads only itself, so
                // the two passes give the same values (and independent work to overlap).
                // Staged across vehicles (same calls on the same values): the tangents, the
                // slip angles, then the rest, so that the CPU overlaps independent chains.
                for chunk in self.vehicles.chunks_mut(CACHED_VEHICLES) {
                    let mut beta = [0.0; CACHED_VEHICLES];
                    for (b, v) in beta.iter_mut().zip(chunk.iter_mut()) {
                        v.integrate_begin(dt, Profile::V1_12);
                        *b = v.steering.tan();
                    }
                    for b in &mut beta[..chunk.len()] {
                        *b = (0.5 * *b).atan();
                    }
                    for (b, v) in beta.iter().zip(chunk.iter_mut()) {
                        v.integrate_end_1_12(dt, *b);
                    }
                }
                self.relocate_all(Profile::V1_12);
                for i in 0..self.vehicles.len() {
                    let (head, tail) = self.vehicles.split_at_mut(i + 1);
                    let a = &mut head[i];
                    for b in tail {
                        handle_collision_sat(a, b, dt);
                    }
                }
            }
            Profile::V2018 => {
                let n = self.vehicles.len();
                for i in 0..n {
                    self.vehicles[i].integrate(dt, Profile::V2018);
                    for j in 0..n {
                        if i != j {
                            let (a, b) = pair_mut(&mut self.vehicles, i, j);
                            check_collision_2018(a, b);
                        }
                    }
                }
                // The closest lanes last: collisions change speeds and flags, never positions
                // or headings, and nothing above reads a lane, so this is the interleaved
                // order's result.
                self.relocate_all(Profile::V2018);
            }
        }
    }

    /// The closest-lane updates of a frame, staged across vehicles (every vehicle's current-lane
    /// metric, then every search: the same operations per vehicle, as independent work).
    fn relocate_all(&mut self, profile: Profile) {
        let net = &*self.network;
        for (c, chunk) in self.vehicles.chunks_mut(CACHED_VEHICLES).enumerate() {
            let mut metrics = [((0.0, 0.0), 0.0); CACHED_VEHICLES];
            for (m, v) in metrics.iter_mut().zip(chunk.iter()) {
                *m = v.relocate_begin(net, profile);
            }
            for (k, (m, v)) in metrics.iter().zip(chunk.iter_mut()).enumerate() {
                let local = v.relocate_end(net, profile, *m);
                remember(&mut self.local_cache, c * CACHED_VEHICLES + k, v, local);
            }
        }
    }

    /// Front and rear neighbours of vehicle `me` on `lane` (default: its current lane), as
    /// indices into [`Scene::vehicles`].
    ///
    /// # Errors
    /// [`TrafficError::UnknownVehicle`] if there is no vehicle `me`;
    /// [`TrafficError::UnknownLane`] if `lane` is not a lane of the network.
    pub fn neighbours(
        &self,
        me: usize,
        lane: Option<LaneIndex>,
    ) -> Result<(Option<usize>, Option<usize>), TrafficError> {
        let count = self.vehicles.len();
        let v = self.vehicles.get(me).ok_or(TrafficError::UnknownVehicle { index: me, count })?;
        let lane = lane.unwrap_or(v.lane);
        if self.network.get_lane(lane).is_none() {
            let (from, to, id) = self.network.describe(lane);
            return Err(TrafficError::UnknownLane {
                from,
                to,
                id: id.to_string(),
                reason: format!("the network has no lane {} on road {}", lane.id, lane.road),
            });
        }
        Ok(self.neighbours_unchecked(me, lane))
    }

    /// [`Scene::neighbours`] for a vehicle index and lane known to be valid.
    pub(crate) fn neighbours_unchecked(
        &self,
        me: usize,
        lane: LaneIndex,
    ) -> (Option<usize>, Option<usize>) {
        let world = World::new(&self.network, self.profile, &self.grid, &self.local_cache);
        let others = Others { before: &self.vehicles[..me], after: &self.vehicles[me + 1..] };
        world.neighbours_outlined(&self.vehicles[me], lane, others)
    }
}

/// Records the coordinates a step computed for vehicle `i` on its lane, or none (positions
/// change only in steps and through [`Scene::vehicles_mut`], so they stay valid for the next
/// decisions).
fn remember(
    cache: &mut [Option<Known>; CACHED_VEHICLES],
    i: usize,
    v: &Vehicle,
    local: Option<(f64, f64)>,
) {
    if let Some(slot) = cache.get_mut(i) {
        *slot = local.map(|(s, r)| Known { lane: v.lane, s, r });
    }
}

/// The state of one neighbour search ([`World::neighbours`]): the decider, the lane and
/// margin, the decider's `s` once needed, and the front and rear so far (index, `s`).
struct Search<'a> {
    v: &'a Vehicle,
    lane_index: LaneIndex,
    margin: f64,
    s: Option<f64>,
    front: Option<(usize, f64)>,
    rear: Option<(usize, f64)>,
}

/// A vehicle with its index in the scene's list.
type Seen<'a> = (usize, &'a Vehicle);

/// The other vehicles of a decision: the list without the deciding vehicle `me`, as the slices
/// before and after it (indices are those of the full list).
#[derive(Clone, Copy)]
struct Others<'a> {
    before: &'a [Vehicle],
    after: &'a [Vehicle],
}

impl<'a> Others<'a> {
    /// Vehicle `j` of the full list (`j` ≠ `me`), with its index.
    fn get(self, j: usize) -> Seen<'a> {
        let me = self.before.len();
        (j, if j < me { &self.before[j] } else { &self.after[j - me - 1] })
    }

    /// The others in list order, with their indices in the full list.
    fn iter(self) -> impl Iterator<Item = (usize, &'a Vehicle)> {
        let me = self.before.len();
        self.before
            .iter()
            .enumerate()
            .chain(self.after.iter().enumerate().map(move |(k, u)| (me + 1 + k, u)))
    }
}

fn pair_mut(v: &mut [Vehicle], i: usize, j: usize) -> (&mut Vehicle, &mut Vehicle) {
    if i < j {
        let (a, b) = v.split_at_mut(j);
        (&mut a[i], &mut b[0])
    } else {
        let (a, b) = v.split_at_mut(i);
        (&mut b[0], &mut a[j])
    }
}

/// Borrowed context of a decision, with the vehicles' lane coordinates: positions do not change
/// while vehicles decide, so vehicle `j`'s coordinates on a lane, once known, serve the rest of
/// the `act()` phase (the values are the ones `Lane::local_coordinates` returns; per vehicle,
/// those on its lane the last step left and those on the last other lane asked for).
struct World<'a> {
    net: &'a RoadNetwork,
    profile: Profile,
    grid: &'a SpeedGrid,
    /// What the last step left ([`Scene`]'s `local_cache`), slot `j` for vehicle `j`.
    own: &'a [Option<Known>; CACHED_VEHICLES],
    /// Slot `j`: vehicle `j`'s coordinates on one more lane, the last [`World::local`] computed
    /// for it in this phase.
    other: [Cell<Option<Known>>; CACHED_VEHICLES],
}

/// Vehicle coordinates on one lane.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct Known {
    lane: LaneIndex,
    s: f64,
    r: f64,
}

impl<'a> World<'a> {
    /// A decision context over the coordinates the last step left (slot `j` for vehicle `j`).
    fn new(
        net: &'a RoadNetwork,
        profile: Profile,
        grid: &'a SpeedGrid,
        own: &'a [Option<Known>; CACHED_VEHICLES],
    ) -> Self {
        Self { net, profile, grid, own, other: Default::default() }
    }

    /// The coordinates of vehicle `j` on `lane` if the last step left them.
    #[inline]
    fn carried(&self, j: usize, lane: LaneIndex) -> Option<(f64, f64)> {
        let k = (*self.own.get(j)?)?;
        (k.lane == lane).then_some((k.s, k.r))
    }

    /// Local coordinates of vehicle `j` (`u`) on `lane`: the last step's, or this phase's.
    #[inline]
    fn local_of(&self, j: usize, u: &Vehicle, lane: LaneIndex) -> (f64, f64) {
        self.carried(j, lane).unwrap_or_else(|| self.local(j, u, lane))
    }

    /// [`World::local_of`] past the carried slot.
    fn local(&self, j: usize, u: &Vehicle, lane: LaneIndex) -> (f64, f64) {
        let slot = self.other.get(j);
        if let Some(k) = slot.and_then(Cell::get)
            && k.lane == lane
        {
            return (k.s, k.r);
        }
        let (s, r) = self.net.lane(lane).local_coordinates(u.position);
        if let Some(slot) = slot {
            slot.set(Some(Known { lane, s, r }));
        }
        (s, r)
    }

    /// `a.lane_distance_to(b)`: on `a`'s current lane.
    fn lane_distance(&self, (i, a): Seen<'_>, (j, b): Seen<'_>) -> f64 {
        self.local_of(j, b, a.lane).0 - self.local_of(i, a, a.lane).0
    }

    /// `follow_road`: once the vehicle is near the end of its target lane, the next lane of its
    /// route becomes the target.
    #[inline(always)]
    fn follow_road(&self, me: usize, v: &mut Vehicle, rng: &mut SceneRng) {
        let length = self.net.lane(v.target_lane).length();
        if self.local_of(me, v, v.target_lane).0 > length - crate::VEHICLE_LENGTH / 2.0 {
            self.next_target(v, rng);
        }
    }

    /// The target change of [`World::follow_road`], out of line (it runs only near lane ends).
    #[cold]
    #[inline(never)]
    fn next_target(&self, v: &mut Vehicle, rng: &mut SceneRng) {
        let mut draw = |n: usize| rng.with(|r| below(r, n));
        v.target_lane =
            self.net.next_lane(v.target_lane, &mut v.route, v.position, self.profile, &mut draw);
    }

    /// ControlledVehicle.act(meta) with MDPVehicle's FASTER/SLOWER on the speed grid.
    fn mdp_act(&self, me: usize, v: &mut Vehicle, action: Option<MetaAction>, rng: &mut SceneRng) {
        let change = match action {
            Some(MetaAction::Faster) => Some(1i64),
            Some(MetaAction::Slower) => Some(-1i64),
            _ => None,
        };
        let lateral = if let Some(delta) = change {
            let i = self.grid.index_of(v.speed) as i64 + delta;
            let i = i.clamp(0, self.grid.len() as i64 - 1) as usize;
            v.behavior = Behavior::Ego { speed_index: i as u8 };
            v.target_speed = self.grid.speeds()[i];
            None
        } else {
            action
        };
        self.follow_road(me, v, rng);
        let side = match lateral {
            Some(MetaAction::LaneRight) => Some(1i64),
            Some(MetaAction::LaneLeft) => Some(-1i64),
            _ => None,
        };
        if let Some(delta) = side {
            let count = self.net.lane_count(v.target_lane.road) as i64;
            let id = (i64::from(v.target_lane.id) + delta).clamp(0, count - 1) as u16;
            let candidate = LaneIndex { road: v.target_lane.road, id };
            if self.net.lane(candidate).is_reachable_from(v.position) {
                v.target_lane = candidate;
            }
        }
        v.acceleration = self.profile.control().kp_a * (v.target_speed - v.speed);
    }

    /// The steering command of a decided vehicle towards its target lane (the controlled
    /// vehicle's law, or the linear vehicle's); a crashed IDM or linear vehicle keeps its
    /// command, as its decision returns early.
    #[inline(always)]
    fn steer(&self, me: usize, v: &mut Vehicle) {
        if v.crashed && !v.is_ego() {
            return;
        }
        let (s, r) = self.local_of(me, v, v.target_lane);
        let target = self.net.lane(v.target_lane);
        v.steering = match v.behavior {
            Behavior::Linear(p) => v.linear_steering_at(p.theta_b, target, s, r, self.profile),
            _ => v.steering_control_at(target, s, r, self.profile),
        };
    }

    /// IDMVehicle.act / LinearVehicle.act.
    fn idm_act(&self, v: &mut Vehicle, all: Others<'_>, rng: &mut SceneRng) {
        let me = all.before.len();
        if v.crashed {
            return;
        }
        // 2018 quirk: the front vehicle is searched before follow_road / MOBIL, on the current
        // lane only, and is not min-combined with the target lane.
        let front_2018 = match self.profile {
            Profile::V2018 => self.neighbours(v, v.lane, all).0,
            Profile::V1_12 => None,
        };
        self.follow_road(me, v, rng);
        if v.enable_lane_change {
            self.change_lane_policy(v, all);
        }
        let caller: &Vehicle = v;
        let me = Some((me, caller));
        let acc = match self.profile {
            Profile::V2018 => self.acceleration(caller, me, front_2018.map(|j| all.get(j))),
            Profile::V1_12 => {
                let (front, _) = self.neighbours(caller, caller.lane, all);
                let mut a = self.acceleration(caller, me, front.map(|j| all.get(j)));
                if caller.lane != caller.target_lane {
                    let (front, _) = self.neighbours_outlined(caller, caller.target_lane, all);
                    a = a.min(self.acceleration(caller, me, front.map(|j| all.get(j))));
                }
                a
            }
        };
        let max = v.params.acc_max;
        v.acceleration = acc.clamp(-max, max);
    }

    /// The caller's longitudinal law applied to `ego` behind `front` (IDM or linear), with the
    /// caller's constants.
    #[inline(always)]
    fn acceleration(
        &self,
        caller: &Vehicle,
        ego: Option<Seen<'_>>,
        front: Option<Seen<'_>>,
    ) -> f64 {
        let Some(ego_seen) = ego else { return 0.0 };
        let ego = ego_seen.1;
        let p = &caller.params;
        match caller.behavior {
            Behavior::Linear(theta) => {
                let vt = ego.target_speed - ego.speed;
                let (mut dv, mut dp) = (0.0, 0.0);
                if let Some(front_seen) = front {
                    let front = front_seen.1;
                    let d_safe = match self.profile {
                        Profile::V1_12 => p.distance_wanted + ego.speed.max(0.0) * p.time_wanted,
                        Profile::V2018 => p.distance_wanted + ego.speed * p.time_wanted + LENGTH,
                    };
                    let d = self.lane_distance(ego_seen, front_seen);
                    dv = (front.speed - ego.speed).min(0.0);
                    dp = (d - d_safe).min(0.0);
                }
                theta.theta_a[0] * vt + theta.theta_a[1] * dv + theta.theta_a[2] * dp
            }
            _ => match self.profile {
                Profile::V1_12 => {
                    let mut target = ego.target_speed;
                    if let Some(limit) = self.net.lane(ego.lane).speed_limit() {
                        target = target.clamp(0.0, limit);
                    }
                    let ratio = ego.speed.max(0.0) / crate::lane::not_zero(target, true).abs();
                    let mut a = p.comfort_acc_max * (1.0 - ratio.powf(p.delta));
                    if let Some(front_seen @ (_, front)) = front {
                        let d = self.lane_distance(ego_seen, front_seen);
                        let gap = self.desired_gap(p, ego, front) / crate::lane::not_zero(d, true);
                        a -= p.comfort_acc_max * gap.powf(2.0);
                    }
                    a
                }
                Profile::V2018 => {
                    let ratio = ego.speed / crate::lane::not_zero(ego.target_speed, false);
                    let mut a = p.comfort_acc_max * (1.0 - ratio.powf(p.delta));
                    if let Some(front_seen @ (_, front)) = front {
                        let d = self.lane_distance(ego_seen, front_seen);
                        let gap = self.desired_gap(p, ego, front) / crate::lane::not_zero(d, false);
                        a -= p.comfort_acc_max * gap.powf(2.0);
                    }
                    a
                }
            },
        }
    }

    /// IDM desired gap d* with the caller's constants.
    fn desired_gap(&self, p: &DriverParams, ego: &Vehicle, front: &Vehicle) -> f64 {
        let ab = -p.comfort_acc_max * p.comfort_acc_min;
        let (d0, dv) = match self.profile {
            Profile::V1_12 => {
                let rel = ego.velocity() - front.velocity();
                let dir = ego.direction();
                (p.distance_wanted, rel.x * dir.x + rel.y * dir.y)
            }
            Profile::V2018 => {
                (p.distance_wanted + LENGTH / 2.0 + LENGTH / 2.0, ego.speed - front.speed)
            }
        };
        d0 + ego.speed * p.time_wanted + ego.speed * dv / (2.0 * ab.sqrt())
    }

    fn change_lane_policy(&self, v: &mut Vehicle, all: Others<'_>) {
        if v.lane != v.target_lane {
            if v.lane.road == v.target_lane.road {
                let me = all.before.len();
                for (j, u) in all.iter() {
                    if u.lane != v.target_lane && u.target_lane == v.target_lane {
                        let d = self.lane_distance((me, v), (j, u));
                        let d_star = self.desired_gap(&v.params, v, u);
                        if 0.0 < d && d < d_star {
                            v.target_lane = v.lane;
                            break;
                        }
                    }
                }
            }
            return;
        }
        if v.params.lane_change_delay >= v.timer {
            return;
        }
        v.timer = 0.0;
        let (sides, n) = self.net.side_lanes(v.lane);
        for &side in &sides[..n] {
            if !self.net.lane(side).is_reachable_from(v.position) {
                continue;
            }
            // 1.12.1 only: no lane change below 1 m/s.
            if self.profile == Profile::V1_12 && v.speed.abs() < 1.0 {
                continue;
            }
            if self.mobil(v, side, all) {
                v.target_lane = side;
            }
        }
    }

    fn mobil(&self, v: &Vehicle, lane: LaneIndex, all: Others<'_>) -> bool {
        let p = &v.params;
        let get = |j: Option<usize>| j.map(|j| all.get(j));
        let me = Some((all.before.len(), v));
        let (new_front, new_rear) = self.neighbours_outlined(v, lane, all);
        let (new_front, new_rear) = (get(new_front), get(new_rear));
        let new_rear_a = self.acceleration(v, new_rear, new_front);
        let new_rear_pred_a = self.acceleration(v, new_rear, me);
        if new_rear_pred_a < -p.lane_change_max_braking_imposed {
            return false;
        }
        let (old_front, old_rear) = self.neighbours_outlined(v, v.lane, all);
        let (old_front, old_rear) = (get(old_front), get(old_rear));
        let self_pred_a = self.acceleration(v, me, new_front);
        // 2018 quirk: a route lane id of 0 is falsy, so it counts as "no lane preference".
        let preferred = v
            .route
            .first()
            .and_then(|s| s.lane)
            .filter(|&id| self.profile == Profile::V1_12 || id != 0);
        if let Some(route_id) = preferred {
            let sign = |x: i64| x.signum();
            let target = i64::from(v.target_lane.id);
            if sign(i64::from(lane.id) - target) != sign(i64::from(route_id) - target) {
                return false;
            }
            if self_pred_a < -p.lane_change_max_braking_imposed {
                return false;
            }
        } else {
            let self_a = self.acceleration(v, me, old_front);
            let old_rear_a = self.acceleration(v, old_rear, me);
            let old_rear_pred_a = self.acceleration(v, old_rear, old_front);
            let jerk = self_pred_a - self_a
                + p.politeness * (new_rear_pred_a - new_rear_a + old_rear_pred_a - old_rear_a);
            if jerk < p.lane_change_min_acc_gain {
                return false;
            }
        }
        true
    }

    /// [`World::neighbours`] as a call, for the rarer searches (lane changes, other lanes).
    #[inline(never)]
    fn neighbours_outlined(
        &self,
        v: &Vehicle,
        lane_index: LaneIndex,
        all: Others<'_>,
    ) -> (Option<usize>, Option<usize>) {
        self.neighbours(v, lane_index, all)
    }

    /// `neighbour_vehicles` (highway-env `road/road.py`, `Road.neighbour_vehicles`): front = smallest s ≥ s_me (ties: later wins), rear =
    /// largest s < s_me (ties: earlier wins), among vehicles on the lane (1.12.1: margin 1;
    /// 2018: margin 0 and the candidate's current lane must be that lane or the same id on a
    /// downstream road).
    ///
    /// Inlined into the per-frame front searches (the current lane's);
    /// [`World::neighbours_outlined`] serves the others.
    #[inline(always)]
    fn neighbours(
        &self,
        v: &Vehicle,
        lane_index: LaneIndex,
        all: Others<'_>,
    ) -> (Option<usize>, Option<usize>) {
        let lane = self.net.lane(lane_index);
        let margin = match self.profile {
            Profile::V1_12 => 1.0,
            Profile::V2018 => 0.0,
        };
        let filter_2018 = self.profile == Profile::V2018;
        let lane_end = self.net.road_nodes(lane_index.road).1;
        let b = lane.on_lane_box(margin);
        // The cheap tests: the 2018 road filter, and the box outside which `on_lane` is false.
        let passes = |u: &Vehicle| {
            let p = u.position;
            !(filter_2018
                && u.lane != lane_index
                && !(u.lane.id == lane_index.id && self.net.road_nodes(u.lane.road).0 == lane_end))
                && b[0] <= p.x
                && p.x <= b[2]
                && b[1] <= p.y
                && p.y <= b[3]
        };
        let mut search = Search { v, lane_index, margin, s: None, front: None, rear: None };
        // Two plain loops (the list before and after the decider), the rest out of line.
        let me = all.before.len();
        for (j, u) in all.before.iter().enumerate() {
            if passes(u) {
                self.consider(&mut search, me, j, u);
            }
        }
        for (k, u) in all.after.iter().enumerate() {
            if passes(u) {
                self.consider(&mut search, me, me + 1 + k, u);
            }
        }
        (search.front.map(|f| f.0), search.rear.map(|r| r.0))
    }

    /// [`World::neighbours`] past the cheap tests: whether vehicle `j` (`u`) is on the lane,
    /// and if so where it falls against the front and rear found so far.
    #[inline(never)]
    fn consider(&self, search: &mut Search<'_>, me: usize, j: usize, u: &Vehicle) {
        let (lane_index, margin) = (search.lane_index, search.margin);
        let lane = self.net.lane(lane_index);
        // Exactly `local_coordinates_near`'s values: the carried ones when `u` is on the lane
        // (`on_lane_local` below applies the same |r| bound).
        let Some((su, ru)) = self
            .carried(j, lane_index)
            .or_else(|| lane.local_coordinates_near(u.position, lane.width() / 2.0 + margin))
        else {
            return;
        };
        if !lane.on_lane_local(su, ru, margin) {
            return;
        }
        // The decider's own s, computed once when a candidate first needs it (same value).
        let s = *search.s.get_or_insert_with(|| self.local_of(me, search.v, lane_index).0);
        if s <= su && search.front.is_none_or(|(_, sf)| su <= sf) {
            search.front = Some((j, su));
        }
        if su < s && search.rear.is_none_or(|(_, sr)| su > sr) {
            search.rear = Some((j, su));
        }
    }
}

/// Corners of a vehicle rectangle, (−,−), (−,+), (+,+), (+,−), rotated and translated.
fn polygon(v: &Vehicle) -> [DVec2; 4] {
    let (s, c) = v.heading.sin_cos();
    let (hl, hw) = (LENGTH / 2.0, WIDTH / 2.0);
    [(-hl, -hw), (-hl, hw), (hl, hw), (hl, -hw)]
        .map(|(x, y)| DVec2::new(c * x - s * y, s * x + c * y) + v.position)
}

fn project(poly: &[DVec2; 4], axis: DVec2) -> (f64, f64) {
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    for p in poly {
        let d = p.x * axis.x + p.y * axis.y;
        lo = lo.min(d);
        hi = hi.max(d);
    }
    (lo, hi)
}

fn interval_distance(min_a: f64, max_a: f64, min_b: f64, max_b: f64) -> f64 {
    if min_a < min_b { min_b - max_a } else { min_a - max_b }
}

fn mean(poly: &[DVec2; 4]) -> DVec2 {
    (poly[0] + poly[1] + poly[2] + poly[3]) / 4.0
}

/// Checks a simulation time step: finite and positive.
///
/// # Errors
/// [`TrafficError::BadConfig`] naming `dt` and its value.
pub(crate) fn check_dt(dt: f64) -> Result<(), TrafficError> {
    if dt.is_finite() && dt > 0.0 {
        Ok(())
    } else {
        Err(TrafficError::BadConfig {
            field: "dt",
            value: dt.to_string(),
            expected: "a finite time step above 0 s",
        })
    }
}

/// A cheap sufficient condition of `(d.x² + d.y²).sqrt() > reach` as computed in floating
/// point: one coordinate alone exceeds a positive, not tiny reach by more than the rounding of
/// the square root of the sum of squares (a few units in 2⁻⁵³; no square underflows then), so
/// the coarse circle tests skip far pairs without the squares; when it is false, the exact
/// test decides.
#[inline]
fn farther_on_an_axis(d: DVec2, reach: f64) -> bool {
    let far = reach * (1.0 + 1e-12);
    far > 1e-100 && (d.x.abs() > far || d.y.abs() > far)
}

/// 1.12.1 `handle_collisions`: coarse circle test, then the separating-axis test with swept
/// displacement; impacts are applied at the next step (which also sets `crashed`), current
/// overlaps crash both at once.
pub(crate) fn handle_collision_sat(a: &mut Vehicle, b: &mut Vehicle, dt: f64) {
    let diagonal = (LENGTH * LENGTH + WIDTH * WIDTH).sqrt();
    let d = b.position - a.position;
    let reach = diagonal + a.speed * dt;
    if farther_on_an_axis(d, reach) || (d.x * d.x + d.y * d.y).sqrt() > reach {
        return;
    }
    let pa = polygon(a);
    let pb = polygon(b);
    let disp = a.velocity() * dt - b.velocity() * dt;
    let mut intersecting = true;
    let mut will_intersect = true;
    let mut min_distance = f64::INFINITY;
    let mut axis_best = DVec2::ZERO;
    let centre = mean(&pa) - mean(&pb);
    for poly in [&pa, &pb] {
        for k in 0..4 {
            let (p1, p2) = (poly[k], poly[(k + 1) % 4]);
            let normal = DVec2::new(-p2.y + p1.y, p2.x - p1.x);
            let normal = normal / (normal.x * normal.x + normal.y * normal.y).sqrt();
            let (mut min_a, mut max_a) = project(&pa, normal);
            let (min_b, max_b) = project(&pb, normal);
            if interval_distance(min_a, max_a, min_b, max_b) > 0.0 {
                intersecting = false;
            }
            let vp = normal.x * disp.x + normal.y * disp.y;
            if vp < 0.0 {
                min_a += vp;
            } else {
                max_a += vp;
            }
            let distance = interval_distance(min_a, max_a, min_b, max_b);
            if distance > 0.0 {
                will_intersect = false;
            }
            if !intersecting && !will_intersect {
                break;
            }
            if distance.abs() < min_distance {
                min_distance = distance.abs();
                axis_best =
                    if centre.x * normal.x + centre.y * normal.y > 0.0 { normal } else { -normal };
            }
        }
    }
    if will_intersect {
        let translation = min_distance * axis_best;
        a.impact = Some(translation / 2.0);
        b.impact = Some(-translation / 2.0);
    }
    if intersecting {
        a.crashed = true;
        b.crashed = true;
    }
}

/// 2018 `check_collision`: skip if `a` is crashed or farther than L; rectangles scaled to 0.9;
/// on a hit both speeds become the minimum and both crash.
pub(crate) fn check_collision_2018(a: &mut Vehicle, b: &mut Vehicle) {
    if a.crashed {
        return;
    }
    let d = b.position - a.position;
    if farther_on_an_axis(d, LENGTH) || (d.x * d.x + d.y * d.y).sqrt() > LENGTH {
        return;
    }
    let ra = (a.position, 0.9 * LENGTH, 0.9 * WIDTH, a.heading);
    let rb = (b.position, 0.9 * LENGTH, 0.9 * WIDTH, b.heading);
    if rotated_rectangles_intersect(ra, rb, Profile::V2018) {
        let v = a.speed.min(b.speed);
        a.speed = v;
        b.speed = v;
        a.crashed = true;
        b.crashed = true;
    }
}

type Rect = (DVec2, f64, f64, f64);

/// highway-env's `rotated_rectangles_intersect`: a test point of one rectangle inside the other,
/// or vice versa.
pub(crate) fn rotated_rectangles_intersect(r1: Rect, r2: Rect, profile: Profile) -> bool {
    has_point_inside(r1, r2, profile) || has_point_inside(r2, r1, profile)
}

fn has_point_inside(r1: Rect, r2: Rect, profile: Profile) -> bool {
    let (c1, l1, w1, a1) = r1;
    let (l, w) = (l1 / 2.0, w1 / 2.0);
    // 2018 quirk: the (0, −w/2) midpoint is missing and (0, +w/2) is listed twice.
    let lower_mid = match profile {
        Profile::V2018 => (0.0, w),
        Profile::V1_12 => (0.0, -w),
    };
    let points =
        [(0.0, 0.0), (-l, 0.0), (l, 0.0), (0.0, w), lower_mid, (-l, -w), (-l, w), (l, -w), (l, w)];
    let (s, c) = a1.sin_cos();
    points.iter().any(|&(x, y)| {
        let p = c1 + DVec2::new(c * x - s * y, s * x + c * y);
        point_in_rotated_rectangle(p, r2)
    })
}

/// Quirk (both profiles): the point is rotated by R(+α) rather than R(−α), so the test is
/// against the rectangle mirrored about its own axis.
fn point_in_rotated_rectangle(p: DVec2, r: Rect) -> bool {
    let (center, length, width, angle) = r;
    let (s, c) = angle.sin_cos();
    let d = p - center;
    let ru = DVec2::new(c * d.x - s * d.y, s * d.x + c * d.y);
    -length / 2.0 <= ru.x && ru.x <= length / 2.0 && -width / 2.0 <= ru.y && ru.y <= width / 2.0
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Runs `frames` frames of act + step, moving vehicle 1 every fourth frame (a hook), and
    /// forgetting the carried coordinates before every act when `forget` is set.
    fn run(mut scene: Scene, frames: usize, forget: bool) -> Vec<String> {
        let mut states = Vec::new();
        for f in 0..frames {
            if f % 4 == 3
                && let Some(v) = scene.vehicles_mut().get_mut(1)
            {
                v.position += DVec2::new(0.3, -0.2);
            }
            if forget {
                scene.local_cache = [None; CACHED_VEHICLES];
            }
            scene.act();
            scene.step_unchecked(crate::DT);
            states.push(format!("{:?}", scene.vehicles()));
        }
        states
    }

    #[test]
    fn carried_coordinates_never_change_a_result() {
        for profile in Profile::ALL {
            let config = crate::RoundaboutConfig::paper(profile);
            let env = crate::Roundabout::new(config).expect("valid config");
            for seed in 0..4 {
                let scene = env.reset(seed);
                // Debug prints every float exactly (shortest round trip), so equal strings are
                // equal bits.
                assert_eq!(run(scene.clone(), 90, false), run(scene, 90, true), "{profile:?}");
            }
        }
    }

    #[test]
    fn mirrored_rectangle_quirk() {
        let rect = (DVec2::ZERO, 10.0, 2.0, std::f64::consts::FRAC_PI_4);
        assert!(!point_in_rotated_rectangle(DVec2::new(3.0, 3.0), rect));
        assert!(point_in_rotated_rectangle(DVec2::new(3.0, -3.0), rect));
    }

    #[test]
    fn rng_helpers_stay_in_range() {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let mut sum = 0.0;
        for _ in 0..2000 {
            let u = unit(&mut rng);
            assert!((0.0..1.0).contains(&u));
            assert!(below(&mut rng, 3) < 3);
            sum += normal(&mut rng);
        }
        assert!((sum / 2000.0).abs() < 0.1, "{sum}");
    }
}
