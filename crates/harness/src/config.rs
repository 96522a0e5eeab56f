//! Experiment configs: the TOML schema, its validation into typed values, the built-in configs,
//! command-line overrides and the run fingerprint.
//!
//! A config has one `[experiment]` table and one `[[agent]]` row per agent:
//!
//! ```toml
//! [experiment]
//! name = "table1"
//! episodes = 100        # per agent
//! seed = 2018           # master seed: episode i gets episode_seed(seed, i)
//! profile = "v2018"     # "v2018" | "v1.12"
//! decisions = 11        # decisions per episode (an episode ends earlier on a crash)
//!
//! [[agent]]
//! name = "Oracle"
//! planner = "opd"       # "opd" | "drop" | "irc"
//! models = "true"       # "true" | "random-routes" | "route-branches" | "random-behaviour"
//!                       # | "interval-behaviour" | "sound-interval-behaviour"
//!                       # | both ambiguities: "random-routes-and-behaviour" (opd)
//!                       # | "route-branches-random-behaviour" | "sampled-behaviour"
//!                       # | "route-branches-sampled-behaviour" (drop)
//!                       # | "sound-interval-random-routes" | "sound-interval-route-branches"
//!                       # | "interval-route-branches" (irc)
//! budget = 75
//! budget_unit = "authors" # optional: "authors" (default, expansions = budget / 5) | "expansions"
//! gamma = 0.9
//! profile = "v1.12"     # optional: overrides experiment.profile for this agent
//! paper = { worst = 9.83, mean = 10.84, std = 0.16 } # optional reference numbers
//! split = { parameter = "theta_b[1]", parts = 3 }       # optional, irc only: plan robustly
//!                       # over the parts^4 pieces of Θ ("theta_a[0..2]" | "theta_b[0..1]", 1-8)
//! samples = 16          # optional, sampled-behaviour sets only: θ draws per decision
//!                       # (1 to MAX_SAMPLES, default DEFAULT_SAMPLES)
//! refine = { rounds = 4, pieces = 16 } # optional, sound irc only: refine per vehicle where a
//!                       # possible crash decides the plan's bound, up to `rounds` times
//! ```
//!
//! Parsing is in two steps. serde (with `deny_unknown_fields` on every table) reads the text into
//! raw structs whose enum-like fields are strings, so that toml reports unknown keys, missing
//! fields and wrong types with its own message naming the key and line. The raw values are then
//! converted into typed enums and checked ([`ExperimentConfig::validate`]); each failure is a
//! [`ConfigError`] variant naming the key and the value.

use std::fmt;
use std::path::Path;
use std::str::FromStr;

use serde::{Deserialize, Serialize};
use traffic::{PARAMETER_NAMES, Profile};

use crate::error::{ConfigError, HarnessError};

/// Actions per expansion in the authors' budget convention: rl-agents' OPD turns a budget into
/// `budget // n_actions` expansions, and the roundabout has 5 actions.
pub const AUTHORS_ACTIONS: u64 = 5;

/// The most episodes per agent a config may ask for.
pub const MAX_EPISODES: u64 = 1_000_000;

/// The most decisions per episode a config may ask for.
pub const MAX_DECISIONS: u64 = 100_000;

/// The most tree expansions per decision a config may ask for (the paper's budgets are 10 to
/// 20; at this cap a tree of roundabout states holds about a gigabyte).
pub const MAX_EXPANSIONS: u64 = 100_000;

/// The config the paper's Table 1 was run with (budgets and discounts as the authors set them).
pub const TABLE1_TOML: &str = include_str!("../experiments/table1.toml");

/// The same five agents with equal budgets (75, authors' units) and γ = 0.9 for all: the fair
/// comparison the paper did not make.
pub const TABLE1_FAIR_TOML: &str = include_str!("../experiments/table1-fair.toml");

/// IRC on the sound predictor over finer partitions of Θ (1.12.1), beside the authors' observer.
pub const IRC_SPLIT_TOML: &str = include_str!("../experiments/irc-split.toml");
/// IRC on the sound predictor with lazy per-vehicle refinement (1.12.1), beside the Oracle.
pub const IRC_REFINE_TOML: &str = include_str!("../experiments/irc-refine.toml");
/// The built-in `table1-combined` config: routes and θ both unknown to every agent but the
/// Oracle; robust to the routes only, to θ only, and to both.
pub const TABLE1_COMBINED_TOML: &str = include_str!("../experiments/table1-combined.toml");

/// DROP over a finite sample of Θ (1.12.1), beside the Oracle and sound IRC.
pub const SAMPLED_BEHAVIOUR_TOML: &str = include_str!("../experiments/sampled-behaviour.toml");

/// The built-in configs, by name.
pub const BUILTIN_CONFIGS: [(&str, &str); 6] = [
    ("table1", TABLE1_TOML),
    ("table1-fair", TABLE1_FAIR_TOML),
    ("irc-split", IRC_SPLIT_TOML),
    ("irc-refine", IRC_REFINE_TOML),
    ("table1-combined", TABLE1_COMBINED_TOML),
    ("sampled-behaviour", SAMPLED_BEHAVIOUR_TOML),
];

/// Which planner an agent runs, by its config name (`opd`, `drop`, `irc`); the planners
/// themselves are `drop::Planner` and the `irc` crate's searches.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum PlannerKind {
    /// Optimistic planning for deterministic systems on one model.
    Opd,
    /// DROP (Algorithm 1): optimistic planning on the worst of M models.
    Drop,
    /// IRC (Algorithm 2): optimistic planning on an interval prediction.
    Irc,
}

/// What the agent's planner is told about the other vehicles.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum ModelSet {
    /// The true scene (routes and behaviour parameters): the oracle.
    True,
    /// One model with every other vehicle's next branch redrawn at random.
    RandomRoutes,
    /// M models, model m sending every vehicle to branch m (DROP's finite set).
    RouteBranches,
    /// One model with every vehicle's behaviour parameters redrawn from their box.
    RandomBehaviour,
    /// The interval scene: nominal parameters plus their box (IRC), predicted as the authors
    /// did: highway-env's corner-propagating observer and its worst-case collision test (not a
    /// guaranteed enclosure).
    IntervalBehaviour,
    /// The interval scene predicted by the sound predictor, with the sound collision test (a
    /// guaranteed lower bound of the reward, Property 1).
    SoundIntervalBehaviour,
    /// Both ambiguities, nominally: one model with every other vehicle's next branch redrawn
    /// at random and its behaviour parameters redrawn from their box.
    RandomRoutesAndBehaviour,
    /// Both ambiguities, robust to the routes only: the M = 2 route-branch models of one
    /// copy whose behaviour parameters are redrawn from their box.
    RouteBranchesRandomBehaviour,
    /// Both ambiguities, robust to θ only: the sound interval scene of a copy whose next
    /// branches are redrawn at random.
    SoundIntervalRandomRoutes,
    /// Both ambiguities, robust to both (the paper's conclusion: the two "can be combined"):
    /// the sound interval scenes of the M = 2 route-branch models, the planner robust over
    /// both (DROP's minimum over models, each evaluated on the sound predictor).
    SoundIntervalRouteBranches,
    /// The same on the authors' observer (tighter, not an enclosure): the interval scenes of
    /// the route-branch models, predicted as the authors did.
    IntervalRouteBranches,
    /// M models, each a copy in which every linear vehicle's behaviour parameters are redrawn
    /// from their box (DROP robust over a finite sample of Θ: each sampled model is predicted
    /// exactly, but the θ between the samples are not covered, so no bound holds for them).
    SampledBehaviour,
    /// Both ambiguities, robust to both by sampling: the M = 2 route-branch models of each of
    /// `samples` copies whose behaviour parameters are drawn from their box (2·`samples`
    /// models; robust to the draws, not guaranteed over Θ).
    RouteBranchesSampledBehaviour,
}

/// The unit of an agent's budget.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum BudgetUnit {
    /// rl-agents' convention: expansions = budget / [`AUTHORS_ACTIONS`] (integer division).
    Authors,
    /// Tree expansions, directly.
    Expansions,
}

// One table per enum, each variant written once beside its config name, gives `ALL`, `name`,
// `Display` and `FromStr`. Why not serde-derived enums (`#[serde(rename_all = "kebab-case")]`),
// evaluated for issue 15 item 13: it would be longer, not shorter.
// - The raw structs must keep these fields as strings anyway: serde's unknown-variant error is a
//   toml message ("unknown variant `mcts`, expected one of `opd`, `drop`, `irc`" at a line and
//   column) that cannot name the agent (a sibling field) and is no `ConfigError::UnknownPlanner`
//   / `UnknownModelSet` / `UnknownBudgetUnit` / `UnknownProfile { key }`, which the config tests
//   and callers match on. So the derive would only stand in for `from_name` (through
//   `IntoDeserializer`).
// - serde gives no way to list a derived enum's variants or to read one variant's name as a
//   `&'static str` (for `ALL`, `name`, `Display` and the `&'static str` fields of `ConfigError`)
//   short of a hand-written `Serializer`/`Deserializer` shim that captures the names serde_derive
//   passes internally (an undocumented detail); otherwise every name is written twice.
// - `traffic::Profile` is a foreign type: deriving for it needs a `#[serde(remote)]` mirror,
//   while `profile_name` is one `match`.
macro_rules! named_enum {
    ($ty:ident, $err:expr, { $($variant:ident => $name:literal),+ $(,)? }) => {
        impl $ty {
            /// Every value, in declaration order.
            pub const ALL: &'static [Self] = &[$(Self::$variant),+];

            /// The name used in configs.
            #[must_use]
            pub fn name(self) -> &'static str {
                match self { $(Self::$variant => $name),+ }
            }

            fn from_name(s: &str) -> Option<Self> {
                match s { $($name => Some(Self::$variant),)+ _ => None }
            }
        }

        impl fmt::Display for $ty {
            fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str(self.name())
            }
        }

        impl FromStr for $ty {
            type Err = ConfigError;

            /// Parses the config name (for command-line flags: a profile's error names `--profile`).
            fn from_str(s: &str) -> Result<Self, ConfigError> {
                Self::from_name(s).ok_or_else(|| ($err)(s))
            }
        }
    };
}

named_enum!(PlannerKind, |s: &str| ConfigError::UnknownPlanner { agent: String::new(), value: s.into() }, {
    Opd => "opd",
    Drop => "drop",
    Irc => "irc",
});
named_enum!(ModelSet, |s: &str| ConfigError::UnknownModelSet { agent: String::new(), value: s.into() }, {
    True => "true",
    RandomRoutes => "random-routes",
    RouteBranches => "route-branches",
    RandomBehaviour => "random-behaviour",
    IntervalBehaviour => "interval-behaviour",
    SoundIntervalBehaviour => "sound-interval-behaviour",
    RandomRoutesAndBehaviour => "random-routes-and-behaviour",
    RouteBranchesRandomBehaviour => "route-branches-random-behaviour",
    SoundIntervalRandomRoutes => "sound-interval-random-routes",
    SoundIntervalRouteBranches => "sound-interval-route-branches",
    IntervalRouteBranches => "interval-route-branches",
    SampledBehaviour => "sampled-behaviour",
    RouteBranchesSampledBehaviour => "route-branches-sampled-behaviour",
});
named_enum!(BudgetUnit, |s: &str| ConfigError::UnknownBudgetUnit { agent: String::new(), value: s.into() }, {
    Authors => "authors",
    Expansions => "expansions",
});

/// The config name of `profile`: `v2018` or `v1.12` (configs, `--profile`, summaries and the
/// fingerprint).
#[must_use]
pub fn profile_name(profile: Profile) -> &'static str {
    match profile {
        Profile::V2018 => "v2018",
        Profile::V1_12 => "v1.12",
    }
}

fn profile_from_name(name: &str) -> Option<Profile> {
    Profile::ALL.into_iter().find(|&p| profile_name(p) == name)
}

/// The profile whose config name ([`profile_name`]) is `name`.
///
/// # Errors
///
/// [`ConfigError::UnknownProfile`] naming `--profile` (for command-line flags) otherwise.
pub fn parse_profile(name: &str) -> Result<Profile, ConfigError> {
    profile_from_name(name)
        .ok_or_else(|| ConfigError::UnknownProfile { key: "--profile".into(), value: name.into() })
}

impl BudgetUnit {
    /// The largest budget in this unit that converts to at most [`MAX_EXPANSIONS`] expansions.
    #[must_use]
    pub fn max_budget(self) -> u64 {
        match self {
            Self::Authors => MAX_EXPANSIONS * AUTHORS_ACTIONS + (AUTHORS_ACTIONS - 1),
            Self::Expansions => MAX_EXPANSIONS,
        }
    }
}

impl PlannerKind {
    /// The model sets this planner can use.
    #[must_use]
    pub fn accepts(self, models: ModelSet) -> bool {
        match self {
            Self::Opd => {
                matches!(
                    models,
                    ModelSet::True
                        | ModelSet::RandomRoutes
                        | ModelSet::RandomBehaviour
                        | ModelSet::RandomRoutesAndBehaviour
                )
            }
            Self::Drop => {
                matches!(
                    models,
                    ModelSet::RouteBranches
                        | ModelSet::RouteBranchesRandomBehaviour
                        | ModelSet::SampledBehaviour
                        | ModelSet::RouteBranchesSampledBehaviour
                )
            }
            Self::Irc => matches!(
                models,
                ModelSet::IntervalBehaviour
                    | ModelSet::SoundIntervalBehaviour
                    | ModelSet::SoundIntervalRandomRoutes
                    | ModelSet::SoundIntervalRouteBranches
                    | ModelSet::IntervalRouteBranches
            ),
        }
    }

    fn expected_models(self) -> &'static str {
        match self {
            Self::Opd => {
                "\"true\", \"random-routes\", \"random-behaviour\" or \"random-routes-and-behaviour\""
            }
            Self::Drop => {
                "\"route-branches\", \"route-branches-random-behaviour\", \"sampled-behaviour\" or \"route-branches-sampled-behaviour\""
            }
            Self::Irc => {
                "\"interval-behaviour\", \"sound-interval-behaviour\", \"sound-interval-random-routes\", \"sound-interval-route-branches\" or \"interval-route-branches\""
            }
        }
    }
}

/// An agent's planning budget as its config gives it, with its unit;
/// [`AgentBudget::expansions`] converts it to the tree expansions of a `drop::Budget`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct AgentBudget {
    /// The number given in the config.
    pub value: u64,
    /// Its unit.
    pub unit: BudgetUnit,
}

impl AgentBudget {
    /// Tree expansions per decision: `value / 5` in the authors' units, `value` otherwise.
    #[must_use]
    pub fn expansions(self) -> u64 {
        match self.unit {
            BudgetUnit::Authors => self.value / AUTHORS_ACTIONS,
            BudgetUnit::Expansions => self.value,
        }
    }
}

/// The paper's numbers for an agent (Table 1).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PaperReference {
    /// Worst-case return over the paper's 100 episodes.
    pub worst: f64,
    /// Mean return.
    pub mean: f64,
    /// Standard deviation of the return.
    pub std: f64,
}

/// The most parts a `split` may ask for (the roundabout's 4 interval vehicles then make
/// 8⁴ = 4096 interval models, `traffic::MAX_SPLIT_SCENES`).
pub const MAX_SPLIT_PARTS: usize = 8;

/// An IRC agent's partition of Θ: every interval vehicle's `parameter` cut into `parts` equal
/// pieces, and the planner robust over all `parts^n` interval models (DROP's minimum over
/// models, see `traffic::IntervalScene::split_parameter`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ParamSplit {
    /// Index into [`traffic::PARAMETER_NAMES`].
    pub component: usize,
    /// Pieces per vehicle, in `1..=MAX_SPLIT_PARTS`.
    pub parts: usize,
}

/// The most θ draws a sampled-behaviour agent may make per decision.
pub const MAX_SAMPLES: usize = 256;
/// The θ draws a sampled-behaviour agent (`"sampled-behaviour"`,
/// `"route-branches-sampled-behaviour"`) makes per decision when its config gives no
/// `samples`.
pub const DEFAULT_SAMPLES: usize = 16;

/// The most refinement rounds an IRC agent's `refine` may ask for.
pub const MAX_REFINE_ROUNDS: usize = 16;
/// The most pieces an IRC agent's `refine` may ask for.
pub const MAX_REFINE_PIECES: usize = 256;

/// An IRC agent's lazy, per-vehicle refinement of Θ (a branch-and-bound on the robust value,
/// see `traffic::RefinedScene`): after each search, if the plan's bound is lost to a possible
/// crash, the pieces that report it are refined (the vehicle's box split out of the base
/// scene, or its part bisected) and the search runs again; the best bound found is played.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ParamRefine {
    /// Searches after the first, at most, in `1..=MAX_REFINE_ROUNDS`.
    pub rounds: usize,
    /// Interval scenes in the refined state, at most, in `2..=MAX_REFINE_PIECES`.
    pub pieces: usize,
}

/// `refine = { rounds = 4, pieces = 16 }` as written.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawRefine {
    rounds: u64,
    pieces: u64,
}

/// `split = { parameter = "theta_b[1]", parts = 3 }` as written.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSplit {
    parameter: String,
    parts: u64,
}

/// One agent of an experiment (a Table 1 row).
#[derive(Clone, Debug, PartialEq)]
pub struct AgentSpec {
    /// Unique name; records are keyed by it.
    pub name: String,
    /// The planner.
    pub planner: PlannerKind,
    /// What the planner is told about the other vehicles.
    pub models: ModelSet,
    /// Planning budget per decision.
    pub budget: AgentBudget,
    /// Discount factor, in (0, 1).
    pub gamma: f64,
    /// Profile override (else the experiment's).
    pub profile: Option<Profile>,
    /// The paper's reference numbers, if any.
    pub paper: Option<PaperReference>,
    /// IRC only: a partition of Θ to plan robustly over (none: the whole box).
    pub split: Option<ParamSplit>,
    /// Sound IRC only: lazy per-vehicle refinement of Θ (none: plan on the state as given).
    pub refine: Option<ParamRefine>,
    /// Sampled-behaviour model sets only: the θ draws per decision, in `1..=MAX_SAMPLES`
    /// (none: [`DEFAULT_SAMPLES`]).
    pub samples: Option<usize>,
}

impl AgentSpec {
    /// The profile this agent runs in: its override, else `default`.
    #[must_use]
    pub fn profile_or(&self, default: Profile) -> Profile {
        self.profile.unwrap_or(default)
    }

    /// The θ draws a sampled-behaviour agent makes per decision: its `samples`, else
    /// [`DEFAULT_SAMPLES`] (`None` for the other model sets).
    #[must_use]
    pub fn sample_count(&self) -> Option<usize> {
        self.models.is_sampled().then(|| self.samples.unwrap_or(DEFAULT_SAMPLES))
    }
}

impl ModelSet {
    /// Whether the agent draws `samples` copies of θ per decision (`"sampled-behaviour"`,
    /// `"route-branches-sampled-behaviour"`).
    #[must_use]
    pub fn is_sampled(self) -> bool {
        matches!(self, Self::SampledBehaviour | Self::RouteBranchesSampledBehaviour)
    }
}

/// The `[experiment]` table.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ExperimentSettings {
    /// The experiment's name (shown in summaries).
    pub name: String,
    /// Episodes per agent.
    pub episodes: u64,
    /// Master seed; episode `i` is seeded with [`crate::episode_seed`]`(seed, i)`.
    pub seed: u64,
    /// Default profile of every agent.
    pub profile: Profile,
    /// Decisions per episode (fewer on a crash).
    pub decisions: usize,
}

/// A validated experiment config.
///
/// Fields are public so that code can build or adjust a config; [`crate::run_experiment`]
/// validates it again before running.
#[derive(Clone, Debug, PartialEq)]
pub struct ExperimentConfig {
    /// The `[experiment]` table.
    pub experiment: ExperimentSettings,
    /// The `[[agent]]` rows, in order.
    pub agents: Vec<AgentSpec>,
}

/// Command-line overrides of a config's `[experiment]` table.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Overrides {
    /// Replaces `experiment.episodes`.
    pub episodes: Option<u64>,
    /// Replaces `experiment.seed` (at most `i64::MAX`, as in a TOML file).
    pub seed: Option<u64>,
    /// Replaces `experiment.profile` (agents with their own `profile` keep it).
    pub profile: Option<Profile>,
}

#[derive(Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawConfig {
    experiment: RawExperiment,
    #[serde(default)]
    agent: Vec<RawAgent>,
}

#[derive(Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawExperiment {
    name: String,
    episodes: u64,
    seed: u64,
    profile: String,
    decisions: usize,
}

#[derive(Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawAgent {
    name: String,
    planner: String,
    models: String,
    budget: u64,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    budget_unit: Option<String>,
    gamma: f64,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    profile: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    paper: Option<PaperReference>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    split: Option<RawSplit>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    refine: Option<RawRefine>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    samples: Option<u64>,
}

/// A name must be non-empty, free of control characters, and without leading or trailing
/// whitespace (so that `"Oracle"` and `"Oracle "` cannot name two agents).
fn check_name(key: &str, value: &str) -> Result<(), ConfigError> {
    if value.trim().is_empty() || value.trim() != value || value.chars().any(char::is_control) {
        return Err(ConfigError::InvalidName { key: key.into(), value: value.into() });
    }
    Ok(())
}

impl RawConfig {
    fn into_typed(self) -> Result<ExperimentConfig, ConfigError> {
        let e = self.experiment;
        let profile = profile_from_name(&e.profile).ok_or_else(|| ConfigError::UnknownProfile {
            key: "experiment.profile".into(),
            value: e.profile.clone(),
        })?;
        let experiment = ExperimentSettings {
            name: e.name,
            episodes: e.episodes,
            seed: e.seed,
            profile,
            decisions: e.decisions,
        };
        let agents = self.agent.into_iter().map(RawAgent::into_typed).collect::<Result<_, _>>()?;
        let config = ExperimentConfig { experiment, agents };
        config.validate_content()?;
        Ok(config)
    }

    fn from_typed(config: &ExperimentConfig) -> Self {
        let e = &config.experiment;
        Self {
            experiment: RawExperiment {
                name: e.name.clone(),
                episodes: e.episodes,
                seed: e.seed,
                profile: profile_name(e.profile).into(),
                decisions: e.decisions,
            },
            agent: config
                .agents
                .iter()
                .map(|a| RawAgent {
                    name: a.name.clone(),
                    planner: a.planner.name().into(),
                    models: a.models.name().into(),
                    budget: a.budget.value,
                    budget_unit: Some(a.budget.unit.name().into()),
                    gamma: a.gamma,
                    profile: a.profile.map(|p| profile_name(p).into()),
                    paper: a.paper,
                    split: a.split.map(|sp| RawSplit {
                        parameter: PARAMETER_NAMES[sp.component].into(),
                        parts: sp.parts as u64,
                    }),
                    refine: a
                        .refine
                        .map(|r| RawRefine { rounds: r.rounds as u64, pieces: r.pieces as u64 }),
                    samples: a.sample_count().map(|m| m as u64),
                })
                .collect(),
        }
    }
}

impl RawAgent {
    fn into_typed(self) -> Result<AgentSpec, ConfigError> {
        let agent = self.name;
        let planner = PlannerKind::from_name(&self.planner).ok_or_else(|| {
            ConfigError::UnknownPlanner { agent: agent.clone(), value: self.planner.clone() }
        })?;
        let models = ModelSet::from_name(&self.models).ok_or_else(|| {
            ConfigError::UnknownModelSet { agent: agent.clone(), value: self.models.clone() }
        })?;
        let unit = match self.budget_unit {
            None => BudgetUnit::Authors,
            Some(u) => BudgetUnit::from_name(&u)
                .ok_or_else(|| ConfigError::UnknownBudgetUnit { agent: agent.clone(), value: u })?,
        };
        let profile = match self.profile {
            None => None,
            Some(p) => Some(profile_from_name(&p).ok_or_else(|| ConfigError::UnknownProfile {
                key: format!("agent {agent:?}.profile"),
                value: p,
            })?),
        };
        let split = match self.split {
            None => None,
            Some(RawSplit { parameter, parts }) => {
                let component =
                    PARAMETER_NAMES.iter().position(|&p| p == parameter).ok_or_else(|| {
                        ConfigError::UnknownSplitParameter {
                            agent: agent.clone(),
                            value: parameter.clone(),
                        }
                    })?;
                let parts = usize::try_from(parts)
                    .ok()
                    .filter(|p| (1..=MAX_SPLIT_PARTS).contains(p))
                    .ok_or_else(|| ConfigError::SplitPartsOutOfRange {
                        agent: agent.clone(),
                        parts,
                    })?;
                Some(ParamSplit { component, parts })
            }
        };
        let refine = match self.refine {
            None => None,
            Some(RawRefine { rounds, pieces }) => {
                let in_range = |key: &'static str, value: u64, lo: usize, hi: usize| {
                    usize::try_from(value).ok().filter(|v| (lo..=hi).contains(v)).ok_or_else(|| {
                        ConfigError::RefineOutOfRange { agent: agent.clone(), key, value, lo, hi }
                    })
                };
                Some(ParamRefine {
                    rounds: in_range("rounds", rounds, 1, MAX_REFINE_ROUNDS)?,
                    pieces: in_range("pieces", pieces, 2, MAX_REFINE_PIECES)?,
                })
            }
        };
        let samples = match self.samples {
            None => None,
            Some(value) => Some(
                usize::try_from(value).ok().filter(|m| (1..=MAX_SAMPLES).contains(m)).ok_or_else(
                    || ConfigError::SamplesOutOfRange {
                        agent: agent.clone(),
                        value,
                        max: MAX_SAMPLES,
                    },
                )?,
            ),
        };
        Ok(AgentSpec {
            name: agent,
            planner,
            models,
            budget: AgentBudget { value: self.budget, unit },
            gamma: self.gamma,
            profile,
            paper: self.paper,
            split,
            refine,
            samples,
        })
    }
}

impl ExperimentConfig {
    /// Parses and validates a config. `origin` (a file name or built-in name) prefixes every error.
    ///
    /// # Errors
    /// [`HarnessError::Config`] with the [`ConfigError`] that describes the problem.
    pub fn from_toml_str(text: &str, origin: &str) -> Result<Self, HarnessError> {
        let wrap = |source| HarnessError::Config { origin: origin.into(), source };
        let raw: RawConfig = toml::from_str(text)
            .map_err(|e| wrap(ConfigError::Toml { message: e.to_string().trim_end().into() }))?;
        raw.into_typed().map_err(wrap)
    }

    /// Reads, parses and validates a config file.
    ///
    /// # Errors
    /// [`HarnessError::Io`] if the file cannot be read, else as [`Self::from_toml_str`].
    pub fn load(path: &Path) -> Result<Self, HarnessError> {
        let text = std::fs::read_to_string(path).map_err(|e| HarnessError::io(path, e))?;
        Self::from_toml_str(&text, &path.display().to_string())
    }

    /// A built-in config by name (`table1`, `table1-fair`, `irc-split`, `irc-refine`,
    /// `table1-combined` or `sampled-behaviour`, see
    /// [`BUILTIN_CONFIGS`]).
    ///
    /// # Errors
    /// [`ConfigError::UnknownBuiltin`] for another name.
    pub fn builtin(name: &str) -> Result<Self, HarnessError> {
        match BUILTIN_CONFIGS.iter().find(|(n, _)| *n == name) {
            Some((n, text)) => Self::from_toml_str(text, &format!("built-in config {n}")),
            None => Err(HarnessError::Config {
                origin: "--config".into(),
                source: ConfigError::UnknownBuiltin {
                    name: name.into(),
                    expected: BUILTIN_CONFIGS
                        .iter()
                        .map(|(n, _)| format!("{n:?}"))
                        .collect::<Vec<_>>()
                        .join(", "),
                },
            }),
        }
    }

    /// A config file if `arg` names an existing file or looks like a path (it contains a path
    /// separator or ends in `.toml`), else a built-in config of that name.
    ///
    /// # Errors
    /// As [`Self::load`] (a missing file is an I/O error naming the path) or [`Self::builtin`].
    pub fn load_or_builtin(arg: &str) -> Result<Self, HarnessError> {
        let path = Path::new(arg);
        let is_builtin = BUILTIN_CONFIGS.iter().any(|(name, _)| *name == arg);
        let looks_like_path = arg.contains(std::path::MAIN_SEPARATOR) || arg.ends_with(".toml");
        if path.is_file() || (!is_builtin && looks_like_path) {
            Self::load(path)
        } else {
            Self::builtin(arg)
        }
    }

    /// Applies command-line overrides and validates the result.
    ///
    /// # Errors
    /// [`HarnessError::Config`] (origin `command line`) if an override is invalid (episodes 0).
    pub fn with_overrides(mut self, overrides: &Overrides) -> Result<Self, HarnessError> {
        if let Some(episodes) = overrides.episodes {
            self.experiment.episodes = episodes;
        }
        if let Some(seed) = overrides.seed {
            self.experiment.seed = seed;
        }
        if let Some(profile) = overrides.profile {
            self.experiment.profile = profile;
        }
        self.validate_content()
            .map_err(|source| HarnessError::Config { origin: "command line".into(), source })?;
        Ok(self)
    }

    /// Checks every rule of the schema that the types do not enforce.
    ///
    /// # Errors
    /// [`HarnessError::Config`] (origin `config`) naming the first broken rule.
    pub fn validate(&self) -> Result<(), HarnessError> {
        self.validate_content()
            .map_err(|source| HarnessError::Config { origin: "config".into(), source })
    }

    fn validate_content(&self) -> Result<(), ConfigError> {
        let e = &self.experiment;
        check_name("experiment.name", &e.name)?;
        if e.episodes == 0 {
            return Err(ConfigError::ZeroEpisodes);
        }
        if e.decisions == 0 {
            return Err(ConfigError::ZeroDecisions);
        }
        let at_most = |key: String, value: u64, max: u64, why| {
            if value > max { Err(ConfigError::TooLarge { key, value, max, why }) } else { Ok(()) }
        };
        at_most(
            "experiment.episodes".into(),
            e.episodes,
            MAX_EPISODES,
            "the records of every episode are held in memory",
        )?;
        at_most(
            "experiment.decisions".into(),
            e.decisions as u64,
            MAX_DECISIONS,
            "each decision's record is held in memory",
        )?;
        if i64::try_from(e.seed).is_err() {
            return Err(ConfigError::SeedOutOfRange { seed: e.seed });
        }
        if self.agents.is_empty() {
            return Err(ConfigError::NoAgents);
        }
        for (i, a) in self.agents.iter().enumerate() {
            check_name("agent.name", &a.name)?;
            if self.agents[..i].iter().any(|b| b.name == a.name) {
                return Err(ConfigError::DuplicateAgent { name: a.name.clone() });
            }
            if !a.planner.accepts(a.models) {
                return Err(ConfigError::IncompatibleModels {
                    agent: a.name.clone(),
                    planner: a.planner.name(),
                    models: a.models.name(),
                    expected: a.planner.expected_models(),
                });
            }
            if a.budget.value == 0 {
                return Err(ConfigError::ZeroBudget { agent: a.name.clone() });
            }
            if a.budget.expansions() == 0 {
                return Err(ConfigError::BudgetTooSmall {
                    agent: a.name.clone(),
                    budget: a.budget.value,
                    actions: AUTHORS_ACTIONS,
                });
            }
            if a.budget.expansions() > MAX_EXPANSIONS {
                return Err(ConfigError::BudgetTooLarge {
                    agent: a.name.clone(),
                    budget: a.budget.value,
                    unit: a.budget.unit.name(),
                    expansions: a.budget.expansions(),
                    max_budget: a.budget.unit.max_budget(),
                    max_expansions: MAX_EXPANSIONS,
                });
            }
            if a.split.is_some() && a.planner != PlannerKind::Irc {
                return Err(ConfigError::SplitNeedsIrc {
                    agent: a.name.clone(),
                    planner: a.planner.name(),
                });
            }
            if a.refine.is_some()
                && (a.models != ModelSet::SoundIntervalBehaviour || a.split.is_some())
            {
                return Err(ConfigError::RefineNeedsSoundIrc {
                    agent: a.name.clone(),
                    models: a.models.name(),
                    split: a.split.is_some(),
                });
            }
            if a.samples.is_some() && !a.models.is_sampled() {
                return Err(ConfigError::SamplesNeedSampledModels {
                    agent: a.name.clone(),
                    models: a.models.name(),
                });
            }
            if let Some(m) = a.samples.filter(|m| !(1..=MAX_SAMPLES).contains(m)) {
                return Err(ConfigError::SamplesOutOfRange {
                    agent: a.name.clone(),
                    value: m as u64,
                    max: MAX_SAMPLES,
                });
            }
            if !(a.gamma > 0.0 && a.gamma < 1.0) {
                return Err(ConfigError::GammaOutOfRange { agent: a.name.clone(), gamma: a.gamma });
            }
            if let Some(p) = a.paper {
                for (key, value) in [("worst", p.worst), ("mean", p.mean), ("std", p.std)] {
                    if !value.is_finite() || (key == "std" && value < 0.0) {
                        return Err(ConfigError::InvalidPaperReference {
                            agent: a.name.clone(),
                            key,
                            value,
                        });
                    }
                }
            }
        }
        Ok(())
    }

    /// The config as normalised TOML (every optional key that has a default written out). It
    /// parses back to an equal config.
    #[must_use]
    pub fn to_toml(&self) -> String {
        // The raw structs hold only strings, integers, floats and tables: serialisation cannot fail.
        toml::to_string(&RawConfig::from_typed(self)).unwrap_or_default()
    }

    /// The agent with this name.
    #[must_use]
    pub fn agent(&self, name: &str) -> Option<&AgentSpec> {
        self.agents.iter().find(|a| a.name == name)
    }

    /// Number of (agent, episode) pairs of the experiment.
    #[must_use]
    pub fn total_episodes(&self) -> usize {
        usize::try_from(self.experiment.episodes)
            .unwrap_or(usize::MAX)
            .saturating_mul(self.agents.len())
    }

    /// The run fingerprint: 16 hex digits of a 64-bit FNV-1a hash of the run-relevant, normalised
    /// config and of the build's [`SOURCE_ID`].
    ///
    /// Hashed: the identity of the sources the build was made from ([`SOURCE_ID`], so that a
    /// run after a code change never resumes or merges the records of another build), episodes,
    /// master seed, decisions, and per agent (in order) its name, planner,
    /// models, budget in **expansions** (so `75` authors' = `15` expansions), γ (its bits) and its
    /// effective profile (override or experiment default), and its split, refinement and
    /// sample count if it has them. Not
    /// hashed: the experiment's name and
    /// the paper's reference numbers, which do not change any episode.
    #[must_use]
    pub fn fingerprint(&self) -> String {
        self.fingerprint_for(SOURCE_ID)
    }

    /// [`fingerprint`](Self::fingerprint) for the sources identified by `source`.
    fn fingerprint_for(&self, source: &str) -> String {
        let e = &self.experiment;
        let mut text = format!(
            "harness-fingerprint-v2;source={source};episodes={};seed={};decisions={}",
            e.episodes, e.seed, e.decisions
        );
        for a in &self.agents {
            text.push_str(&format!(
                ";agent={:?},planner={},models={},expansions={},gamma={:016x},profile={}",
                a.name,
                a.planner,
                a.models,
                a.budget.expansions(),
                a.gamma.to_bits(),
                profile_name(a.profile_or(e.profile))
            ));
            // (Appended only when present, so configs without one keep their fingerprints.)
            if let Some(sp) = a.split {
                text.push_str(&format!(",split={}/{}", PARAMETER_NAMES[sp.component], sp.parts));
            }
            if let Some(r) = a.refine {
                text.push_str(&format!(",refine={}/{}", r.rounds, r.pieces));
            }
            if let Some(m) = a.sample_count() {
                text.push_str(&format!(",samples={m}"));
            }
        }
        format!("{:016x}", fnv1a64(text.as_bytes()))
    }
}

/// The identity of the sources this build was made from: 16 hex digits of a hash of every
/// file under the `src/` of the workspace crates that can change an episode (`interval`, `mdp`,
/// `drop`, `traffic`, `irc`, `harness`, `xtask`), their manifests and `Cargo.lock`, computed
/// by the build script. The same sources give the same identity on every machine (paths are
/// relative to the workspace and sorted); any change to them gives another.
pub const SOURCE_ID: &str = env!("HARNESS_SOURCE_ID");

/// 64-bit FNV-1a: tiny, stable across platforms and Rust versions (unlike `DefaultHasher`);
/// the same hash as the sources' identity ([`crate::source_id`]).
pub(crate) fn fnv1a64(bytes: &[u8]) -> u64 {
    crate::source_id::fnv1a64_from(crate::source_id::FNV_BASIS, bytes)
}

#[cfg(test)]
mod tests {
    #![allow(clippy::float_cmp)]
    use super::*;

    #[test]
    fn the_fingerprint_covers_the_sources() {
        let c = ExperimentConfig::from_toml_str(TABLE1_TOML, "table1").expect("built-in config");
        assert_eq!(c.fingerprint(), c.fingerprint_for(SOURCE_ID));
        assert_ne!(c.fingerprint_for("0000000000000000"), c.fingerprint_for("0000000000000001"));
        assert_eq!(c.fingerprint_for("abc"), c.fingerprint_for("abc"));
    }

    #[test]
    fn budgets_convert_to_expansions() {
        assert_eq!(AgentBudget { value: 75, unit: BudgetUnit::Authors }.expansions(), 15);
        assert_eq!(AgentBudget { value: 54, unit: BudgetUnit::Authors }.expansions(), 10);
        assert_eq!(AgentBudget { value: 4, unit: BudgetUnit::Authors }.expansions(), 0);
        assert_eq!(AgentBudget { value: 4, unit: BudgetUnit::Expansions }.expansions(), 4);
    }

    #[test]
    fn planners_accept_their_model_sets_only() {
        let accepted: Vec<(PlannerKind, ModelSet)> = PlannerKind::ALL
            .iter()
            .flat_map(|&p| ModelSet::ALL.iter().map(move |&m| (p, m)))
            .filter(|&(p, m)| p.accepts(m))
            .collect();
        assert_eq!(
            accepted,
            [
                (PlannerKind::Opd, ModelSet::True),
                (PlannerKind::Opd, ModelSet::RandomRoutes),
                (PlannerKind::Opd, ModelSet::RandomBehaviour),
                (PlannerKind::Opd, ModelSet::RandomRoutesAndBehaviour),
                (PlannerKind::Drop, ModelSet::RouteBranches),
                (PlannerKind::Drop, ModelSet::RouteBranchesRandomBehaviour),
                (PlannerKind::Drop, ModelSet::SampledBehaviour),
                (PlannerKind::Drop, ModelSet::RouteBranchesSampledBehaviour),
                (PlannerKind::Irc, ModelSet::IntervalBehaviour),
                (PlannerKind::Irc, ModelSet::SoundIntervalBehaviour),
                (PlannerKind::Irc, ModelSet::SoundIntervalRandomRoutes),
                (PlannerKind::Irc, ModelSet::SoundIntervalRouteBranches),
                (PlannerKind::Irc, ModelSet::IntervalRouteBranches),
            ]
        );
    }

    #[test]
    fn names_round_trip() {
        for p in Profile::ALL {
            assert_eq!(parse_profile(profile_name(p)), Ok(p));
        }
        for &m in ModelSet::ALL {
            assert_eq!(m.name().parse::<ModelSet>(), Ok(m));
        }
        assert!(matches!(parse_profile("v3"), Err(ConfigError::UnknownProfile { .. })));
    }

    #[test]
    fn fnv_matches_the_reference_vectors() {
        assert_eq!(fnv1a64(b""), 0xcbf2_9ce4_8422_2325);
        assert_eq!(fnv1a64(b"a"), 0xaf63_dc4c_8601_ec8c);
        assert_eq!(fnv1a64(b"foobar"), 0x8594_4171_f739_67e8);
    }
}
