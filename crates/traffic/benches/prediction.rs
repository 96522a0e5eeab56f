//! Criterion benchmarks of the interval predictor on the roundabout (ego plus four linear
//! vehicles): one frame and one decision (15 frames) of the interval scene, with the sound
//! predictor and the compatibility observer, against the same steps of the point scene; and
//! one decision of a refined state (every vehicle's box split in two, 1 + 2n scenes).

use std::hint::black_box;

use criterion::{BatchSize, Criterion, criterion_group, criterion_main};
use mdp::DeterministicMdp;
use traffic::{
    DT, IntervalRoundabout, MetaAction, ParamBox, Predictor, Profile, Roundabout, RoundaboutConfig,
};

fn steps(c: &mut Criterion) {
    for profile in Profile::ALL {
        let env = Roundabout::new(RoundaboutConfig::paper(profile)).expect("valid config");
        let scene = env.reset(2);
        let name = profile.name();
        c.bench_function(&format!("point_frame_{name}"), |b| {
            b.iter_batched_ref(
                || scene.clone(),
                |s| {
                    s.act();
                    s.step(black_box(DT)).expect("a valid time step");
                },
                BatchSize::SmallInput,
            );
        });
        c.bench_function(&format!("point_decision_{name}"), |b| {
            b.iter_batched_ref(
                || scene.clone(),
                |s| black_box(env.step(s, black_box(MetaAction::Idle))),
                BatchSize::SmallInput,
            );
        });
        for (label, predictor) in [("sound", Predictor::Sound), ("compat", Predictor::Compat)] {
            let mdp = match predictor {
                Predictor::Sound => {
                    IntervalRoundabout::sound(env.clone(), ParamBox::nominal(profile))
                }
                _ => IntervalRoundabout::authors(env.clone(), ParamBox::nominal(profile)),
            }
            .expect("valid box");
            let state = mdp.interval_state(&scene).expect("interval state");
            c.bench_function(&format!("interval_{label}_frame_{name}"), |b| {
                b.iter_batched_ref(
                    || state.clone(),
                    |s| s.step_frame(black_box(DT)),
                    BatchSize::SmallInput,
                );
            });
            c.bench_function(&format!("interval_{label}_decision_{name}"), |b| {
                b.iter_batched_ref(
                    || state.clone(),
                    |s| black_box(mdp.predict(s, black_box(MetaAction::Idle))),
                    BatchSize::SmallInput,
                );
            });
        }
        let mdp =
            IntervalRoundabout::sound(env.clone(), ParamBox::nominal(profile)).expect("valid box");
        let mut refined = mdp.refined_state(&scene).expect("refined state");
        refined.refine_every_vehicle(1, 64).expect("refines");
        c.bench_function(&format!("interval_refined_decision_{name}"), |b| {
            b.iter_batched_ref(
                || refined.clone(),
                |s| black_box(mdp.predict_refined(s, black_box(MetaAction::Idle))),
                BatchSize::SmallInput,
            );
        });
    }
}

criterion_group!(benches, steps);
criterion_main!(benches);
