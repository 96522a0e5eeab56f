//! One planning decision of every agent of the built-in configs `table1` (2018 profile),
//! `table1-combined` and `irc-refine` (1.12.1) on the initial roundabout scene of episode 0. Measured figures, against rl-agents': docs/benchmarks.md, section "`harness`:
//! one planning decision per Table 1 agent, against rl-agents".

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use harness::{Agent, Episode, ExperimentConfig, RoundaboutRunner, episode_seed};

fn bench(c: &mut Criterion) {
    for name in ["table1", "table1-combined", "irc-refine"] {
        let config = ExperimentConfig::builtin(name).expect("built-in config");
        let settings = &config.experiment;
        let env =
            RoundaboutRunner::environment(settings.profile, settings.decisions).expect("valid env");
        let seed = episode_seed(settings.seed, 0);
        let scene = env.reset(seed);
        let mut group = c.benchmark_group(format!("decision-{name}"));
        for agent in &config.agents {
            let ep = Episode {
                agent,
                profile: settings.profile,
                index: 0,
                seed,
                decisions: settings.decisions,
            };
            let mut planner = Agent::new(&ep, &env).expect("valid agent");
            group.bench_function(agent.name.as_str(), |b| {
                b.iter(|| planner.decide(black_box(&scene)).expect("plans").action);
            });
        }
        group.finish();
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
