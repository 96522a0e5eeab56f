//! Criterion benchmarks of the roundabout: one decision (15 frames of act + step with the ego
//! and four linear vehicles) per profile, and a scene clone (what a planner pays per node).

use std::hint::black_box;

use criterion::{BatchSize, Criterion, criterion_group, criterion_main};
use mdp::DeterministicMdp;
use traffic::{MetaAction, Profile, Roundabout, RoundaboutConfig};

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

fn scene_clone(c: &mut Criterion) {
    let env = Roundabout::new(RoundaboutConfig::paper(Profile::V2018)).expect("valid config");
    let scene = env.reset(2);
    c.bench_function("scene_clone", |b| b.iter(|| black_box(black_box(&scene).clone())));
}

criterion_group!(benches, decision_step, scene_clone);
criterion_main!(benches);
