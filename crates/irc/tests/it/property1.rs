//! Property 1 (the surrogate is a lower bound of the return under every θ ∈ Θ) and the soundness
//! of the toy's interval predictor it rests on.

use interval::Interval;
use irc::toy::UncertainGain;
use irc::{ActionSequence, IntervalSystem, Parametrised, SurrogateConfig, evaluate};
use proptest::prelude::*;

use crate::support::{TowardsTarget, induced_actions, pushes, systems, theta_in};

proptest! {
    #![proptest_config(ProptestConfig::with_cases(4000))]

    /// For open-loop sequences: v̂(π) ≤ R_θ(π) for θ at the vertices and inside the box, and
    /// v̂(π) ≤ min over θ of R_θ(π), the exact robust return.
    #[test]
    fn surrogate_is_below_every_return_open_loop(
        system in systems(),
        seq in pushes(10),
        x0 in -6.0..6.0_f64,
        gamma in 0.05..0.99_f64,
        pick in any::<u8>(),
        frac in 0.0..=1.0_f64,
    ) {
        let start = Interval::point(x0).expect("finite");
        let config = SurrogateConfig::new(gamma, seq.len()).expect("valid");
        let policy = ActionSequence::new(seq.clone()).expect("non-empty");
        let v_hat = evaluate(&system, &start, &policy, config).expect("in range").value;
        let theta = theta_in(system.gain(), pick, frac);
        let ret = system.return_under(theta, x0, &seq, gamma);
        prop_assert!(v_hat <= ret, "v̂ = {v_hat} > R(θ = {theta}) = {ret}");
        let robust = system.exact_robust_return(x0, &seq, gamma);
        prop_assert!(v_hat <= robust, "v̂ = {v_hat} > v^r = {robust}");
        // The breakpoint formula is exact in real arithmetic; both sides are then evaluated in
        // floating point, whose rounding depends on θ (e.g. (x0 + θ) − θ ≠ x0), hence the 1e-12.
        prop_assert!(robust <= ret + 1e-12, "v^r = {robust} > R(θ = {theta}) = {ret}");
    }

    /// For hull-feedback policies of the parametrised family: v̂(π) ≤ R_θ(π).
    #[test]
    fn surrogate_is_below_every_return_closed_loop(
        system in systems(),
        w0 in -2.0..2.0_f64,
        w1 in -2.0..2.0_f64,
        horizon in 1_usize..12,
        x0 in -6.0..6.0_f64,
        gamma in 0.05..0.99_f64,
        pick in any::<u8>(),
        frac in 0.0..=1.0_f64,
    ) {
        let family = TowardsTarget { target: 1.0 };
        let params = [w0, w1];
        let policy = Parametrised { family: &family, params: &params };
        let start = Interval::point(x0).expect("finite");
        let config = SurrogateConfig::new(gamma, horizon).expect("valid");
        let v_hat = evaluate(&system, &start, &policy, config).expect("in range").value;
        let seq = induced_actions(&system, &start, &policy, horizon);
        let theta = theta_in(system.gain(), pick, frac);
        let ret = system.return_under(theta, x0, &seq, gamma);
        prop_assert!(v_hat <= ret, "v̂ = {v_hat} > R(θ = {theta}) = {ret}");
    }

    /// The predicted hull contains the trajectory of every θ at every step.
    #[test]
    fn toy_predictor_encloses_every_trajectory(
        system in systems(),
        seq in pushes(20),
        x0 in -6.0..6.0_f64,
        pick in any::<u8>(),
        frac in 0.0..=1.0_f64,
    ) {
        let theta = theta_in(system.gain(), pick, frac);
        let mut hull = Interval::point(x0).expect("finite");
        let mut x = x0;
        for (t, &p) in seq.iter().enumerate() {
            let bound = system.predict(&mut hull, p);
            x = UncertainGain::step_point(theta, x, p);
            prop_assert!(hull.contains(x), "step {t}: x = {x} outside {hull}");
            prop_assert!(bound.reward_lower <= system.reward(x));
        }
    }
}

#[test]
fn surrogate_is_tight_without_uncertainty_up_to_rounding() {
    // θ̲ = θ̄: the hull is a (slightly widened) point, so v̂ is the nominal return minus a few ulps.
    let system = UncertainGain::new(1.0, 1.0, 3.0, 2.0).expect("valid");
    let seq = vec![irc::toy::Push::Forward; 4];
    let config = SurrogateConfig::new(0.9, 4).expect("valid");
    let start = Interval::point(0.0).expect("finite");
    let v_hat = evaluate(&system, &start, &ActionSequence::new(seq.clone()).expect("ok"), config)
        .expect("in range")
        .value;
    let exact = system.return_under(1.0, 0.0, &seq, 0.9);
    // Positions 1, 2, 3, 4 earn 0, 0.5, 1, 0.5: 0.9 · 0.5 + 0.81 + 0.729 · 0.5 = 1.6245.
    assert!((exact - 1.6245).abs() < 1e-12, "{exact}");
    // A few ulps per step (outward rounding of the hull, the reward bound and the sum): measured
    // 4.2e-15, i.e. 19 ulps of 1.6245.
    assert!(
        v_hat <= exact && exact - v_hat <= 64.0 * f64::EPSILON * exact,
        "v̂ = {v_hat}, exact = {exact}"
    );
}
