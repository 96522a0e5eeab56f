//! The interval scene: the ego and any point vehicles exact, the other vehicles as interval
//! vehicles around their nominal trajectories; frame and decision stepping, and the
//! deterministic MDP a robust planner runs on.

use interval::Interval;

use super::collision::{
    CollisionTest, possible_collision, rectangles_may_touch, worst_case_collision,
};
use super::compat::{ObserverInputs, partial_step};
use super::decide::{self, Agent, LaneSet, Modes, Timers, View};
use super::geometry;
use super::local::{self, Local};
use super::lpv::{LpvInputs, LpvPair};
use super::segment;
use super::sound::{self, SoundBox, ThetaBox};
use super::{FrameDecision, PredictionError, Predictor, StateBounds};
use crate::lane::VEHICLE_LENGTH;
use crate::network::{LaneIndex, Route};
use crate::profile::{DriverParams, LinearParams, ParamBox, Profile};
use crate::roundabout::{DT, FRAMES_PER_DECISION, Roundabout};
use crate::scene::Scene;
use crate::vehicle::{Behavior, LENGTH, MetaAction, Vehicle};

/// One interval vehicle: its index in the nominal scene, its bounds, the sets of discrete
/// states its trajectories may be in, and what the last frame decided.
#[derive(Clone, Debug)]
struct Tracked {
    index: usize,
    bounds: StateBounds,
    /// The bounds before the current frame's step.
    pre_bounds: StateBounds,
    theta: ParamBox,
    theta_box: ThetaBox,
    /// Lanes some trajectory may be on (its closest lane).
    lanes: LaneSet,
    /// Target lanes some trajectory may follow, with their route offsets.
    modes: Modes,
    /// The route the offsets of `modes` apply to.
    route: Route,
    /// The lane-change timers the trajectories may have, s.
    timer: Timers,
    /// Whether some trajectory may have crashed (into any vehicle).
    maybe_crashed: bool,
    /// 1.12.1: a bound on the impact some trajectory may have pending (applied at the next
    /// step), per position component; 0 if none.
    pending_impact: f64,
    decision: FrameDecision,
    steering: Interval,
    acceleration: Interval,
    /// The next heading by monotonicity in the heading (see [`sound::heading_step`]), when
    /// established for every candidate target lane.
    heading: Option<Interval>,
    /// Whether `heading` came from monotonicity for every target (then it replaces the plain
    /// step; the centred form is intersected with it).
    heading_monotone: bool,
    /// Local coordinates on the nominal's current lane, when it is circular (see `local`).
    local: Option<Local>,
    /// 1.12.1: the steering law towards the carried lane, when it is the only target, for the
    /// centred polar step (see `local::step_centred`).
    lateral_law: Option<sound::LateralLaw>,
    /// The LPVs of the compatibility LPV predictor, once created.
    lpv: Option<Box<LpvPair>>,
    /// 2018: the lowest speed a crash within this frame may give before the step.
    speed_floor: Option<Interval>,
    /// Whether this frame's step may use the crashed dynamics (no steering, braking by the
    /// speed).
    crash_step: bool,
    /// 2018: the lowest speed a crash within this frame may give after the step.
    crash_floor: Option<Interval>,
}

/// What [`IntervalScene::decide`] returns.
struct Decided {
    modes: Modes,
    timer: Timers,
    /// Whether some trajectories may draw from the scene's random stream this frame while
    /// others do not.
    draw_spread: bool,
}

/// The speeds after a crashed step (`v + (−v)·dt`, increasing in `v` for `dt < 1`) over a
/// speed box: the endpoint values, widened by 8 ulps relative (the float rounding of the two
/// operations) and 1e-300 absolute.
fn crashed_speed(v: Interval, dt: f64) -> Interval {
    let g = |x: f64| x + (-x) * dt;
    let (lo, hi) = (g(v.lo()), g(v.hi()));
    let pad = |y: f64| 8.0 * f64::EPSILON * y.abs() + 1e-300;
    Interval::new(lo - pad(lo), hi + pad(hi)).unwrap_or(Interval::ENTIRE)
}

fn point(x: f64) -> Interval {
    Interval::point(x).unwrap_or(Interval::ENTIRE)
}

fn symmetric(m: f64) -> Interval {
    Interval::new(-m, m).unwrap_or(Interval::ENTIRE)
}

/// Runs `f` on a buffer of `n` copies of `init`: on the stack for up to 16 elements (every
/// scene of the paper), on the heap beyond.
fn with_buf<T: Copy, R>(n: usize, init: T, f: impl FnOnce(&mut [T]) -> R) -> R {
    const STACK: usize = 16;
    if n <= STACK {
        let mut a = [init; STACK];
        f(&mut a[..n])
    } else {
        let mut v = vec![init; n];
        f(&mut v)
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
    /// 2018: whether the interval vehicles' trajectories may have drawn from the scene's
    /// random stream different numbers of times (then an ego draw is no longer the nominal's).
    draws_spread: bool,
    /// Whether the ego may have left the nominal ego (see [`IntervalScene::ego_exact`]).
    ego_uncertain: bool,
    /// The vehicles (bit `j` for vehicle `j < 64`; every vehicle from 64 on is watched) whose
    /// possible contact with the ego the collision test reports (see
    /// [`IntervalScene::watch_only`]).
    watch: u64,
    /// The watched vehicles whose box may have touched the ego so far.
    threats: u64,
}

fn check_box(b: &ParamBox) -> Result<(), PredictionError> {
    match b.invalid_component() {
        Some((component, lo, hi)) => {
            Err(PredictionError::InvalidParameterBox { component, lo, hi })
        }
        None => Ok(()),
    }
}

/// The sound predictor's bounds are only a guarantee with a collision test that fires for
/// every state of the box: the authors' worst-case test (one point of the box) would void it.
fn check_pairing(predictor: Predictor, collision: CollisionTest) -> Result<(), PredictionError> {
    if predictor == Predictor::Sound && collision == CollisionTest::Reference {
        return Err(PredictionError::UnsoundPairing { predictor, collision });
    }
    Ok(())
}

/// The most scenes [`IntervalScene::split_parameter`] returns.
pub const MAX_SPLIT_SCENES: usize = 4096;

/// Part `part` of `[lo, hi]` cut into `parts` equal pieces: the same formula at both ends of a
/// cut (adjacent parts share a bound bit for bit), the exact bounds at the ends, and rounding
/// kept inside `[lo, hi]`.
fn cut(lo: f64, hi: f64, part: usize, parts: usize) -> (f64, f64) {
    let at = |k: usize| {
        if k == parts { hi } else { (lo + (hi - lo) * (k as f64 / parts as f64)).max(lo).min(hi) }
    };
    (at(part), at(part + 1))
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
        check_pairing(predictor, collision)?;
        scene.validate()?;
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
    /// [`PredictionError::NoSuchVehicle`], [`PredictionError::NotLinear`],
    /// [`PredictionError::InvalidParameterBox`], or, for [`Predictor::Sound`],
    /// [`PredictionError::NotAllInterval`] if a non-ego vehicle is not listed (the sound
    /// predictor bounds every vehicle but the ego).
    pub fn with_interval_vehicles(
        scene: &Scene,
        indices: &[usize],
        theta: ParamBox,
        predictor: Predictor,
        collision: CollisionTest,
    ) -> Result<Self, PredictionError> {
        check_box(&theta)?;
        check_pairing(predictor, collision)?;
        scene.validate()?;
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
        if predictor == Predictor::Sound
            && let Some(index) = scene
                .vehicles()
                .iter()
                .enumerate()
                .position(|(j, v)| !v.is_ego() && !indices.contains(&j))
        {
            return Err(PredictionError::NotAllInterval { index });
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
        let mut indices = indices.to_vec();
        indices.sort_unstable();
        indices.dedup();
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
                    lanes: LaneSet::one(v.lane),
                    modes: Modes::one(v.target_lane, v.route.offset()),
                    route: v.route,
                    timer: Timers::one(v.timer),
                    maybe_crashed: v.crashed,
                    pending_impact: v
                        .impact
                        .map_or(0.0, |d| (d.x.abs().max(d.y.abs()) + 1e-9) * (1.0 + 1e-9)),
                    decision: FrameDecision::nominal(v),
                    steering: Interval::ZERO,
                    acceleration: Interval::ZERO,
                    heading: None,
                    heading_monotone: false,
                    local: None,
                    lateral_law: None,
                    lpv: None,
                    speed_floor: None,
                    crash_step: false,
                    crash_floor: None,
                }
            })
            .collect();
        Ok(Self {
            nominal,
            tracked,
            predictor,
            collision,
            possibly_crashed: false,
            draws_spread: false,
            ego_uncertain: false,
            watch: u64::MAX,
            threats: 0,
        })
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

    /// Splits every interval vehicle's parameter `component` (in [`ParamBox::at`]'s order:
    /// `θ_a[0..3]`, then `θ_b[0..2]`) into `parts` equal sub-intervals, and returns the
    /// `parts^n` scenes of every combination (`n` interval vehicles; vehicle 0's part varies
    /// fastest). Their boxes cover this scene's exactly (adjacent parts share a bound), so
    /// whatever holds for every one of them, such as a lower bound of the return, holds for this
    /// scene; each sub-scene's boxes are tighter. Planning robustly over them (DROP's minimum over
    /// models) is IRC on a finer partition of Θ.
    ///
    /// # Errors
    /// [`PredictionError::InvalidSplit`] for a component past 4, no parts, or more than
    /// [`MAX_SPLIT_SCENES`] scenes.
    pub fn split_parameter(
        &self,
        component: usize,
        parts: usize,
    ) -> Result<Vec<IntervalScene>, PredictionError> {
        let n = self.tracked.len();
        let bad = |reason: String| PredictionError::InvalidSplit { component, parts, reason };
        if component > 4 {
            return Err(bad("expected a component in 0..=4 (θ_a[0..3], θ_b[0..2])".into()));
        }
        if parts == 0 {
            return Err(bad("expected at least one part".into()));
        }
        let count = u32::try_from(n)
            .ok()
            .and_then(|n| parts.checked_pow(n))
            .filter(|&c| c <= MAX_SPLIT_SCENES)
            .ok_or_else(|| {
                bad(format!(
                    "{parts}^{n} scenes for {n} interval vehicles: expected at most {MAX_SPLIT_SCENES}"
                ))
            })?;
        let mut out = Vec::with_capacity(count);
        for combo in 0..count {
            let mut scene = self.clone();
            let mut code = combo;
            for t in &mut scene.tracked {
                let part = code % parts;
                code /= parts;
                let (lo, hi) = match component {
                    0..=2 => {
                        (&mut t.theta.lo.theta_a[component], &mut t.theta.hi.theta_a[component])
                    }
                    _ => (
                        &mut t.theta.lo.theta_b[component - 3],
                        &mut t.theta.hi.theta_b[component - 3],
                    ),
                };
                (*lo, *hi) = cut(*lo, *hi, part, parts);
                t.theta_box = theta_box(&t.theta);
            }
            out.push(scene);
        }
        Ok(out)
    }

    /// Splits interval vehicle `index`'s parameter `component` (in [`ParamBox::at`]'s order)
    /// into `parts` equal sub-intervals and returns one scene per part, every other vehicle's
    /// box unchanged (the cost of a refinement is then linear in the parts, not a power of
    /// them). The parts cover the vehicle's box exactly (adjacent parts share a bound, the
    /// ends are the box's own), so a state of that vehicle reachable with some θ of its box is
    /// reachable in the part holding θ, and that part's scene bounds every vehicle.
    ///
    /// # Errors
    /// [`PredictionError::NoSuchVehicle`] if `index` is not an interval vehicle;
    /// [`PredictionError::InvalidSplit`] for a component past 4, no parts or more than
    /// [`MAX_SPLIT_SCENES`] parts.
    pub fn split_vehicle(
        &self,
        index: usize,
        component: usize,
        parts: usize,
    ) -> Result<Vec<IntervalScene>, PredictionError> {
        let bad = |reason: String| PredictionError::InvalidSplit { component, parts, reason };
        if component > 4 {
            return Err(bad("expected a component in 0..=4 (θ_a[0..3], θ_b[0..2])".into()));
        }
        if parts == 0 || parts > MAX_SPLIT_SCENES {
            return Err(bad(format!("expected between 1 and {MAX_SPLIT_SCENES} parts")));
        }
        let k = self.tracked.iter().position(|t| t.index == index).ok_or(
            PredictionError::NoSuchVehicle { index, count: self.nominal.vehicles().len() },
        )?;
        let mut out = Vec::with_capacity(parts);
        for part in 0..parts {
            let mut scene = self.clone();
            let t = &mut scene.tracked[k];
            let (lo, hi) = match component {
                0..=2 => (&mut t.theta.lo.theta_a[component], &mut t.theta.hi.theta_a[component]),
                _ => {
                    (&mut t.theta.lo.theta_b[component - 3], &mut t.theta.hi.theta_b[component - 3])
                }
            };
            (*lo, *hi) = cut(*lo, *hi, part, parts);
            t.theta_box = theta_box(&t.theta);
            out.push(scene);
        }
        Ok(out)
    }

    /// Whether the collision test reports the ego's possible contact with vehicle `index`
    /// (every vehicle, unless [`IntervalScene::watch_only`] or [`IntervalScene::unwatch`]
    /// said otherwise).
    #[must_use]
    pub fn watches(&self, index: usize) -> bool {
        index >= 64 || self.watch & (1 << index) != 0
    }

    /// From now on, the collision test reports (and lets crash the ego for) only the ego's
    /// possible contact with vehicle `index`: contacts with the others are left to other
    /// scenes that bound them (see [`RefinedScene`](crate::RefinedScene)). Every vehicle is
    /// still predicted.
    ///
    /// # Errors
    /// [`PredictionError::NotRefinable`] for an index from 64 on (always watched).
    pub fn watch_only(&mut self, index: usize) -> Result<(), PredictionError> {
        if index >= 64 {
            return Err(PredictionError::NotRefinable { index });
        }
        self.watch = 1 << index;
        Ok(())
    }

    /// From now on, the collision test ignores the ego's possible contact with vehicle
    /// `index` (left to other scenes that bound it).
    ///
    /// # Errors
    /// [`PredictionError::NotRefinable`] for an index from 64 on (always watched).
    pub fn unwatch(&mut self, index: usize) -> Result<(), PredictionError> {
        if index >= 64 {
            return Err(PredictionError::NotRefinable { index });
        }
        self.watch &= !(1 << index);
        Ok(())
    }

    /// The watched vehicles (indices below 64) whose boxes may have touched the ego so far,
    /// in index order.
    pub fn threats(&self) -> impl Iterator<Item = usize> + '_ {
        (0..64).filter(|&j| self.threats & (1 << j) != 0)
    }

    /// Indices (into the nominal scene's vehicles) of the interval vehicles.
    pub fn interval_vehicles(&self) -> impl Iterator<Item = usize> + '_ {
        self.tracked.iter().map(|t| t.index)
    }

    /// The parameter box of interval vehicle `index` (the scene's, or a part of it after
    /// [`IntervalScene::split_parameter`]).
    #[must_use]
    pub fn parameter_box(&self, index: usize) -> Option<ParamBox> {
        self.tracked.iter().find(|t| t.index == index).map(|t| t.theta)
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
        for t in &mut self.tracked {
            t.pre_bounds = t.bounds;
        }
        match self.predictor {
            Predictor::Sound => {
                self.check_ego_draw();
                with_buf(self.nominal.vehicles().len(), Agent::PLACEHOLDER, |agents| {
                    self.fill_agents(agents);
                    self.nominal.act();
                    self.sound_frame(dt, agents);
                });
            }
            Predictor::Compat | Predictor::CompatLpv => {
                self.nominal.act();
                self.compat_frame(dt);
            }
        }
        self.collide(dt);
    }

    /// Whether the ego is exactly the nominal ego: true until, in 2018, the ego draws its
    /// branch at a junction (its route exhausted) from the scene's random stream while the
    /// interval vehicles' trajectories may have advanced that stream differently. The state is
    /// then made terminal (as if possibly crashed): the bounds, computed against the nominal
    /// ego, are not guaranteed from there on.
    #[must_use]
    pub fn ego_exact(&self) -> bool {
        !self.ego_uncertain
    }

    /// Marks the ego uncertain if its next `follow_road` draws among several roads while the
    /// draws of the interval vehicles may differ between trajectories.
    fn check_ego_draw(&mut self) {
        if !self.draws_spread || self.predictor != Predictor::Sound {
            return;
        }
        let Some(e) = self.nominal.ego() else { return };
        let net = self.nominal.network();
        let lane = net.lane(e.target_lane);
        let switch = lane.length() - VEHICLE_LENGTH / 2.0;
        if lane.local_coordinates(e.position).0 > switch
            && net.random_branches(e.target_lane, &e.route) >= 2
        {
            self.ego_uncertain = true;
            self.possibly_crashed = true;
        }
    }

    /// Every vehicle before `act()`: interval vehicles with their boxes and sets, the others
    /// as points (their target lanes after `act()` are added once it ran).
    fn fill_agents(&self, agents: &mut [Agent]) {
        let mut k = 0;
        for ((j, v), slot) in self.nominal.vehicles().iter().enumerate().zip(agents.iter_mut()) {
            let t = self.tracked.get(k).filter(|t| t.index == j);
            *slot = match t {
                Some(t) => {
                    k += 1;
                    Agent {
                        id: j as u16,
                        bx: sound_box(&t.bounds),
                        lanes: t.lanes,
                        targets: t.modes.lanes(),
                        target_speed: v.target_speed,
                    }
                }
                None => Agent {
                    id: j as u16,
                    bx: sound_box(&StateBounds::point(v)),
                    lanes: LaneSet::one(v.lane),
                    targets: LaneSet::one(v.target_lane),
                    target_speed: v.target_speed,
                },
            };
        }
    }

    /// The carried local coordinates of tracked vehicle `k` on its nominal's current lane
    /// (transferred from the previous lane when it is on the same circle or both are segment
    /// frames, else derived from the box), intersected with the box-derived ones.
    fn local_of(&self, k: usize, me: &SoundBox) -> Option<Local> {
        let t = &self.tracked[k];
        let net = self.nominal.network();
        // The lane the steering law looks at when there is one target (then the centred
        // steps apply), else the nominal's current lane.
        let mut targets = t.modes.iter().map(|&(c, _)| c);
        let lane_ix = match (t.modes.complete, targets.next(), targets.next()) {
            (true, Some(c), None) => c,
            _ => self.nominal.vehicles()[t.index].lane,
        };
        let lane = net.lane(lane_ix);
        if let Some(f) = segment::segment(lane) {
            let (gs, gq) = f.coordinates_of(me.position());
            let carried = t.local.and_then(|l| {
                if l.lane == lane_ix {
                    Some((l.s, l.q))
                } else {
                    segment::segment(net.lane(l.lane)).map(|from| from.transfer(&f, l.s, l.q))
                }
            });
            let (s, q) = match carried {
                Some((s, q)) => (s.intersect(gs).unwrap_or(s), q.intersect(gq).unwrap_or(q)),
                None if gs.is_bounded() && gq.is_bounded() => (gs, gq),
                None => return None,
            };
            return Some(Local { lane: lane_ix, s, r: f.r_of(s, q), q });
        }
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
        // (A transfer re-expresses the same positions on the next lane of the circle.)
        Some(Local { lane: lane_ix, s, r, q: r })
    }

    fn sound_frame(&mut self, dt: f64, agents: &mut [Agent]) {
        let profile = self.nominal.profile();
        let net = self.nominal.network().clone();
        // Point vehicles may be seen before or after their own decision this frame.
        for (j, v) in self.nominal.vehicles().iter().enumerate() {
            if !self.tracked.iter().any(|t| t.index == j) {
                agents[j].targets.insert(v.target_lane);
            }
        }
        // The carried local coordinates (tighter than the box's) seed the memo.
        let memo = std::cell::RefCell::new(decide::Memo::new());
        for k in 0..self.tracked.len() {
            let me = sound_box(&self.tracked[k].bounds);
            let local = self.local_of(k, &me);
            if let Some(l) = local {
                memo.borrow_mut().seed(self.tracked[k].index as u16, l.lane, (l.s, l.r));
            }
            self.tracked[k].local = local;
        }
        for k in 0..self.tracked.len() {
            let t = &self.tracked[k];
            let i = t.index;
            let v = &self.nominal.vehicles()[i];
            let me = sound_box(&t.bounds);
            let theta = t.theta_box;
            let lanes = t.lanes;
            let d = self.decide(k, &me, agents, &net, &memo);
            self.draws_spread |= d.draw_spread;
            let targets = d.modes.lanes();
            agents[i].targets = targets;
            let view = View { net: &net, profile, agents, memo: &memo };
            let at = |lane: LaneIndex| view.local(&agents[i], lane);
            let full_acc = symmetric(v.params.acc_max);
            // The longitudinal law on each possible lane behind each possible front; 1.12.1
            // also takes the minimum with the law behind each front on a different target.
            let mut acc: Option<Interval> = None;
            let mut hull = |a: Interval| acc = Some(acc.map_or(a, |x: Interval| x.hull(a)));
            if !lanes.is_complete() || !d.modes.complete {
                hull(full_acc);
            } else {
                for l in lanes.iter() {
                    let mut mine = agents[i];
                    mine.lanes = LaneSet::one(l);
                    let (fronts, _) = view.neighbours(i, at(l).0, l);
                    if !fronts.complete {
                        hull(full_acc);
                        continue;
                    }
                    let ahead = |c: &decide::Cands| {
                        let (fronts, n) = view.options(c);
                        view.law_over(&theta, &v.params, &[Some(&mine)], &fronts[..n])
                    };
                    let a_lane = ahead(&fronts);
                    if profile == Profile::V2018 {
                        hull(a_lane);
                        continue;
                    }
                    for &(c, _) in d.modes.iter() {
                        if c == l {
                            hull(a_lane);
                            continue;
                        }
                        let (target_fronts, _) = view.neighbours(i, at(c).0, c);
                        if target_fronts.complete {
                            hull(a_lane.min(ahead(&target_fronts)));
                        } else {
                            hull(full_acc);
                        }
                    }
                }
            }
            let acceleration = sound::clip_acceleration(acc.unwrap_or(full_acc), &v.params);
            // The steering towards each possible target, and each one's monotone heading bound.
            let clip = symmetric(profile.control().max_steering);
            let mut steering: Option<Interval> = None;
            let mut heading: Option<Interval> = None;
            let mut monotone = true;
            let mut lateral_law = None;
            if d.modes.complete {
                // The steering law's parts towards each target, computed once for both uses.
                let mut parts = [None; decide::SET_CAPACITY];
                for (slot, &(c, _)) in parts.iter_mut().zip(d.modes.iter()) {
                    let sr = at(c);
                    let p = sound::SteeringParts::new(&me, net.lane(c), sr, profile);
                    let s = sound::steering(&me, &theta, p, profile);
                    steering = Some(steering.map_or(s, |x| x.hull(s)));
                    *slot = Some((p, sr.1));
                    // (On a circle, r is the same number on every lane of the circle.)
                    let on_circle = |l: &Local| {
                        l.lane == c || local::same_circle(net.lane(l.lane), net.lane(c))
                    };
                    if d.modes.iter().count() == 1
                        && !t.maybe_crashed
                        && t.local.is_some_and(|l| on_circle(&l))
                    {
                        lateral_law = sound::LateralLaw::new(&me, &theta, p, sr.1, profile);
                    }
                }
                if let Some(st) = steering {
                    for &(p, r) in parts.iter().flatten() {
                        let Some((n, mono)) =
                            sound::heading_step(&me, &theta, p, r, st, dt, profile)
                        else {
                            heading = None;
                            break;
                        };
                        monotone &= mono;
                        heading = Some(heading.map_or(n, |h: Interval| h.hull(n)));
                    }
                }
            }
            let mut steering = steering.unwrap_or(clip);
            if t.maybe_crashed {
                // A crashed vehicle steers 0 (its heading stays) and brakes by its speed
                // (`integrate_begin`; the speed is hulled after the step, see `crashed_speed`).
                steering = steering.hull(Interval::ZERO);
                heading = heading.map(|h| h.hull(me.heading));
            }
            let tr = &mut self.tracked[k];
            tr.crash_step = tr.maybe_crashed;
            tr.lateral_law = lateral_law;
            tr.decision = FrameDecision { lanes, targets, maybe_crashed: tr.maybe_crashed };
            tr.modes = d.modes;
            tr.timer = d.timer;
            tr.steering = steering;
            tr.acceleration = acceleration;
            tr.heading = heading;
            tr.heading_monotone = monotone;
        }
        self.nominal.step_unchecked(dt);
        if profile == Profile::V2018 {
            self.crashes_2018(agents, dt);
        }
        for t in &mut self.tracked {
            let mut old = sound_box(&t.bounds);
            if let Some(floor) = t.speed_floor.take() {
                // A 2018 crash within the frame may lower the speed the step integrates with.
                old.speed = old.speed.hull(floor);
            }
            // A monotone heading bound replaces the plain step; a centred one is intersected
            // with it (both enclose the next heading).
            let replacement = t.heading.filter(|_| t.heading_monotone);
            let (mut b, alpha) =
                sound::kinematics(&old, t.steering, t.acceleration, dt, profile, replacement);
            if replacement.is_none()
                && let Some(h) = t.heading.and_then(|h| h.intersect(b.heading))
            {
                b.heading = h;
            }
            if t.pending_impact > 0.0 {
                // 1.12.1 applies a pending impact in this step, and the vehicle is crashed from
                // then on.
                let m = std::mem::take(&mut t.pending_impact);
                b.x = b.x.inflate(m).unwrap_or(Interval::ENTIRE);
                b.y = b.y.inflate(m).unwrap_or(Interval::ENTIRE);
                t.local = None;
                t.maybe_crashed = true;
            }
            // The carried local coordinates, one step on.
            // 1.12.1 steps them by the centred form when the steering law towards the carried
            // lane is known (it keeps the law's feedback on r, and it is intersected with the
            // plain evaluation), else by the plain polar step.
            let law = t.lateral_law.take();
            let stepped = t.local.and_then(|l| {
                local::step_carried(net.lane(l.lane), l, law.as_ref(), &old, alpha, dt)
            });
            t.local = stepped.map(|(l, _)| l);
            // Centred coordinates are tighter than the box: their position box cuts it. (The
            // plain ones are not: measured over the test suite, the polar cut never narrowed a
            // box by more than 1e-6 m.)
            if let Some(pb) = stepped.and_then(|(_, cut)| cut) {
                b.x = b.x.intersect(pb.x).unwrap_or(b.x);
                b.y = b.y.intersect(pb.y).unwrap_or(b.y);
            }
            if std::mem::take(&mut t.crash_step) {
                b.speed = b.speed.hull(crashed_speed(old.speed, dt));
            }
            if let Some(floor) = t.crash_floor.take() {
                // A 2018 crash after the step sets the speed to the minimum of the two.
                b.speed = b.speed.hull(floor);
            }
            t.bounds = bounds_of(&b);
            t.timer.advance(dt);
            let carried = t.local.map(|l| (l.lane, (l.s, l.r)));
            t.lanes = decide::closest_lanes(&net, &b, profile, &t.lanes, carried);
        }
        if profile == Profile::V1_12 {
            self.crashes_1_12(dt);
        }
    }

    /// The discrete decisions of tracked vehicle `k` this frame (`follow_road`, then the lane
    /// change policy), as sets.
    fn decide(
        &self,
        k: usize,
        me: &SoundBox,
        agents: &[Agent],
        net: &crate::network::RoadNetwork,
        memo: &std::cell::RefCell<decide::Memo>,
    ) -> Decided {
        let t = &self.tracked[k];
        let i = t.index;
        let v = &self.nominal.vehicles()[i];
        let profile = self.nominal.profile();
        let view = View { net, profile, agents, memo };
        // follow_road: trajectories past the switching point of their target take the next
        // lane (every branch the box and a draw allow), the others keep it.
        let mut modes = t.modes.empty_like();
        // Whether some (every) trajectory draws from the random stream in `next_lane`.
        let (mut may_draw, mut sure_draw) = (!t.modes.complete, t.modes.complete);
        for &(c, offset) in t.modes.iter() {
            let s = view.local(&agents[i], c).0;
            let switch = net.lane(c).length() - VEHICLE_LENGTH / 2.0;
            let mut drew = false;
            if s.hi() > switch {
                let route = t.route.at_offset(offset);
                drew = decide::next_lanes(net, c, route, me, profile, &mut modes);
                may_draw |= drew;
            }
            sure_draw &= drew && s.lo() > switch;
            // (Interval bounds are never NaN.)
            if s.lo() <= switch {
                modes.insert(c, offset);
            }
        }
        let mut timer = t.timer;
        if v.enable_lane_change {
            if t.lanes.is_complete() && modes.complete {
                let after_road = modes;
                let delay = v.params.lane_change_delay;
                let (mut may_reset, mut sure_reset) = (false, !t.maybe_crashed);
                for l in t.lanes.iter() {
                    for &(c, offset) in after_road.iter() {
                        if l != c {
                            sure_reset = false;
                            if l.road == c.road && view.may_abort(i, l, c, &v.params) {
                                modes.insert(l, offset);
                            }
                            continue;
                        }
                        if !timer.may_exceed(delay) {
                            continue;
                        }
                        may_reset = true;
                        let route = t.route.at_offset(offset);
                        let preferred = route
                            .first()
                            .and_then(|s| s.lane)
                            .filter(|&id| profile == Profile::V1_12 || id != 0);
                        // The target the sign test sees: this lane, or (for the second side) the
                        // first side if MOBIL may have taken it.
                        let mut seen = [l.id, l.id];
                        let mut n_seen = 1;
                        let (sides, n) = net.side_lanes(l);
                        for &side in &sides[..n] {
                            if !decide::may_reach(net.lane(side), me) {
                                continue;
                            }
                            if profile == Profile::V1_12 && me.speed.mag() < 1.0 {
                                continue;
                            }
                            let pref = preferred.map(|id| (id, &seen[..n_seen]));
                            if view.mobil_may(i, l, side, &t.theta_box, &v.params, pref) {
                                modes.insert(side, offset);
                                seen[1] = side.id;
                                n_seen = 2;
                            }
                        }
                    }
                }
                if may_reset {
                    timer.reset(delay, sure_reset);
                }
            } else {
                modes.complete = false;
                timer.reset(v.params.lane_change_delay, false);
            }
        }
        if t.maybe_crashed {
            // A crashed vehicle skips its decisions.
            modes.union(&t.modes);
            timer.union(&t.timer);
            sure_draw = false;
        }
        Decided { modes, timer, draw_spread: may_draw && !sure_draw }
    }

    /// 2018 collisions (each vehicle checks every other right after its own step): for every
    /// pair that may touch within the frame, both may be crashed from now on, may integrate
    /// this step with crashed dynamics, and may leave it with the other's speed.
    fn crashes_2018(&mut self, agents: &[Agent], dt: f64) {
        let n = agents.len();
        let a_max = self.tracked.iter().map(|t| self.nominal.vehicles()[t.index].params.acc_max);
        let a_max = a_max.fold(0.0f64, f64::max);
        // Where each vehicle may be during the frame, the lowest speed it may have, and
        // whether it may crash.
        let ego = self.nominal.vehicles().iter().position(Vehicle::is_ego);
        with_buf(n, (Interval::ZERO, Interval::ZERO, 0.0f64, false), |reach| {
            for ((j, a), r) in agents.iter().enumerate().zip(reach.iter_mut()) {
                let post = self.nominal.vehicles()[j];
                let lo = a.bx.speed.lo();
                // A step brakes by at most a_max·dt, or by the speed times dt when crashed.
                let low = lo.min(post.speed);
                let floor = low - if low > 0.0 { low.max(a_max) } else { a_max } * dt - 1e-9;
                r.2 = floor;
            }
            let close = |p: &(Interval, Interval, f64, bool),
                         q: &(Interval, Interval, f64, bool)| {
                let gap =
                    |p: Interval, q: Interval| (p.lo() - q.hi()).max(q.lo() - p.hi()).max(0.0);
                let (dx, dy) = (gap(p.0, q.0), gap(p.1, q.1));
                dx * dx + dy * dy <= LENGTH * LENGTH * (1.0 + 1e-9) + 1e-9
            };
            // A crash before a vehicle's own step can make it integrate with a speed down to
            // its group's floor, which moves it farther: the reach is recomputed until the
            // floors and the crash flags are stable (they only decrease, each to one of the n
            // initial floors, and only turn on: at most n² + n changes).
            for _ in 0..n * n + n + 2 {
                for ((j, a), r) in agents.iter().enumerate().zip(reach.iter_mut()) {
                    let post = self.nominal.vehicles()[j];
                    let (lo, hi) = a.bx.speed.bounds();
                    let v = lo.abs().max(hi.abs()).max(r.2.abs());
                    let ds = (v + a_max * dt) * dt + 1e-9;
                    let grow = |x: Interval, p: f64| {
                        x.inflate(ds).unwrap_or(Interval::ENTIRE).hull(point(p))
                    };
                    r.0 = grow(a.bx.x, post.position.x);
                    r.1 = grow(a.bx.y, post.position.y);
                }
                // Speeds propagate along chains of crashes: the floor of a connected group is
                // its minimum.
                let mut changed_any = false;
                for _ in 0..n {
                    let mut changed = false;
                    for t in &self.tracked {
                        let a = t.index;
                        for b in 0..n {
                            // A crash with the ego ends the guarantee (the state is terminal).
                            if a != b && Some(b) != ego && close(&reach[a], &reach[b]) {
                                changed |= !reach[a].3;
                                reach[a].3 = true;
                                let m = reach[a].2.min(reach[b].2);
                                changed |= m < reach[a].2 || m < reach[b].2;
                                reach[a].2 = m;
                                reach[b].2 = m;
                            }
                        }
                    }
                    changed_any |= changed;
                    if !changed {
                        break;
                    }
                }
                if !changed_any {
                    break;
                }
            }
            for t in &mut self.tracked {
                let (_, _, floor, hit) = reach[t.index];
                if hit {
                    t.maybe_crashed = true;
                    let f = point(floor);
                    t.speed_floor = Some(f);
                    t.crash_floor = Some(f);
                    t.crash_step = true;
                    t.steering = t.steering.hull(Interval::ZERO);
                    t.heading = t.heading.map(|h| h.hull(sound_box(&t.bounds).heading));
                }
            }
        });
    }

    /// 1.12.1 collisions (pairs after every step): a pair whose rectangles may intersect or be
    /// about to may be crashed from now on, with an impact pending for the next step.
    fn crashes_1_12(&mut self, dt: f64) {
        // Every non-ego vehicle is an interval vehicle (the sound predictor refuses others), and
        // a crash with the ego ends the guarantee (the state is terminal then): the pairs are
        // the interval vehicles'.
        let n = self.tracked.len();
        for a in 0..n {
            for b in a + 1..n {
                let (pa, pb) =
                    (sound_box(&self.tracked[a].bounds), sound_box(&self.tracked[b].bounds));
                if let Some(m) = rectangles_may_touch(&pa, &pb, 1.0, dt) {
                    for k in [a, b] {
                        let t = &mut self.tracked[k];
                        t.maybe_crashed = true;
                        t.pending_impact = t.pending_impact.max(m);
                    }
                }
            }
        }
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
                let front = view.neighbours_unchecked(i, v.lane).0;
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
        self.nominal.step_unchecked(dt);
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
            if hit && (index >= 64 || self.watch & (1 << index) != 0) {
                if index < 64 {
                    self.threats |= 1 << index;
                }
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
                        self.check_ego_draw();
                        self.nominal.ego_act(action);
                    }
                    self.step_frame(dt);
                    on_frame(self);
                }
                self.possibly_crashed()
            }
            Profile::V2018 => {
                self.check_ego_draw();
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

/// What one decision of the interval roundabout guarantees about every trajectory its interval
/// state encloses ([`IntervalRoundabout::predict`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IntervalStep {
    /// A lower bound, in \[0, 1\], of the decision's reward over the interval state.
    pub reward_lower: f64,
    /// Whether some enclosed trajectory may be terminal: possibly crashed, or (2018) the
    /// episode's duration reached.
    pub maybe_terminal: bool,
}

/// The roundabout on interval scenes: what the authors' interval robust planner ran (their
/// deterministic planner on `change_vehicles(IntervalVehicle)` copies), and the system that the
/// `irc` crate's robust control plans on (the experiment harness implements its traits on it).
///
/// The reward is a lower bound of the point reward over the interval state: the ego is
/// counted as crashed as soon as the collision test fires; it is clamped to \[0, 1\] (1.12.1's
/// reward can dip below 0; clamping is monotone, so it stays a lower bound of the clamped
/// point reward). In 1.12.1 a possibly crashed state's bound is 0: the reward is multiplied by
/// `on_road`, and a crash's impact moves the ego by an amount the interval state does not
/// track. Terminal = possibly crashed (or, in 2018, the duration reached).
///
/// Build it with [`IntervalRoundabout::sound`] (the sound predictor with the sound collision
/// test: the reward is a guaranteed lower bound) or [`IntervalRoundabout::authors`]
/// (highway-env's observer and worst-case test, not an enclosure), so that a predictor is
/// never paired with a collision test that voids its guarantee.
#[derive(Clone, Debug)]
pub struct IntervalRoundabout {
    env: Roundabout,
    theta: ParamBox,
    predictor: Predictor,
    collision: CollisionTest,
}

impl IntervalRoundabout {
    /// The sound interval roundabout: [`Predictor::Sound`] with [`CollisionTest::Sound`].
    ///
    /// # Errors
    /// [`PredictionError::InvalidParameterBox`].
    pub fn sound(env: Roundabout, theta: ParamBox) -> Result<Self, PredictionError> {
        Self::with(env, theta, Predictor::Sound, CollisionTest::Sound)
    }

    /// The authors' interval roundabout: highway-env's corner-propagating observer
    /// ([`Predictor::Compat`]) with its worst-case collision test ([`CollisionTest::Reference`]).
    ///
    /// # Errors
    /// [`PredictionError::InvalidParameterBox`].
    pub fn authors(env: Roundabout, theta: ParamBox) -> Result<Self, PredictionError> {
        Self::with(env, theta, Predictor::Compat, CollisionTest::Reference)
    }

    /// highway-env's LPV predictor ([`Predictor::CompatLpv`]) with the worst-case collision
    /// test.
    ///
    /// # Errors
    /// [`PredictionError::InvalidParameterBox`].
    pub fn authors_lpv(env: Roundabout, theta: ParamBox) -> Result<Self, PredictionError> {
        Self::with(env, theta, Predictor::CompatLpv, CollisionTest::Reference)
    }

    fn with(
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

    /// The predictor in use.
    #[must_use]
    pub fn predictor(&self) -> Predictor {
        self.predictor
    }

    /// The parameter box Θ.
    #[must_use]
    pub fn theta(&self) -> ParamBox {
        self.theta
    }

    /// The interval state of a point scene (`change_vehicles`).
    ///
    /// # Errors
    /// [`PredictionError::Scene`] if the scene is invalid.
    pub fn interval_state(&self, scene: &Scene) -> Result<IntervalScene, PredictionError> {
        IntervalScene::new(scene, self.theta, self.predictor, self.collision)
    }

    /// The reward lower bound of the state reached by `action`, clamped to \[0, 1\].
    #[must_use]
    pub fn reward_lower_bound(&self, state: &IntervalScene, action: MetaAction) -> f64 {
        let r = self.env.reward_model().reward(state.nominal(), action).clamp(0.0, 1.0);
        // 1.12.1 multiplies by `on_road`: after a crash (whose impact moves the ego by an
        // amount the interval state does not know) the ego may be off the road, reward 0.
        if self.env.config().profile == Profile::V1_12 && state.possibly_crashed() {
            return 0.0;
        }
        r
    }

    /// The ego's meta-actions at `state` (those of its nominal scene: the ego is exact), in
    /// the environment's order, appended to `out`.
    pub fn actions(&self, state: &IntervalScene, out: &mut Vec<MetaAction>) {
        self.env.available_actions(state.nominal(), out);
    }

    /// One decision from `state` under `action`, in place: the reward lower bound over the
    /// new state and whether it may be terminal.
    pub fn predict(&self, state: &mut IntervalScene, action: MetaAction) -> IntervalStep {
        let maybe_terminal =
            state.step_decision(action, FRAMES_PER_DECISION, DT, self.env.config().duration);
        IntervalStep { reward_lower: self.reward_lower_bound(state, action), maybe_terminal }
    }
}
