//! Interval prediction of the other vehicles (the paper's "interval predictor"): the linear
//! vehicles' states are bounded for **all** parameters θ = (θ_a, θ_b) in a box Θ, around their
//! nominal trajectory, and the ego is checked against those bounds with a worst-case collision
//! test. A sound predictor and two compatibility modes (highway-env's) are provided.
//!
//! The full discussion (sound predictor, compatibility modes, assumptions) is the documentation
//! of [`Predictor`], so that it appears in the public docs; measured widths, miss rates and
//! costs are in docs/benchmarks.md.

mod affine;
mod boxes;
mod collision;
mod compat;
mod decide;
mod geometry;
mod impact_pair;
mod interval_scene;
mod local;
mod lpv;
mod refine;
mod segment;
mod sound;
mod sound_scene;

/// The point code's next position of a linear vehicle at `p` (heading `psi`, speed `v`) that
/// steers towards `lane` with gains `theta_b`: its steering law and kinematics
/// (`Vehicle::integrate`), one step of `dt`; the prediction modules' unit tests compare their
/// enclosures with it.
#[cfg(test)]
fn test_steered_step(
    lane: &crate::Lane,
    p: glam::DVec2,
    (psi, v): (f64, f64),
    theta_b: [f64; 2],
    profile: crate::Profile,
    dt: f64,
) -> glam::DVec2 {
    let net = crate::network::RoadNetwork::straight_road(1, 100.0, None);
    let mut veh = crate::Vehicle::new(&net, profile, p, psi, v, crate::Behavior::Idm);
    (veh.position, veh.heading, veh.speed) = (p, psi, v);
    let (s, r) = lane.local_coordinates(p);
    veh.steering = veh.linear_steering_at(theta_b, lane, s, r, profile);
    veh.acceleration = 0.0;
    veh.integrate(dt, profile);
    veh.position
}

/// A vehicle of `profile` exactly at `(x, y)` with heading `heading` and speed `speed` (on a
/// one-lane road, IDM behaviour), for the prediction modules' unit tests.
#[cfg(test)]
fn test_vehicle(
    profile: crate::Profile,
    x: f64,
    y: f64,
    heading: f64,
    speed: f64,
) -> crate::Vehicle {
    let net = crate::network::RoadNetwork::straight_road(1, 100.0, None);
    let p = glam::DVec2::new(x, y);
    let mut v = crate::Vehicle::new(&net, profile, p, heading, speed, crate::Behavior::Idm);
    v.position = p;
    v
}

/// The arc the prediction modules' unit tests share: radius 20 from 66° to 24°, around
/// `center`, in `direction` (±1).
#[cfg(test)]
fn test_ring(center: glam::DVec2, direction: f64) -> crate::Lane {
    use crate::lane::{LineType, Shape};
    crate::Lane::new(
        Shape::Circular {
            center,
            radius: 20.0,
            start_phase: 66f64.to_radians(),
            end_phase: 24f64.to_radians(),
            direction,
        },
        4.0,
        None,
        false,
        [LineType::Continuous, LineType::Striped],
    )
}

pub use collision::{CollisionTest, possible_collision, worst_case_collision};
pub use decide::{LaneSet, SET_CAPACITY};
pub use interval_scene::{IntervalRoundabout, IntervalScene, IntervalStep, MAX_SPLIT_SCENES};
pub use refine::{Culprit, REFINE_ORDER, RefinedScene};

use crate::vehicle::Vehicle;

/// Which interval predictor an [`IntervalScene`] runs.
///
/// # The sound predictor ([`Predictor::Sound`])
///
/// The appendix's region-based scheme — interval features, interval commands, an interval
/// derivative box and an Euler step at the 15 Hz frame rate — applied to the **actual** point
/// model of this crate (the profile's kinematics with the linear laws, clips and saturations)
/// and made sound with the `interval` crate:
///
/// * every primitive is rounded outwards; formulas mirror the point code operation by
///   operation, so the box also covers the point code's own rounding (round-to-nearest is
///   monotone);
/// * products are the tight interval product (not the paper's p/n sum); `sin`/`cos` are the
///   quadrant-scan versions (sound for any heading, unlike the paper's rule);
/// * `1/v` is only taken when the speed box lies above `not_zero`'s threshold (0.01 m/s);
///   otherwise the steering command is bounded by its saturation `±π/3`, which the point code
///   applies anyway (a conservative fallback, not an error);
/// * `wrap_to_pi(ψ_L − ψ)` is enclosed by a shift of 2π·k when the interval lies in one
///   period, `[−π, π]` otherwise;
/// * lane geometry over the box: straight lanes are affine (exact up to rounding); sine lanes
///   are interval-evaluated from their local-coordinate formulas (`r − A sin(ωs + φ)`,
///   `atan(Aω cos(ωs + φ))`); circular lanes take the radius by interval `sqrt` and the polar
///   angle as the box centre's angle ± the box's angular radius `asin(h/ρ) ≤ x/√(1 − x²)`
///   (`x = h/ρ`, `h` the half-diagonal), widened by 1e-12 rad; a box too close to the centre
///   (`x ≥ 1/2`) or whose range could cross the angle cut gives the whole line for `s` (and so
///   a saturated steering bound);
/// * bounds below 1e-300 in magnitude are flushed outwards before products (outward rounding
///   turns exact zeros into subnormals, whose arithmetic is slow);
/// * the 1.12.1 speed saturation at ±40 m/s is hulled in when the box straddles it.
///
/// **Against the growth of the boxes.** The plain interval Euler step of the heading,
/// `ψ + dt·Y(δ(ψ_L − ψ))`, sees `ψ` twice with opposite signs, so the heading width grows by
/// `dt·θ_b0·sec²δ` of itself per frame instead of shrinking (the lane keeping is stable);
/// and the lateral offset `r` derived from an axis-aligned position box on the ring is as wide
/// as the box, which feeds back through `θ_b1·r·L/v²` into a saturated steering range (the
/// wrapping effect). Three sound remedies:
///
/// * the heading step is evaluated at the heading box's two bounds (monotonicity in `ψ`,
///   proven when `dt·|θ_b0|·S(δ) < 1`), or in centred form with a bound on `|∂ψ′/∂ψ|`
///   otherwise (`sound::heading_step`; a monotone bound then replaces the plain step, a
///   centred one is intersected with it);
/// * on circular lanes an enclosure of the local coordinates `(s, r)` is carried with the
///   exact polar form of the Euler step, and steering, lane distances and gaps on that lane
///   use them (`local`; straight and sine lanes carry their segment-frame coordinates,
///   `frame`). The carried lane is the target lane when there is one (the lane the steering
///   law looks at), else the nominal's current lane;
/// * in 1.12.1 the carried coordinates are stepped by a centred (mean-value) form in `(ψ, r)`
///   with the steering law inside (`local::step_centred`, `Segment::step_centred` in `local`, see
///   [`interval::centred`]): the direction of motion `ψ + β` depends, through the slip
///   angle, on the law, which feeds back `r` and `ψ`, and a plain step would pair the largest
///   `r` with the `β` of the other side (the carried `r` would grow where every trajectory
///   converges). Those coordinates then cut the position box.
///
/// The mean widths of the boxes (20 roundabout scenes × 4 vehicles, idle ego; the tests
/// `sound_box_widths` and `sampled_hull_against_the_boxes` print them) are in
/// docs/benchmarks.md, section "`traffic`: the interval predictor against the point
/// simulation".
///
/// What a box cannot do: in 2018 the lateral loop `(r, ψ − ψ_L)`, a non-cooperative pair (r′
/// grows with the relative heading, the relative heading's update falls with r) with complex
/// eigenvalues, has a box image that grows every frame with the paper's ±50% steering gains
/// whatever the bounds of each component (no sheared coordinate `χ + k·r` contracts for every
/// θ of that box); and in both profiles every frame adds the spread of the trajectories'
/// different θ (largest where the lateral error is, on turning into an exit lane), which a box
/// cannot take back when those trajectories converge again. Both need the state's dependence
/// on θ carried, which the next remedy does.
///
/// **The θ-keeping forms.** Beside its box, each interval vehicle carries its state as affine
/// forms ([`interval::Affine`]) in noise symbols shared by its four components, three of them
/// its own θ_a0, θ_b0, θ_b1, on each cell of a grid of its steering gains (each gain cut until
/// every part is within ±12.5% of its centre, at most 4 parts per gain; module `affine`).
/// Linear operations act on the symbols exactly, so the loop's rotation no longer wraps, and
/// the first-order dependence on θ is kept; on cells, the bilinear `θ_b·state` terms the forms
/// bound as errors stay below what the loop damps. Each frame whose discrete decisions the box
/// predictor found regular (a complete set of targets) mirrors the point
/// code's steering law, the acceleration law (its
/// front terms taken from the box predictor's sets, as an interval), and the kinematics, on
/// the forms, each operation widened by the point code's own rounding (a correctly rounded
/// primitive, or libm within [`interval::LIBM_ULPS`] ulps); nonlinear functions use the
/// min-range linearisation where they are convex or concave over the form's range, else the
/// mean-value one. The hull of the cells' ranges then cuts the box, and the box cuts each
/// cell's forms (a component restarts from the box where the box is much narrower). Other
/// frames restart the forms from the box. Both are enclosures of the same states, so the cut
/// is one: the forms can only tighten.
///
/// The cells come in *branches*, one per target lane (with its route offset): each branch
/// encloses the trajectories that follow that target, with their lane-change timers, and
/// steers towards it alone. Each frame every branch takes its own trajectories' discrete
/// decisions (the box predictor's, from the branch's targets and timers) and splits into one
/// branch per possible target; branches past the cap (8, and 32 cells per vehicle) are joined
/// cell by cell, the closest two with the same target first, all into one (steering towards
/// the hull of its targets) when none share one.
///
/// The possible crashes between the other vehicles once their boxes can touch widen both
/// boxes (1.12.1 pushes a crashed pair apart by an impact, bounded as in the list below). In
/// 1.12.1 the forms go on: the crash test looks at the pairs of the two vehicles' branches,
/// and the trajectories that may have crashed are carried by a crashed branch of their own (a
/// copy of every branch when the test fires: no decisions, steering 0, braking by the speed;
/// a pending impact widens it by the impact bound), beside the branches that did not crash.
/// In 2018 (where a crash within the frame changes the speeds the step integrates with) the
/// forms follow the trajectories that have not crashed, and those that may have are carried by
/// a crashed part of their own: a box stepped with the crashed dynamics, which a frame the test
/// flags enlarges by the free part's possible states (either dynamics, the speed floors); the
/// vehicle's box is the hull of both parts.
///
/// A decision every trajectory makes is taken as made: a MOBIL lane change that the test
/// passes for every point of the box and every θ drops the staying target. A vehicle's
/// coordinates on lanes other than its own come from its carried strip of local coordinates,
/// cut into pieces along the lane, as well as from its box.
///
/// **Discrete decisions, as sets.** A vehicle's trajectory also depends on discrete choices
/// that comparisons over its state make: its current (closest) lane, its target lane
/// (`follow_road`, MOBIL lane changes and their abort rule, the lane-change timer), its front
/// and rear vehicles, and whether it has crashed. Different θ make different choices, so the
/// sound predictor does not take them from the nominal vehicle: each interval vehicle carries
/// the **set** of discrete states its trajectories may be in (`decide`), and every command is
/// hulled over that set:
///
/// * current lanes: every lane of the network whose closest-lane metric (L1 lane distance,
///   plus the heading term in 1.12.1) may be the smallest over the box (lanes pruned by their
///   bounding box and, on circles, by the radial gap);
/// * target lanes (each with its route's progress): `follow_road` keeps the lane and/or takes
///   every branch `next_lane` may take over the box (route steps, every successor of a random
///   draw, every lane of a road whose lane count differs by the closest-lane rule); MOBIL adds
///   a side lane whenever its criterion, interval-evaluated over the boxes of the new and old
///   fronts and rears, may pass while the timer may have run out; the abort rule adds the
///   current lane when some vehicle may be heading for the same lane within the desired gap;
///   the timer is an interval (`[0, hi]` once a reset may have happened);
/// * fronts and rears on a lane: every vehicle that may be on the lane (the 2018 filter on its
///   possible current lanes, the margin, the box's local coordinates) and may be ahead
///   (behind), except those certainly beyond a vehicle certainly on the lane and certainly
///   closer; "no front" when no such vehicle exists;
/// * crashes between vehicles: a pair whose boxes may touch (2018 within the frame, with the
///   interleaved checks that can lower a speed and switch to crashed dynamics before the
///   other vehicle steps; 1.12.1 after the step) makes both possibly crashed from then on:
///   their commands are hulled with the crashed ones (no steering, braking by the speed), their
///   decisions with the skipped ones, their speed with the other's lowest, and (1.12.1) their
///   position at the next step with the impact (at most half of the rectangles' diagonal
///   plus the swept displacement `(|v_a| + |v_b|)·dt`).
///
/// A set that would exceed [`SET_CAPACITY`] becomes *incomplete*, and the commands fall back to
/// their clips (steering ±max steering, acceleration ±a_max), which hold whatever the choice.
/// The sets of each frame are recorded in [`FrameDecision`].
///
/// So the bounds contain every trajectory with θ ∈ Θ (each vehicle its own θ), whatever
/// discrete decisions it makes, as long as the ego has not crashed (from then on the state is
/// terminal); the property tests check every sampled vehicle-frame. The ego is exact: its
/// decisions read no other vehicle, with one exception, which the scene detects: in 2018 an
/// ego whose route is exhausted at a junction draws its branch from the scene's random stream,
/// which the other vehicles' own draws also advance; once their trajectories may have drawn
/// different numbers of times, such a draw is no longer the nominal one, and the state is
/// made terminal ([`IntervalScene::ego_exact`] turns false, [`IntervalScene::possibly_crashed`]
/// true). Every non-ego vehicle must be an interval vehicle: [`IntervalScene::new`] makes them
/// all so, and [`IntervalScene::with_interval_vehicles`] (highway-env's mode, where the other
/// vehicles stay nominal points) refuses the sound predictor unless all are listed.
///
/// # The compatibility observer ([`Predictor::Compat`])
///
/// highway-env's `IntervalVehicle` in "partial" mode (highway-env
/// `vehicle/uncertainty/prediction.py`, `IntervalVehicle.partial_observer_step` and
/// `IntervalVehicle.observer_step`; in the 2018 tree `vehicle/uncertainty.py`,
/// `IntervalVehicle.partial_step`): only the lower-corner
/// and upper-corner boxes are propagated and merged; the heading model is the linearised
/// `θ_b0·(ψ_L − ψ) + θ_b1·(−r/v)` with the face-wise `integrator_interval`; the paper's p/n
/// product and cos/sin rules; the lane geometry at the nominal state; plain round-to-nearest
/// arithmetic on raw bound pairs that may invert; ±0.3·dt inflation of position and heading in
/// 1.12.1, none in 2018 (where the speed derivative also uses the integrator bound and the
/// heading merge takes the corners' bounds directly). Each interval vehicle is updated in list
/// order, seeing the vehicles before it already stepped, as `Road.step` does. It reproduces
/// every "partial" `d_interval_*` recording of both profiles (eight files) within the
/// tolerance `tests/it/prediction_compat.rs` asserts (1e-6).
///
/// [`Predictor::CompatLpv`] is highway-env's LPV interval predictor ("predictor" mode,
/// highway-env `vehicle/uncertainty/prediction.py`, `IntervalVehicle.predictor_step` and
/// `interval.py`, `LPV`; 1.12.1 only): it reproduces the four `d_interval_*_predictor`
/// recordings (its lateral part diverges by design of the reference, see `lpv`).
///
/// Neither is an enclosure: sampled trajectories with θ ∈ Θ leave their bounds. The
/// integration test `compat_observer_miss_rate` samples trajectories with θ drawn per vehicle
/// and component at the lower vertex, the upper vertex or uniformly inside, asserts that the
/// sound predictor misses none, and prints the fraction outside the compatibility observer's
/// bounds (docs/benchmarks.md, section "`traffic`: the compatibility observer's miss rate").
///
/// # Worst-case collisions
///
/// [`worst_case_collision`] is highway-env's test (highway-env
/// `vehicle/uncertainty/prediction.py`, `IntervalVehicle.check_collision`): the ego's position projected
/// on the box, rectangles at the nominal heading. highway-env 1.12.1 never calls it (only
/// pairs i < j are checked and the ego is first); the 2018 tree does. Here it is live in both
/// profiles ([`CollisionTest::Reference`]). [`possible_collision`] is a sound separating-axis
/// test over the box ([`CollisionTest::Sound`]): it fires whenever some state of the box could
/// trigger the point simulator's collision test, so a crash of any sampled trajectory is
/// flagged no later than it happens.
///
/// # The interval MDP
///
/// [`IntervalRoundabout`] steps [`IntervalScene`]s one decision at a time
/// ([`IntervalRoundabout::predict`]): the reward is the lower bound of the reward over the
/// interval state (crashed as soon as the collision test fires) and the state is terminal once
/// possibly crashed. This is what the authors' interval robust planner ran; the experiment
/// harness plans on it through the `irc` crate's robust control. Property 1
/// (the discounted sum of reward lower bounds never exceeds the point return of the same
/// actions with any θ ∈ Θ) is a property test in `tests/it/prediction.rs`.
///
/// # Cost
///
/// The interval step includes the nominal point step. Time and instruction counts against the
/// point step, with where the instructions go: docs/benchmarks.md, section "`traffic`: the
/// interval predictor against the point simulation".
///
/// # Example
///
/// One decision of the interval MDP on a fresh roundabout episode:
///
/// ```
/// use traffic::{IntervalRoundabout, MetaAction, ParamBox, Profile, Roundabout, RoundaboutConfig};
///
/// let profile = Profile::V2018;
/// let env = Roundabout::new(RoundaboutConfig::paper(profile))?;
/// let scene = env.reset(2);
/// let mdp = IntervalRoundabout::sound(env, ParamBox::nominal(profile))?;
/// let mut state = mdp.interval_state(&scene)?;
/// let outcome = mdp.predict(&mut state, MetaAction::Idle);
/// assert!((0.0..=1.0).contains(&outcome.reward_lower));
/// // The nominal trajectory lies in the bounds of every interval vehicle.
/// for i in state.interval_vehicles() {
///     let b = state.bounds(i).expect("interval vehicle");
///     assert!(b.contains(&state.nominal().vehicles()[i]));
/// }
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Predictor {
    /// The sound region-based predictor.
    Sound,
    /// highway-env's "partial" observer (not an enclosure).
    Compat,
    /// highway-env's LPV interval predictor, "predictor" mode (not an enclosure: its lateral
    /// part diverges, and it is not sound for the nonlinear model).
    CompatLpv,
}

/// Bounds of one vehicle's state, `[lo, hi]` per component. Always ordered for the sound
/// predictor; the compatibility observer stores highway-env's raw bounds, which may invert.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct StateBounds {
    /// x, m.
    pub x: [f64; 2],
    /// y, m.
    pub y: [f64; 2],
    /// Heading (not wrapped), rad.
    pub heading: [f64; 2],
    /// Speed, m/s.
    pub speed: [f64; 2],
}

impl StateBounds {
    /// The zero-width bounds at a vehicle's state.
    #[must_use]
    pub fn point(v: &Vehicle) -> Self {
        Self {
            x: [v.position.x; 2],
            y: [v.position.y; 2],
            heading: [v.heading; 2],
            speed: [v.speed; 2],
        }
    }

    /// Whether `v`'s (x, y, heading, speed) lies in the bounds (never, on an inverted pair).
    #[must_use]
    pub fn contains(&self, v: &Vehicle) -> bool {
        let within = |b: [f64; 2], x: f64| b[0] <= x && x <= b[1];
        within(self.x, v.position.x)
            && within(self.y, v.position.y)
            && within(self.heading, v.heading)
            && within(self.speed, v.speed)
    }

    /// Which of (x, y, heading, speed) lie outside the bounds.
    #[must_use]
    pub fn misses(&self, v: &Vehicle) -> [bool; 4] {
        let out = |b: [f64; 2], x: f64| !(b[0] <= x && x <= b[1]);
        [
            out(self.x, v.position.x),
            out(self.y, v.position.y),
            out(self.heading, v.heading),
            out(self.speed, v.speed),
        ]
    }

    /// The component-wise hull with `other` (of the ordered pairs).
    #[must_use]
    pub fn hull(&self, other: &Self) -> Self {
        let h = |a: [f64; 2], b: [f64; 2]| {
            [a[0].min(a[1]).min(b[0]).min(b[1]), a[0].max(a[1]).max(b[0]).max(b[1])]
        };
        Self {
            x: h(self.x, other.x),
            y: h(self.y, other.y),
            heading: h(self.heading, other.heading),
            speed: h(self.speed, other.speed),
        }
    }
}

/// The discrete states one frame's prediction of an interval vehicle covered: every lane some
/// trajectory may be on, every target lane some may follow (after `follow_road` and lane
/// changes), and whether some may have crashed. The sound predictor's bounds hold whichever of
/// them a trajectory is in; the compatibility modes record the nominal vehicle's only.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct FrameDecision {
    /// Possible current (closest) lanes, before the frame's decisions.
    pub lanes: LaneSet,
    /// Possible target lanes, after them.
    pub targets: LaneSet,
    /// Whether some trajectory may be crashed.
    pub maybe_crashed: bool,
}

impl FrameDecision {
    /// The nominal vehicle's decisions only.
    #[must_use]
    pub fn nominal(v: &Vehicle) -> Self {
        Self {
            lanes: LaneSet::one(v.lane),
            targets: LaneSet::one(v.target_lane),
            maybe_crashed: v.crashed,
        }
    }
}

/// What a caller of the interval predictor can get wrong.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum PredictionError {
    /// A parameter box component is not a finite ordered pair.
    #[error(
        "parameter box component {component} is [{lo}, {hi}]: expected finite bounds with lo <= hi"
    )]
    InvalidParameterBox {
        /// Which component (one of [`crate::PARAMETER_NAMES`]).
        component: &'static str,
        /// Its lower bound.
        lo: f64,
        /// Its upper bound.
        hi: f64,
    },
    /// An interval vehicle index beyond the scene.
    #[error("vehicle index {index} is out of range: the scene has {count} vehicles")]
    NoSuchVehicle {
        /// The index.
        index: usize,
        /// Vehicles in the scene.
        count: usize,
    },
    /// The sound predictor was asked to leave a non-ego vehicle as a point: it would then
    /// not bound that vehicle's reactions to the interval vehicles.
    #[error(
        "vehicle {index} is not listed as an interval vehicle: the sound predictor needs every non-ego vehicle to be one"
    )]
    NotAllInterval {
        /// The first non-ego vehicle not listed.
        index: usize,
    },
    /// A parameter split that [`IntervalScene::split_parameter`] cannot make.
    #[error("cannot split parameter component {component} into {parts} parts: {reason}")]
    InvalidSplit {
        /// The component asked for.
        component: usize,
        /// The number of parts asked for.
        parts: usize,
        /// What was expected.
        reason: String,
    },
    /// The scene itself is not valid ([`Scene::validate`](crate::Scene::validate)).
    #[error("invalid scene: {0}")]
    Scene(#[from] crate::TrafficError),
    /// A predictor paired with a collision test that voids its guarantee (the sound predictor
    /// with the authors' worst-case test, which checks one point of the box).
    #[error(
        "predictor {predictor:?} with collision test {collision:?}: the sound predictor needs CollisionTest::Sound (or Off)"
    )]
    UnsoundPairing {
        /// The predictor asked for.
        predictor: Predictor,
        /// The collision test asked for.
        collision: CollisionTest,
    },
    /// A vehicle whose collision watch cannot be restricted (index 64 or more: such vehicles
    /// are always watched).
    #[error("vehicle {index} cannot be refined: expected an index below 64")]
    NotRefinable {
        /// The index.
        index: usize,
    },
    /// An interval vehicle that is not a linear vehicle.
    #[error("vehicle {index} is {found}: only linear vehicles can be interval vehicles")]
    NotLinear {
        /// The index.
        index: usize,
        /// What it is.
        found: &'static str,
    },
}
