//! Every recording in `tests/data/reference` (copied from the highway-env reference set) replays
//! within 1e-6 on every state component of every frame, with identical crash flags, lane indices
//! and rewards.

use std::path::PathBuf;

use traffic::{ReplayReport, replay_text};

use super::data_dir;

const TOLERANCE: f64 = 1e-6;

fn files() -> Vec<PathBuf> {
    let mut out = Vec::new();
    for era in ["highway-env-2018", "highway-env-1.12"] {
        let dir = data_dir().join(era);
        let mut v: Vec<PathBuf> = std::fs::read_dir(&dir)
            .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
            .filter_map(Result::ok)
            .map(|e| e.path())
            .filter(|p| p.extension().is_some_and(|x| x == "json"))
            .collect();
        v.sort();
        out.extend(v);
    }
    out
}

fn replay(path: &PathBuf) -> ReplayReport {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let name = path.strip_prefix(data_dir()).unwrap_or(path).display().to_string();
    replay_text(&name, &text, None).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn every_reference_recording_replays_within_tolerance() {
    let files = files();
    assert_eq!(files.len(), 29, "the reference set has 29 recordings");
    let mut failures = Vec::new();
    for path in &files {
        let r = replay(path);
        eprintln!(
            "{:55} frames {:4} max|dx| {:.2e} |dy| {:.2e} |dpsi| {:.2e} |dv| {:.2e} lanes {} crashes {} reward {:.2e} first {:?}",
            r.file,
            r.frames,
            r.max_error.x,
            r.max_error.y,
            r.max_error.heading,
            r.max_error.speed,
            r.lane_mismatches,
            r.crash_mismatches,
            r.max_reward_error,
            r.first_divergent_frame
        );
        assert!(r.frames > 1, "{}: no frames compared", r.file);
        if !r.passes(TOLERANCE) {
            failures.push(r.file.clone());
        }
    }
    assert!(failures.is_empty(), "recordings beyond {TOLERANCE}: {failures:?}");
}
