//! The compatibility observer reproduces highway-env's stored interval bounds (as recorded,
//! possibly inverted) in every "partial" `d_interval_*` recording of both profiles.

use serde_json::Value;
use traffic::{
    CollisionTest, IntervalScene, LinearParams, ParamBox, Predictor, Profile, Recording,
    RecordingKind, StateBounds,
};

use super::data_dir;

const TOLERANCE: f64 = 1e-6;

fn pair(v: &Value) -> [f64; 2] {
    let a = v.as_array().expect("pair");
    [a[0].as_f64().expect("number"), a[1].as_f64().expect("number")]
}

fn bounds(v: &Value) -> StateBounds {
    StateBounds {
        x: pair(&v["x"]),
        y: pair(&v["y"]),
        heading: pair(&v["heading"]),
        speed: pair(&v["speed"]),
    }
}

fn param_box(a: &Value, b: &Value) -> ParamBox {
    let row = |v: &Value| -> Vec<f64> {
        v.as_array().expect("row").iter().map(|x| x.as_f64().expect("number")).collect()
    };
    let (alo, ahi, blo, bhi) = (row(&a[0]), row(&a[1]), row(&b[0]), row(&b[1]));
    ParamBox {
        lo: LinearParams { theta_a: [alo[0], alo[1], alo[2]], theta_b: [blo[0], blo[1]] },
        hi: LinearParams { theta_a: [ahi[0], ahi[1], ahi[2]], theta_b: [bhi[0], bhi[1]] },
    }
}

fn error(a: &StateBounds, b: &StateBounds) -> f64 {
    let d = |x: [f64; 2], y: [f64; 2]| (x[0] - y[0]).abs().max((x[1] - y[1]).abs());
    d(a.x, b.x).max(d(a.y, b.y)).max(d(a.heading, b.heading)).max(d(a.speed, b.speed))
}

/// Replays one file; returns (intervals compared, max error).
fn replay(era: &str, name: &str) -> (usize, f64) {
    let path = data_dir().join(era).join(name);
    let text = std::fs::read_to_string(&path).expect("recording");
    let root: Value = serde_json::from_str(&text).expect("json");
    let rec = Recording::parse(name, &text, None).expect("parse");
    let initial = root["initial"].as_array().expect("initial");
    let interval: Vec<usize> = initial
        .iter()
        .enumerate()
        .filter(|(_, v)| v["params"]["class"] == "IntervalVehicle")
        .map(|(i, _)| i)
        .collect();
    assert!(!interval.is_empty(), "{name}: no interval vehicle");
    let p0 = &initial[interval[0]]["params"];
    let theta = param_box(&p0["theta_a_i"], &p0["theta_b_i"]);
    let collision = match rec.profile {
        Profile::V2018 => CollisionTest::Reference,
        Profile::V1_12 => CollisionTest::Off,
    };
    let mut scene = IntervalScene::with_interval_vehicles(
        &rec.scene,
        &interval,
        theta,
        Predictor::Compat,
        collision,
    )
    .expect("interval scene");
    let frames = root["frames"].as_array().expect("frames");
    let (mut compared, mut worst) = (0usize, 0.0f64);
    let mut check = |scene: &IntervalScene, k: usize, worst: &mut f64| {
        let f = &frames[k];
        match rec.kind {
            RecordingKind::IntervalStraight => {
                let got = scene.bounds(interval[0]).expect("bounds");
                *worst = worst.max(error(&got, &bounds(&f["interval"])));
                compared += 1;
            }
            _ => {
                for &i in &interval {
                    let got = scene.bounds(i).expect("bounds");
                    *worst = worst.max(error(&got, &bounds(&f["vehicles"][i]["interval"])));
                    compared += 1;
                }
            }
        }
    };
    check(&scene, 0, &mut worst);
    match rec.kind {
        RecordingKind::IntervalStraight => {
            for k in 1..frames.len() {
                scene.step_frame(rec.dt);
                check(&scene, k, &mut worst);
            }
        }
        _ => {
            let mut k = 1;
            for &a in &rec.actions {
                scene.step_decision_with(a, rec.frames_per_decision, rec.dt, rec.duration, |s| {
                    check(s, k, &mut worst);
                    k += 1;
                });
            }
            assert_eq!(k, frames.len(), "{name}: every frame replayed");
        }
    }
    (compared, worst)
}

#[test]
fn compat_observer_reproduces_every_partial_recording() {
    let files = [
        ("highway-env-1.12", "d_interval_follow_default_partial.json"),
        ("highway-env-1.12", "d_interval_follow_narrow_partial.json"),
        ("highway-env-1.12", "d_interval_free_default_partial.json"),
        ("highway-env-1.12", "d_interval_free_narrow_partial.json"),
        ("highway-env-1.12", "d_interval_roundabout_seed2.json"),
        ("highway-env-2018", "d_interval_follow_default_partial.json"),
        ("highway-env-2018", "d_interval_free_default_partial.json"),
        ("highway-env-2018", "d_interval_roundabout_seed2.json"),
    ];
    let mut failures = Vec::new();
    for (era, name) in files {
        let (n, e) = replay(era, name);
        eprintln!("compat observer {era}/{name:45} intervals {n:4} max error {e:.2e}");
        assert!(n > 70, "{name}: only {n} intervals compared");
        if e.is_nan() || e > TOLERANCE {
            failures.push(format!("{era}/{name}: {e:.3e}"));
        }
    }
    assert!(failures.is_empty(), "beyond {TOLERANCE}: {failures:?}");
}
