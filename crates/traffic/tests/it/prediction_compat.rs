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

/// Largest (absolute, relative) errors; relative to the recorded magnitude where it exceeds 1
/// (the LPV predictor's lateral bounds diverge to 1e11 m, where 1e-6 is below one ulp).
fn error(a: &StateBounds, b: &StateBounds) -> (f64, f64) {
    let pairs = [(a.x, b.x), (a.y, b.y), (a.heading, b.heading), (a.speed, b.speed)];
    let (mut abs, mut rel) = (0.0f64, 0.0f64);
    for (x, y) in pairs {
        for k in 0..2 {
            let e = (x[k] - y[k]).abs();
            abs = abs.max(e);
            rel = rel.max(e / y[k].abs().max(1.0));
        }
    }
    (abs, rel)
}

/// Replays one file; returns (intervals compared, max error).
fn replay(era: &str, name: &str, predictor: Predictor) -> (usize, (f64, f64)) {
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
    let theta = match p0.get("theta_a_i") {
        Some(a) => param_box(a, &p0["theta_b_i"]),
        None => param_box(&root["theta_a_i"], &root["theta_b_i"]),
    };
    let collision = match rec.profile {
        Profile::V2018 => CollisionTest::Reference,
        Profile::V1_12 => CollisionTest::Off,
    };
    let mut scene =
        IntervalScene::with_interval_vehicles(&rec.scene, &interval, theta, predictor, collision)
            .expect("interval scene");
    let frames = root["frames"].as_array().expect("frames");
    let (mut compared, mut worst) = (0usize, (0.0f64, 0.0f64));
    let mut check = |scene: &IntervalScene, k: usize, worst: &mut (f64, f64)| {
        let f = &frames[k];
        match rec.kind {
            RecordingKind::IntervalStraight => {
                let got = scene.bounds(interval[0]).expect("bounds");
                let e = error(&got, &bounds(&f["interval"]));
                *worst = (worst.0.max(e.0), worst.1.max(e.1));
                compared += 1;
            }
            _ => {
                for &i in &interval {
                    let got = scene.bounds(i).expect("bounds");
                    let e = error(&got, &bounds(&f["vehicles"][i]["interval"]));
                    *worst = (worst.0.max(e.0), worst.1.max(e.1));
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
        let (n, e) = replay(era, name, Predictor::Compat);
        eprintln!("compat observer {era}/{name:45} intervals {n:4} max |error| {:.2e}", e.0);
        let e = e.0;
        assert!(n > 70, "{name}: only {n} intervals compared");
        if e.is_nan() || e > TOLERANCE {
            failures.push(format!("{era}/{name}: {e:.3e}"));
        }
    }
    assert!(failures.is_empty(), "beyond {TOLERANCE}: {failures:?}");
}

/// The LPV predictor ("predictor" mode, 1.12.1 only) reproduces the four recordings (errors
/// relative to the magnitude where it exceeds 1: the lateral part diverges to ~1e11).
#[test]
fn compat_lpv_predictor_reproduces_every_predictor_recording() {
    let mut failures = Vec::new();
    for name in [
        "d_interval_follow_default_predictor.json",
        "d_interval_follow_narrow_predictor.json",
        "d_interval_free_default_predictor.json",
        "d_interval_free_narrow_predictor.json",
    ] {
        let (n, e) = replay("highway-env-1.12", name, Predictor::CompatLpv);
        eprintln!(
            "compat LPV predictor highway-env-1.12/{name:45} intervals {n:4} max |error| {:.2e}, relative {:.2e}",
            e.0, e.1
        );
        let e = e.1;
        assert!(n > 70, "{name}: only {n} intervals compared");
        if e.is_nan() || e > TOLERANCE {
            failures.push(format!("{name}: {e:.3e}"));
        }
    }
    assert!(failures.is_empty(), "beyond {TOLERANCE}: {failures:?}");
}
