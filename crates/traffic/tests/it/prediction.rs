//! Property tests of the interval predictor against sampled point trajectories: soundness of
//! the sound predictor (every sampled state in the bounds, every frame, 5 s), the lower-bound
//! property of the interval MDP's rewards, and the measured miss rate of the compatibility
//! observer.
//!
//! Samples: the same scene with each interval vehicle's θ drawn from Θ (vertices and interior
//! points, independently per vehicle and component), the same ego actions. Every vehicle-frame
//! is checked, whatever discrete decisions (lanes, targets, lane changes, fronts, crashes
//! between other vehicles) the sample makes, until the ego crashes (a terminal state).

use std::sync::Arc;

use proptest::prelude::*;
use rand::rngs::ChaCha8Rng;
use rand::{RngExt, SeedableRng};
use traffic::{
    Behavior, CollisionTest, DT, FRAMES_PER_DECISION, IntervalRoundabout, IntervalScene,
    LinearParams, MetaAction, ParamBox, Predictor, Profile, RewardModel, RoadNetwork, Roundabout,
    RoundaboutConfig, Scene, SpeedGrid, StateBounds, Vehicle,
};

/// A θ from the box: each component at the lower vertex, the upper vertex or inside.
fn draw_theta(rng: &mut ChaCha8Rng, b: &ParamBox) -> LinearParams {
    let mut u = [0.0; 5];
    for x in &mut u {
        *x = match rng.random_range(0..4) {
            0 => 0.0,
            1 => 1.0,
            _ => rng.random_range(0.0..1.0),
        };
    }
    b.at(u)
}

fn roundabout(profile: Profile, seed: u64) -> Scene {
    Roundabout::new(RoundaboutConfig::paper(profile)).expect("config").reset(seed)
}

/// A straight road with the ego behind 2–4 linear vehicles.
fn straight(profile: Profile, rng: &mut ChaCha8Rng) -> Scene {
    let lanes = rng.random_range(1..=3usize);
    let limit = match profile {
        Profile::V1_12 => Some(30.0),
        Profile::V2018 => None,
    };
    let net = Arc::new(RoadNetwork::straight_road(lanes, 10_000.0, limit));
    let lane = |k: usize| net.lane_index("0", "1", k).expect("lane");
    let mut scene = Scene::new(net.clone(), profile, SpeedGrid::default(), 0);
    let l0 = net.lane(lane(0));
    let mut ego = Vehicle::new(
        &net,
        profile,
        l0.position(0.0, 0.0),
        0.0,
        25.0,
        Behavior::Ego { speed_index: 1 },
    );
    ego.target_speed = 25.0;
    scene.push(ego);
    let n = rng.random_range(2..=4usize);
    for k in 0..n {
        let l = net.lane(lane(rng.random_range(0..lanes)));
        let s = 20.0 + 25.0 * k as f64 + rng.random_range(0.0..10.0);
        let p = l.position(s, rng.random_range(-1.0..1.0));
        let mut v = Vehicle::new(
            &net,
            profile,
            p,
            rng.random_range(-0.05..0.05),
            rng.random_range(15.0..28.0),
            Behavior::Linear(LinearParams::nominal(profile)),
        );
        v.target_speed = rng.random_range(18.0..30.0);
        v.enable_lane_change = rng.random_bool(0.5);
        scene.push(v);
    }
    scene
}

fn random_actions(rng: &mut ChaCha8Rng, n: usize) -> Vec<MetaAction> {
    (0..n).map(|_| MetaAction::ALL[rng.random_range(0..5)]).collect()
}

/// Counts of one run.
#[derive(Default, Clone, Copy, Debug)]
struct Tally {
    /// Vehicle-frames predicted and checked.
    total: usize,
    /// Vehicle-frames whose prediction covered more than one discrete state (several lanes or
    /// targets, or a possible crash).
    ambiguous: usize,
    /// Vehicle-frames whose sample had crashed into another vehicle.
    crashed: usize,
    /// Vehicle-frames outside the sound bounds.
    sound_misses: usize,
    /// Vehicle-frames outside the compat bounds (any component).
    compat_misses: usize,
    /// Per component (x, y, ψ, v) compat misses.
    compat_component: [usize; 4],
}

impl Tally {
    fn add(&mut self, o: &Tally) {
        self.total += o.total;
        self.ambiguous += o.ambiguous;
        self.crashed += o.crashed;
        self.sound_misses += o.sound_misses;
        self.compat_misses += o.compat_misses;
        for k in 0..4 {
            self.compat_component[k] += o.compat_component[k];
        }
    }
}

/// One interval vehicle's bounds and decisions at a frame.
type Predicted = (StateBounds, traffic::FrameDecision);

fn ego_crashed(s: &Scene) -> bool {
    s.ego().is_some_and(|e| e.crashed)
}

/// Runs the sound predictor (and optionally the compat observer) and one sampled scene over
/// `actions`; returns the tally and the first soundness failure, if any.
fn run(
    scene: &Scene,
    actions: &[MetaAction],
    rng: &mut ChaCha8Rng,
    compat: bool,
) -> (Tally, Option<String>) {
    let profile = scene.profile();
    let theta = ParamBox::nominal(profile);
    let mut sound =
        IntervalScene::new(scene, theta, Predictor::Sound, CollisionTest::Off).expect("scene");
    let mut obs = compat.then(|| {
        IntervalScene::new(scene, theta, Predictor::Compat, CollisionTest::Off).expect("scene")
    });
    let tracked: Vec<usize> = sound.interval_vehicles().collect();
    let mut sample = sound.nominal().clone();
    for &i in &tracked {
        sample.vehicles_mut()[i].behavior = Behavior::Linear(draw_theta(rng, &theta));
    }
    let mut tally = Tally::default();
    for &a in actions {
        let mut frames: Vec<(Vec<Predicted>, Option<Vehicle>)> = Vec::new();
        sound.step_decision_with(a, FRAMES_PER_DECISION, DT, u32::MAX, |s| {
            let b = tracked
                .iter()
                .map(|&i| (s.bounds(i).expect("b"), s.decision(i).expect("d")))
                .collect();
            let ego = (!ego_crashed(s.nominal())).then(|| s.nominal().ego().copied()).flatten();
            frames.push((b, ego));
        });
        let mut compat_frames: Vec<Vec<StateBounds>> = Vec::new();
        if let Some(o) = obs.as_mut() {
            o.step_decision_with(a, FRAMES_PER_DECISION, DT, u32::MAX, |s| {
                compat_frames.push(tracked.iter().map(|&i| s.bounds(i).expect("b")).collect());
            });
        }
        sample.ego_act(a);
        for (f, (frame, nominal_ego)) in frames.iter().enumerate() {
            sample.act();
            sample.step(DT);
            // The ego is exact (its decisions read no other vehicle) until it crashes.
            let Some(nominal_ego) = nominal_ego else { return (tally, None) };
            if ego_crashed(&sample) {
                return (tally, None);
            }
            let e = sample.ego().expect("ego");
            if (e.position, e.heading, e.speed)
                != (nominal_ego.position, nominal_ego.heading, nominal_ego.speed)
            {
                return (
                    tally,
                    Some(format!("{profile:?} frame {f}: the sampled ego left the nominal ego")),
                );
            }
            for (k, &i) in tracked.iter().enumerate() {
                tally.total += 1;
                let v = sample.vehicles()[i];
                let (b, d) = frame[k];
                tally.ambiguous += usize::from(
                    d.lanes.len() > 1
                        || d.targets.len() > 1
                        || !d.lanes.is_complete()
                        || !d.targets.is_complete()
                        || d.maybe_crashed,
                );
                tally.crashed += usize::from(v.crashed);
                if !b.contains(&v) {
                    tally.sound_misses += 1;
                    return (
                        tally,
                        Some(format!(
                            "{profile:?} frame {f} vehicle {i}: x {} y {} psi {} v {} lane {:?} target {:?} outside {b:?} {d:?}",
                            v.position.x, v.position.y, v.heading, v.speed, v.lane, v.target_lane
                        )),
                    );
                }
                if let Some(c) = compat_frames.get(f) {
                    let m = c[k].misses(&v);
                    if m.iter().any(|&x| x) {
                        tally.compat_misses += 1;
                    }
                    for (q, &x) in m.iter().enumerate() {
                        tally.compat_component[q] += usize::from(x);
                    }
                }
            }
        }
    }
    (tally, None)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 3000, ..ProptestConfig::default() })]

    /// Every sampled roundabout trajectory stays in the sound bounds for 75 frames.
    #[test]
    fn sound_predictor_contains_sampled_roundabout_trajectories(seed in any::<u64>(), v2018 in any::<bool>()) {
        let profile = if v2018 { Profile::V2018 } else { Profile::V1_12 };
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let scene = roundabout(profile, seed);
        let actions = random_actions(&mut rng, 5);
        let (_, failure) = run(&scene, &actions, &mut rng, false);
        prop_assert!(failure.is_none(), "{}", failure.unwrap_or_default());
    }

    /// Every sampled straight-road trajectory stays in the sound bounds for 75 frames.
    #[test]
    fn sound_predictor_contains_sampled_straight_road_trajectories(seed in any::<u64>(), v2018 in any::<bool>()) {
        let profile = if v2018 { Profile::V2018 } else { Profile::V1_12 };
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let scene = straight(profile, &mut rng);
        let actions = random_actions(&mut rng, 5);
        let (_, failure) = run(&scene, &actions, &mut rng, false);
        prop_assert!(failure.is_none(), "{}", failure.unwrap_or_default());
    }
}

/// Coverage of the soundness check and the compat observer's miss rate (measured, printed; the
/// sound predictor's misses are asserted to be 0).
#[test]
fn compat_observer_miss_rate() {
    for profile in Profile::ALL {
        for kind in ["roundabout", "straight"] {
            let mut all = Tally::default();
            for seed in 0..150u64 {
                let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x5eed);
                let scene = match kind {
                    "roundabout" => roundabout(profile, seed),
                    _ => straight(profile, &mut rng),
                };
                let actions = random_actions(&mut rng, 5);
                for _ in 0..4 {
                    let (t, failure) = run(&scene, &actions, &mut rng, true);
                    assert!(failure.is_none(), "{}", failure.unwrap_or_default());
                    all.add(&t);
                }
            }
            let pct = |x: usize| 100.0 * x as f64 / all.total.max(1) as f64;
            eprintln!(
                "miss rate {:4} {kind:10}: {} vehicle-frames ({:.1} % with several discrete states, {:.2} % of samples crashed into another vehicle); sound misses {}; compat misses {:.2} % (x {:.2} %, y {:.2} %, psi {:.2} %, v {:.2} %)",
                profile.name(),
                all.total,
                pct(all.ambiguous),
                pct(all.crashed),
                all.sound_misses,
                pct(all.compat_misses),
                pct(all.compat_component[0]),
                pct(all.compat_component[1]),
                pct(all.compat_component[2]),
                pct(all.compat_component[3]),
            );
            assert_eq!(all.sound_misses, 0);
            assert!(all.total > 50_000, "{profile:?} {kind}: only {} vehicle-frames", all.total);
        }
    }
}

/// Discounted sums over a 5-decision episode (each side until it is terminal): (interval lower
/// bounds, point rewards, decisions compared).
fn lower_bound_sums(profile: Profile, seed: u64, gamma: f64) -> (f64, f64, usize) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let env = Roundabout::new(RoundaboutConfig::paper(profile)).expect("config");
    let scene = env.reset(seed);
    let theta = ParamBox::nominal(profile);
    let mdp = IntervalRoundabout::new(env.clone(), theta, Predictor::Sound, CollisionTest::Sound)
        .expect("mdp");
    let mut state = mdp.interval_state(&scene).expect("state");
    let tracked: Vec<usize> = state.interval_vehicles().collect();
    let mut sample = state.nominal().clone();
    for &i in &tracked {
        sample.vehicles_mut()[i].behavior = Behavior::Linear(draw_theta(&mut rng, &theta));
    }
    let actions = random_actions(&mut rng, 5);
    let reward = RewardModel::of(profile);
    let (mut lo_sum, mut point_sum, mut discount) = (0.0, 0.0, 1.0);
    let (mut interval_done, mut point_done) = (false, false);
    let mut compared = 0;
    for &a in &actions {
        let mut out = Outcome2::default();
        if !interval_done {
            let o = state.step_decision(a, FRAMES_PER_DECISION, DT, env.config().duration);
            out.interval = Some((mdp.reward_lower_bound(&state, a), o));
        }
        if !point_done {
            sample.ego_act(a);
            for _ in 0..FRAMES_PER_DECISION {
                sample.act();
                sample.step(DT);
                if profile == Profile::V2018 && ego_crashed(&sample) {
                    break;
                }
            }
            let r = reward.reward(&sample, a).clamp(0.0, 1.0);
            // (The 2018 duration, 11 decisions, is beyond these 5.)
            out.point = Some((r, ego_crashed(&sample)));
        }
        compared += 1;
        if let Some((r, terminal)) = out.interval {
            lo_sum += discount * r;
            interval_done = terminal;
        }
        if let Some((r, terminal)) = out.point {
            point_sum += discount * r;
            point_done = terminal;
        }
        discount *= gamma;
    }
    (lo_sum, point_sum, compared)
}

/// What one decision produced on each side: (reward, terminal).
#[derive(Default)]
struct Outcome2 {
    interval: Option<(f64, bool)>,
    point: Option<(f64, bool)>,
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 4000, ..ProptestConfig::default() })]

    /// Property 1 in traffic: the interval MDP's discounted sum of reward lower bounds never
    /// exceeds the point return of the same actions with any θ ∈ Θ.
    #[test]
    fn interval_rewards_lower_bound_the_point_return(seed in any::<u64>(), v2018 in any::<bool>()) {
        let profile = if v2018 { Profile::V2018 } else { Profile::V1_12 };
        let (lo, point, _) = lower_bound_sums(profile, seed, 0.9);
        prop_assert!(lo <= point + 1e-12, "lower {lo} > point {point}");
    }
}

/// The lower-bound property over 400 episodes, and how often the bound is strict.
#[test]
fn lower_bound_property_holds_on_whole_episodes() {
    let (mut compared, mut strict) = (0, 0);
    for seed in 0..200u64 {
        for profile in Profile::ALL {
            let (lo, point, c) = lower_bound_sums(profile, seed, 0.9);
            assert!(lo <= point + 1e-12, "{profile:?} seed {seed}: {lo} > {point}");
            compared += c;
            strict += usize::from(lo < point - 1e-9);
        }
    }
    eprintln!("lower bound: {compared} decisions compared, strict in {strict} of 400 runs");
    assert_eq!(compared, 400 * 5);
}

#[test]
fn bad_inputs_are_errors_naming_the_value() {
    let profile = Profile::V1_12;
    let scene = roundabout(profile, 1);
    let mut bad = ParamBox::nominal(profile);
    bad.lo.theta_b[1] = 20.0;
    let e = IntervalScene::new(&scene, bad, Predictor::Sound, CollisionTest::Sound).unwrap_err();
    assert_eq!(
        e,
        traffic::PredictionError::InvalidParameterBox {
            component: "theta_b[1]",
            lo: 20.0,
            hi: bad.hi.theta_b[1]
        }
    );
    assert!(e.to_string().contains("theta_b[1]") && e.to_string().contains("20"), "{e}");
    let theta = ParamBox::nominal(profile);
    let e = IntervalScene::with_interval_vehicles(
        &scene,
        &[9],
        theta,
        Predictor::Sound,
        CollisionTest::Sound,
    )
    .unwrap_err();
    assert_eq!(e, traffic::PredictionError::NoSuchVehicle { index: 9, count: 5 });
    let e = IntervalScene::with_interval_vehicles(
        &scene,
        &[0],
        theta,
        Predictor::Sound,
        CollisionTest::Sound,
    )
    .unwrap_err();
    assert_eq!(e, traffic::PredictionError::NotLinear { index: 0, found: "the ego" });
    let mut nan = theta;
    nan.hi.theta_a[0] = f64::NAN;
    let env = Roundabout::new(RoundaboutConfig::paper(profile)).expect("config");
    assert!(matches!(
        IntervalRoundabout::new(env, nan, Predictor::Sound, CollisionTest::Sound),
        Err(traffic::PredictionError::InvalidParameterBox { component: "theta_a[0]", .. })
    ));
}

/// Mean widths of the sound boxes at 1, 2, 3 and 5 s (20 roundabout scenes, every interval
/// vehicle, idle ego; measured and printed for the docs), with the nominal vehicle inside its
/// box at every frame.
#[test]
fn sound_box_widths() {
    for profile in Profile::ALL {
        let marks = [15usize, 30, 45, 75];
        let mut sums = [[0.0f64; 2]; 4];
        let mut counts = [0usize; 4];
        for seed in 0..20u64 {
            let scene = roundabout(profile, seed);
            let theta = ParamBox::nominal(profile);
            let mut s = IntervalScene::new(&scene, theta, Predictor::Sound, CollisionTest::Off)
                .expect("scene");
            let tracked: Vec<usize> = s.interval_vehicles().collect();
            let mut frame = 0;
            for _ in 0..5 {
                s.step_decision_with(MetaAction::Idle, FRAMES_PER_DECISION, DT, u32::MAX, |s| {
                    frame += 1;
                    if ego_crashed(s.nominal()) {
                        return;
                    }
                    for &i in &tracked {
                        let b = s.bounds(i).expect("bounds");
                        assert!(b.contains(&s.nominal().vehicles()[i]), "{profile:?} seed {seed}");
                        if let Some(m) = marks.iter().position(|&m| m == frame) {
                            sums[m][0] += b.x[1] - b.x[0];
                            sums[m][1] += b.heading[1] - b.heading[0];
                            counts[m] += 1;
                        }
                    }
                });
            }
        }
        for (m, &f) in marks.iter().enumerate() {
            let n = counts[m].max(1) as f64;
            eprintln!(
                "widths {:4} at {:.0} s: x {:.2} m, heading {:.2} rad ({} boxes)",
                profile.name(),
                f as f64 / 15.0,
                sums[m][0] / n,
                sums[m][1] / n,
                counts[m]
            );
        }
        assert!(counts.iter().all(|&c| c > 0));
    }
}
