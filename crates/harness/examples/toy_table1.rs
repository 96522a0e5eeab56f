//! Runs the built-in Table 1 config with a toy runner (returns drawn from the seed, crashes for
//! the nominal agents now and then) to show the outputs: `cargo run -p harness --example
//! toy_table1 -- OUT_DIR [MS_PER_EPISODE]` (a delay per episode shows the progress bar).

use harness::{Episode, EpisodeOutcome, ExperimentConfig, RunOptions, run_experiment, splitmix64};

fn toy(ep: &Episode<'_>, delay_ms: u64) -> Result<EpisodeOutcome, std::io::Error> {
    std::thread::sleep(std::time::Duration::from_millis(delay_ms));
    let u = |k: u64| (splitmix64(ep.seed ^ k) >> 11) as f64 / (1u64 << 53) as f64;
    let nominal = ep.agent.gamma < 0.85;
    let crash_at = (nominal && u(1) < 0.12).then(|| 1 + (u(2) * 8.0) as usize);
    let n = crash_at.map_or(ep.decisions, |c| c.min(ep.decisions));
    let rewards = (0..n as u64).map(|d| 0.9 + 0.1 * u(10 + d)).collect();
    Ok(EpisodeOutcome { rewards, crashed: crash_at.is_some(), planning_seconds: 0.002 * n as f64 })
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = std::env::args().nth(1).unwrap_or_else(|| "target/toy-table1".into());
    let delay_ms: u64 = std::env::args().nth(2).map_or(Ok(0), |s| s.parse())?;
    let config = ExperimentConfig::builtin("table1")?;
    let runner = |ep: &Episode<'_>| toy(ep, delay_ms);
    let report = run_experiment(&config, &runner, out.as_ref(), &RunOptions::default())?;
    println!("{}", report.status());
    if let Some(summary) = &report.summary {
        print!("{}", summary.format_table());
    }
    Ok(())
}
