//! What a caller of the harness can get wrong: [`ConfigError`] for a config file's content, and
//! [`HarnessError`] for everything else (files, records, shards, runs, merges).

use std::path::PathBuf;

/// A problem with the content of an experiment config.
///
/// Every message names the offending key (as `experiment.<key>` or `agent "<name>".<key>`) and
/// value, and says what was expected. [`HarnessError::Config`] adds the file it came from.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ConfigError {
    /// The TOML did not parse or did not match the schema: an unknown key, a missing field, a
    /// value of the wrong type. The message is toml's own, which names the key and its line.
    #[error("{message}")]
    Toml {
        /// toml's error text.
        message: String,
    },
    /// `experiment.episodes = 0`.
    #[error("experiment.episodes = 0: an experiment needs at least one episode per agent")]
    ZeroEpisodes,
    /// A master seed above `i64::MAX` (TOML integers are signed 64-bit, and the normalised
    /// config is stored as TOML in `run.json`).
    #[error(
        "experiment.seed = {seed}: expected a seed in 0..=9223372036854775807 (TOML integers are signed 64-bit)"
    )]
    SeedOutOfRange {
        /// The offending seed.
        seed: u64,
    },
    /// A count above what one run can hold: episodes or decisions per episode (a budget too
    /// large is [`ConfigError::BudgetTooLarge`]).
    #[error("{key} = {value}: expected at most {max} ({why})")]
    TooLarge {
        /// The key (`experiment.episodes` or `experiment.decisions`).
        key: String,
        /// The value given.
        value: u64,
        /// The largest accepted value.
        max: u64,
        /// What the limit protects.
        why: &'static str,
    },
    /// A `split` naming no parameter of [`traffic::PARAMETER_NAMES`].
    #[error(
        "agent {agent:?}.split.parameter = {value:?}: expected one of \"theta_a[0]\", \"theta_a[1]\", \
         \"theta_a[2]\", \"theta_b[0]\", \"theta_b[1]\""
    )]
    UnknownSplitParameter {
        /// The agent.
        agent: String,
        /// The offending value.
        value: String,
    },
    /// A `split` with no parts or more than [`crate::MAX_SPLIT_PARTS`].
    #[error("agent {agent:?}.split.parts = {parts}: expected 1 to 8 parts")]
    SplitPartsOutOfRange {
        /// The agent.
        agent: String,
        /// The offending count.
        parts: u64,
    },
    /// A `split` on an agent whose planner is not IRC (only interval models can be split).
    #[error(
        "agent {agent:?} has a split but planner {planner:?}: only \"irc\" agents plan on interval models"
    )]
    SplitNeedsIrc {
        /// The agent.
        agent: String,
        /// Its planner.
        planner: &'static str,
    },
    /// A `samples` count out of its range.
    #[error("agent {agent:?}.samples = {value}: expected 1 to {max}")]
    SamplesOutOfRange {
        /// The agent.
        agent: String,
        /// The count given.
        value: u64,
        /// The most allowed ([`crate::MAX_SAMPLES`]).
        max: usize,
    },
    /// A `samples` count on an agent whose models are not a sampled-behaviour set.
    #[error(
        "agent {agent:?} has samples but models {models:?}: only \"sampled-behaviour\" and \"route-branches-sampled-behaviour\" agents draw θ"
    )]
    SamplesNeedSampledModels {
        /// The agent.
        agent: String,
        /// Its model set.
        models: &'static str,
    },
    /// A `refine` setting out of its range.
    #[error("agent {agent:?}.refine.{key} = {value}: expected {lo} to {hi}")]
    RefineOutOfRange {
        /// The agent.
        agent: String,
        /// `rounds` or `pieces`.
        key: &'static str,
        /// The offending value.
        value: u64,
        /// The smallest accepted value.
        lo: usize,
        /// The largest accepted value.
        hi: usize,
    },
    /// A `refine` on an agent that is not sound IRC without a split.
    #[error(
        "agent {agent:?} has a refine but models {models:?}{}: only \"sound-interval-behaviour\" agents without a split refine",
        if *split { " and a split" } else { "" }
    )]
    RefineNeedsSoundIrc {
        /// The agent.
        agent: String,
        /// Its model set.
        models: &'static str,
        /// Whether it also has a split.
        split: bool,
    },
    /// `experiment.decisions = 0`.
    #[error("experiment.decisions = 0: an episode needs at least one decision")]
    ZeroDecisions,
    /// An empty name, a name with control characters, or one with leading or trailing
    /// whitespace.
    #[error(
        "{key} = {value:?}: expected a non-empty name without control characters or leading or \
         trailing whitespace"
    )]
    InvalidName {
        /// The key (`experiment.name` or `agent.name`).
        key: String,
        /// The offending name.
        value: String,
    },
    /// The config lists no `[[agent]]`.
    #[error("no [[agent]] rows: an experiment needs at least one agent")]
    NoAgents,
    /// Two agents share a name (records are keyed by agent name).
    #[error("agent name {name:?} appears twice: agent names must be unique")]
    DuplicateAgent {
        /// The repeated name.
        name: String,
    },
    /// A profile that is neither `v2018` nor `v1.12`.
    #[error("{key} = {value:?}: unknown profile, expected one of \"v2018\", \"v1.12\"")]
    UnknownProfile {
        /// Where it was given (`experiment.profile`, `agent "X".profile` or `--profile`).
        key: String,
        /// The offending value.
        value: String,
    },
    /// A planner that is not `opd`, `drop` or `irc`.
    #[error(
        "agent {agent:?}.planner = {value:?}: unknown planner, expected one of \"opd\", \"drop\", \"irc\""
    )]
    UnknownPlanner {
        /// The agent.
        agent: String,
        /// The offending value.
        value: String,
    },
    /// A model set that is not one of the known ones ([`crate::ModelSet::ALL`]).
    #[error(
        "agent {agent:?}.models = {value:?}: unknown model set, expected one of \"true\", \
         \"random-routes\", \"route-branches\", \"random-behaviour\", \"interval-behaviour\", \
         \"sound-interval-behaviour\", \"random-routes-and-behaviour\", \
         \"route-branches-random-behaviour\", \"sound-interval-random-routes\", \
         \"sound-interval-route-branches\", \"interval-route-branches\", \"sampled-behaviour\", \
         \"route-branches-sampled-behaviour\""
    )]
    UnknownModelSet {
        /// The agent.
        agent: String,
        /// The offending value.
        value: String,
    },
    /// A budget unit that is neither `authors` nor `expansions`.
    #[error(
        "agent {agent:?}.budget_unit = {value:?}: unknown budget unit, expected \"authors\" or \"expansions\""
    )]
    UnknownBudgetUnit {
        /// The agent.
        agent: String,
        /// The offending value.
        value: String,
    },
    /// A planner paired with a model set it cannot use.
    #[error(
        "agent {agent:?}: planner \"{planner}\" cannot use models = \"{models}\", expected models = {expected}"
    )]
    IncompatibleModels {
        /// The agent.
        agent: String,
        /// The planner's config name.
        planner: &'static str,
        /// The model set's config name.
        models: &'static str,
        /// The model sets this planner accepts, quoted and comma-separated.
        expected: &'static str,
    },
    /// `budget = 0`.
    #[error("agent {agent:?}.budget = 0: a planner needs a budget of at least one expansion")]
    ZeroBudget {
        /// The agent.
        agent: String,
    },
    /// An authors' budget that buys no expansion (`budget / actions == 0`).
    #[error(
        "agent {agent:?}.budget = {budget} (authors' units) is below {actions}: the authors' budget \
         counts expansions times {actions} actions, so it buys no expansion"
    )]
    BudgetTooSmall {
        /// The agent.
        agent: String,
        /// The offending budget.
        budget: u64,
        /// Actions per expansion in the authors' convention.
        actions: u64,
    },
    /// A budget that converts to more than [`crate::MAX_EXPANSIONS`] expansions per decision.
    #[error(
        "agent {agent:?}.budget = {budget} (budget_unit = {unit:?}, {expansions} expansions per \
         decision): expected at most {max_budget} in that unit ({max_expansions} expansions per \
         decision; the tree keeps a state per action and model of each)"
    )]
    BudgetTooLarge {
        /// The agent.
        agent: String,
        /// The budget as written in the config.
        budget: u64,
        /// Its unit's config name (`authors` or `expansions`).
        unit: &'static str,
        /// The expansions per decision it converts to.
        expansions: u64,
        /// The largest budget accepted in that unit.
        max_budget: u64,
        /// [`crate::MAX_EXPANSIONS`].
        max_expansions: u64,
    },
    /// A discount factor outside the open interval (0, 1), or NaN.
    #[error(
        "agent {agent:?}.gamma = {gamma}: expected a discount factor in the open interval (0, 1)"
    )]
    GammaOutOfRange {
        /// The agent.
        agent: String,
        /// The offending value.
        gamma: f64,
    },
    /// A paper reference number that is not finite (or a negative standard deviation).
    #[error("agent {agent:?}.paper.{key} = {value}: expected a finite number (std ≥ 0)")]
    InvalidPaperReference {
        /// The agent.
        agent: String,
        /// `worst`, `mean` or `std`.
        key: &'static str,
        /// The offending value.
        value: f64,
    },
    /// A built-in config name that does not exist.
    #[error("no built-in config named {name:?}, expected one of {expected}")]
    UnknownBuiltin {
        /// The requested name.
        name: String,
        /// The built-in names, quoted and comma-separated.
        expected: String,
    },
}

/// Everything the harness can report, apart from a runner's own failures (which it wraps in
/// [`HarnessError::Episode`]).
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum HarnessError {
    /// A config's content is wrong; `origin` names the file (or built-in) it came from.
    #[error("{origin}: {source}")]
    Config {
        /// The file or built-in name.
        origin: String,
        /// What is wrong.
        #[source]
        source: ConfigError,
    },
    /// A file or folder could not be read or written.
    #[error("{}: {source}", path.display())]
    Io {
        /// The path.
        path: PathBuf,
        /// The OS error.
        #[source]
        source: std::io::Error,
    },
    /// A `--shard` value that is not `k/n` with `0 ≤ k < n`.
    #[error("shard {value:?}: expected k/n with integers 0 ≤ k < n (for example 0/2)")]
    InvalidShard {
        /// The offending value.
        value: String,
    },
    /// `threads = 0`.
    #[error("threads = 0: expected at least one worker thread")]
    ZeroThreads,
    /// More worker threads than [`crate::MAX_THREADS`].
    #[error("threads = {threads}: expected at most {max} worker threads")]
    TooManyThreads {
        /// The requested count.
        threads: usize,
        /// The largest accepted count ([`crate::MAX_THREADS`]).
        max: usize,
    },
    /// rayon could not build the thread pool.
    #[error("could not build a pool of {threads} threads: {message}")]
    ThreadPool {
        /// Requested threads.
        threads: usize,
        /// rayon's message.
        message: String,
    },
    /// The output folder holds a run of a different config, or of a build from other sources.
    #[error(
        "{}: holds a run with fingerprint {found}, but this config and build give fingerprint \
         {expected} (the fingerprint covers the config and the build's sources): use another \
         output folder, or the config and the code of that run",
        dir.display()
    )]
    FingerprintMismatch {
        /// The output folder.
        dir: PathBuf,
        /// This config's fingerprint.
        expected: String,
        /// The fingerprint in the folder's `run.json`.
        found: String,
    },
    /// Shards to merge come from different configs.
    #[error(
        "cannot merge {} (fingerprint {found}) with {} (fingerprint {expected}): shards must come from the same config and the same sources",
        path.display(), first.display()
    )]
    MergeFingerprintMismatch {
        /// The first input.
        first: PathBuf,
        /// Its fingerprint.
        expected: String,
        /// The mismatching input.
        path: PathBuf,
        /// Its fingerprint.
        found: String,
    },
    /// Another run holds the output folder's lock (`run.lock`).
    #[error(
        "{}: another run{} holds run.lock; wait for it or use another folder",
        dir.display(),
        pid.map(|p| format!(" (process {p})")).unwrap_or_default()
    )]
    FolderLocked {
        /// The output folder.
        dir: PathBuf,
        /// The holder's process id, as it wrote it into `run.lock` (`None` if it has not yet).
        pid: Option<u32>,
    },
    /// `records.jsonl` exists but `run.json` does not.
    #[error(
        "{}: records.jsonl exists without run.json, so its config is unknown: use an empty output folder",
        dir.display()
    )]
    MissingManifest {
        /// The folder.
        dir: PathBuf,
    },
    /// `run.json` is not a manifest this version understands.
    #[error("{}: invalid run manifest: {message}", path.display())]
    InvalidManifest {
        /// The manifest path.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// A complete line of a records file is not a valid record of this run.
    #[error("{}:{line}: invalid record: {message}", path.display())]
    InvalidRecord {
        /// The records file.
        path: PathBuf,
        /// 1-based line number.
        line: usize,
        /// What is wrong.
        message: String,
    },
    /// A record of a records file was written under another config than the run's.
    #[error(
        "{}:{line}: record written under fingerprint {found}, but this run's config and build \
         have fingerprint {expected}: it belongs to another run",
        path.display()
    )]
    RecordFingerprintMismatch {
        /// The records file.
        path: PathBuf,
        /// 1-based line number.
        line: usize,
        /// The run fingerprint (config and sources).
        expected: String,
        /// The fingerprint in the record.
        found: String,
    },
    /// The same (agent, episode) pair is recorded twice with different outcomes.
    #[error(
        "{}: agent {agent:?} episode {episode} is recorded twice with different outcomes",
        path.display()
    )]
    ConflictingRecords {
        /// The file with the second record.
        path: PathBuf,
        /// The agent.
        agent: String,
        /// The episode index.
        episode: u64,
    },
    /// A runner returned an outcome that breaks the episode contract.
    #[error("agent {agent:?} episode {episode}: invalid outcome: {message}")]
    InvalidOutcome {
        /// The agent.
        agent: String,
        /// The episode index.
        episode: u64,
        /// What is wrong.
        message: String,
    },
    /// A runner failed on an episode. Records written before it are kept; resume to go on.
    #[error("agent {agent:?} episode {episode} (seed {seed}) failed: {source}")]
    Episode {
        /// The agent.
        agent: String,
        /// The episode index.
        episode: u64,
        /// The episode's seed.
        seed: u64,
        /// The runner's error.
        #[source]
        source: Box<dyn std::error::Error + Send + Sync + 'static>,
    },
    /// A merge was asked of no input.
    #[error("merge needs at least one input folder or records file")]
    NothingToMerge,
    /// The merge output already holds records that are not among the inputs.
    #[error(
        "{}: already holds records.jsonl and is not one of the inputs: refusing to overwrite it",
        dir.display()
    )]
    OutputNotEmpty {
        /// The output folder.
        dir: PathBuf,
    },
    /// A summary was asked of an incomplete set of records.
    #[error(
        "incomplete run: {recorded} of {expected} episodes recorded, so there is no summary yet"
    )]
    Incomplete {
        /// Episodes recorded.
        recorded: usize,
        /// Episodes expected (agents × episodes).
        expected: usize,
    },
}

impl HarnessError {
    pub(crate) fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Self::Io { path: path.into(), source }
    }
}
