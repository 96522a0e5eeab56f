//! Benchmarks of the harness's own computations: the Student t quantile and the summary of a
//! 500-episode run (what `cargo xtask experiment` adds on top of the episodes themselves).

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use harness::{EpisodeRecord, ExperimentConfig, Summary, episode_seed, student_t_quantile};

fn records(config: &ExperimentConfig) -> Vec<EpisodeRecord> {
    let mut out = Vec::new();
    for agent in &config.agents {
        for i in 0..config.experiment.episodes {
            let seed = episode_seed(config.experiment.seed, i);
            let rewards: Vec<f64> = (0..11).map(|d| ((seed >> d) & 0xff) as f64 / 255.0).collect();
            out.push(EpisodeRecord {
                agent: agent.name.clone(),
                episode: i,
                fingerprint: config.fingerprint(),
                seed,
                total_return: rewards.iter().sum(),
                crashed: seed.is_multiple_of(7),
                decisions: rewards.len(),
                planning_seconds: 1.0,
                rewards,
            });
        }
    }
    out
}

fn bench(c: &mut Criterion) {
    c.bench_function("student_t_quantile(0.975, 99)", |b| {
        b.iter(|| student_t_quantile(black_box(0.975), black_box(99.0)));
    });
    let config = ExperimentConfig::builtin("table1").expect("built-in config parses");
    let recs = records(&config);
    c.bench_function("summary of 5 agents x 100 episodes", |b| {
        b.iter(|| Summary::from_records(&config, black_box(&recs)).map(|s| s.agents.len()));
    });
    c.bench_function("returns.svg of 5 agents x 100 episodes", |b| {
        b.iter(|| harness::returns_svg(&config, black_box(&recs)).len());
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
