//! The gym env against highway-env 1.12.1's recorded roundabout episodes: from each recording's
//! initial scene, its action sequence gives the recorded observations (float32), rewards and
//! terminated / truncated flags.

use harness::{GymConfig, GymEnv};
use serde_json::Value;
use traffic::{OtherVehicles, Recording};

const FILES: [&str; 4] = [
    "c_roundabout_idm_seed0_crash.json",
    "c_roundabout_idm_seed2_default.json",
    "c_roundabout_idm_seed2_long.json",
    "c_roundabout_linear_seed2_long.json",
];

fn path(file: &str) -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../traffic/tests/data/reference/highway-env-1.12")
        .join(file)
}

fn observation(v: &Value) -> Vec<f64> {
    let rows = v.as_array().expect("rows");
    rows.iter()
        .flat_map(|r| r.as_array().expect("row").iter().map(|x| x.as_f64().expect("number")))
        .collect()
}

#[test]
fn recorded_episodes_replay_through_the_env() {
    let mut compared = 0;
    for file in FILES {
        let text = std::fs::read_to_string(path(file)).expect("shipped recording");
        let json: Value = serde_json::from_str(&text).expect("json");
        let recording = Recording::parse(file, &text, None).expect("parses");
        let config = &json["config"];
        let other =
            if config["other_vehicles_type"].as_str().is_some_and(|s| s.ends_with("LinearVehicle"))
            {
                OtherVehicles::Linear
            } else {
                OtherVehicles::Idm
            };
        let duration = u32::try_from(config["duration"].as_u64().expect("duration")).expect("fits");
        let mut env =
            GymEnv::new(GymConfig { other_vehicles: other, duration, ..GymConfig::default() })
                .expect("config");
        let first = env.reset_to(recording.scene.clone()).expect("valid scene").to_vec();
        let expected = observation(&json["initial_observation"]);
        for (a, b) in first.iter().zip(&expected) {
            assert!((f64::from(*a) - b).abs() <= 1e-6, "{file}: initial {a} vs {b}");
        }
        for step in json["steps"].as_array().expect("steps") {
            let action = step["action"].as_i64().expect("action");
            let out = env.step(action).expect("in the episode");
            let k = step["policy_step"].as_u64().unwrap_or(0);
            let reward = step["reward"].as_f64().expect("reward");
            assert!(
                (out.reward - reward).abs() <= 1e-9,
                "{file} step {k}: reward {} vs {reward}",
                out.reward
            );
            assert_eq!(
                out.terminated,
                step["terminated"].as_bool().expect("flag"),
                "{file} step {k}"
            );
            assert_eq!(
                out.truncated,
                step["truncated"].as_bool().expect("flag"),
                "{file} step {k}"
            );
            let info = &step["info_rewards"];
            assert_eq!(
                out.info.rewards.collision,
                info["collision_reward"].as_bool().expect("flag")
            );
            assert_eq!(out.info.rewards.on_road, info["on_road_reward"].as_bool().expect("flag"));
            assert!(
                (out.info.rewards.high_speed - info["high_speed_reward"].as_f64().expect("x"))
                    .abs()
                    < 1e-15
            );
            let expected = observation(&step["observation"]);
            assert_eq!(env.observation().len(), expected.len());
            for (i, (a, b)) in env.observation().iter().zip(&expected).enumerate() {
                assert!((f64::from(*a) - b).abs() <= 1e-6, "{file} step {k} value {i}: {a} vs {b}");
            }
            compared += 1;
        }
        assert!(env.is_over(), "{file}: the recording ends with the episode");
    }
    assert!(compared >= 80, "{compared} steps compared");
}
