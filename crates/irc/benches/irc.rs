//! IRC on the uncertain-gain toy: one surrogate evaluation (horizon 10), one optimistic search
//! at the authors' IRC budget (75 → 15 expansions with 5 actions; here 3 actions, 15 expansions)
//! and one cross-entropy search.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use interval::Interval;
use irc::toy::{Push, UncertainGain};
use irc::{
    ActionSequence, CemConfig, CrossEntropy, HullPolicy, OptimisticSearch, PolicyFamily,
    PolicySearch, SurrogateConfig, evaluate_into,
};

struct Constant;

impl PolicyFamily<UncertainGain> for Constant {
    fn dim(&self) -> usize {
        1
    }

    fn act(&self, params: &[f64], _hull: &Interval, _t: usize) -> Push {
        if params[0] > 0.0 { Push::Forward } else { Push::Hold }
    }
}

fn benches(c: &mut Criterion) {
    let system = UncertainGain::new(0.8, 1.2, 3.0, 2.0).expect("valid");
    let start = Interval::point(0.0).expect("finite");
    let config = SurrogateConfig::new(0.9, 10).expect("valid");
    let seq = ActionSequence::new(vec![Push::Forward; 10]).expect("non-empty");
    let mut scratch = Vec::with_capacity(10);
    c.bench_function("irc/toy_surrogate_h10", |b| {
        b.iter(|| {
            evaluate_into(&system, black_box(&start), &seq, config, &mut scratch).expect("ok")
        });
    });
    let mut opd = OptimisticSearch::new(0.9, 15).expect("valid");
    c.bench_function("irc/toy_optimistic_15_expansions", |b| {
        b.iter(|| opd.search(&system, black_box(&start)).expect("plans"));
    });
    let cem_config = CemConfig {
        population: 16,
        elites: 4,
        iterations: 4,
        initial_mean: vec![0.0],
        initial_std: vec![1.0],
        min_std: 0.01,
        seed: 3,
    };
    let mut cem = CrossEntropy::new(Constant, 1, cem_config, config).expect("valid");
    c.bench_function("irc/toy_cem_64_policies", |b| {
        b.iter(|| cem.search(&system, black_box(&start)).expect("searches"));
    });
    // Keep the HullPolicy impl of sequences exercised as a policy object.
    let _: &dyn HullPolicy<UncertainGain> = &seq;
}

criterion_group!(irc_benches, benches);
criterion_main!(irc_benches);
