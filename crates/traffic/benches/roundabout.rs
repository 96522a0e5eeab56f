//! Criterion benchmarks of the roundabout: one decision (15 frames of act + step with the ego
//! and four linear vehicles) per profile, its two halves (one frame's `act` and `step`), and a
//! scene clone (what a planner pays per node).

use std::hint::black_box;

use criterion::{BatchSize, Criterion, criterion_group, criterion_main};
use mdp::DeterministicMdp;
use traffic::{MetaAction, Profile, Roundabout, RoundaboutConfig, Scene};

fn decision_step(c: &mut Criterion) {
    for profile in Profile::ALL {
        let env = Roundabout::new(RoundaboutConfig::paper(profile)).expect("valid config");
        let scene = env.reset(2);
        c.bench_function(&format!("roundabout_decision_step_{}", profile.name()), |b| {
            b.iter_batched_ref(
                || scene.clone(),
                |s| black_box(env.step(s, black_box(MetaAction::Idle))),
                BatchSize::SmallInput,
            );
        });
    }
}

fn frame_parts(c: &mut Criterion) {
    for profile in Profile::ALL {
        let env = Roundabout::new(RoundaboutConfig::paper(profile)).expect("valid config");
        let scene = env.reset(2);
        c.bench_function(&format!("frame_act_{}", profile.name()), |b| {
            b.iter_batched_ref(|| scene.clone(), Scene::act, BatchSize::SmallInput);
        });
        c.bench_function(&format!("frame_step_{}", profile.name()), |b| {
            b.iter_batched_ref(
                || scene.clone(),
                |s| s.step(black_box(traffic::DT)),
                BatchSize::SmallInput,
            );
        });
    }
}

fn scene_clone(c: &mut Criterion) {
    let env = Roundabout::new(RoundaboutConfig::paper(Profile::V2018)).expect("valid config");
    let scene = env.reset(2);
    c.bench_function("scene_clone", |b| b.iter(|| black_box(black_box(&scene).clone())));
}

criterion_group!(benches, decision_step, frame_parts, scene_clone);
criterion_main!(benches);
