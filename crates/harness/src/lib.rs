//! The experiment harness: TOML configs of the paper's Table 1, seeded parallel episodes,
//! resumable JSONL records, shards and merges, summaries (Markdown, CSV, JSON, terminal) and
//! SVG plots.
//!
//! Table 1 of the paper runs five agents on the roundabout for 100 episodes each and reports the
//! worst-case and mean return. The harness does everything around the episodes and nothing
//! inside them: an [`EpisodeRunner`] plays one episode of one agent from a seed, and the harness
//!
//! 1. reads an [`ExperimentConfig`] (built-in [`TABLE1_TOML`] and [`TABLE1_FAIR_TOML`], or a
//!    file), validating every key into typed values;
//! 2. seeds episode `i` with [`episode_seed`]`(master, i)`, the same for every agent, so all
//!    agents face the same scenes and nothing depends on the thread count;
//! 3. runs the pending (agent, episode) pairs on a rayon pool ([`run_experiment`]), appending one
//!    JSON line per finished episode to `records.jsonl`, resuming after an interruption, and
//!    optionally only one [`Shard`] of the episodes ([`merge`] joins shards);
//! 4. once every pair is recorded, writes a [`Summary`] (worst, mean ± std, a 95 % Student t
//!    interval of the mean, crash rate, time per decision, the paper's numbers) and
//!    `returns.svg`, drawn with the [`svg`](https://docs.rs/svg) crate.
//!
//! # Example
//!
//! A toy runner whose return depends on the seed, two episodes per agent of the built-in config:
//!
//! ```
//! use harness::{
//!     Episode, EpisodeOutcome, ExperimentConfig, Overrides, Progress, RunOptions, Shard,
//!     run_experiment,
//! };
//!
//! let config = ExperimentConfig::builtin("table1")?
//!     .with_overrides(&Overrides { episodes: Some(2), ..Overrides::default() })?;
//! assert_eq!(config.agents.len(), 6); // the five of Table 1 and the sound IRC
//! assert_eq!(config.agents[0].budget.expansions(), 15); // "Oracle": budget 75 / 5 actions
//!
//! let toy = |ep: &Episode<'_>| -> Result<EpisodeOutcome, std::io::Error> {
//!     let reward = (ep.seed % 100) as f64 / 100.0 * ep.agent.gamma;
//!     Ok(EpisodeOutcome { rewards: vec![reward; ep.decisions], crashed: false, planning_seconds: 0.01 })
//! };
//! let out = std::env::temp_dir().join(format!("harness-doctest-{}", std::process::id()));
//! # let _ = std::fs::remove_dir_all(&out);
//! let options = RunOptions { threads: 2, shard: Shard::ALL, progress: Progress::Hidden };
//! let report = run_experiment(&config, &toy, &out, &options)?;
//! assert_eq!((report.ran, report.recorded, report.expected), (12, 12, 12));
//! let summary = report.summary.as_ref().expect("complete run");
//! assert_eq!(summary.agents[0].agent, "Oracle");
//! assert!(summary.format_table().contains("Continuous / IRC"));
//! assert!(out.join("summary.md").exists() && out.join("returns.svg").exists());
//!
//! // Running again resumes: nothing is left to run.
//! let again = run_experiment(&config, &toy, &out, &options)?;
//! assert_eq!((again.ran, again.reused), (0, 12));
//! # std::fs::remove_dir_all(&out).ok();
//! # Ok::<(), harness::HarnessError>(())
//! ```
//!
//! # Front ends
//!
//! `cargo xtask experiment` fills an [`ExperimentArgs`] from its flags and calls [`experiment`]
//! with the real roundabout runner; `cargo xtask merge` fills a [`MergeArgs`] and calls
//! [`merge_shards`]. Both return a [`RunReport`] whose [`RunReport::status`] and
//! [`Summary::format_table`] are what to print.
//!
//! # Output folder
//!
//! * `run.json`: the [`Manifest`] (format version, run fingerprint of the config and the sources, normalised config TOML).
//! * `records.jsonl`: one [`EpisodeRecord`] per line, in completion order.
//! * `run.lock`: only while a run is active (locked by it, and holding its process id).
//! * `summary.md`, `summary.csv`, `summary.json`, `returns.svg`: only for a complete run.

mod agents;
mod args;
mod config;
mod draw;
mod episode;
mod error;
mod gym;
mod plot;
mod raster;
mod records;
pub mod render;
mod robust;
mod run;
// (Its file walk serves the build script and the tests; the crate uses its hash.)
#[cfg_attr(not(test), allow(dead_code))]
mod source_id;
mod stats;
mod summary;

pub use agents::{Agent, AgentError, DecisionView, Plan, RoundaboutRunner, render_episode};
pub use args::{
    DEFAULT_CONFIG, DEFAULT_OUT_ROOT, ExperimentArgs, MergeArgs, ResolvedExperiment,
    config_argument, default_out_dir, experiment, merge_shards,
};
pub use config::{
    AUTHORS_ACTIONS, AgentBudget, AgentSpec, BUILTIN_CONFIGS, BudgetUnit, DEFAULT_SAMPLES,
    ExperimentConfig, ExperimentSettings, IRC_REFINE_TOML, IRC_SPLIT_TOML, MAX_DECISIONS,
    MAX_EPISODES, MAX_EXPANSIONS, MAX_REFINE_PIECES, MAX_REFINE_ROUNDS, MAX_SAMPLES,
    MAX_SPLIT_PARTS, ModelSet, Overrides, PaperReference, ParamRefine, ParamSplit, PlannerKind,
    SAMPLED_BEHAVIOUR_TOML, SOURCE_ID, TABLE1_COMBINED_TOML, TABLE1_FAIR_TOML, TABLE1_TOML,
    parse_profile, profile_name,
};
pub use episode::{Episode, EpisodeOutcome, EpisodeRunner, episode_seed, splitmix64};
pub use error::{ConfigError, HarnessError};
pub use gym::{GymConfig, GymEnv, GymError, StepInfo, StepOutcome};
pub use plot::returns_svg;
pub use raster::{MAX_SCREEN, RenderSettings, render_rgb};
pub use records::{
    EpisodeRecord, FORMAT_VERSION, MANIFEST_FILE, Manifest, RECORDS_FILE, read_records,
    write_atomic,
};
pub use robust::RoundaboutSystem;
pub use run::{
    LOCK_FILE, MAX_THREADS, Progress, RunOptions, RunReport, Shard, merge, run_experiment,
    summarize_dir,
};
pub use stats::{student_t_cdf, student_t_quantile};
pub use summary::{AgentSummary, CI_METHOD, SUMMARY_FILES, Summary};
