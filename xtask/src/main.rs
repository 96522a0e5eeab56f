//! Project automation, run as `cargo xtask <task>` (see matklad/cargo-xtask).
//!
//! Tasks:
//! * `experiment`: the main job, the paper's Table 1 (the harness lands with issue 6; until then
//!   this prints what it will run);
//! * `ci`: the checks `.ci/run` performs, runnable locally.

use std::process::Command;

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
    /// Run the CI checks locally (fmt, clippy, tests, bench smoke run, layering).
    Ci,
}

fn main() -> Result<()> {
    match Cli::parse().task {
        Task::Experiment => {
            experiment_plan();
            Ok(())
        }
        Task::Ci => ci(),
    }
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
