//! Project automation, run as `cargo xtask <task>` (see matklad/cargo-xtask).
//!
//! Tasks:
//! * `experiment`: the main job, the paper's Table 1 on the roundabout (`harness` crate): runs
//!   the agents of a config in parallel, resumably, and prints the table beside the paper's
//!   numbers;
//! * `merge --out DIR SHARD...`: combines the output folders of `experiment --shard k/n` runs;
//! * `replay FILE...`: replays highway-env reference recordings with the `traffic` crate and
//!   prints per file the maximum errors (exit status 1 when one exceeds `--tolerance`);
//! * `ci`: the checks `.ci/run` performs, runnable locally.

use std::path::PathBuf;
use std::process::{Command, ExitCode};

use anyhow::{Context, Result, bail};
use clap::{Parser, Subcommand};

#[derive(Parser)]
#[command(name = "cargo xtask", about = "Project automation for the robust-control workspace")]
struct Cli {
    #[command(subcommand)]
    task: Task,
}

#[derive(Subcommand)]
enum Task {
    /// Reproduce the paper's Table 1 on the roundabout (resumes an interrupted run).
    Experiment {
        /// A config file, or a built-in one: `table1` (as the authors ran it, the default),
        /// `table1-fair` (equal budgets and discounts), `irc-split` (IRC over partitions of Θ,
        /// 1.12.1), `irc-refine` (IRC with lazy per-vehicle refinement, 1.12.1) or
        /// `table1-combined` (routes and θ both unknown: robust to one, the other
        /// or both, 1.12.1) or `sampled-behaviour` (DROP over sampled θ beside sound IRC,
        /// 1.12.1).
        #[arg(long)]
        config: Option<String>,
        /// Episodes per agent (default: the config's, 100 for Table 1).
        #[arg(long)]
        episodes: Option<u64>,
        /// Master seed; episode i is seeded from (seed, i).
        #[arg(long)]
        seed: Option<u64>,
        /// Worker threads, 1 to 1024 (default: all cores). Results do not depend on it.
        #[arg(long)]
        threads: Option<usize>,
        /// Simulator profile: `v2018` (the paper's, default) or `v1.12`.
        #[arg(long, value_parser = parse_harness_profile)]
        profile: Option<traffic::Profile>,
        /// Output folder (default: `target/experiments/<name>-<fingerprint>`).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Run only shard k of n (episodes with index % n == k), e.g. `0/2`.
        #[arg(long, value_parser = parse_shard)]
        shard: Option<harness::Shard>,
        /// Never draw the progress bar.
        #[arg(long)]
        quiet: bool,
    },
    /// Merge the output folders (or records.jsonl files) of sharded runs into one.
    Merge {
        /// Where to write the merged run.
        #[arg(long)]
        out: PathBuf,
        /// Shard output folders or records files.
        #[arg(required = true)]
        inputs: Vec<PathBuf>,
    },
    /// Replay highway-env reference recordings and compare every frame.
    Replay {
        /// Recording files (reference schema: straight-road, roundabout and interval files).
        #[arg(required = true)]
        files: Vec<PathBuf>,
        /// Profile to replay with (`2018` or `1.12`); default: read from the file's `versions`.
        #[arg(long, value_parser = parse_profile)]
        profile: Option<traffic::Profile>,
        /// Print the reports as JSON (one array).
        #[arg(long)]
        json: bool,
        /// Largest acceptable absolute error of x, y, heading, speed and reward.
        #[arg(long, default_value_t = 1e-6)]
        tolerance: f64,
    },
    /// Run the CI checks locally (`.ci/run`: fmt, clippy, layering, bench smoke run, rustdoc,
    /// tests).
    Ci,
}

fn main() -> ExitCode {
    match run(Cli::parse()) {
        Ok(code) => code,
        Err(e) => {
            // One line per distinct cause: the harness's messages already quote their source.
            let mut message = e.to_string();
            for cause in e.chain().skip(1) {
                let cause = cause.to_string();
                if !message.contains(&cause) {
                    message.push_str(": ");
                    message.push_str(&cause);
                }
            }
            #[allow(clippy::print_stderr)]
            {
                eprintln!("error: {message}");
            }
            ExitCode::FAILURE
        }
    }
}

fn run(cli: Cli) -> Result<ExitCode> {
    match cli.task {
        Task::Experiment { config, episodes, seed, threads, profile, out, shard, quiet } => {
            let cwd = std::env::current_dir()?;
            // Paths are relative to where the command was typed; the run itself happens from
            // the workspace root.
            let config = config.map(|c| harness::config_argument(&c, &cwd));
            let mut args = harness::ExperimentArgs {
                config,
                episodes,
                seed,
                threads,
                profile,
                out: out.map(|o| cwd.join(o)),
                shard,
                quiet,
            };
            // Default outputs go under the workspace's target/, wherever the command is typed;
            // the paths printed are absolute, so they are right from any folder.
            let root = workspace_root()?;
            std::env::set_current_dir(&root)?;
            let resolved = args.resolve()?;
            if args.out.is_none() {
                args.out = Some(root.join(&resolved.out_dir));
            }
            let report = harness::experiment(&args, &harness::RoundaboutRunner)?;
            print_report(&report);
            if report.summary.is_some() && args.shard.is_none() {
                write_pictures(&resolved.config, &report.out_dir)?;
            }
            Ok(ExitCode::SUCCESS)
        }
        Task::Merge { out, inputs } => {
            let report = harness::merge_shards(&harness::MergeArgs { inputs, out })?;
            print_report(&report);
            Ok(ExitCode::SUCCESS)
        }
        Task::Replay { files, profile, json, tolerance } => {
            replay(&files, profile, json, tolerance)
        }
        Task::Ci => ci().map(|()| ExitCode::SUCCESS),
    }
}

fn parse_profile(s: &str) -> Result<traffic::Profile, String> {
    match s {
        "2018" | "v2018" | "V2018" => Ok(traffic::Profile::V2018),
        "1.12" | "1.12.1" | "v1.12" | "V1_12" => Ok(traffic::Profile::V1_12),
        other => Err(format!("unknown profile `{other}`: expected `2018` or `1.12`")),
    }
}

#[allow(clippy::print_stdout)]
fn replay(
    files: &[PathBuf],
    profile: Option<traffic::Profile>,
    json: bool,
    tolerance: f64,
) -> Result<ExitCode> {
    if !(tolerance.is_finite() && tolerance >= 0.0) {
        bail!("--tolerance must be a non-negative number, got {tolerance}");
    }
    // A bad file is reported (naming the file and the field) and counts as a failure; the
    // other files are still replayed.
    let mut reports = Vec::with_capacity(files.len());
    let mut errors: Vec<(String, String)> = Vec::new();
    for file in files {
        let name = file.display().to_string();
        let result = std::fs::read_to_string(file)
            .map_err(|e| format!("{name}: cannot read: {e}"))
            .and_then(|text| {
                traffic::replay_text(&name, &text, profile).map_err(|e| e.to_string())
            });
        match result {
            Ok(report) => reports.push(report),
            Err(message) => errors.push((name, message)),
        }
    }
    let failed = reports.iter().filter(|r| !r.passes(tolerance)).count() + errors.len();
    if json {
        let errors: Vec<_> = errors
            .iter()
            .map(|(file, error)| serde_json::json!({ "file": file, "error": error }))
            .collect();
        let out =
            serde_json::json!({ "tolerance": tolerance, "reports": reports, "errors": errors });
        println!("{}", serde_json::to_string_pretty(&out)?);
    } else {
        println!(
            "{:<50} {:>7} {:>6} {:>9} {:>9} {:>9} {:>9} {:>5} {:>5} {:>9}  verdict",
            "file",
            "profile",
            "frames",
            "max|dx|",
            "max|dy|",
            "max|dpsi|",
            "max|dv|",
            "lane",
            "crash",
            "reward"
        );
        for r in &reports {
            let e = &r.max_error;
            println!(
                "{:<50} {:>7} {:>6} {:>9.2e} {:>9.2e} {:>9.2e} {:>9.2e} {:>5} {:>5} {:>9.2e}  {}",
                r.file,
                r.profile.name(),
                r.frames,
                e.x,
                e.y,
                e.heading,
                e.speed,
                r.lane_mismatches,
                r.crash_mismatches,
                r.max_reward_error,
                if r.passes(tolerance) { "ok" } else { "FAIL" }
            );
        }
        for (_, message) in &errors {
            println!("error: {message}");
        }
        let total = reports.len() + errors.len();
        println!(
            "{total} file(s), {} within tolerance {tolerance:e}, {failed} beyond or unreadable",
            total - failed
        );
    }
    Ok(if failed == 0 { ExitCode::SUCCESS } else { ExitCode::FAILURE })
}

#[allow(clippy::print_stdout)]
fn print_report(report: &harness::RunReport) {
    if let Some(summary) = &report.summary {
        println!("{}", summary.format_table());
    }
    println!("{}", report.status());
}

/// Episode strips of the robust agents (episode 0) and the prediction figures (the paper's
/// figure 4b: the sound predictor, the same with every vehicle's box in 8 parts, and
/// highway-env's observer) next to the summary.
#[allow(clippy::print_stdout)]
fn write_pictures(config: &harness::ExperimentConfig, out: &std::path::Path) -> Result<()> {
    use harness::{Episode, PlannerKind, RoundaboutRunner, episode_seed, render};
    let settings = &config.experiment;
    let seed = episode_seed(settings.seed, 0);
    let mut written = Vec::new();
    for agent in config.agents.iter().filter(|a| a.planner != PlannerKind::Opd) {
        let ep = Episode {
            agent,
            profile: agent.profile_or(settings.profile),
            index: 0,
            seed,
            decisions: settings.decisions,
        };
        let slug: String = agent
            .name
            .chars()
            .map(|c| if c.is_ascii_alphanumeric() { c.to_ascii_lowercase() } else { '-' })
            .collect();
        let slug = slug.split('-').filter(|p| !p.is_empty()).collect::<Vec<_>>().join("-");
        let file = out.join(format!("episode-{slug}.svg"));
        std::fs::write(&file, harness::render_episode(&ep)?)?;
        written.push(file);
    }
    let env = RoundaboutRunner::environment(settings.profile, settings.decisions)?;
    let scene = env.reset(seed);
    let profile = env.config().profile;
    let duration = env.config().duration;
    // (2 s: the range over which the plans are decided; the sound boxes saturate by 3–5 s.)
    let actions = [traffic::MetaAction::Idle; 2];
    for (predictor, refine, name) in [
        (traffic::Predictor::Sound, 0, "sound"),
        (traffic::Predictor::Sound, 3, "refined"),
        (traffic::Predictor::Compat, 0, "observer"),
    ] {
        let spec = render::PredictionSpec {
            actions: &actions,
            theta: traffic::ParamBox::nominal(profile),
            predictor,
            samples: 20,
            every: 5,
            seed,
            duration,
            refine,
        };
        let svg = render::prediction_figure(&scene, &spec)?;
        let file = out.join(format!("prediction-{name}.svg"));
        std::fs::write(&file, svg)?;
        written.push(file);
    }
    for file in written {
        println!("wrote {}", file.display());
    }
    Ok(())
}

fn parse_harness_profile(s: &str) -> Result<traffic::Profile, String> {
    // The replay command's spellings are accepted too.
    let name = match s {
        "2018" | "V2018" => "v2018",
        "1.12" | "1.12.1" | "V1_12" => "v1.12",
        other => other,
    };
    harness::parse_profile(name).map_err(|e| e.to_string())
}

fn parse_shard(s: &str) -> Result<harness::Shard, String> {
    s.parse().map_err(|e: harness::HarnessError| e.to_string())
}

fn workspace_root() -> Result<PathBuf> {
    Ok(std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .context("xtask has no parent dir")?
        .to_path_buf())
}

fn ci() -> Result<()> {
    let root = workspace_root()?;
    let status = Command::new("bash").arg(root.join(".ci/run")).current_dir(&root).status()?;
    if !status.success() {
        bail!(".ci/run failed with {status}");
    }
    Ok(())
}
