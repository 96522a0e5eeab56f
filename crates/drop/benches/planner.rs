//! Planner throughput: expansions per second and bytes per node on a synthetic MDP with K = 5
//! actions, for M ∈ {1, 2, 8} models. One expansion costs K × M transitions, so the time per
//! expansion should grow linearly in M.
//!
//! `cargo bench -p drop --bench planner -- --warm-up-time 1 --measurement-time 2`

use std::hint::black_box;

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use drop::{Budget, Model, Planner, PlannerConfig};
use mdp::{DeterministicMdp, Outcome};

const EXPANSIONS: usize = 200;

/// A deterministic pseudo-random MDP: the state is a 64-bit hash of the path, the reward its
/// top 53 bits as a number in [0, 1). Each model salts the hash differently.
struct Synthetic {
    salt: u64,
}

fn mix(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

impl DeterministicMdp for Synthetic {
    type State = u64;
    type Action = u8;

    fn actions(&self, _: &u64, out: &mut Vec<u8>) {
        out.extend(0..5);
    }

    fn step(&self, state: &mut u64, action: u8) -> Outcome {
        *state =
            mix(*state ^ self.salt ^ (u64::from(action) + 1).wrapping_mul(0x9e37_79b9_7f4a_7c15));
        Outcome { reward: (*state >> 11) as f64 / (1u64 << 53) as f64, terminal: false }
    }
}

fn planner(c: &mut Criterion) {
    let mut group = c.benchmark_group("plan_200_expansions_k5");
    group.throughput(Throughput::Elements(EXPANSIONS as u64));
    for m in [1usize, 2, 8] {
        let mdps: Vec<Synthetic> =
            (0..m as u64).map(|salt| Synthetic { salt: mix(salt + 1) }).collect();
        let state = 0u64;
        let models: Vec<Model<'_, Synthetic>> =
            mdps.iter().map(|mdp| Model::new(mdp, &state)).collect();
        let config = PlannerConfig::new(0.9, Budget::Expansions(EXPANSIONS));
        let mut planner = Planner::new(config).expect("valid config");
        let decision = planner.plan(&models).expect("plans");
        eprintln!(
            "M = {m}: {} nodes, depth {}, {:.1} bytes/node",
            decision.nodes,
            decision.depth,
            planner.tree_bytes() as f64 / decision.nodes as f64
        );
        group.bench_function(BenchmarkId::from_parameter(format!("M{m}")), |b| {
            b.iter(|| black_box(planner.plan(black_box(&models)).expect("plans")));
        });
    }
    group.finish();
}

criterion_group!(benches, planner);
criterion_main!(benches);
