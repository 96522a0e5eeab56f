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

mod impacts {
    use std::sync::Arc;

    use glam::DVec2;
    use serde_json::{Value, json};
    use traffic::{Behavior, Profile, RoadNetwork, Scene, SpeedGrid, Vehicle, replay_text};

    /// A vehicle state in the recording schema (`vehicle_state`), with its pending impact.
    fn state(net: &RoadNetwork, v: &Vehicle) -> Value {
        let lane = |ix| {
            let (from, to, id) = net.describe(ix);
            json!([from, to, id])
        };
        json!({
            "x": v.position.x, "y": v.position.y, "heading": v.heading, "speed": v.speed,
            "crashed": v.crashed, "lane_index": lane(v.lane),
            "target_lane_index": lane(v.target_lane), "target_speed": v.target_speed,
            "timer": v.timer, "steering": v.steering, "acceleration": v.acceleration,
            "impact": v.impact.map(|d| [d.x, d.y]),
        })
    }

    /// A 1.12.1 straight-road scene in which the second step leaves an impact pending: a fast
    /// car runs into a slow one. Returns the scene just after that step.
    fn scene_with_a_pending_impact() -> Scene {
        let net = Arc::new(RoadNetwork::straight_road(1, 1000.0, Some(30.0)));
        let mut scene = Scene::new(net.clone(), Profile::V1_12, SpeedGrid::default(), 0);
        for (x, speed) in [(20.0, 25.0), (29.0, 2.0)] {
            let v =
                Vehicle::new(&net, Profile::V1_12, DVec2::new(x, 0.0), 0.0, speed, Behavior::Idm);
            scene.push(v).expect("a vehicle of the road");
        }
        for _ in 0..30 {
            scene.act();
            scene.step(1.0 / 15.0).expect("a valid time step");
            if scene.vehicles().iter().any(|v| v.impact.is_some()) {
                return scene;
            }
        }
        panic!("no collision in 2 s")
    }

    /// The recording of `frames` frames from `start` (frame 0 = `start`), in the schema.
    fn recording(start: &Scene, frames: usize) -> Value {
        let net = start.network().clone();
        let initial: Vec<Value> = start
            .vehicles()
            .iter()
            .map(|v| {
                let mut s = state(&net, v);
                let p = &v.params;
                s["params"] = json!({
                    "class": "IDMVehicle", "DELTA": p.delta, "COMFORT_ACC_MAX": p.comfort_acc_max,
                    "COMFORT_ACC_MIN": p.comfort_acc_min, "ACC_MAX": p.acc_max,
                    "DISTANCE_WANTED": p.distance_wanted, "TIME_WANTED": p.time_wanted,
                    "POLITENESS": p.politeness,
                    "LANE_CHANGE_MIN_ACC_GAIN": p.lane_change_min_acc_gain,
                    "LANE_CHANGE_MAX_BRAKING_IMPOSED": p.lane_change_max_braking_imposed,
                    "LANE_CHANGE_DELAY": p.lane_change_delay,
                    "enable_lane_change": v.enable_lane_change,
                });
                s
            })
            .collect();
        let mut scene = start.clone();
        let mut out = Vec::new();
        for k in 0..=frames {
            if k > 0 {
                scene.act();
                scene.step(1.0 / 15.0).expect("a valid time step");
            }
            let vehicles: Vec<Value> = scene.vehicles().iter().map(|v| state(&net, v)).collect();
            out.push(json!({ "t": k as f64 / 15.0, "vehicles": vehicles }));
        }
        json!({
            "name": "pending-impact",
            "versions": { "highway-env": "1.12.1" },
            "road": [{
                "index": ["0", "1", 0], "kind": "straight", "width": 4.0, "speed_limit": 30.0,
                "start": [0.0, 0.0], "end": [1000.0, 0.0],
            }],
            "initial": initial,
            "dt": 1.0 / 15.0,
            "frames": out,
        })
    }

    #[test]
    fn a_pending_impact_round_trips_through_a_recording() {
        let start = scene_with_a_pending_impact();
        let json = recording(&start, 10);
        let text = json.to_string();
        // Parsed back: the pending impacts are the scene's, to the bit.
        let parsed = traffic::Recording::parse("impact.json", &text, None).expect("parses");
        let impacts = |s: &Scene| {
            s.vehicles()
                .iter()
                .map(|v| v.impact.map(|d| (d.x.to_bits(), d.y.to_bits())))
                .collect::<Vec<_>>()
        };
        assert_eq!(impacts(&parsed.scene), impacts(&start));
        assert!(impacts(&start).iter().any(Option::is_some));
        // Frame 0 records them too.
        let recorded: Vec<_> = parsed.frames[0].iter().map(|s| s.impact).collect();
        let expected: Vec<_> = start.vehicles().iter().map(|v| Some(v.impact)).collect();
        assert_eq!(recorded, expected);
        // The replay applies them at the first step and matches every frame exactly.
        let report = parsed.replay();
        assert!(report.passes(0.0), "{report:?}");
        assert_eq!(report.impact_mismatches, 0);

        // Without the initial impact the replay diverges at frame 1.
        let mut without = json.clone();
        for v in without["initial"].as_array_mut().expect("initial") {
            v.as_object_mut().expect("object").remove("impact");
        }
        let report = replay_text("no-impact.json", &without.to_string(), None).expect("parses");
        assert_eq!(report.first_divergent_frame, Some(1), "{report:?}");
        assert!(!report.passes(1e-6));

        // A frame that records no pending impact where the replay has one is a mismatch, and
        // frames without the key are not compared.
        let mut wrong = json.clone();
        for v in wrong["frames"][0]["vehicles"].as_array_mut().expect("vehicles") {
            v["impact"] = Value::Null;
        }
        let report = replay_text("wrong.json", &wrong.to_string(), None).expect("parses");
        assert!(report.impact_mismatches > 0 && !report.passes(1e-6), "{report:?}");
        let mut unrecorded = json;
        for f in unrecorded["frames"].as_array_mut().expect("frames") {
            for v in f["vehicles"].as_array_mut().expect("vehicles") {
                v.as_object_mut().expect("object").remove("impact");
            }
        }
        let report = replay_text("unrecorded.json", &unrecorded.to_string(), None).expect("parses");
        assert!(report.passes(0.0), "{report:?}");

        // A malformed impact names its field.
        let bad = text.replacen("\"impact\":[", "\"impact\":[\"x\",", 1);
        let e = replay_text("bad.json", &bad, None).expect_err("bad impact");
        assert!(e.to_string().contains("impact"), "{e}");
    }
}
