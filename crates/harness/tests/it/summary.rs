//! Properties of the summary statistics over arbitrary records.

use harness::{EpisodeRecord, Summary, episode_seed};
use proptest::prelude::*;

use crate::common::small_config;

/// Records of the small config (3 agents × `returns.len() / 3` episodes) with the given rewards.
fn records(rows: &[(Vec<f64>, bool, f64)], episodes: u64) -> Vec<EpisodeRecord> {
    let config = small_config(episodes);
    let mut out = Vec::new();
    let mut it = rows.iter().cycle();
    for agent in &config.agents {
        for i in 0..episodes {
            let (rewards, crashed, time) = it.next().expect("cycle").clone();
            out.push(EpisodeRecord {
                agent: agent.name.clone(),
                episode: i,
                fingerprint: config.fingerprint(),
                seed: episode_seed(7, i),
                total_return: rewards.iter().sum(),
                crashed,
                decisions: rewards.len(),
                planning_seconds: time,
                rewards,
            });
        }
    }
    out
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(128))]

    /// worst ≤ CI low ≤ mean ≤ CI high, std ≥ 0, rates in [0, 1]; the summary does not depend on
    /// the order of the records.
    #[test]
    fn summary_is_consistent_and_order_free(
        rows in proptest::collection::vec(
            (proptest::collection::vec(0.0f64..1.0, 0..=5), any::<bool>(), 0.0f64..2.0), 1..20),
        episodes in 1u64..12,
        rotate in 0usize..100,
    ) {
        let config = small_config(episodes);
        let mut recs = records(&rows, episodes);
        let summary = Summary::from_records(&config, &recs).expect("complete");
        let n = recs.len();
        recs.rotate_left(rotate % n);
        recs.reverse();
        prop_assert_eq!(&Summary::from_records(&config, &recs).expect("complete"), &summary);
        for a in &summary.agents {
            prop_assert_eq!(a.episodes as u64, episodes);
            prop_assert!(a.worst <= a.mean + 1e-12 && a.mean <= a.best + 1e-12);
            prop_assert!((0.0..=1.0).contains(&a.crash_rate));
            match (a.std, a.ci_low, a.ci_high) {
                (Some(std), Some(lo), Some(hi)) => {
                    prop_assert!(episodes >= 2 && std >= 0.0);
                    prop_assert!(lo <= a.mean + 1e-12 && a.mean <= hi + 1e-12);
                    prop_assert!(((hi - a.mean) - (a.mean - lo)).abs() < 1e-9);
                }
                (None, None, None) => prop_assert_eq!(episodes, 1),
                other => prop_assert!(false, "inconsistent spread {:?}", other),
            }
        }
    }

    /// Incomplete record sets never summarise.
    #[test]
    fn a_missing_record_means_no_summary(episodes in 1u64..8, drop in 0usize..100) {
        let config = small_config(episodes);
        let mut recs = records(&[(vec![0.5; 5], false, 0.1)], episodes);
        let n = recs.len();
        recs.remove(drop % n);
        let is_incomplete = matches!(
            Summary::from_records(&config, &recs),
            Err(harness::HarnessError::Incomplete { .. })
        );
        prop_assert!(is_incomplete);
    }
}
