//! End-to-end: the Table 1 experiment with the real roundabout agents, as `cargo xtask
//! experiment` runs it.
//!
//! * The outputs follow their schema, and the records and summaries are identical whatever the
//!   number of threads.
//! * A run killed with SIGKILL midway resumes from its JSONL with no episode lost or duplicated,
//!   and ends with the same records as an uninterrupted run.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use harness::{
    EpisodeRecord, ExperimentArgs, RECORDS_FILE, RoundaboutRunner, SUMMARY_FILES, read_records,
};

/// A fresh, empty folder under the system's temp dir.
fn scratch(name: &str) -> PathBuf {
    let dir =
        std::env::temp_dir().join(format!("robust-control-e2e-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn args(out: &Path, episodes: u64, threads: usize) -> ExperimentArgs {
    ExperimentArgs {
        config: Some("table1".into()),
        episodes: Some(episodes),
        threads: Some(threads),
        out: Some(out.to_path_buf()),
        quiet: true,
        ..Default::default()
    }
}

/// The records keyed by (agent, episode), outcomes only (planning times differ run to run).
fn outcomes(dir: &Path) -> BTreeMap<(String, u64), (u64, Vec<u64>, bool)> {
    let records: Vec<EpisodeRecord> = read_records(&dir.join(RECORDS_FILE)).expect("records parse");
    let n = records.len();
    let map: BTreeMap<_, _> = records
        .into_iter()
        .map(|r| {
            let rewards = r.rewards.iter().map(|x| x.to_bits()).collect();
            ((r.agent, r.episode), (r.seed, rewards, r.crashed))
        })
        .collect();
    assert_eq!(map.len(), n, "duplicate (agent, episode) records in {}", dir.display());
    map
}

#[test]
fn table1_outputs_are_complete_and_identical_across_thread_counts() {
    let (one, two) = (scratch("threads-1"), scratch("threads-2"));
    let a = harness::experiment(&args(&one, 4, 1), &RoundaboutRunner).expect("runs");
    let b = harness::experiment(&args(&two, 4, 2), &RoundaboutRunner).expect("runs");
    assert_eq!((a.expected, a.recorded, b.recorded), (24, 24, 24));
    assert!(a.summary.is_some() && b.summary.is_some(), "complete runs have a summary");
    assert_eq!(outcomes(&one), outcomes(&two));
    // Every JSONL line has the documented fields.
    let text = std::fs::read_to_string(one.join(RECORDS_FILE)).expect("readable");
    for line in text.lines() {
        let v: serde_json::Value = serde_json::from_str(line).expect("one JSON object per line");
        for key in [
            "agent",
            "episode",
            "seed",
            "fingerprint",
            "return",
            "crashed",
            "decisions",
            "time_s",
            "rewards",
        ] {
            assert!(v.get(key).is_some(), "record lacks `{key}`: {line}");
        }
        let rewards = v["rewards"].as_array().expect("array");
        assert_eq!(v["decisions"].as_u64(), Some(rewards.len() as u64));
        assert!(rewards.iter().all(|r| r.as_f64().is_some_and(|r| (0.0..=1.0).contains(&r))));
    }
    for file in SUMMARY_FILES {
        assert!(one.join(file).is_file(), "missing {file}");
    }
    // The summaries agree up to the timing column.
    let summary = |dir: &Path| {
        let v: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(dir.join("summary.json")).expect("readable"),
        )
        .expect("JSON");
        let mut v = v;
        strip_times(&mut v);
        v
    };
    assert_eq!(summary(&one), summary(&two));
    let _ = std::fs::remove_dir_all(&one);
    let _ = std::fs::remove_dir_all(&two);
}

/// Removes every timing field from a summary (they measure the machine, not the result).
fn strip_times(v: &mut serde_json::Value) {
    match v {
        serde_json::Value::Object(map) => {
            map.retain(|k, _| !k.contains("time") && !k.contains("ms") && !k.contains("seconds"));
            map.values_mut().for_each(strip_times);
        }
        serde_json::Value::Array(items) => items.iter_mut().for_each(strip_times),
        _ => {}
    }
}

#[test]
fn a_run_killed_midway_resumes_without_losing_or_duplicating_episodes() {
    let episodes = 40;
    let total = 6 * episodes as usize;
    let killed = scratch("killed");
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_experiment-child"))
        .arg(&killed)
        .arg(episodes.to_string())
        .spawn()
        .expect("child starts");
    // Wait until a part of the run is on disk, then SIGKILL the child (Child::kill on Unix).
    let records = killed.join(RECORDS_FILE);
    let started = Instant::now();
    let lines = || std::fs::read_to_string(&records).map(|t| t.lines().count()).unwrap_or(0);
    while lines() < 10 {
        assert!(started.elapsed() < Duration::from_secs(120), "the child wrote no records");
        assert!(child.try_wait().expect("waitable").is_none(), "the child ended before the kill");
        std::thread::sleep(Duration::from_millis(5));
    }
    child.kill().expect("SIGKILL");
    child.wait().expect("reaped");
    let before = lines();
    assert!(before < total, "the child finished ({before} records) before it was killed");
    assert!(!killed.join("summary.json").exists(), "an interrupted run must not look complete");

    // Resume in-process, and compare with an uninterrupted run.
    let resumed =
        harness::experiment(&args(&killed, episodes, 2), &RoundaboutRunner).expect("resumes");
    assert_eq!(resumed.recorded, total);
    assert!(resumed.reused >= before.saturating_sub(1), "resume redid recorded episodes");
    let fresh = scratch("fresh");
    harness::experiment(&args(&fresh, episodes, 2), &RoundaboutRunner).expect("runs");
    let (k, f) = (outcomes(&killed), outcomes(&fresh));
    assert_eq!(k.len(), total);
    assert_eq!(k, f, "the resumed run differs from an uninterrupted one");
    let _ = std::fs::remove_dir_all(&killed);
    let _ = std::fs::remove_dir_all(&fresh);
}
