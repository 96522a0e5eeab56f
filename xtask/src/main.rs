//! Project automation, run as `cargo xtask <task>` (see matklad/cargo-xtask).
//!
//! Tasks:
//! * `experiment`: the main job, the paper's Table 1 (the harness lands with issue 6; until then
//!   this prints what it will run);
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
    /// Reproduce the paper's Table 1 on the roundabout.
    Experiment,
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
    /// Run the CI checks locally (fmt, clippy, tests, bench smoke run, layering).
    Ci,
}

fn main() -> Result<ExitCode> {
    match Cli::parse().task {
        Task::Experiment => {
            experiment_plan();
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
fn experiment_plan() {
    println!(
        "The experiment harness is not built yet (issue 6). When it is, this command will run the\n\
         paper's Table 1 on the roundabout: 5 agents x 100 episodes, 11 decisions each:\n\
         \x20 Oracle              OPD on the true scene,                  budget 75, gamma 0.9\n\
         \x20 Discrete nominal    OPD on randomly redrawn routes,         budget 50, gamma 0.8\n\
         \x20 Discrete DROP       DROP over M = 2 route models,           budget 50, gamma 0.9\n\
         \x20 Continuous nominal  OPD on redrawn behaviour parameters,    budget 50, gamma 0.8\n\
         \x20 Continuous IRC      optimistic planning on interval scenes, budget 75, gamma 0.9\n\
         and print worst-case and mean returns beside the paper's numbers."
    );
}

fn ci() -> Result<()> {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .context("xtask has no parent dir")?;
    let status = Command::new("bash").arg(root.join(".ci/run")).current_dir(root).status()?;
    if !status.success() {
        bail!(".ci/run failed with {status}");
    }
    Ok(())
}
