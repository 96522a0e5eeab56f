//! The gym env's hot paths: one decision step (15 frames, reward, observation) from a fresh
//! reset, the Kinematics observation alone, and one `rgb_array` picture, in both profiles.
//! Measured figures: docs/benchmarks.md, section "The gym env (Rust side)".

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use harness::{GymConfig, GymEnv};
use traffic::{KinematicsConfig, Profile, observe};

fn bench(c: &mut Criterion) {
    for (profile, name) in [(Profile::V1_12, "1.12.1"), (Profile::V2018, "2018")] {
        let mut group = c.benchmark_group(format!("gym-{name}"));
        let mut env = GymEnv::new(GymConfig { profile, ..GymConfig::default() }).expect("config");
        env.reset(2);
        let start = env.clone();
        group.bench_function("step (one decision)", |b| {
            b.iter_batched_ref(
                || start.clone(),
                |env| env.step(black_box(1)).expect("in the episode").reward,
                criterion::BatchSize::SmallInput,
            );
        });
        let scene = start.scene().expect("reset").clone();
        let config = KinematicsConfig::roundabout();
        let ranges = config.features_range.clone().unwrap_or_default();
        let (mut scratch, mut out) = (Vec::new(), Vec::new());
        group.bench_function("observation", |b| {
            b.iter(|| {
                observe(black_box(&scene), &config, &ranges, &mut scratch, &mut out);
                out[1]
            });
        });
        group.bench_function("render 600x600", |b| b.iter(|| start.render().len()));
        group.finish();
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
