//! Plain argument structs for the command-line front ends (`cargo xtask experiment` and
//! `cargo xtask merge`): the binary parses its flags into these (with clap or anything else) and
//! calls [`experiment`] or [`merge_shards`]. [`Shard`] implements `FromStr` and
//! [`parse_profile`](crate::parse_profile) parses a profile, so a clap derive can parse both.

use std::path::{Path, PathBuf};

use traffic::Profile;

use crate::config::{ExperimentConfig, Overrides};
use crate::episode::EpisodeRunner;
use crate::error::HarnessError;
use crate::run::{Progress, RunOptions, RunReport, Shard, merge, run_experiment};

/// The built-in config used when no `--config` is given.
pub const DEFAULT_CONFIG: &str = "table1";

/// Folder under which [`default_out_dir`] puts runs.
pub const DEFAULT_OUT_ROOT: &str = "target/experiments";

/// A `--config` argument as typed in folder `cwd`, for a run that happens elsewhere (the
/// workspace root): one that names a file in `cwd`, or looks like a path (it contains a path
/// separator or ends in `.toml`), becomes that absolute path; any other is a built-in name and
/// is kept, so that [`ExperimentConfig::load_or_builtin`] reports an unknown one by listing the
/// built-ins.
#[must_use]
pub fn config_argument(arg: &str, cwd: &Path) -> String {
    let looks_like_path = arg.contains(std::path::MAIN_SEPARATOR) || arg.ends_with(".toml");
    if cwd.join(arg).is_file() || looks_like_path {
        cwd.join(arg).display().to_string()
    } else {
        arg.to_owned()
    }
}

/// `experiment [--config C] [--episodes N] [--seed S] [--threads T] [--profile P] [--out DIR]
/// [--shard k/n]`.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct ExperimentArgs {
    /// A config file, or a built-in name (`table1`, `table1-fair`, `irc-split`, `irc-refine`,
    /// `table1-combined`, `sampled-behaviour`); `None` =
    /// [`DEFAULT_CONFIG`].
    pub config: Option<String>,
    /// Overrides `experiment.episodes`.
    pub episodes: Option<u64>,
    /// Overrides `experiment.seed`.
    pub seed: Option<u64>,
    /// Worker threads; `None` = all available cores.
    pub threads: Option<usize>,
    /// Overrides `experiment.profile`.
    pub profile: Option<Profile>,
    /// Output folder; `None` = [`default_out_dir`].
    pub out: Option<PathBuf>,
    /// Run only this shard of the episodes; `None` = all.
    pub shard: Option<Shard>,
    /// Never draw a progress bar (else: only when stderr is a terminal).
    pub quiet: bool,
}

/// What [`ExperimentArgs::resolve`] produces: everything [`run_experiment`] needs.
#[derive(Clone, Debug, PartialEq)]
pub struct ResolvedExperiment {
    /// The config with the overrides applied, validated.
    pub config: ExperimentConfig,
    /// The output folder.
    pub out_dir: PathBuf,
    /// Threads, shard, progress.
    pub options: RunOptions,
}

impl ExperimentArgs {
    /// Loads the config, applies the overrides and picks the output folder.
    ///
    /// # Errors
    /// A config that cannot be read or is invalid (after overrides), or a thread count outside
    /// 1 to [`crate::MAX_THREADS`].
    pub fn resolve(&self) -> Result<ResolvedExperiment, HarnessError> {
        let config =
            ExperimentConfig::load_or_builtin(self.config.as_deref().unwrap_or(DEFAULT_CONFIG))?
                .with_overrides(&Overrides {
                    episodes: self.episodes,
                    seed: self.seed,
                    profile: self.profile,
                })?;
        let defaults = RunOptions::default();
        let options = RunOptions {
            threads: self.threads.unwrap_or(defaults.threads),
            shard: self.shard.unwrap_or(Shard::ALL),
            progress: if self.quiet { Progress::Hidden } else { Progress::Auto },
        };
        crate::run::check_threads(options.threads)?;
        let out_dir = self
            .out
            .clone()
            .unwrap_or_else(|| default_out_dir(Path::new(DEFAULT_OUT_ROOT), &config));
        Ok(ResolvedExperiment { config, out_dir, options })
    }
}

/// `root/<name>-<fingerprint>`, with the name reduced to `[A-Za-z0-9._-]`: the same command
/// resumes into the same folder, and a changed config or override gets a folder of its own.
#[must_use]
pub fn default_out_dir(root: &Path, config: &ExperimentConfig) -> PathBuf {
    let name: String = config
        .experiment
        .name
        .chars()
        .map(|c| if c.is_ascii_alphanumeric() || matches!(c, '.' | '_' | '-') { c } else { '_' })
        .collect();
    root.join(format!("{name}-{}", config.fingerprint()))
}

/// Resolves `args` and runs the experiment with `runner` ([`run_experiment`]).
///
/// # Errors
/// As [`ExperimentArgs::resolve`] and [`run_experiment`].
pub fn experiment<R: EpisodeRunner>(
    args: &ExperimentArgs,
    runner: &R,
) -> Result<RunReport, HarnessError> {
    let resolved = args.resolve()?;
    run_experiment(&resolved.config, runner, &resolved.out_dir, &resolved.options)
}

/// `merge --out DIR INPUT...` (folders or records files of shards).
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct MergeArgs {
    /// Shard output folders or `records.jsonl` files.
    pub inputs: Vec<PathBuf>,
    /// The merged output folder.
    pub out: PathBuf,
}

/// Merges shards ([`merge`]).
///
/// # Errors
/// As [`merge`].
pub fn merge_shards(args: &MergeArgs) -> Result<RunReport, HarnessError> {
    merge(&args.inputs, &args.out)
}
