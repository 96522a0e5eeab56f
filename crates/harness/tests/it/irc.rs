//! Table 1's IRC rows run the `irc` crate's robust control on the interval roundabout: the
//! decisions are those of the optimistic planner run directly on the interval states (the path
//! the harness took before it went through `irc`), for both predictors and both profiles.

use drop::{Budget, Model, Planner, PlannerConfig, TerminalLeaves};
use harness::{Agent, Episode, ExperimentConfig, ModelSet, RoundaboutRunner, episode_seed};
use mdp::{DeterministicMdp, Outcome, checked_step};
use traffic::{IntervalRoundabout, IntervalScene, MetaAction, ParamBox, Profile};

/// The interval roundabout as a deterministic MDP, planned on by `drop` directly.
struct Direct<'a>(&'a IntervalRoundabout);

impl DeterministicMdp for Direct<'_> {
    type State = IntervalScene;
    type Action = MetaAction;

    fn actions(&self, state: &IntervalScene, out: &mut Vec<MetaAction>) {
        self.0.actions(state, out);
    }

    fn step(&self, state: &mut IntervalScene, action: MetaAction) -> Outcome {
        let step = self.0.predict(state, action);
        Outcome { reward: step.reward_lower, terminal: step.maybe_terminal }
    }
}

#[test]
fn irc_through_robust_control_decides_as_the_planner_on_the_interval_states() {
    let config = ExperimentConfig::builtin("table1").expect("built-in config");
    let (mut compared, mut tight) = (0, 0);
    for models in [ModelSet::IntervalBehaviour, ModelSet::SoundIntervalBehaviour] {
        let agent = config.agents.iter().find(|a| a.models == models).expect("an IRC agent");
        for profile in [Profile::V2018, Profile::V1_12] {
            for index in 0..3 {
                let ep = Episode {
                    agent,
                    profile,
                    index,
                    seed: episode_seed(config.experiment.seed, index),
                    decisions: 4,
                };
                let env = RoundaboutRunner::environment(profile, ep.decisions).expect("env");
                let theta = ParamBox::nominal(env.config().profile);
                let mdp = match models {
                    ModelSet::IntervalBehaviour => IntervalRoundabout::authors(env.clone(), theta),
                    _ => IntervalRoundabout::sound(env.clone(), theta),
                }
                .expect("valid box");
                let expansions = usize::try_from(agent.budget.expansions()).expect("small");
                // The authors' rule for the authors' observer, the absorbing one on the sound
                // predictor (as the agents plan).
                let rule = match models {
                    ModelSet::IntervalBehaviour => TerminalLeaves::Step,
                    _ => TerminalLeaves::Absorb,
                };
                let mut planner = Planner::new(
                    PlannerConfig::new(agent.gamma, Budget::Expansions(expansions))
                        .with_terminal_leaves(rule),
                )
                .expect("valid planner");
                let mut irc_agent = Agent::new(&ep, &env).expect("agent");
                let mut scene = env.reset(ep.seed);
                for _ in 0..ep.decisions {
                    let plan = irc_agent.decide(&scene).expect("plans");
                    let state = mdp.interval_state(&scene).expect("state");
                    let direct = planner.plan(&[Model::new(&Direct(&mdp), &state)]).expect("plans");
                    assert_eq!(plan.action, direct.action, "{} {profile:?} {index}", agent.name);
                    assert_eq!(plan.sequence, direct.sequence);
                    assert_eq!(plan.expansions, direct.expansions);
                    // The surrogate, re-evaluated with downward rounding, is at most the
                    // planner's u-value. With the authors' terminal rule the planner still counts
                    // the rewards after a possibly terminal step, which the surrogate counts as
                    // 0; on a sequence without one they are the same sum, within 1e-12.
                    assert!(plan.value <= direct.u, "{} > {}", plan.value, direct.u);
                    if !crosses_a_terminal_node(&planner, &direct.sequence) {
                        assert!(direct.u - plan.value < 1e-12, "{} vs {}", plan.value, direct.u);
                        tight += 1;
                    }
                    compared += 1;
                    if checked_step(&env, &mut scene, plan.action).expect("steps").terminal {
                        break;
                    }
                }
            }
        }
    }
    assert!(compared >= 24, "{compared} decisions compared");
    assert!(tight >= compared / 2, "{tight} of {compared} decisions without a terminal step");
}

/// Whether the path of `sequence` in the planner's tree has a terminal node before its end.
fn crosses_a_terminal_node(
    planner: &drop::PlannerFor<Direct<'_>>,
    sequence: &[MetaAction],
) -> bool {
    let tree = planner.tree();
    let mut node = tree.root().expect("root");
    let mut crossed = false;
    for (k, &action) in sequence.iter().enumerate() {
        node = node.children().find(|c| c.action() == Some(action)).expect("on the tree");
        crossed |= k + 1 < sequence.len() && node.is_terminal();
    }
    crossed
}
