//! Shared helpers: a fake deterministic runner, a runner that "dies" after k episodes, unique
//! temporary folders that remove themselves, and small configs.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

use harness::{
    Episode, EpisodeOutcome, EpisodeRecord, EpisodeRunner, ExperimentConfig, Progress, RunOptions,
    Shard, read_records, splitmix64,
};

/// A deterministic runner: the rewards depend on the seed, the decision and the agent's γ;
/// about one episode in four crashes at its third decision.
pub(crate) struct FakeRunner;

impl FakeRunner {
    pub(crate) fn outcome(ep: &Episode<'_>) -> EpisodeOutcome {
        let key = ep.seed ^ ep.agent.gamma.to_bits() ^ ep.agent.budget.expansions();
        let crashed = splitmix64(key).is_multiple_of(4);
        let n = if crashed { ep.decisions.min(3) } else { ep.decisions };
        let rewards = (0..n as u64)
            .map(|d| {
                let u = (splitmix64(key.wrapping_add(d + 1)) >> 11) as f64 / (1u64 << 53) as f64;
                0.5 + 0.5 * u * ep.agent.gamma
            })
            .collect();
        EpisodeOutcome { rewards, crashed, planning_seconds: 0.001 * (1 + ep.index % 3) as f64 }
    }
}

impl EpisodeRunner for FakeRunner {
    type Error = std::io::Error;

    fn run(&self, ep: &Episode<'_>) -> Result<EpisodeOutcome, std::io::Error> {
        Ok(Self::outcome(ep))
    }
}

/// The fake runner, failing every call after the first `limit` (a simulated kill).
pub(crate) struct DyingRunner {
    pub(crate) limit: usize,
    pub(crate) calls: AtomicUsize,
}

impl EpisodeRunner for DyingRunner {
    type Error = std::io::Error;

    fn run(&self, ep: &Episode<'_>) -> Result<EpisodeOutcome, std::io::Error> {
        if self.calls.fetch_add(1, Ordering::SeqCst) >= self.limit {
            return Err(std::io::Error::other("killed"));
        }
        Ok(FakeRunner::outcome(ep))
    }
}

/// A unique temporary folder, removed with its contents when the guard is dropped (also when
/// the test fails and unwinds). Dereferences to its path.
pub(crate) struct TempDir(PathBuf);

impl std::ops::Deref for TempDir {
    type Target = Path;

    fn deref(&self) -> &Path {
        &self.0
    }
}

impl AsRef<Path> for TempDir {
    fn as_ref(&self) -> &Path {
        &self.0
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// A fresh, empty, unique temporary folder (not created: the code under test creates it), removed
/// when the returned guard is dropped.
pub(crate) fn temp_dir(name: &str) -> TempDir {
    static COUNTER: AtomicUsize = AtomicUsize::new(0);
    let n = COUNTER.fetch_add(1, Ordering::SeqCst);
    let dir = std::env::temp_dir().join(format!("harness-it-{}-{name}-{n}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    TempDir(dir)
}

pub(crate) fn options(threads: usize) -> RunOptions {
    RunOptions { threads, shard: Shard::ALL, progress: Progress::Hidden }
}

/// A small experiment: three agents, `episodes` episodes of 5 decisions.
pub(crate) fn small_config(episodes: u64) -> ExperimentConfig {
    let text = format!(
        r#"
[experiment]
name = "small"
episodes = {episodes}
seed = 7
profile = "v2018"
decisions = 5

[[agent]]
name = "Oracle"
planner = "opd"
models = "true"
budget = 75
gamma = 0.9
paper = {{ worst = 9.83, mean = 10.84, std = 0.16 }}

[[agent]]
name = "Nominal, random \"routes\""
planner = "opd"
models = "random-routes"
budget = 10
budget_unit = "expansions"
gamma = 0.8

[[agent]]
name = "DROP"
planner = "drop"
models = "route-branches"
budget = 50
gamma = 0.9
profile = "v1.12"
"#
    );
    ExperimentConfig::from_toml_str(&text, "small.toml").expect("the small config is valid")
}

/// The records of a folder, sorted by (agent, episode).
pub(crate) fn sorted_records(dir: &Path) -> Vec<EpisodeRecord> {
    let mut r = read_records(&dir.join("records.jsonl")).expect("records parse");
    r.sort_by(|a, b| (&a.agent, a.episode).cmp(&(&b.agent, b.episode)));
    r
}

pub(crate) fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}
