//! Roads, vehicles, behaviours and the roundabout scenario of highway-env, in two profiles, for
//! the paper "Approximate Robust Control of Uncertain Dynamical Systems" (Leurent et al. 2018).
//!
//! The paper's experiments run on highway-env's roundabout. This crate re-implements that
//! simulator closely enough to replay its recorded trajectories to ~1e-13 (every frame of the 29
//! reference recordings shipped in `tests/data/reference`), and exposes the roundabout as a
//! [`mdp::DeterministicMdp`] so that a planner can plan on it:
//!
//! * **geometry** — [`Lane`] (straight, sine, circular: position ↔ local coordinates, heading,
//!   on-lane / reachable / after-end predicates, L1 distance) and [`RoadNetwork`] (a graph with
//!   highway-env's insertion-order tie-breaks, side lanes, shortest path, next lane along a
//!   [`Route`], route planning, "branch *k* at the next intersection");
//! * **vehicles** — [`Vehicle`]: kinematic bicycle, controlled vehicle (speed law, steering with
//!   a pursuit point), the ego's five [`MetaAction`]s on a [`SpeedGrid`], IDM with MOBIL lane
//!   changes ([`Behavior::Idm`]) and the paper's linear vehicle ([`Behavior::Linear`], θ_a over
//!   [v* − v, n(v_f − v), n(d − d_safe)], θ_b for lane keeping) with its box [`ParamBox`];
//! * **scenes** — [`Scene`]: vehicles in list order (ego first), decisions, stepping and
//!   collisions in each profile's exact order;
//! * **the roundabout** — [`Roundabout`] (geometry, seeded spawning, reward, termination, 15 Hz
//!   simulation and 1 Hz decisions) and the ambiguity hooks: [`Scene::with_route_branch`] (the
//!   authors' M = 2 route models), [`Scene::with_random_routes`] (the nominal agent),
//!   [`Scene::with_resampled_behaviors`] and [`Scene::true_parameters`] (oracle);
//! * **parity** — [`Recording`] / [`replay_text`]: parse a reference recording, replay it and
//!   report the maximum errors ([`ReplayReport`]); `cargo xtask replay FILE...` wraps it;
//! * **interval prediction** — [`IntervalScene`]: the other vehicles bounded for every θ in a
//!   box, by the sound predictor or highway-env's observers ([`Predictor`]);
//!   [`IntervalRoundabout`] ([`IntervalRoundabout::sound`], [`IntervalRoundabout::authors`]):
//!   one decision's reward lower bound, what IRC plans on; [`RefinedScene`]: per-vehicle
//!   refinement of Θ, a reward bound that is the minimum over its pieces.
//!
//! # The two profiles
//!
//! [`Profile::V2018`] is the paper-era tree (git b379ee1, autumn 2018), the code the paper's
//! benchmarks ran on; [`Profile::V1_12`] is highway-env 1.12.1 from PyPI. They differ in more
//! than constants, and each documented quirk is reproduced behind the profile (grep the source
//! for "quirk"):
//!
//! | | 2018 | 1.12.1 |
//! |---|---|---|
//! | kinematics | ψ̇ = v·tan δ / L, no slip, no speed clipping | β = atan(tan δ / 2) in ẋ, ẏ; ψ̇ = v sin β/(L/2); \|v\| ≤ 40 |
//! | steering | δ = (L/v)·atan(K_ψ·Δψ), pursuit 0.3 s, K_y = 2 | δ = atan(2 tan asin((L/2)/v·K_ψ·Δψ)), pursuit 0.1 s, K_y = 1/0.6 |
//! | closest lane | L1 distance | L1 distance + heading mismatch |
//! | collisions | interleaved in the step loop, 0.9-scaled rectangles, both speeds := min | after all steps, pairs i < j, swept SAT, impacts applied one step later |
//! | IDM | jam distance 5 + L, scalar Δv, no speed limits, front searched before MOBIL | jam distance 10, projected Δv, target clipped to the lane limit, min with the target lane |
//! | linear vehicle | θ_a = [0.3, 0.14, 0.8], θ_b = [5, 10], T = 2.0 s, box ±50 % | θ_a = [0.3, 0.3, 2.0], θ_b = [5, 8.33], T = 2.5 s, θ_b box ∓[0.07, 1.5] |
//! | roundabout | R = 30, 3 entries, ego at 5 m/s on [0, 5, 10, 15] | R = 20, 4 entries, ego at 8 m/s on [0, 8, 16] |
//! | reward | lmap(−crash + 0.2·i/3 − 0.05·lc, [−1.05, 0.2], [0, 1]) ∈ [0, 1] | lmap(−crash + 0.2·i/2 − 0.05·lc, [−1, 0.2], [0, 1])·on_road (can be < 0) |
//! | episode | terminal on crash or after 11 decisions; the 11th simulates one frame | terminated on crash, truncated after 11 decisions of 15 frames |
//! | next road without route | drawn at random (scene RNG) | closest to the projected position |
//!
//! # Where the paper's appendix and the code differ
//!
//! Which equation actually runs: the paper's appendix writes ψ̇ = (v/l)·tan β with *l* the
//! half-length and no slip in ẋ, ẏ — neither profile does that (see the table). The paper's
//! longitudinal model uses the speed limit v0 and x_f − x − (d0 + vT); the code uses the
//! vehicle's *target speed*, the gap along the lane, d0 = 10 m including a vehicle length, and
//! clips to ±6 m/s². The paper's lateral law has no saturation; the code clips the heading
//! command to ±π/4 and the steering to ±60°, and the linear model's features carry an extra L/v
//! factor because they output a steering angle. MOBIL adds a route-based lane preference and
//! decides at most every second. The paper assumes rewards in [0, 1]: only the 2018 profile
//! guarantees it. Θ is ±50 % around the nominal θ (θ_b additive in 1.12.1).
//!
//! # Example
//!
//! Plan-free rollout of the paper's roundabout (2018 profile): the rewards of an idle episode
//! stay in [0, 1] and the episode ends after 11 decisions, or earlier on a crash.
//!
//! ```
//! use mdp::{DeterministicMdp, checked_step};
//! use traffic::{MetaAction, Profile, Roundabout, RoundaboutConfig};
//!
//! let env = Roundabout::new(RoundaboutConfig::paper(Profile::V2018))?;
//! let mut scene = env.reset(7);
//! let mut actions = Vec::new();
//! env.actions(&scene, &mut actions);
//! assert_eq!(actions, [MetaAction::Idle, MetaAction::Faster, MetaAction::Slower]);
//!
//! let mut decisions = 0;
//! loop {
//!     let outcome = checked_step(&env, &mut scene, MetaAction::Idle).expect("2018 rewards lie in [0, 1]");
//!     decisions += 1;
//!     if outcome.terminal {
//!         break;
//!     }
//! }
//! assert!(decisions == 11 || scene.ego().is_some_and(|e| e.crashed));
//!
//! // The two route models of the discrete-ambiguity planner share the road network.
//! let stay = scene.with_route_branch(0);
//! assert!(std::sync::Arc::ptr_eq(stay.network(), scene.network()));
//! # Ok::<(), traffic::TrafficError>(())
//! ```
//!
//! # Planning on the roundabout
//!
//! The whole path of the paper's experiment, with the planners of the `drop` and `irc` crates:
//! reset the roundabout, plan with OPD (one model: the true scene), DROP (the authors' two
//! route-branch models) and IRC (optimistic planning on interval predictions over the behaviour
//! box Θ), then step the scene with the chosen action.
//!
//! ```
//! use drop::{Budget, Model, Planner, PlannerConfig};
//! use irc::{FiniteActions, IntervalSystem, OptimisticSearch, PolicySearch, StepBound};
//! use mdp::{DeterministicMdp, checked_step};
//! use traffic::{IntervalRoundabout, IntervalScene, MetaAction, ParamBox, Profile};
//! use traffic::{Roundabout, RoundaboutConfig};
//!
//! let env = Roundabout::new(RoundaboutConfig::paper(Profile::V2018))?;
//! let mut scene = env.reset(7);
//! let mut available = Vec::new();
//! env.actions(&scene, &mut available);
//!
//! // OPD and DROP: the authors' budget 75 with 5 actions is 15 expansions, γ = 0.9.
//! let config = PlannerConfig::new(0.9, Budget::Authors { budget: 75, n_actions: 5 });
//! let mut planner = Planner::new(config)?;
//! let opd = planner.plan(&[Model::new(&env, &scene)])?;
//! let (stay, leave) = (scene.with_route_branch(0), scene.with_route_branch(1));
//! let robust = planner.plan(&[Model::new(&env, &stay), Model::new(&env, &leave)])?;
//! for d in [&opd, &robust] {
//!     assert!(available.contains(&d.action) && d.expansions == 15);
//!     assert!(0.0 <= d.u && d.u <= d.b && d.b <= 1.0 / (1.0 - 0.9));
//! }
//!
//! // IRC: `irc`'s traits on a local wrapper of the interval roundabout.
//! struct Sound(IntervalRoundabout);
//! impl IntervalSystem for Sound {
//!     type Hull = IntervalScene;
//!     type Action = MetaAction;
//!     fn predict(&self, hull: &mut IntervalScene, action: MetaAction) -> StepBound {
//!         let step = self.0.predict(hull, action);
//!         StepBound { reward_lower: step.reward_lower, maybe_terminal: step.maybe_terminal }
//!     }
//! }
//! impl FiniteActions for Sound {
//!     fn actions(&self, hull: &IntervalScene, out: &mut Vec<MetaAction>) {
//!         self.0.actions(hull, out);
//!     }
//! }
//! let system = Sound(IntervalRoundabout::sound(env.clone(), ParamBox::nominal(Profile::V2018))?);
//! let found = OptimisticSearch::new(0.9, 15)?.search(&system, &system.0.interval_state(&scene)?)?;
//! let plan = found.policy.actions();
//! assert!(available.contains(&plan[0]));
//! // Property 1: the surrogate bounds the true scene's return of that sequence from below (its
//! // behaviour parameters lie in Θ).
//! let (mut true_scene, mut value, mut discount) = (scene.clone(), 0.0, 1.0);
//! for &action in plan {
//!     let outcome = env.step(&mut true_scene, action);
//!     value += discount * outcome.reward;
//!     discount *= 0.9;
//!     if outcome.terminal {
//!         break;
//!     }
//! }
//! assert!(0.0 < found.surrogate && found.surrogate <= value, "{} vs {value}", found.surrogate);
//!
//! // Play the robust decision.
//! let outcome = checked_step(&env, &mut scene, robust.action)?;
//! assert!(!outcome.terminal && scene.decisions() == 1);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod error;
mod lane;
mod network;
mod observation;
mod prediction;
mod profile;
mod replay;
mod roundabout;
mod scene;
mod vehicle;

pub use error::TrafficError;
pub use lane::{DEFAULT_WIDTH, Lane, LineType, Shape, VEHICLE_LENGTH, lmap, wrap_to_pi};
pub use network::{LaneIndex, NodeId, ROUTE_CAPACITY, RoadNetwork, Route, RouteStep};
pub use observation::{
    Feature, KinematicsConfig, MAX_OBSERVED_VEHICLES, PERCEPTION_DISTANCE, RewardComponents,
    RewardWeights, default_ranges, observe,
};
pub use prediction::{
    CollisionTest, Culprit, FrameDecision, IntervalRoundabout, IntervalScene, IntervalStep,
    LaneSet, MAX_SPLIT_SCENES, PredictionError, Predictor, REFINE_ORDER, RefinedScene,
    SET_CAPACITY, StateBounds, possible_collision, worst_case_collision,
};
pub use profile::{
    ControlConstants, DriverParams, LinearParams, PARAMETER_NAMES, ParamBox, Profile,
};
pub use replay::{RecordedState, Recording, RecordingKind, ReplayReport, StateErrors, replay_text};
pub use roundabout::{
    DESTINATIONS, DT, FRAMES_PER_DECISION, OtherVehicles, RewardModel, RewardScale, Roundabout,
    RoundaboutConfig, default_params, roundabout_network, simulate_decision,
};
pub use scene::{MAX_COORDINATE, Scene, SceneRng};
pub use vehicle::{Behavior, LENGTH, MAX_SPEED, MetaAction, SpeedGrid, Vehicle, WIDTH};
