//! The interval scene: the ego and any point vehicles exact, the other vehicles as interval
//! vehicles around their nominal trajectories, each with the state its predictor keeps
//! (`VehicleModel`: the sound box predictor's in `sound_scene`, the observers' in `compat` and
//! `lpv`); frame and decision stepping, the collision test against the ego, and the interval
//! roundabout a robust planner runs on.

use super::boxes::cut;
pub(super) use super::boxes::symmetric;
use interval::Interval;

use super::collision::{CollisionTest, possible_collision, worst_case_collision};
use super::lpv::LpvPair;
use super::sound::{SoundBox, ThetaBox};
use super::sound_scene::SoundVehicle;
use super::{FrameDecision, PredictionError, Predictor, StateBounds};
use crate::lane::VEHICLE_LENGTH;
use crate::profile::{DriverParams, LinearParams, ParamBox, Profile};
use crate::roundabout::{DT, FRAMES_PER_DECISION, Roundabout};
use crate::scene::Scene;
use crate::vehicle::{Behavior, MetaAction, Vehicle};

/// One interval vehicle: its index in the nominal scene, its bounds and parameter box, what
/// the last frame decided, and the state the predictor in use keeps of it.
#[derive(Clone, Debug)]
pub(super) struct Tracked {
    pub(super) index: usize,
    pub(super) bounds: StateBounds,
    /// The bounds before the current frame's step.
    pub(super) pre_bounds: StateBounds,
    pub(super) theta: ParamBox,
    pub(super) theta_box: ThetaBox,
    pub(super) decision: FrameDecision,
    pub(super) model: VehicleModel,
}

impl Tracked {
    /// Restricts the parameter box to part `part` of its `component` (in [`ParamBox::at`]'s
    /// order, at most 4) cut into `parts` ([`cut`]).
    fn keep_part(&mut self, component: usize, part: usize, parts: usize) {
        let (lo, hi) = match component {
            0..=2 => (&mut self.theta.lo.theta_a[component], &mut self.theta.hi.theta_a[component]),
            _ => (
                &mut self.theta.lo.theta_b[component - 3],
                &mut self.theta.hi.theta_b[component - 3],
            ),
        };
        (*lo, *hi) = cut(*lo, *hi, part, parts);
        self.theta_box = theta_box(&self.theta);
    }
}

/// What a predictor keeps of one vehicle between frames.
#[derive(Clone, Debug)]
#[allow(
    clippy::large_enum_variant,
    reason = "every vehicle of a scene holds the same variant, and boxing the sound one would               allocate for every vehicle at every clone of a planner's state"
)]
pub(super) enum VehicleModel {
    /// The sound box predictor: the sets of discrete states the trajectories may be in and
    /// the quantities it carries from frame to frame.
    Sound(SoundVehicle),
    /// highway-env's corner-propagating observer: nothing beyond the bounds.
    Observer,
    /// highway-env's LPV predictor: its LPVs, once created.
    Lpv(Option<Box<LpvPair>>),
}

impl VehicleModel {
    pub(super) fn sound(&self) -> Option<&SoundVehicle> {
        match self {
            Self::Sound(s) => Some(s),
            Self::Observer | Self::Lpv(_) => None,
        }
    }

    pub(super) fn sound_mut(&mut self) -> Option<&mut SoundVehicle> {
        match self {
            Self::Sound(s) => Some(s),
            Self::Observer | Self::Lpv(_) => None,
        }
    }
}

pub(super) fn point(x: f64) -> Interval {
    Interval::point(x).unwrap_or(Interval::ENTIRE)
}

/// One interval predictor's frame over the scene: `act()` of the nominal scene, the interval
/// update of every interval vehicle and the nominal `step(dt)` (the collision test follows in
/// [`IntervalScene::step_frame`]). Each predictor's module implements it: the sound predictor
/// in `sound_scene`, highway-env's observers (partial and LPV) in `compat`.
pub(super) trait FramePredictor {
    /// Runs one frame of this predictor.
    fn frame(scene: &mut IntervalScene, dt: f64);
}

/// The frame of `predictor`'s module, chosen once when a scene is built.
fn frame_of(predictor: Predictor) -> fn(&mut IntervalScene, f64) {
    match predictor {
        Predictor::Sound => <super::sound_scene::SoundFrame as FramePredictor>::frame,
        Predictor::Compat | Predictor::CompatLpv => {
            <super::compat::ObserverFrame as FramePredictor>::frame
        }
    }
}

/// A traffic scene whose other vehicles are interval vehicles (see the `prediction` module
/// docs). Cloning copies the nominal scene, a few hundred bytes per interval vehicle and, for
/// the sound predictor, each vehicle's θ-keeping forms (one heap block per vehicle).
#[derive(Clone, Debug)]
pub struct IntervalScene {
    pub(super) nominal: Scene,
    pub(super) tracked: Vec<Tracked>,
    pub(super) predictor: Predictor,
    /// The frame of the predictor's module (see [`FramePredictor`]).
    frame: fn(&mut IntervalScene, f64),
    pub(super) collision: CollisionTest,
    pub(super) possibly_crashed: bool,
    /// 2018: whether the interval vehicles' trajectories may have drawn from the scene's
    /// random stream different numbers of times (then an ego draw is no longer the nominal's).
    pub(super) draws_spread: bool,
    /// Whether the ego may have left the nominal ego (see [`IntervalScene::ego_exact`]).
    pub(super) ego_uncertain: bool,
    /// The vehicles (bit `j` for vehicle `j < 64`; every vehicle from 64 on is watched) whose
    /// possible contact with the ego the collision test reports (see
    /// [`IntervalScene::watch_only`]).
    pub(super) watch: u64,
    /// The watched vehicles whose box may have touched the ego so far.
    pub(super) threats: u64,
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

fn theta_box(b: &ParamBox) -> ThetaBox {
    let iv = |lo: f64, hi: f64| Interval::new(lo, hi).unwrap_or(Interval::ENTIRE);
    ThetaBox {
        a: [0, 1, 2].map(|k| iv(b.lo.theta_a[k], b.hi.theta_a[k])),
        b: [0, 1].map(|k| iv(b.lo.theta_b[k], b.hi.theta_b[k])),
    }
}

pub(super) fn sound_box(b: &StateBounds) -> SoundBox {
    let iv = |p: [f64; 2]| Interval::new(p[0], p[1]).unwrap_or(Interval::ENTIRE);
    SoundBox { x: iv(b.x), y: iv(b.y), heading: iv(b.heading), speed: iv(b.speed) }
}

pub(super) fn bounds_of(b: &SoundBox) -> StateBounds {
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
                    decision: FrameDecision::nominal(v),
                    model: match predictor {
                        Predictor::Sound => VehicleModel::Sound(SoundVehicle::new(v)),
                        Predictor::Compat => VehicleModel::Observer,
                        Predictor::CompatLpv => VehicleModel::Lpv(None),
                    },
                }
            })
            .collect();
        Ok(Self {
            nominal,
            tracked,
            predictor,
            frame: frame_of(predictor),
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
                t.keep_part(component, code % parts, parts);
                code /= parts;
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
            scene.tracked[k].keep_part(component, part, parts);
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

    pub(super) fn tracked_bounds(&self, j: usize) -> Option<StateBounds> {
        self.tracked.iter().find(|t| t.index == j).map(|t| t.bounds)
    }

    /// One simulation frame: `act()` of the nominal scene, the interval update of every
    /// interval vehicle, the nominal `step(dt)`, then the worst-case collision test.
    pub fn step_frame(&mut self, dt: f64) {
        for t in &mut self.tracked {
            t.pre_bounds = t.bounds;
        }
        (self.frame)(self, dt);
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
    pub(super) fn check_ego_draw(&mut self) {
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
                // The ego may give the vehicle an impact: its impact pair's sums stop holding.
                super::sound_scene::end_pair(&mut self.tracked, k);
            }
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
