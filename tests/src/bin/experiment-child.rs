//! A child process for the kill-and-resume test: runs the built-in Table 1 experiment with the
//! real roundabout agents into the folder given as the first argument, on one thread, so that
//! the test can SIGKILL it midway.
//!
//! Usage: `experiment-child OUT_DIR EPISODES`.

use std::path::PathBuf;
use std::process::ExitCode;

fn main() -> ExitCode {
    let mut args = std::env::args().skip(1);
    let (Some(out), Some(episodes)) = (args.next(), args.next()) else {
        eprintln!("usage: experiment-child OUT_DIR EPISODES");
        return ExitCode::from(2);
    };
    let Ok(episodes) = episodes.parse() else {
        eprintln!("EPISODES must be a number, got {episodes:?}");
        return ExitCode::from(2);
    };
    let args = harness::ExperimentArgs {
        config: Some("table1".into()),
        episodes: Some(episodes),
        threads: Some(1),
        out: Some(PathBuf::from(out)),
        quiet: true,
        ..Default::default()
    };
    match harness::experiment(&args, &harness::RoundaboutRunner) {
        Ok(_) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("{e}");
            ExitCode::FAILURE
        }
    }
}
