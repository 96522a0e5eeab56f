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
//! | `random-routes-and-behaviour` | both ambiguities, nominally: a copy with the next branches redrawn at random and the parameters redrawn in the box |
//! | `route-branches-random-behaviour` | both ambiguities, robust to the routes only: the M = 2 route-branch copies of a copy whose parameters are redrawn in the box |
//! | `sound-interval-random-routes` | both ambiguities, robust to θ only: the sound interval scene of a copy with the next branches redrawn at random |
//! | `sound-interval-route-branches` | both ambiguities, robust to both: the sound interval scenes of the M = 2 route-branch copies, the planner robust over both |
//! | `interval-route-branches` | the same on the authors' observer (not an enclosure) |
//! | `route-branches-sampled-behaviour` | both ambiguities, robust to both by sampling: the M = 2 route-branch copies of each of the `samples` draws (2·`samples` models) |
//! | `sampled-behaviour` | M copies (the agent's `samples`, default 16), in each of which every linear vehicle's parameters are redrawn uniformly in the box: DROP robust over a finite sample of Θ, each sample predicted exactly (no bound for the θ between them) |
//!
//! The planner (OPD for one model, DROP for two) plays the root child with the largest robust
//! u-value, ties going to the first action in the environment's order. IRC runs the `irc`
//! crate's robust control (Algorithm 2) with the optimistic search on the interval roundabout
//! ([`RoundaboutSystem`](crate::RoundaboutSystem)): OPD over action sequences on the interval
//! states, robust over several of them (DROP's minimum over models) when the agent splits Θ. The agent's own
//! randomness (the nominal agents' redraws) comes from a ChaCha8 stream seeded with the
//! episode's seed mixed with a fixed salt, so an episode is a pure function of its seed. The
//! true scene is then stepped with the chosen action; the episode ends on a terminal state
//! (crash, or the end of the episode) or after `decisions` decisions.

use std::time::Instant;

use drop::{Budget, Model, PlanError, Planner, PlannerConfig, PlannerFor, TerminalLeaves};
use irc::{ActionSequence, IrcError, OptimisticSearch, SearchOutcome, robust_control};
use mdp::{MdpError, checked_step};
use traffic::{
    DT, FRAMES_PER_DECISION, IntervalRoundabout, IntervalScene, MetaAction, ParamBox,
    PredictionError, Profile, RefinedScene, Roundabout, RoundaboutConfig, Scene, SceneRng,
    TrafficError, simulate_decision,
};

use crate::RoundaboutSystem;

use crate::render::{Overlay, strip_svg};
use crate::{Episode, EpisodeOutcome, EpisodeRunner, ModelSet, splitmix64};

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
    /// Robust control (IRC) refused its configuration or the system.
    #[error("robust control: {0}")]
    Irc(#[from] IrcError),
    /// The decision count does not fit the simulator's counter.
    #[error("decisions = {0}: expected at most {max}", max = u32::MAX)]
    TooManyDecisions(usize),
}

/// Runs the Table 1 agents on the `traffic` roundabout.
#[derive(Clone, Copy, Debug, Default)]
pub struct RoundaboutRunner;

impl RoundaboutRunner {
    /// The environment of an episode: the paper's roundabout in `profile`, `decisions` long.
    ///
    /// # Errors
    /// [`AgentError::Traffic`] or [`AgentError::TooManyDecisions`].
    pub fn environment(profile: Profile, decisions: usize) -> Result<Roundabout, AgentError> {
        let mut config = RoundaboutConfig::paper(profile);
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

/// An IRC agent's machinery: on the interval states as given, or with refinement.
enum Irc {
    Plain(RoundaboutSystem, OptimisticSearch<IntervalScene, MetaAction>),
    Refined(Refiner),
}

/// Sound IRC with lazy per-vehicle refinement: its system, search and settings.
struct Refiner {
    system: RoundaboutSystem<RefinedScene>,
    search: OptimisticSearch<RefinedScene, MetaAction>,
    settings: crate::ParamRefine,
    /// The refined state of the last decision's final round.
    state: Option<RefinedScene>,
}

impl Refiner {
    /// Branch-and-bound on the robust value: search, and while the best plan's bound is lost to
    /// a possible crash that a refinement can address, refine there and search again. Every
    /// round's surrogate is a lower bound of its plan's robust return; the best is played
    /// (ties: the later, tighter round).
    fn decide(&mut self, base: IntervalScene) -> Result<Plan, AgentError> {
        let mut state = RefinedScene::new(base);
        let search = |state: &RefinedScene, search: &mut OptimisticSearch<_, _>| {
            irc_plan(robust_control(&self.system, std::slice::from_ref(state), search)?)
        };
        let mut last = search(&state, &mut self.search)?;
        let mut best = last.clone();
        let mut expansions = last.expansions;
        for _ in 0..self.settings.rounds {
            let culprits = self.system.roundabout().culprits(&state, &last.sequence);
            if culprits.is_empty() || state.refine(&culprits, self.settings.pieces)? == 0 {
                break;
            }
            last = search(&state, &mut self.search)?;
            expansions += last.expansions;
            if last.value >= best.value {
                best = last.clone();
            }
        }
        self.state = Some(state);
        best.expansions = expansions;
        Ok(best)
    }
}

/// The plan of an IRC search: its action sequence (never empty) and surrogate value.
fn irc_plan(found: SearchOutcome<ActionSequence<MetaAction>>) -> Result<Plan, AgentError> {
    let sequence = found.policy.actions().to_vec();
    let action = *sequence.first().ok_or(IrcError::NoActions)?;
    Ok(Plan { action, sequence, value: found.surrogate, expansions: found.evaluations })
}

/// What an agent decided at one decision.
#[derive(Clone, Debug, PartialEq)]
pub struct Plan {
    /// The action to play: the first of [`Plan::sequence`].
    pub action: MetaAction,
    /// The planner's best action sequence.
    pub sequence: Vec<MetaAction>,
    /// What the planner guarantees for it: the root's robust u-value (OPD, DROP), or IRC's
    /// surrogate value (the minimum over the interval states of the discounted reward lower
    /// bounds, a lower bound of the robust return when the predictor is sound).
    pub value: f64,
    /// The planner's node expansions.
    pub expansions: usize,
}

/// One agent's decision machinery for an episode: its planner(s), model-building generator and,
/// for IRC, the interval system and its search. Build it once per episode with
/// [`Agent::new`], then call [`Agent::decide`] at every decision.
pub struct Agent {
    models_kind: ModelSet,
    env: Roundabout,
    planner: PlannerFor<Roundabout>,
    /// IRC only: its interval system and search.
    irc: Option<Irc>,
    /// IRC: the partition of Θ planned over, if any.
    split: Option<crate::ParamSplit>,
    behaviour_box: ParamBox,
    rng: SceneRng,
    /// `sampled-behaviour`: the models drawn per decision.
    samples: usize,
    models: Vec<Scene>,
    /// IRC: the interval states of the last decision (one, or the parts of Θ).
    states: Vec<IntervalScene>,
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
        // `PlannerConfig::new` has the authors' terminal rule (`TerminalLeaves::Step`: a crashed
        // or timed-out copy is stepped again when expanded, as in rl-agents), so Table 1 runs
        // under the rule of the paper's code; IRC's search below takes the same configuration.
        let planner =
            Planner::new(PlannerConfig::new(ep.agent.gamma, Budget::Expansions(expansions)))?;
        let behaviour_box = ParamBox::nominal(ep.profile);
        // IRC plans on the interval system, with a search of its own state type.
        let mdp = match ep.agent.models {
            ModelSet::IntervalBehaviour | ModelSet::IntervalRouteBranches => {
                Some(IntervalRoundabout::authors(env.clone(), behaviour_box)?)
            }
            ModelSet::SoundIntervalBehaviour
            | ModelSet::SoundIntervalRandomRoutes
            | ModelSet::SoundIntervalRouteBranches => {
                Some(IntervalRoundabout::sound(env.clone(), behaviour_box)?)
            }
            ModelSet::True
            | ModelSet::RandomRoutes
            | ModelSet::RouteBranches
            | ModelSet::RandomBehaviour
            | ModelSet::RandomRoutesAndBehaviour
            | ModelSet::RouteBranchesRandomBehaviour
            | ModelSet::SampledBehaviour
            | ModelSet::RouteBranchesSampledBehaviour => None,
        };
        // The authors' interval planner steps a possibly crashed state again, as their
        // deterministic planner does (`TerminalLeaves::Step`, the planner's default); on the
        // sound predictor nothing is known after a possible crash, so the search counts 0
        // from there (`Absorb`): its tree values are then the surrogate itself.
        let search_config = match ep.agent.models {
            ModelSet::IntervalBehaviour | ModelSet::IntervalRouteBranches => *planner.config(),
            _ => planner.config().with_terminal_leaves(TerminalLeaves::Absorb),
        };
        let irc = match (mdp, ep.agent.refine) {
            (Some(mdp), Some(settings)) => Some(Irc::Refined(Refiner {
                system: RoundaboutSystem::new(mdp),
                search: OptimisticSearch::with_config(search_config)?,
                settings,
                state: None,
            })),
            (Some(mdp), None) => Some(Irc::Plain(
                RoundaboutSystem::new(mdp),
                OptimisticSearch::with_config(search_config)?,
            )),
            (None, _) => None,
        };
        Ok(Self {
            models_kind: ep.agent.models,
            env: env.clone(),
            planner,
            irc,
            split: ep.agent.split,
            behaviour_box,
            rng: SceneRng::seed_from_u64(splitmix64(ep.seed ^ AGENT_SALT)),
            samples: ep.agent.sample_count().unwrap_or(1),
            models: Vec::with_capacity(2),
            states: Vec::new(),
        })
    }

    /// Builds the model set from the true `scene` and plans: returns the planner's decision.
    /// [`Agent::models`] and [`Agent::interval_state`] then show what the planner was given.
    ///
    /// # Errors
    /// [`AgentError::Plan`], [`AgentError::Prediction`], [`AgentError::Irc`], or
    /// [`AgentError::Traffic`] for an invalid behaviour box.
    pub fn decide(&mut self, scene: &Scene) -> Result<Plan, AgentError> {
        self.models.clear();
        self.states.clear();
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
            ModelSet::RandomRoutesAndBehaviour => {
                let routes = scene.with_random_routes(&mut self.rng);
                self.models
                    .push(routes.with_resampled_behaviors(&mut self.rng, &self.behaviour_box)?);
            }
            ModelSet::RouteBranchesRandomBehaviour => {
                let drawn = scene.with_resampled_behaviors(&mut self.rng, &self.behaviour_box)?;
                self.models.extend([drawn.with_route_branch(0), drawn.with_route_branch(1)]);
            }
            ModelSet::SampledBehaviour => {
                for _ in 0..self.samples {
                    self.models
                        .push(scene.with_resampled_behaviors(&mut self.rng, &self.behaviour_box)?);
                }
            }
            ModelSet::RouteBranchesSampledBehaviour => {
                for _ in 0..self.samples {
                    let drawn =
                        scene.with_resampled_behaviors(&mut self.rng, &self.behaviour_box)?;
                    self.models.extend([drawn.with_route_branch(0), drawn.with_route_branch(1)]);
                }
            }
            // The interval agents' point scenes (below) are not models of a point planner.
            ModelSet::IntervalBehaviour
            | ModelSet::SoundIntervalBehaviour
            | ModelSet::SoundIntervalRandomRoutes
            | ModelSet::SoundIntervalRouteBranches
            | ModelSet::IntervalRouteBranches => {}
        }
        match self.irc.as_mut() {
            Some(Irc::Refined(refiner)) => {
                let base = refiner.system.roundabout().interval_state(scene)?;
                refiner.decide(base)
            }
            Some(Irc::Plain(system, search)) => {
                // The point scenes the interval states start from: the true one, a copy with
                // random routes, or the route-branch copies (robust over both).
                let copies: Vec<Scene>;
                let starts = match self.models_kind {
                    ModelSet::SoundIntervalRandomRoutes => {
                        copies = vec![scene.with_random_routes(&mut self.rng)];
                        &copies[..]
                    }
                    ModelSet::SoundIntervalRouteBranches | ModelSet::IntervalRouteBranches => {
                        copies = vec![scene.with_route_branch(0), scene.with_route_branch(1)];
                        &copies[..]
                    }
                    _ => std::slice::from_ref(scene),
                };
                for start in starts {
                    let state = system.roundabout().interval_state(start)?;
                    match self.split {
                        // Robust over the parts of Θ: each part's surrogate bounds the return
                        // of every θ in it from below, so their minimum bounds it for every θ.
                        Some(split) => {
                            self.states.extend(state.split_parameter(split.component, split.parts)?)
                        }
                        None => self.states.push(state),
                    }
                }
                irc_plan(robust_control(&*system, &self.states, search)?)
            }
            None => {
                let env = &self.env;
                let pairs: Vec<Model<'_, Roundabout>> =
                    self.models.iter().map(|s| Model::new(env, s)).collect();
                let d = self.planner.plan(&pairs)?;
                Ok(Plan {
                    action: d.action,
                    sequence: d.sequence,
                    value: d.u,
                    expansions: d.expansions,
                })
            }
        }
    }

    /// The point models of the last decision (empty for IRC).
    #[must_use]
    pub fn models(&self) -> &[Scene] {
        &self.models
    }

    /// The interval state of the last decision (IRC only; with a split of Θ, its first part;
    /// with refinement, the base scene of the refined state).
    #[must_use]
    pub fn interval_state(&self) -> Option<&IntervalScene> {
        self.states.first().or_else(|| self.refined_state().map(RefinedScene::base))
    }

    /// The interval states of the last decision: one, or every part of a split Θ (IRC only).
    #[must_use]
    pub fn interval_states(&self) -> &[IntervalScene] {
        &self.states
    }

    /// The refined state of the last decision (sound IRC with refinement only): the pieces the
    /// last round planned on.
    #[must_use]
    pub fn refined_state(&self) -> Option<&RefinedScene> {
        match &self.irc {
            Some(Irc::Refined(r)) => r.state.as_ref(),
            _ => None,
        }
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
    fn a_sampled_behaviour_agent_plans_over_its_draws_of_the_box() {
        let text = "[experiment]\nname = 's'\nepisodes = 1\nseed = 3\nprofile = 'v1.12'\n\
                    decisions = 11\n[[agent]]\nname = 'S'\nplanner = 'drop'\n\
                    models = 'sampled-behaviour'\nsamples = 5\nbudget = 75\ngamma = 0.9\n";
        let config = ExperimentConfig::from_toml_str(text, "sampled").expect("valid");
        let agent = &config.agents[0];
        let ep = Episode { agent, profile: Profile::V1_12, index: 0, seed: 11, decisions: 11 };
        let env = RoundaboutRunner::environment(ep.profile, ep.decisions).expect("environment");
        let scene = env.reset(ep.seed);
        let theta = ParamBox::nominal(ep.profile);
        let plan = |scene: &Scene| {
            let mut a = Agent::new(&ep, &env).expect("agent");
            let d = a.decide(scene).expect("plan");
            (d.action, d.value, a.models().to_vec())
        };
        let (action, value, models) = plan(&scene);
        assert_eq!(models.len(), 5);
        let linear = |m: &Scene| -> Vec<traffic::LinearParams> {
            m.vehicles()
                .iter()
                .filter_map(|v| match v.behavior {
                    traffic::Behavior::Linear(p) => Some(p),
                    _ => None,
                })
                .collect()
        };
        assert!(!linear(&scene).is_empty());
        for m in &models {
            assert!(linear(m).iter().all(|p| theta.contains(p)));
            assert_eq!(m.vehicles().len(), scene.vehicles().len());
        }
        // Five draws, not one copied five times.
        assert!(models.windows(2).all(|w| linear(&w[0]) != linear(&w[1])));
        // A pure function of the episode's seed.
        let again = plan(&scene);
        assert_eq!((again.0, again.1.to_bits()), (action, value.to_bits()));
        assert!(again.2.iter().zip(&models).all(|(a, b)| linear(a) == linear(b)));
        // Both ambiguities: each draw's two route branches, which share its θ.
        let both = ExperimentConfig::from_toml_str(
            &text.replace("'sampled-behaviour'", "'route-branches-sampled-behaviour'"),
            "sampled",
        )
        .expect("valid");
        let ep = Episode { agent: &both.agents[0], ..ep };
        let mut a = Agent::new(&ep, &env).expect("agent");
        a.decide(&scene).expect("plan");
        let pairs = a.models();
        assert_eq!(pairs.len(), 10);
        for pair in pairs.chunks(2) {
            assert_eq!(linear(&pair[0]), linear(&pair[1]));
            assert!(linear(&pair[0]).iter().all(|p| theta.contains(p)));
        }
        assert!(
            pairs
                .chunks(2)
                .zip(pairs.chunks(2).skip(1))
                .all(|(x, y)| linear(&x[0]) != linear(&y[0]))
        );
    }

    #[test]
    fn every_table1_agent_runs_an_episode_deterministically() {
        for name in ["table1", "table1-combined"] {
            every_agent_runs_an_episode_deterministically(name);
        }
    }

    /// The position of the config's sound IRC agent.
    fn sound_irc_agent(config: &ExperimentConfig) -> usize {
        config
            .agents
            .iter()
            .position(|a| a.models == ModelSet::SoundIntervalBehaviour)
            .expect("a sound IRC agent")
    }

    fn every_agent_runs_an_episode_deterministically(name: &str) {
        let config = ExperimentConfig::builtin(name).expect("built-in config");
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
        let i = sound_irc_agent(&config);
        let split = crate::ParamSplit { component: 4, parts: 2 };
        config.agents[i].split = Some(split);
        config.agents[i].budget =
            crate::AgentBudget { value: 3, unit: crate::BudgetUnit::Expansions };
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
        assert_eq!(split_agent.interval_states().len(), models);
        assert!(models > 1 && decision.expansions >= 1, "{models} {}", decision.expansions);
        assert_eq!(decision, split_agent.decide(&scene).expect("plans again"));
        let outcome = RoundaboutRunner.run(&ep).expect("runs");
        assert!(!outcome.rewards.is_empty());
    }

    #[test]
    fn a_refining_irc_agent_never_bounds_worse_than_without() {
        let mut config = ExperimentConfig::builtin("table1").expect("built-in config");
        let i = sound_irc_agent(&config);
        let plain = config.agents[i].clone();
        config.agents[i].refine = Some(crate::ParamRefine { rounds: 2, pieces: 8 });
        let refining = &config.agents[i];
        let (mut refined, mut better) = (0, 0);
        for profile in [Profile::V2018, Profile::V1_12] {
            for index in 0..4 {
                let seed = crate::episode_seed(config.experiment.seed, index);
                let ep = |agent| Episode { agent, profile, index, seed, decisions: 3 };
                let env = RoundaboutRunner::environment(profile, 3).expect("env");
                let mut scene = env.reset(seed);
                let mut a = Agent::new(&ep(refining), &env).expect("agent");
                let mut b = Agent::new(&ep(&plain), &env).expect("agent");
                for _ in 0..3 {
                    let with = a.decide(&scene).expect("plans");
                    let without = b.decide(&scene).expect("plans");
                    // Round 0 is the plain search, and the best round is played.
                    assert!(with.value >= without.value, "{} < {}", with.value, without.value);
                    assert!(with.expansions >= without.expansions);
                    assert_eq!(with, a.decide(&scene).expect("again"), "deterministic");
                    let pieces = a.refined_state().expect("refined state").len();
                    refined += usize::from(pieces > 1);
                    better += usize::from(with.value > without.value);
                    if checked_step(&env, &mut scene, with.action).expect("steps").terminal {
                        break;
                    }
                }
            }
        }
        assert!(refined > 0, "some decision refined");
        eprintln!("refined at {refined} decisions, a better bound at {better}");
    }
}
