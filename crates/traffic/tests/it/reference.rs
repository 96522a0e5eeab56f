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
        assert_eq!(
            r.frames, r.recorded_frames,
            "{}: not every recorded frame was compared",
            r.file
        );
        assert_eq!(
            r.rewards, r.recorded_rewards,
            "{}: not every recorded reward was compared",
            r.file
        );
        if !r.passes(TOLERANCE) {
            failures.push(r.file.clone());
        }
    }
    assert!(failures.is_empty(), "recordings beyond {TOLERANCE}: {failures:?}");
}

#[test]
fn a_replay_that_stops_early_does_not_pass() {
    // Cut the action sequence of a roundabout recording to one decision: the frames after it
    // are never simulated, and the report must say so instead of passing.
    let path = data_dir().join("highway-env-2018/c_roundabout_idm_seed2.json");
    let text = std::fs::read_to_string(&path).expect("readable");
    let mut json: serde_json::Value = serde_json::from_str(&text).expect("JSON");
    let steps = json["steps"].as_array_mut().expect("steps");
    steps.truncate(1);
    let r = replay_text("cut", &json.to_string(), None).expect("parses");
    assert!(r.frames < r.recorded_frames, "{} of {}", r.frames, r.recorded_frames);
    assert!(!r.passes(TOLERANCE));
    // A non-integral frame count is a bad field, not a silent truncation.
    json["frames_per_policy_step"] = serde_json::json!(1.5);
    let err = replay_text("cut", &json.to_string(), None).expect_err("refused");
    assert!(err.to_string().contains("frames_per_policy_step"), "{err}");
}

#[test]
fn a_circular_lane_with_a_huge_phase_replays_promptly() {
    // A roundabout recording whose first circular lane is stretched to an absurd end phase: the
    // replay is still an ordinary, quick run, not a hang.
    let path = data_dir().join("highway-env-2018/c_roundabout_idm_seed2.json");
    let text = std::fs::read_to_string(&path).expect("readable");
    for end_phase in [1e8, 1e300] {
        let mut json: serde_json::Value = serde_json::from_str(&text).expect("JSON");
        let lane = json["road"]
            .as_array_mut()
            .expect("road")
            .iter_mut()
            .find(|l| l["kind"] == "circular")
            .expect("a circular lane");
        lane["end_phase"] = serde_json::json!(end_phase);
        lane.as_object_mut().expect("object").remove("length");
        let started = std::time::Instant::now();
        let result = replay_text("huge-phase", &json.to_string(), None);
        let took = started.elapsed();
        assert!(took.as_secs_f64() < 1.0, "end_phase {end_phase}: {took:?}, {result:?}");
    }
}
