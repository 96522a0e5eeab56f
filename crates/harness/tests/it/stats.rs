//! The Student t quantile against published values, and its properties; the episode seeds.

use std::collections::HashSet;

use harness::{episode_seed, student_t_cdf, student_t_quantile};
use proptest::prelude::*;

#[test]
fn t_quantile_matches_tables() {
    // (p, dof, t): standard tables (R's qt), to the digits given.
    let known = [
        (0.975, 99.0, 1.984_217_2),
        (0.975, 4.0, 2.776_445_1),
        (0.975, 1.0, 12.706_204_7),
        (0.975, 2.0, 4.302_652_7),
        (0.975, 10.0, 2.228_138_9),
        (0.975, 30.0, 2.042_272_5),
        (0.95, 10.0, 1.812_461_1),
        (0.995, 5.0, 4.032_142_8),
        (0.9, 3.0, 1.637_744_4),
        (0.975, 1e6, 1.959_966_4),
    ];
    for (p, dof, t) in known {
        let got = student_t_quantile(p, dof).expect("valid arguments");
        assert!((got - t).abs() < 1e-6, "t({p}, {dof}) = {got}, expected {t}");
        let low = student_t_quantile(1.0 - p, dof).expect("valid arguments");
        assert!((low + t).abs() < 1e-6, "t({}, {dof}) = {low}", 1.0 - p);
    }
    assert!((student_t_quantile(0.975, 99.0).expect("valid") - 1.9842).abs() < 1e-3);
    assert!((student_t_quantile(0.975, 4.0).expect("valid") - 2.7764).abs() < 1e-3);
    assert_eq!(student_t_quantile(0.5, 7.0), Some(0.0));
    for (p, dof) in
        [(0.0, 3.0), (1.0, 3.0), (f64::NAN, 3.0), (0.9, 0.0), (0.9, -1.0), (0.9, f64::NAN)]
    {
        assert_eq!(student_t_quantile(p, dof), None, "p = {p}, dof = {dof}");
    }
    assert_eq!(student_t_cdf(f64::NAN, 3.0), None);
}

#[test]
fn episode_seeds_are_distinct_and_independent_of_anything_else() {
    let seeds: HashSet<u64> = (0..10_000).map(|i| episode_seed(2018, i)).collect();
    assert_eq!(seeds.len(), 10_000);
    assert_ne!(episode_seed(1, 0), episode_seed(2, 0));
    // Documented formula: splitmix64(master ^ i · golden).
    assert_eq!(
        episode_seed(5, 3),
        harness::splitmix64(5 ^ 3u64.wrapping_mul(0x9E37_79B9_7F4A_7C15))
    );
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// The quantile inverts the CDF.
    #[test]
    fn quantile_inverts_the_cdf(p in 0.001f64..0.999, dof in 0.5f64..500.0) {
        let t = student_t_quantile(p, dof).expect("valid");
        let back = student_t_cdf(t, dof).expect("valid");
        prop_assert!((back - p).abs() < 1e-10, "cdf(quantile({p})) = {back}");
    }

    /// The quantile inverts the CDF next to the median too, where `ν/(ν+t²)` rounds to just
    /// below 1.
    #[test]
    fn quantile_inverts_the_cdf_near_the_median(dp in -1e-6f64..1e-6, dof in 0.5f64..500.0) {
        let p = 0.5 + dp;
        let t = student_t_quantile(p, dof).expect("valid");
        let back = student_t_cdf(t, dof).expect("valid");
        prop_assert!((back - p).abs() < 1e-14, "cdf(quantile({p})) = {back}");
    }

    /// The quantile is odd in p − ½ and increasing in p.
    #[test]
    fn quantile_is_symmetric_and_increasing(p in 0.501f64..0.999, dp in 1e-4f64..0.4, dof in 0.5f64..200.0) {
        let t = student_t_quantile(p, dof).expect("valid");
        let mirror = student_t_quantile(1.0 - p, dof).expect("valid");
        prop_assert!((t + mirror).abs() < 1e-9 * t.abs().max(1.0));
        let q = (p + dp).min(0.9999);
        prop_assert!(student_t_quantile(q, dof).expect("valid") >= t);
    }

    /// Heavier tails with fewer degrees of freedom: the upper quantile decreases in ν towards the
    /// normal quantile.
    #[test]
    fn upper_quantile_decreases_with_dof(p in 0.55f64..0.999, dof in 0.5f64..100.0, extra in 0.1f64..100.0) {
        let t1 = student_t_quantile(p, dof).expect("valid");
        let t2 = student_t_quantile(p, dof + extra).expect("valid");
        prop_assert!(t2 <= t1 + 1e-12);
    }

    /// The CDF is a CDF: in [0, 1], increasing, F(−t) = 1 − F(t).
    #[test]
    fn cdf_is_monotone_and_symmetric(t in -50.0f64..50.0, dt in 0.0f64..10.0, dof in 0.5f64..300.0) {
        let f = student_t_cdf(t, dof).expect("valid");
        prop_assert!((0.0..=1.0).contains(&f));
        prop_assert!(student_t_cdf(t + dt, dof).expect("valid") >= f - 1e-15);
        prop_assert!((student_t_cdf(-t, dof).expect("valid") - (1.0 - f)).abs() < 1e-12);
    }

    /// Episode seeds are injective in the episode index for any master seed.
    #[test]
    fn episode_seeds_are_injective(master in any::<u64>(), i in any::<u64>(), j in any::<u64>()) {
        prop_assume!(i != j);
        prop_assert_ne!(episode_seed(master, i), episode_seed(master, j));
    }
}
