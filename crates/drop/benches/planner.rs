//! Planner throughput: expansions per second and bytes per node on a synthetic MDP with K = 5
//! actions, for M ∈ {1, 2, 8} models. One expansion costs K × M transitions, so the time per
//! expansion should grow linearly in M.
//!
//! `cargo bench -p drop --bench planner -- --warm-up-time 1 --measurement-time 2`
//!
//! 200 expansions (1,001 nodes) per decision. Measured figures: docs/benchmarks.md, section
//! "`drop`: time per expansion and bytes per node".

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

/// A costlier model, closer to a traffic scene: a 256-byte state (32 numbers) integrated
/// through 15 sub-steps per transition.
struct Heavy {
    salt: u64,
}

impl DeterministicMdp for Heavy {
    type State = [f64; 32];
    type Action = u8;

    fn actions(&self, _: &[f64; 32], out: &mut Vec<u8>) {
        out.extend(0..5);
    }

    fn step(&self, state: &mut [f64; 32], action: u8) -> Outcome {
        let push = f64::from(action) * 0.1 + (self.salt % 7) as f64 * 0.01;
        for _ in 0..15 {
            for i in 0..32 {
                let next = state[(i + 1) % 32];
                state[i] = 0.9 * state[i] + 0.1 * next.sin() + push;
            }
        }
        Outcome { reward: 0.5 + 0.5 * state[0].tanh(), terminal: false }
    }
}

fn planner(c: &mut Criterion) {
    bench_models(c, "plan_200_expansions_k5", 0u64, |salt| Synthetic { salt: mix(salt + 1) });
    bench_models(c, "plan_200_expansions_k5_heavy", [0.0; 32], |salt| Heavy { salt });
}

fn bench_models<P, F>(c: &mut Criterion, name: &str, state: P::State, make: F)
where
    P: DeterministicMdp,
    F: Fn(u64) -> P,
{
    let mut group = c.benchmark_group(name);
    group.throughput(Throughput::Elements(EXPANSIONS as u64));
    for m in [1usize, 2, 8] {
        let mdps: Vec<P> = (0..m as u64).map(&make).collect();
        let models: Vec<Model<'_, P>> = mdps.iter().map(|mdp| Model::new(mdp, &state)).collect();
        let config = PlannerConfig::new(0.9, Budget::Expansions(EXPANSIONS));
        let mut planner = Planner::new(config).expect("valid config");
        let decision = planner.plan(&models).expect("plans");
        eprintln!(
            "{name} M = {m}: {} nodes, depth {}, {:.1} bytes/node",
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
