//! The real agents: planners on the roundabout of the `traffic` crate, one [`EpisodeRunner`].
//!
//! An episode resets the roundabout (the paper's setting: linear vehicles with behaviour
//! parameters drawn in their box, random destinations) from the episode's seed, then makes up
//! to `decisions` decisions. At each decision the agent builds its model set from the *current
//! true scene*, as rl-agents does (a fresh copy per decision, the tree thrown away):
//!
//! | models | what the planner is given |
//! |---|---|
//! | `true` | the true scene (true routes and parameters): the Oracle |
//! | `random-routes` | a copy in which every other vehicle's branch at its next intersection is redrawn at random |
//! | `route-branches` | M = 2 copies: every vehicle takes branch 0 (stay in the ring), every vehicle takes branch 1 (exit) |
//! | `random-behaviour` | a copy in which every linear vehicle's parameters are redrawn uniformly in the box |
//! | `interval-behaviour` | the interval scene (IRC) as the authors ran it: every other vehicle becomes an interval vehicle with the nominal parameters and the parameter box, predicted by highway-env's corner-propagating observer, with its worst-case collision test |
//! | `sound-interval-behaviour` | the same interval scene predicted by the sound predictor, with the sound collision test: the reward is a guaranteed lower bound over the interval state |
//!
//! The planner (OPD for one model, DROP for two, OPD on the interval MDP for IRC) plays the root child with the largest robust
//! u-value, ties going to the first action in the environment's order. The agent's own
//! randomness (the nominal agents' redraws) comes from a ChaCha8 stream seeded with the
//! episode's seed mixed with a fixed salt, so an episode is a pure function of its seed. The
//! true scene is then stepped with the chosen action; the episode ends on a terminal state
//! (crash, or the end of the episode) or after `decisions` decisions.

use std::time::Instant;

use drop::{Budget as DropBudget, Decision, Model, PlanError, Planner, PlannerConfig, PlannerFor};
use mdp::{MdpError, checked_step};
use traffic::{
    CollisionTest, DT, FRAMES_PER_DECISION, IntervalRoundabout, IntervalScene, MetaAction,
    ParamBox, PredictionError, Predictor, Roundabout, RoundaboutConfig, Scene, SceneRng,
    TrafficError, simulate_decision,
};

use crate::render::{Overlay, strip_svg};
use crate::{Episode, EpisodeOutcome, EpisodeRunner, ModelSet, Profile, splitmix64};

/// Salt mixed into the episode seed for the agent's own generator, so that it never shares a
/// stream with the scene's.
const AGENT_SALT: u64 = 0x00A6_E75E_ED0F_D20B;

/// What can go wrong while running a roundabout episode.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum AgentError {
    /// The roundabout refused its configuration.
    #[error("roundabout: {0}")]
    Traffic(#[from] TrafficError),
    /// The planner refused its configuration or the scene.
    #[error("planner: {0}")]
    Plan(#[from] PlanError),
    /// The environment produced a reward outside [0, 1].
    #[error("environment: {0}")]
    Mdp(#[from] MdpError),
    /// The interval predictor refused its configuration or the scene.
    #[error("interval prediction: {0}")]
    Prediction(#[from] PredictionError),
    /// The decision count does not fit the simulator's counter.
    #[error("decisions = {0}: expected at most {max}", max = u32::MAX)]
    TooManyDecisions(usize),
}

/// Runs the Table 1 agents on the `traffic` roundabout.
#[derive(Clone, Copy, Debug, Default)]
pub struct RoundaboutRunner;

fn traffic_profile(profile: Profile) -> traffic::Profile {
    match profile {
        Profile::V2018 => traffic::Profile::V2018,
        Profile::V1_12 => traffic::Profile::V1_12,
    }
}

impl RoundaboutRunner {
    /// The environment of an episode: the paper's roundabout in `profile`, `decisions` long.
    ///
    /// # Errors
    /// [`AgentError::Traffic`] or [`AgentError::TooManyDecisions`].
    pub fn environment(profile: Profile, decisions: usize) -> Result<Roundabout, AgentError> {
        let mut config = RoundaboutConfig::paper(traffic_profile(profile));
        config.duration =
            u32::try_from(decisions).map_err(|_| AgentError::TooManyDecisions(decisions))?;
        Ok(Roundabout::new(config)?)
    }
}

/// What an observer of [`RoundaboutRunner::run_observed`] sees at each decision, before the
/// true scene is stepped.
#[derive(Debug)]
pub struct DecisionView<'a> {
    /// Index of the decision in the episode.
    pub index: usize,
    /// The true scene.
    pub scene: &'a Scene,
    /// The point models the planner was given (empty for IRC).
    pub models: &'a [Scene],
    /// The interval state the planner was given (IRC only).
    pub interval: Option<&'a IntervalScene>,
    /// The planner's best action sequence; its first action is played.
    pub plan: &'a [MetaAction],
}

impl EpisodeRunner for RoundaboutRunner {
    type Error = AgentError;

    fn run(&self, ep: &Episode<'_>) -> Result<EpisodeOutcome, AgentError> {
        self.run_observed(ep, |_| {})
    }
}

/// One agent's decision machinery for an episode: its planner(s), model-building generator and,
/// for IRC, the interval MDP. Build it once per episode with [`Agent::new`], then call
/// [`Agent::decide`] at every decision.
pub struct Agent {
    models_kind: ModelSet,
    env: Roundabout,
    planner: PlannerFor<Roundabout>,
    interval: Option<(IntervalRoundabout, PlannerFor<IntervalRoundabout>)>,
    /// IRC: the partition of Θ planned over, if any.
    split: Option<crate::ParamSplit>,
    behaviour_box: ParamBox,
    rng: SceneRng,
    models: Vec<Scene>,
    state: Option<IntervalScene>,
}

impl std::fmt::Debug for Agent {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Agent").field("models", &self.models_kind).finish_non_exhaustive()
    }
}

impl Agent {
    /// The agent of `ep` (its planner, budget, discount and model set) on `env`.
    ///
    /// # Errors
    /// [`AgentError::Plan`] or [`AgentError::Prediction`] for an invalid configuration.
    pub fn new(ep: &Episode<'_>, env: &Roundabout) -> Result<Self, AgentError> {
        let expansions = usize::try_from(ep.agent.budget.expansions()).unwrap_or(usize::MAX);
        let planner =
            Planner::new(PlannerConfig::new(ep.agent.gamma, DropBudget::Expansions(expansions)))?;
        let behaviour_box = ParamBox::nominal(traffic_profile(ep.profile));
        // IRC plans on the interval MDP, with a planner of its own state type.
        let prediction = match ep.agent.models {
            ModelSet::IntervalBehaviour => Some((Predictor::Compat, CollisionTest::Reference)),
            ModelSet::SoundIntervalBehaviour => Some((Predictor::Sound, CollisionTest::Sound)),
            _ => None,
        };
        let interval = match prediction {
            Some((predictor, collision)) => {
                let mdp =
                    IntervalRoundabout::new(env.clone(), behaviour_box, predictor, collision)?;
                Some((mdp, Planner::new(*planner.config())?))
            }
            None => None,
        };
        Ok(Self {
            models_kind: ep.agent.models,
            env: env.clone(),
            planner,
            interval,
            split: ep.agent.split,
            behaviour_box,
            rng: SceneRng::seed_from_u64(splitmix64(ep.seed ^ AGENT_SALT)),
            models: Vec::with_capacity(2),
            state: None,
        })
    }

    /// Builds the model set from the true `scene` and plans: returns the planner's decision.
    /// [`Agent::models`] and [`Agent::interval_state`] then show what the planner was given.
    ///
    /// # Errors
    /// [`AgentError::Plan`], [`AgentError::Prediction`], or [`AgentError::Traffic`] for an
    /// invalid behaviour box.
    pub fn decide(&mut self, scene: &Scene) -> Result<Decision<MetaAction>, AgentError> {
        self.models.clear();
        self.state = None;
        match self.models_kind {
            ModelSet::True => self.models.push(scene.clone()),
            ModelSet::RandomRoutes => self.models.push(scene.with_random_routes(&mut self.rng)),
            ModelSet::RouteBranches => {
                self.models.extend([scene.with_route_branch(0), scene.with_route_branch(1)]);
            }
            ModelSet::RandomBehaviour => {
                self.models
                    .push(scene.with_resampled_behaviors(&mut self.rng, &self.behaviour_box)?);
            }
            ModelSet::IntervalBehaviour | ModelSet::SoundIntervalBehaviour => {}
        }
        if let Some((mdp, planner)) = self.interval.as_mut() {
            let state = mdp.interval_state(scene)?;
            let decision = match self.split {
                // Robust over the parts of Θ: each model's value bounds the return of every θ
                // in its part from below, so their minimum bounds it for every θ in Θ.
                Some(split) => {
                    let parts = state.split_parameter(split.component, split.parts)?;
                    let models: Vec<_> = parts.iter().map(|s| Model::new(&*mdp, s)).collect();
                    planner.plan(&models)?
                }
                None => planner.plan(&[Model::new(&*mdp, &state)])?,
            };
            self.state = Some(state);
            Ok(decision)
        } else {
            let env = &self.env;
            let pairs: Vec<Model<'_, Roundabout>> =
                self.models.iter().map(|s| Model::new(env, s)).collect();
            Ok(self.planner.plan(&pairs)?)
        }
    }

    /// The point models of the last decision (empty for IRC).
    #[must_use]
    pub fn models(&self) -> &[Scene] {
        &self.models
    }

    /// The interval state of the last decision (IRC only).
    #[must_use]
    pub fn interval_state(&self) -> Option<&IntervalScene> {
        self.state.as_ref()
    }
}

impl RoundaboutRunner {
    /// [`EpisodeRunner::run`], calling `observe` at every decision (for pictures and debugging).
    ///
    /// # Errors
    /// As [`EpisodeRunner::run`].
    pub fn run_observed(
        &self,
        ep: &Episode<'_>,
        mut observe: impl FnMut(&DecisionView<'_>),
    ) -> Result<EpisodeOutcome, AgentError> {
        let env = Self::environment(ep.profile, ep.decisions)?;
        let mut agent = Agent::new(ep, &env)?;
        let mut scene = env.reset(ep.seed);
        let mut outcome =
            EpisodeOutcome { rewards: Vec::with_capacity(ep.decisions), ..Default::default() };
        for index in 0..ep.decisions {
            let started = Instant::now();
            let decision = agent.decide(&scene)?;
            outcome.planning_seconds += started.elapsed().as_secs_f64();
            observe(&DecisionView {
                index,
                scene: &scene,
                models: agent.models(),
                interval: agent.interval_state(),
                plan: &decision.sequence,
            });
            let step = checked_step(&env, &mut scene, decision.action)?;
            outcome.rewards.push(step.reward);
            if step.terminal {
                break;
            }
        }
        outcome.crashed = scene.ego().is_some_and(|ego| ego.crashed);
        Ok(outcome)
    }
}

/// An episode strip: one panel per decision showing the true scene, the ego's planned path (on
/// the planner's first model, or on the interval state's nominal scene for IRC), and for IRC the
/// predicted interval hulls of the other vehicles along the plan (every 5 frames).
///
/// # Errors
/// As [`EpisodeRunner::run`].
pub fn render_episode(ep: &Episode<'_>) -> Result<String, AgentError> {
    let mut panels = Vec::new();
    let duration =
        u32::try_from(ep.decisions).map_err(|_| AgentError::TooManyDecisions(ep.decisions))?;
    // The first error of a plan's simulation (the observer itself cannot return one).
    let mut failure: Option<TrafficError> = None;
    let outcome = RoundaboutRunner.run_observed(ep, |view| {
        let mut overlay =
            Overlay { title: format!("decision {}", view.index + 1), ..Overlay::default() };
        if let Some(interval) = view.interval {
            let mut state = interval.clone();
            let mut frame = 0;
            for &a in view.plan {
                state.step_decision_with(a, FRAMES_PER_DECISION, DT, duration, |s| {
                    frame += 1;
                    if let Some(ego) = s.nominal().ego() {
                        overlay.plan.push(ego.position);
                    }
                    if frame % 5 == 0 {
                        overlay.hulls.extend(s.interval_vehicles().filter_map(|i| s.bounds(i)));
                    }
                });
            }
        } else if let Some(model) = view.models.first() {
            let mut s = model.clone();
            for &a in view.plan {
                let simulated =
                    simulate_decision(&mut s, a, FRAMES_PER_DECISION, DT, duration, |s| {
                        if let Some(ego) = s.ego() {
                            overlay.plan.push(ego.position);
                        }
                    });
                if let Err(e) = simulated {
                    failure.get_or_insert(e);
                    break;
                }
            }
        }
        panels.push((view.scene.clone(), overlay));
    })?;
    if let Some(e) = failure {
        return Err(e.into());
    }
    let title = format!(
        "{}: episode {} (seed {}), return {:.2}{}",
        ep.agent.name,
        ep.index,
        ep.seed,
        outcome.total_return(),
        if outcome.crashed { ", crashed" } else { "" }
    );
    Ok(strip_svg(&title, &panels, 300.0))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ExperimentConfig;

    fn episode(
        config: &ExperimentConfig,
        agent: usize,
        index: u64,
    ) -> Result<EpisodeOutcome, AgentError> {
        let agent = &config.agents[agent];
        let ep = Episode {
            agent,
            profile: agent.profile_or(config.experiment.profile),
            index,
            seed: crate::episode_seed(config.experiment.seed, index),
            decisions: config.experiment.decisions,
        };
        RoundaboutRunner.run(&ep)
    }

    #[test]
    fn every_table1_agent_runs_an_episode_deterministically() {
        let config = ExperimentConfig::builtin("table1").expect("built-in config");
        for (i, agent) in config.agents.iter().enumerate() {
            let first = episode(&config, i, 3).expect("runs");
            let again = episode(&config, i, 3).expect("runs");
            assert_eq!(first.rewards, again.rewards, "{}", agent.name);
            assert!(!first.rewards.is_empty() && first.rewards.len() <= 11);
            assert!(first.rewards.iter().all(|r| (0.0..=1.0).contains(r)));
            assert_eq!(first.crashed, again.crashed);
        }
    }

    #[test]
    fn an_irc_agent_plans_over_the_parts_of_a_split_box() {
        let mut config = ExperimentConfig::builtin("table1").expect("built-in config");
        let i = config
            .agents
            .iter()
            .position(|a| a.models == ModelSet::SoundIntervalBehaviour)
            .expect("a sound IRC agent");
        let split = crate::ParamSplit { component: 4, parts: 2 };
        config.agents[i].split = Some(split);
        config.agents[i].budget = crate::Budget { value: 3, unit: crate::BudgetUnit::Expansions };
        let agent = &config.agents[i];
        let ep = Episode {
            agent,
            profile: agent.profile_or(config.experiment.profile),
            index: 0,
            seed: crate::episode_seed(config.experiment.seed, 0),
            decisions: 2,
        };
        let env = RoundaboutRunner::environment(ep.profile, ep.decisions).expect("env");
        let scene = env.reset(ep.seed);
        let mut split_agent = Agent::new(&ep, &env).expect("agent");
        let decision = split_agent.decide(&scene).expect("plans");
        // Each part's interval scene is a model: an expansion simulates every one of them.
        let n = split_agent.interval_state().expect("state").interval_vehicles().count();
        let models = 2usize.pow(u32::try_from(n).expect("few"));
        assert!(models > 1 && decision.expansions >= 1, "{models} {}", decision.expansions);
        assert_eq!(decision, split_agent.decide(&scene).expect("plans again"));
        let outcome = RoundaboutRunner.run(&ep).expect("runs");
        assert!(!outcome.rewards.is_empty());
    }
}
