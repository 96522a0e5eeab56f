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
    LinearParams, MetaAction, ParamBox, Predictor, Profile, RoadNetwork, Roundabout,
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
    scene.push(ego).expect("valid vehicle");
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
        scene.push(v).expect("valid vehicle");
    }
    scene
}

/// A fork: a two-lane road `a → b` splitting into `b → c` and `b → d` (one lane each, then
/// dead ends), the ego routed to `c`, 2–4 linear vehicles without routes (2018 draws their
/// branch from the scene's random stream, 1.12.1 takes the closest).
fn fork(profile: Profile, rng: &mut ChaCha8Rng) -> Scene {
    let mut net = RoadNetwork::new();
    let lane = |a: (f64, f64), b: (f64, f64)| {
        traffic::Lane::straight(glam::DVec2::new(a.0, a.1), glam::DVec2::new(b.0, b.1))
    };
    let ab0 = net.add_lane("a", "b", lane((0.0, 0.0), (120.0, 0.0)));
    net.add_lane("a", "b", lane((0.0, 4.0), (120.0, 4.0)));
    let bc = net.add_lane("b", "c", lane((120.0, 0.0), (240.0, 25.0)));
    net.add_lane("b", "d", lane((120.0, 4.0), (240.0, -21.0)));
    let net = Arc::new(net);
    let mut scene =
        Scene::new(net.clone(), profile, SpeedGrid::default(), rng.random_range(0..1000));
    let mut ego = Vehicle::new(
        &net,
        profile,
        glam::DVec2::new(0.0, 0.0),
        0.0,
        15.0,
        Behavior::Ego { speed_index: 1 },
    );
    ego.target_speed = 15.0;
    ego.route = traffic::Route::new(&[
        traffic::RouteStep { road: ab0.road, lane: None },
        traffic::RouteStep { road: bc.road, lane: None },
    ])
    .expect("route");
    scene.push(ego).expect("valid vehicle");
    let n = rng.random_range(2..=4usize);
    for k in 0..n {
        let y = if rng.random_bool(0.5) { 0.0 } else { 4.0 };
        let x = 25.0 + 22.0 * k as f64 + rng.random_range(0.0..8.0);
        let mut v = Vehicle::new(
            &net,
            profile,
            glam::DVec2::new(x, y + rng.random_range(-0.5..0.5)),
            rng.random_range(-0.05..0.05),
            rng.random_range(10.0..22.0),
            Behavior::Linear(LinearParams::nominal(profile)),
        );
        v.target_speed = rng.random_range(12.0..25.0);
        v.enable_lane_change = rng.random_bool(0.5);
        scene.push(v).expect("valid vehicle");
    }
    scene
}

/// A dense single-lane road: 3–5 linear vehicles 6–10 m apart (centres), fast ones behind
/// slow ones, so that sampled vehicles crash into each other (chains included).
fn dense(profile: Profile, rng: &mut ChaCha8Rng) -> Scene {
    let net = Arc::new(RoadNetwork::straight_road(1, 10_000.0, None));
    let lane = net.lane_index("0", "1", 0).expect("lane");
    let mut scene = Scene::new(net.clone(), profile, SpeedGrid::default(), 0);
    let l0 = net.lane(lane);
    let mut ego = Vehicle::new(
        &net,
        profile,
        l0.position(0.0, 0.0),
        0.0,
        10.0,
        Behavior::Ego { speed_index: 1 },
    );
    ego.target_speed = 10.0;
    scene.push(ego).expect("valid vehicle");
    let n = rng.random_range(3..=5usize);
    let mut s = 60.0;
    for k in 0..n {
        let mut v = Vehicle::new(
            &net,
            profile,
            l0.position(s, rng.random_range(-0.3..0.3)),
            0.0,
            // Faster behind, slower ahead.
            30.0 - 5.0 * k as f64 + rng.random_range(-2.0..2.0),
            Behavior::Linear(LinearParams::nominal(profile)),
        );
        v.target_speed = rng.random_range(10.0..30.0);
        v.enable_lane_change = false;
        scene.push(v).expect("valid vehicle");
        s += rng.random_range(6.0..10.0);
    }
    scene
}

/// Two linear vehicles about to collide and nothing near them: on a two-lane road, a fast
/// one 5.5–9 m behind a slow one (rear-end) or in the next lane and cutting in (side), at a
/// small angle; the ego 60 m behind. Their crash is the only one, so they form an impact pair.
fn pair(profile: Profile, rng: &mut ChaCha8Rng) -> Scene {
    let net = Arc::new(RoadNetwork::straight_road(2, 10_000.0, None));
    let lane = |k: usize| net.lane_index("0", "1", k).expect("lane");
    let mut scene = Scene::new(net.clone(), profile, SpeedGrid::default(), 0);
    let mut ego = Vehicle::new(
        &net,
        profile,
        net.lane(lane(0)).position(0.0, 0.0),
        0.0,
        10.0,
        Behavior::Ego { speed_index: 1 },
    );
    ego.target_speed = 10.0;
    scene.push(ego).expect("valid vehicle");
    let front_lane = rng.random_range(0..2usize);
    let s_front = 70.0 + rng.random_range(0.0..10.0);
    let slow = rng.random_range(3.0..12.0);
    let mut front = Vehicle::new(
        &net,
        profile,
        net.lane(lane(front_lane)).position(s_front, rng.random_range(-0.3..0.3)),
        rng.random_range(-0.05..0.05),
        slow,
        Behavior::Linear(LinearParams::nominal(profile)),
    );
    front.target_speed = slow;
    front.enable_lane_change = false;
    scene.push(front).expect("valid vehicle");
    let side = rng.random_bool(0.5);
    let back_lane = if side { 1 - front_lane } else { front_lane };
    let mut back = Vehicle::new(
        &net,
        profile,
        net.lane(lane(back_lane)).position(s_front - rng.random_range(5.5..9.0), 0.0),
        rng.random_range(-0.1..0.1),
        slow + rng.random_range(3.0..12.0),
        Behavior::Linear(LinearParams::nominal(profile)),
    );
    back.target_speed = back.speed;
    back.enable_lane_change = false;
    if side {
        // Cutting in: its target is the front vehicle's lane.
        back.target_lane = lane(front_lane);
    }
    scene.push(back).expect("valid vehicle");
    scene
}

/// The box widened to twice its width about its centre.
fn wide(b: ParamBox) -> ParamBox {
    let mut out = b;
    for k in 0..3 {
        let h = 0.5 * (b.hi.theta_a[k] - b.lo.theta_a[k]);
        out.lo.theta_a[k] -= h;
        out.hi.theta_a[k] += h;
    }
    for k in 0..2 {
        let h = 0.5 * (b.hi.theta_b[k] - b.lo.theta_b[k]);
        out.lo.theta_b[k] -= h;
        out.hi.theta_b[k] += h;
    }
    out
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
    run_with(scene, ParamBox::nominal(scene.profile()), actions, rng, compat)
}

/// [`run`] with a parameter box.
fn run_with(
    scene: &Scene,
    theta: ParamBox,
    actions: &[MetaAction],
    rng: &mut ChaCha8Rng,
    compat: bool,
) -> (Tally, Option<String>) {
    let sound =
        IntervalScene::new(scene, theta, Predictor::Sound, CollisionTest::Off).expect("scene");
    let obs = compat.then(|| {
        IntervalScene::new(scene, theta, Predictor::Compat, CollisionTest::Off).expect("scene")
    });
    let mut sample = sound.nominal().clone();
    for i in sound.interval_vehicles() {
        sample.vehicles_mut()[i].behavior = Behavior::Linear(draw_theta(rng, &theta));
    }
    run_prepared(sound, obs, sample, actions)
}

/// Whether `p` lies in `b`.
fn box_contains(b: &ParamBox, p: &LinearParams) -> bool {
    let within = |lo: &[f64], hi: &[f64], x: &[f64]| {
        lo.iter().zip(hi).zip(x).all(|((l, h), v)| l <= v && v <= h)
    };
    within(&b.lo.theta_a, &b.hi.theta_a, &p.theta_a)
        && within(&b.lo.theta_b, &b.hi.theta_b, &p.theta_b)
}

/// [`run`] on the sub-scene of a split parameter box that holds the sampled θ: the sound
/// bounds of that sub-scene must contain the sample.
fn run_split(
    scene: &Scene,
    (component, parts): (usize, usize),
    actions: &[MetaAction],
    rng: &mut ChaCha8Rng,
) -> (Tally, Option<String>) {
    let theta = ParamBox::nominal(scene.profile());
    let base =
        IntervalScene::new(scene, theta, Predictor::Sound, CollisionTest::Off).expect("scene");
    let subs = base.split_parameter(component, parts).expect("split");
    let tracked: Vec<usize> = base.interval_vehicles().collect();
    let mut sample = base.nominal().clone();
    let draws: Vec<LinearParams> = tracked.iter().map(|_| draw_theta(rng, &theta)).collect();
    for (&i, d) in tracked.iter().zip(&draws) {
        sample.vehicles_mut()[i].behavior = Behavior::Linear(*d);
    }
    let holding = subs.into_iter().find(|s| {
        tracked
            .iter()
            .zip(&draws)
            .all(|(&i, d)| s.parameter_box(i).is_some_and(|b| box_contains(&b, d)))
    });
    let Some(sound) = holding else {
        return (Tally::default(), Some("no sub-scene holds the sampled θ".to_owned()));
    };
    run_prepared(sound, None, sample, actions)
}

/// The checks of [`run`] on a prepared sound scene, compat scene and sample.
fn run_prepared(
    mut sound: IntervalScene,
    mut obs: Option<IntervalScene>,
    mut sample: Scene,
    actions: &[MetaAction],
) -> (Tally, Option<String>) {
    let profile = sample.profile();
    let tracked: Vec<usize> = sound.interval_vehicles().collect();
    let mut tally = Tally::default();
    for &a in actions {
        let mut frames: Vec<(Vec<Predicted>, Option<Vehicle>)> = Vec::new();
        sound.step_decision_with(a, FRAMES_PER_DECISION, DT, u32::MAX, |s| {
            let b = tracked
                .iter()
                .map(|&i| (s.bounds(i).expect("b"), s.decision(i).expect("d")))
                .collect();
            let exact = !ego_crashed(s.nominal()) && s.ego_exact();
            let ego = exact.then(|| s.nominal().ego().copied()).flatten();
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
            sample.step(DT).expect("a valid time step");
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

/// The soundness check of one generated scene: `make`'s scene in the profile `v2018` picks,
/// from the stream of `seed`, with 5 random ego actions; every sampled trajectory must stay in
/// the sound bounds (see [`run`]).
fn contains_sampled_trajectories(
    seed: u64,
    v2018: bool,
    make: fn(Profile, &mut ChaCha8Rng) -> Scene,
) -> Result<(), TestCaseError> {
    let profile = if v2018 { Profile::V2018 } else { Profile::V1_12 };
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let scene = make(profile, &mut rng);
    let actions = random_actions(&mut rng, 5);
    let (_, failure) = run(&scene, &actions, &mut rng, false);
    prop_assert!(failure.is_none(), "{}", failure.unwrap_or_default());
    Ok(())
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

    /// Every sampled trajectory through a fork (vehicles without routes: random or closest
    /// branches) stays in the sound bounds for 75 frames.
    #[test]
    fn sound_predictor_contains_sampled_fork_trajectories(seed in any::<u64>(), v2018 in any::<bool>()) {
        contains_sampled_trajectories(seed, v2018, fork)?;
    }

    /// Every sampled trajectory of a dense road, where vehicles crash into each other, stays
    /// in the sound bounds for 75 frames.
    #[test]
    fn sound_predictor_contains_sampled_crashing_trajectories(seed in any::<u64>(), v2018 in any::<bool>()) {
        contains_sampled_trajectories(seed, v2018, dense)?;
    }

    /// Every sampled trajectory of two vehicles that crash into each other (and nothing else)
    /// stays in the sound bounds for 75 frames, through their repeated impacts.
    #[test]
    fn sound_predictor_contains_sampled_pair_crash_trajectories(seed in any::<u64>(), v2018 in any::<bool>()) {
        contains_sampled_trajectories(seed, v2018, pair)?;
    }

    /// With a parameter box twice as wide, every sampled roundabout trajectory stays in the
    /// sound bounds.
    #[test]
    fn sound_predictor_contains_trajectories_of_a_wider_box(seed in any::<u64>(), v2018 in any::<bool>()) {
        let profile = if v2018 { Profile::V2018 } else { Profile::V1_12 };
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let scene = roundabout(profile, seed);
        let actions = random_actions(&mut rng, 5);
        let (_, failure) = run_with(&scene, wide(ParamBox::nominal(profile)), &actions, &mut rng, false);
        prop_assert!(failure.is_none(), "{}", failure.unwrap_or_default());
    }

    /// Splitting a gain's box: the sub-scene holding a sampled θ contains its trajectory for
    /// 75 frames (so the union of the sub-scenes' boxes does too, and each is tighter).
    #[test]
    fn split_sound_predictor_contains_sampled_roundabout_trajectories(
        seed in any::<u64>(), v2018 in any::<bool>(), component in 0usize..5, parts in 1usize..4,
    ) {
        let profile = if v2018 { Profile::V2018 } else { Profile::V1_12 };
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let scene = roundabout(profile, seed);
        let actions = random_actions(&mut rng, 5);
        let (_, failure) = run_split(&scene, (component, parts), &actions, &mut rng);
        prop_assert!(failure.is_none(), "{}", failure.unwrap_or_default());
    }

    /// Every sampled straight-road trajectory stays in the sound bounds for 75 frames.
    #[test]
    fn sound_predictor_contains_sampled_straight_road_trajectories(seed in any::<u64>(), v2018 in any::<bool>()) {
        contains_sampled_trajectories(seed, v2018, straight)?;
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
    let mdp = IntervalRoundabout::sound(env.clone(), theta).expect("mdp");
    let mut state = mdp.interval_state(&scene).expect("state");
    let tracked: Vec<usize> = state.interval_vehicles().collect();
    let mut sample = state.nominal().clone();
    for &i in &tracked {
        sample.vehicles_mut()[i].behavior = Behavior::Linear(draw_theta(&mut rng, &theta));
    }
    let actions = random_actions(&mut rng, 5);
    // The point return under the reward the interval MDP bounds (the env's scale).
    let reward = env.reward_model();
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
                sample.step(DT).expect("a valid time step");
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
    // The sound predictor bounds every non-ego vehicle: leaving one as a point is refused
    // (the compatibility observer, highway-env's mode, accepts it).
    let linear: Vec<usize> = (1..scene.vehicles().len()).collect();
    let e = IntervalScene::with_interval_vehicles(
        &scene,
        &linear[1..],
        theta,
        Predictor::Sound,
        CollisionTest::Sound,
    )
    .unwrap_err();
    assert_eq!(e, traffic::PredictionError::NotAllInterval { index: 1 });
    assert!(e.to_string().contains("vehicle 1 is not listed"), "{e}");
    let mut compat = scene.clone();
    for v in compat.vehicles_mut().iter_mut().skip(1) {
        v.behavior = Behavior::Linear(LinearParams::nominal(profile));
    }
    assert!(
        IntervalScene::with_interval_vehicles(
            &compat,
            &linear[1..],
            theta,
            Predictor::Compat,
            CollisionTest::Reference
        )
        .is_ok()
    );
    assert!(
        IntervalScene::with_interval_vehicles(
            &compat,
            &linear,
            theta,
            Predictor::Sound,
            CollisionTest::Sound
        )
        .is_ok()
    );
    let mut nan = theta;
    nan.hi.theta_a[0] = f64::NAN;
    let env = Roundabout::new(RoundaboutConfig::paper(profile)).expect("config");
    for mdp in [
        IntervalRoundabout::sound(env.clone(), nan),
        IntervalRoundabout::authors(env.clone(), nan),
        IntervalRoundabout::authors_lpv(env, nan),
    ] {
        assert!(matches!(
            mdp,
            Err(traffic::PredictionError::InvalidParameterBox { component: "theta_a[0]", .. })
        ));
    }
    // The sound predictor with the authors' worst-case test (one point of the box) would not
    // be a guarantee: refused, naming both.
    let e =
        IntervalScene::new(&scene, theta, Predictor::Sound, CollisionTest::Reference).unwrap_err();
    assert_eq!(
        e,
        traffic::PredictionError::UnsoundPairing {
            predictor: Predictor::Sound,
            collision: CollisionTest::Reference
        }
    );
    assert!(e.to_string().contains("Sound") && e.to_string().contains("Reference"), "{e}");
    let e = IntervalScene::with_interval_vehicles(
        &compat,
        &linear,
        theta,
        Predictor::Sound,
        CollisionTest::Reference,
    )
    .unwrap_err();
    assert!(matches!(e, traffic::PredictionError::UnsoundPairing { .. }), "{e}");
    assert!(IntervalScene::new(&scene, theta, Predictor::Compat, CollisionTest::Sound).is_ok());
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

/// Of the 60 pair scenes of `pair_boxes_against_the_sampled_hull`, how many at least keep both
/// vehicles' sound boxes under [`PAIR_TIGHT`] wide (x and y) at 5 s (measured − 20 %).
const PAIR_TIGHT_SCENES: usize = 13;

/// The width, m, under which a pair scene's boxes count as kept tight.
const PAIR_TIGHT: f64 = 5.0;

/// Two vehicles that crash into each other (`pair` scenes, 1.12.1, idle ego, 5 s): every
/// sampled trajectory in the sound boxes, the median widths of the boxes against the hull of
/// 100 sampled trajectories at 1, 2, 3 and 5 s (printed), and how many scenes keep both boxes
/// under a few metres at 5 s (asserted: an impact pair keeps a rear-end's wrecks together,
/// where inflating each box by the impact bound at every frame grows without end); most
/// scenes' samples do crash.
#[test]
fn pair_boxes_against_the_sampled_hull() {
    let profile = Profile::V1_12;
    let marks = [15usize, 30, 45, 75];
    let theta = ParamBox::nominal(profile);
    let mut widths: [Vec<f64>; 4] = Default::default();
    let mut hulls: [Vec<f64>; 4] = Default::default();
    let (mut crashed_scenes, mut tight_scenes) = (0, 0);
    let scenes = 60u64;
    for seed in 0..scenes {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let scene = pair(profile, &mut rng);
        let mut s =
            IntervalScene::new(&scene, theta, Predictor::Sound, CollisionTest::Off).expect("scene");
        let tracked: Vec<usize> = s.interval_vehicles().collect();
        let mut samples: Vec<Scene> = (0..100)
            .map(|_| {
                let mut x = s.nominal().clone();
                for &i in &tracked {
                    x.vehicles_mut()[i].behavior = Behavior::Linear(draw_theta(&mut rng, &theta));
                }
                x
            })
            .collect();
        let mut frames: Vec<Vec<StateBounds>> = Vec::new();
        for _ in 0..5 {
            s.step_decision_with(MetaAction::Idle, FRAMES_PER_DECISION, DT, u32::MAX, |s| {
                frames.push(tracked.iter().map(|&i| s.bounds(i).expect("bounds")).collect());
            });
        }
        let empty = [f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY];
        let mut hull = vec![vec![empty; tracked.len()]; frames.len()];
        let mut any_crash = false;
        for x in &mut samples {
            for (f, frame) in frames.iter().enumerate() {
                if f % FRAMES_PER_DECISION as usize == 0 {
                    x.ego_act(MetaAction::Idle);
                }
                x.act();
                x.step(DT).expect("a valid time step");
                for (k, &i) in tracked.iter().enumerate() {
                    let v = x.vehicles()[i];
                    any_crash |= v.crashed;
                    let h = &mut hull[f][k];
                    *h = [
                        h[0].min(v.position.x),
                        h[1].max(v.position.x),
                        h[2].min(v.position.y),
                        h[3].max(v.position.y),
                    ];
                    assert!(frame[k].contains(&v), "seed {seed} frame {f} vehicle {i}: outside");
                }
            }
        }
        crashed_scenes += usize::from(any_crash);
        let last = &frames[frames.len() - 1];
        tight_scenes += usize::from(
            last.iter().all(|b| b.x[1] - b.x[0] < PAIR_TIGHT && b.y[1] - b.y[0] < PAIR_TIGHT),
        );
        for (m, &f) in marks.iter().enumerate() {
            for (b, h) in frames[f - 1].iter().zip(&hull[f - 1]) {
                widths[m].push((b.x[1] - b.x[0]).max(b.y[1] - b.y[0]));
                hulls[m].push((h[1] - h[0]).max(h[3] - h[2]));
            }
        }
    }
    let median = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    for (m, &f) in marks.iter().enumerate() {
        eprintln!(
            "pair boxes at {:.0} s: median of the larger of x and y widths {:.2} m, sampled {:.2} m",
            f as f64 / 15.0,
            median(&mut widths[m]),
            median(&mut hulls[m])
        );
    }
    eprintln!(
        "pair scenes: {crashed_scenes} of {scenes} with sampled crashes, {tight_scenes} with both \
         boxes under {PAIR_TIGHT} m at 5 s"
    );
    assert!(crashed_scenes * 2 > scenes as usize, "only {crashed_scenes} of {scenes} crash");
    assert!(
        tight_scenes >= PAIR_TIGHT_SCENES,
        "{tight_scenes} pair scenes kept under {PAIR_TIGHT} m, expected at least {PAIR_TIGHT_SCENES}"
    );
}

/// The depth of the uniform per-vehicle refinement measured by `sampled_hull_against_the_boxes`
/// (2^depth parts per vehicle, bisected along `traffic::REFINE_ORDER`).
const REFINE_DEPTH: usize = 3;

/// The mean x widths of the sound boxes at 1, 2 and 3 s that `sampled_hull_against_the_boxes`
/// accepts, m: [2018, 1.12.1].
const WIDTH_CEILINGS: [[f64; 3]; 2] = [[1.4, 7.0, 25.0], [0.1, 0.17, 0.3]];

/// The same for the mean y widths of the sound box.
const Y_WIDTH_CEILINGS: [[f64; 3]; 2] = [[1.2, 6.7, 24.8], [0.1, 0.15, 0.37]];

/// The same for the hull of the refined pieces (measured + 25 %). Not bounded by the box's
/// widths: a piece's scene carries the θ-keeping forms only for the vehicle it watches, so the
/// other vehicles it sees are wider there than in the unrefined scene.
const REFINED_CEILINGS: [[f64; 3]; 2] = [[1.4, 11.2, 43.6], [0.1, 0.17, 8.3]];

/// The tightness target (issue 13): mean widths at most this many times the sampled hull's,
/// asserted where it is met (1.12.1; 2018 is bounded by the ceilings above).
const TARGET_RATIO: f64 = 2.0;

/// Per frame (3 decisions, idle ego), per tracked vehicle: the hull of the vehicle's boxes over
/// the pieces of a uniform refinement in which every vehicle's box is cut into `2^depth` parts,
/// each part's scene giving that vehicle's box; `None` once the ego may have crashed or left
/// the nominal ego.
fn refined_boxes(
    scene: &Scene,
    theta: ParamBox,
    tracked: &[usize],
    depth: usize,
) -> Vec<Option<Vec<StateBounds>>> {
    let base =
        IntervalScene::new(scene, theta, Predictor::Sound, CollisionTest::Off).expect("scene");
    let mut state = traffic::RefinedScene::new(base);
    state.refine_every_vehicle(depth, 4096).expect("refines");
    let frames = 3 * FRAMES_PER_DECISION as usize;
    let mut acc: Vec<Vec<Option<StateBounds>>> = vec![vec![None; tracked.len()]; frames];
    let mut valid = vec![true; frames];
    for (k, piece) in state.scenes().enumerate() {
        let Some(focus) = state.focus(k) else { continue };
        let slot = tracked.iter().position(|&i| i == focus).expect("tracked");
        let mut s = piece.clone();
        let mut frame = 0;
        for _ in 0..3 {
            s.step_decision_with(MetaAction::Idle, FRAMES_PER_DECISION, DT, u32::MAX, |s| {
                valid[frame] &= !ego_crashed(s.nominal()) && s.ego_exact();
                let b = s.bounds(focus).expect("bounds");
                let entry = &mut acc[frame][slot];
                *entry = Some(entry.map_or(b, |e| e.hull(&b)));
                frame += 1;
            });
        }
    }
    acc.into_iter()
        .zip(valid)
        .map(|(v, ok)| if ok { v.into_iter().collect() } else { None })
        .collect()
}

/// How loose the sound boxes are: the hull of 200 sampled trajectories per scene (θ drawn as in
/// the soundness tests) against the sound box and the compatibility observer's, mean widths
/// over 20 roundabout scenes × 4 vehicles at 1, 2 and 3 s, idle ego, until the ego crashes
/// (measured and printed for the docs; the sampled hull must lie in the sound box).
#[test]
fn sampled_hull_against_the_boxes() {
    const SAMPLES: usize = 200;
    let marks = [15usize, 30, 45];
    for profile in Profile::ALL {
        let theta = ParamBox::nominal(profile);
        // Per mark: sums of the x and heading widths of the hull, the sound and compat boxes,
        // and the refined pieces' hull; then the y widths of the hull and the sound box.
        let mut sums = [[0.0f64; 10]; 3];
        let mut counts = [0usize; 3];
        for seed in 0..20u64 {
            let scene = roundabout(profile, seed);
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let boxes = |predictor| {
                let mut s = IntervalScene::new(&scene, theta, predictor, CollisionTest::Off)
                    .expect("scene");
                let tracked: Vec<usize> = s.interval_vehicles().collect();
                let mut out = Vec::new();
                for _ in 0..3 {
                    s.step_decision_with(
                        MetaAction::Idle,
                        FRAMES_PER_DECISION,
                        DT,
                        u32::MAX,
                        |s| {
                            let exact = !ego_crashed(s.nominal()) && s.ego_exact();
                            let b: Vec<StateBounds> =
                                tracked.iter().map(|&i| s.bounds(i).expect("bounds")).collect();
                            out.push(exact.then_some(b));
                        },
                    );
                }
                (tracked, out)
            };
            let (tracked, sound) = boxes(Predictor::Sound);
            let (_, compat) = boxes(Predictor::Compat);
            let refined = refined_boxes(&scene, theta, &tracked, REFINE_DEPTH);
            // Per mark and vehicle: [x lo, x hi, psi lo, psi hi, y lo, y hi] of the samples.
            let mut hull = vec![
                [
                    f64::INFINITY,
                    f64::NEG_INFINITY,
                    f64::INFINITY,
                    f64::NEG_INFINITY,
                    f64::INFINITY,
                    f64::NEG_INFINITY
                ];
                3 * tracked.len()
            ];
            let mut alive = [true; 3];
            for _ in 0..SAMPLES {
                let mut sample = scene.clone();
                for &i in &tracked {
                    sample.vehicles_mut()[i].behavior =
                        Behavior::Linear(draw_theta(&mut rng, &theta));
                }
                for frame in 1..=marks[2] {
                    if frame % FRAMES_PER_DECISION as usize == 1 {
                        sample.ego_act(MetaAction::Idle);
                    }
                    sample.act();
                    sample.step(DT).expect("a valid time step");
                    let Some(m) = marks.iter().position(|&m| m == frame) else { continue };
                    if ego_crashed(&sample) || sound[frame - 1].is_none() {
                        alive[m] = false;
                        continue;
                    }
                    for (k, &i) in tracked.iter().enumerate() {
                        let v = sample.vehicles()[i];
                        let h = &mut hull[m * tracked.len() + k];
                        h[0] = h[0].min(v.position.x);
                        h[1] = h[1].max(v.position.x);
                        h[2] = h[2].min(v.heading);
                        h[3] = h[3].max(v.heading);
                        h[4] = h[4].min(v.position.y);
                        h[5] = h[5].max(v.position.y);
                    }
                }
            }
            for (m, &frame) in marks.iter().enumerate() {
                let (Some(sb), Some(cb), Some(rb)) =
                    (&sound[frame - 1], &compat[frame - 1], &refined[frame - 1])
                else {
                    continue;
                };
                if !alive[m] {
                    continue;
                }
                for k in 0..tracked.len() {
                    let h = hull[m * tracked.len() + k];
                    let (b, c, r) = (sb[k], cb[k], rb[k]);
                    assert!(
                        r.x[0] <= h[0] && h[1] <= r.x[1],
                        "{profile:?} seed {seed}: sampled hull {h:?} outside the refined {r:?}"
                    );
                    assert!(
                        b.x[0] <= h[0]
                            && h[1] <= b.x[1]
                            && b.heading[0] <= h[2]
                            && h[3] <= b.heading[1]
                            && b.y[0] <= h[4]
                            && h[5] <= b.y[1],
                        "{profile:?} seed {seed}: sampled hull {h:?} outside {b:?}"
                    );
                    let widths = [
                        h[1] - h[0],
                        b.x[1] - b.x[0],
                        c.x[1] - c.x[0],
                        h[3] - h[2],
                        b.heading[1] - b.heading[0],
                        c.heading[1] - c.heading[0],
                        r.x[1] - r.x[0],
                        r.heading[1] - r.heading[0],
                        h[5] - h[4],
                        b.y[1] - b.y[0],
                    ];
                    for (acc, w) in sums[m].iter_mut().zip(widths) {
                        *acc += w;
                    }
                    counts[m] += 1;
                }
            }
        }
        for (m, &f) in marks.iter().enumerate() {
            let n = counts[m].max(1) as f64;
            let w: Vec<f64> = sums[m].iter().map(|x| x / n).collect();
            eprintln!(
                "hull {:4} at {:.0} s: x sampled {:.2} / sound {:.2} / refined {:.2} / compat {:.2} m, y sampled {:.2} / sound {:.2} m, heading sampled {:.3} / sound {:.3} / refined {:.3} / compat {:.3} rad ({} boxes)",
                profile.name(),
                f as f64 / 15.0,
                w[0],
                w[1],
                w[6],
                w[2],
                w[8],
                w[9],
                w[3],
                w[4],
                w[7],
                w[5],
                counts[m]
            );
            // Ceilings on the mean x widths (m), so that a loosening fails: the measured widths
            // (docs/benchmarks.md) with a 25% margin for other scenes' spread, for the box and
            // for the refined pieces' hull (see REFINED_CEILINGS).
            let ceiling = WIDTH_CEILINGS[usize::from(profile == Profile::V1_12)][m];
            assert!(w[1] <= ceiling, "{profile:?} at {f} frames: sound x {} > {ceiling}", w[1]);
            let ceiling = Y_WIDTH_CEILINGS[usize::from(profile == Profile::V1_12)][m];
            assert!(w[9] <= ceiling, "{profile:?} at {f} frames: sound y {} > {ceiling}", w[9]);
            if profile == Profile::V1_12 {
                // The issue's tightness target, met in 1.12.1: the mean x and y widths at most
                // TARGET_RATIO times the sampled hull's.
                for (what, sound, sampled) in [("x", w[1], w[0]), ("y", w[9], w[8])] {
                    assert!(
                        sound <= TARGET_RATIO * sampled,
                        "1.12.1 at {f} frames: sound {what} {sound} > {TARGET_RATIO} × {sampled}"
                    );
                }
            }
            let refined_ceiling = REFINED_CEILINGS[usize::from(profile == Profile::V1_12)][m];
            assert!(
                w[6] <= refined_ceiling,
                "{profile:?} at {f} frames: refined x {} > {refined_ceiling}",
                w[6]
            );
        }
        assert!(counts.iter().all(|&c| c > 0));
    }
}

/// 2018: an ego whose route runs out at a junction draws its branch from the scene's random
/// stream; once an interval vehicle's trajectories may have drawn at different frames, that
/// draw is not the nominal's, and the scene says so (terminal, ego no longer exact). 1.12.1
/// never draws.
#[test]
fn an_ego_draw_after_the_interval_vehicles_may_have_drawn_is_flagged() {
    for profile in Profile::ALL {
        let mut net = RoadNetwork::new();
        let lane = |a: (f64, f64), b: (f64, f64)| {
            traffic::Lane::straight(glam::DVec2::new(a.0, a.1), glam::DVec2::new(b.0, b.1))
        };
        // The ego's fork, far from the other vehicle's fork.
        net.add_lane("a", "b", lane((0.0, 0.0), (60.0, 0.0)));
        net.add_lane("b", "c", lane((60.0, 0.0), (160.0, 20.0)));
        net.add_lane("b", "d", lane((60.0, 0.0), (160.0, -20.0)));
        net.add_lane("p", "q", lane((0.0, 1000.0), (70.0, 1000.0)));
        net.add_lane("q", "r", lane((70.0, 1000.0), (170.0, 1020.0)));
        net.add_lane("q", "s", lane((70.0, 1000.0), (170.0, 980.0)));
        let net = Arc::new(net);
        let mut scene = Scene::new(net.clone(), profile, SpeedGrid::default(), 3);
        let mut ego = Vehicle::new(
            &net,
            profile,
            glam::DVec2::new(0.0, 0.0),
            0.0,
            10.0,
            Behavior::Ego { speed_index: 1 },
        );
        ego.target_speed = 10.0;
        scene.push(ego).expect("valid vehicle");
        let mut v = Vehicle::new(
            &net,
            profile,
            glam::DVec2::new(0.0, 1000.0),
            0.0,
            5.0,
            Behavior::Linear(LinearParams::nominal(profile)),
        );
        v.target_speed = 20.0;
        v.enable_lane_change = false;
        scene.push(v).expect("valid vehicle");
        let theta = ParamBox::nominal(profile);
        let mut s =
            IntervalScene::new(&scene, theta, Predictor::Sound, CollisionTest::Off).expect("scene");
        let mut exact = Vec::new();
        for _ in 0..8 {
            s.step_decision_with(MetaAction::Idle, FRAMES_PER_DECISION, DT, u32::MAX, |s| {
                exact.push(s.ego_exact());
            });
        }
        match profile {
            Profile::V2018 => {
                assert!(exact.contains(&false), "the ego's draw was not flagged");
                assert!(s.possibly_crashed());
                // Flagged only once the other vehicle may have drawn: not at the start.
                assert!(exact[0]);
            }
            Profile::V1_12 => assert!(exact.iter().all(|&e| e)),
        }
    }
}

/// The dense-road scenes do exercise the crash model: sampled vehicles crash into each other
/// (and are checked after it) in a good share of the runs, with no sound miss.
#[test]
fn dense_roads_make_sampled_vehicles_crash() {
    for profile in Profile::ALL {
        let mut all = Tally::default();
        for seed in 0..100u64 {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let scene = dense(profile, &mut rng);
            let actions = random_actions(&mut rng, 5);
            let (t, failure) = run(&scene, &actions, &mut rng, false);
            assert!(failure.is_none(), "{}", failure.unwrap_or_default());
            all.add(&t);
        }
        eprintln!(
            "dense {:4}: {} vehicle-frames, {} of them crashed samples",
            profile.name(),
            all.total,
            all.crashed
        );
        assert!(
            all.crashed * 20 > all.total,
            "{profile:?}: only {} crashed of {}",
            all.crashed,
            all.total
        );
    }
}

#[test]
fn split_parameter_covers_the_box_exactly_and_reports_bad_splits() {
    let profile = Profile::V1_12;
    let theta = ParamBox::nominal(profile);
    let base =
        IntervalScene::new(&roundabout(profile, 3), theta, Predictor::Sound, CollisionTest::Off)
            .expect("scene");
    let tracked: Vec<usize> = base.interval_vehicles().collect();
    let n = tracked.len();
    let subs = base.split_parameter(4, 3).expect("split");
    assert_eq!(subs.len(), 3usize.pow(u32::try_from(n).expect("few")));
    // Per vehicle, the parts of θ_b[1] tile [lo, hi]: sorted, they chain end to start.
    for &i in &tracked {
        let mut parts: Vec<(f64, f64)> = subs
            .iter()
            .map(|s| s.parameter_box(i).expect("box"))
            .map(|b| (b.lo.theta_b[1], b.hi.theta_b[1]))
            .collect();
        parts.sort_by(|a, b| a.0.total_cmp(&b.0));
        parts.dedup();
        assert_eq!(parts.len(), 3);
        // (Exact: the parts share their bounds bit for bit.)
        assert_eq!(parts[0].0.to_bits(), theta.lo.theta_b[1].to_bits());
        assert_eq!(parts[2].1.to_bits(), theta.hi.theta_b[1].to_bits());
        assert!(
            parts.windows(2).all(|w| w[0].1.to_bits() == w[1].0.to_bits() && w[0].0 < w[0].1),
            "{parts:?}"
        );
        // The other components are untouched.
        for s in &subs {
            let b = s.parameter_box(i).expect("box");
            assert_eq!((b.lo.theta_a, b.hi.theta_a), (theta.lo.theta_a, theta.hi.theta_a));
            assert_eq!(
                (b.lo.theta_b[0], b.hi.theta_b[0]),
                (theta.lo.theta_b[0], theta.hi.theta_b[0])
            );
        }
    }
    // Every combination once: vehicle 0's part varies fastest.
    let key = |s: &IntervalScene| -> Vec<u64> {
        tracked.iter().map(|&i| s.parameter_box(i).expect("box").lo.theta_b[1].to_bits()).collect()
    };
    let mut keys: Vec<Vec<u64>> = subs.iter().map(key).collect();
    keys.sort();
    keys.dedup();
    assert_eq!(keys.len(), subs.len());
    // One part is the scene itself.
    let one = base.split_parameter(0, 1).expect("one part");
    assert_eq!(one.len(), 1);
    assert_eq!(one[0].parameter_box(tracked[0]), base.parameter_box(tracked[0]));
    // Bad splits name what was expected.
    for (component, parts, needle) in
        [(5, 2, "0..=4"), (4, 0, "at least one part"), (4, 9, "expected at most 4096")]
    {
        let e = base.split_parameter(component, parts).expect_err("bad split");
        assert!(
            matches!(e, traffic::PredictionError::InvalidSplit { .. })
                && e.to_string().contains(needle),
            "{e}"
        );
    }
}

fn in_box(b: &ParamBox, p: &LinearParams) -> bool {
    (0..3).all(|k| b.lo.theta_a[k] <= p.theta_a[k] && p.theta_a[k] <= b.hi.theta_a[k])
        && (0..2).all(|k| b.lo.theta_b[k] <= p.theta_b[k] && p.theta_b[k] <= b.hi.theta_b[k])
}

/// What a refined run measured: (interval lower-bound sum, point return, pieces, piece-frames
/// of the sample checked against the pieces holding its θ, the first failure).
struct RefinedRun {
    lower: f64,
    point: f64,
    pieces: usize,
    checked: usize,
    failure: Option<String>,
}

/// Property 1 on a refined state: refined where the pieces report contacts along the actions
/// (as the refining agent does, `rounds` times) and on `extra` random vehicles, then the
/// discounted sum of the refined reward lower bounds against the point return of one sampled
/// θ (vertices and interior points, per vehicle and component), with every piece whose box
/// holds the sample checked to bound every vehicle at every frame of the 5 s, until the ego
/// crashes.
fn refined_run(profile: Profile, seed: u64, rounds: usize, extra: usize) -> RefinedRun {
    let gamma = 0.9;
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x005E_ED0F_AE1F);
    let env = Roundabout::new(RoundaboutConfig::paper(profile)).expect("config");
    let scene = env.reset(seed);
    let theta = ParamBox::nominal(profile);
    let mdp = IntervalRoundabout::sound(env.clone(), theta).expect("mdp");
    let mut state = mdp.refined_state(&scene).expect("state");
    let tracked: Vec<usize> = state.base().interval_vehicles().collect();
    let actions = random_actions(&mut rng, 5);
    for _ in 0..rounds {
        let culprits = mdp.culprits(&state, &actions);
        if culprits.is_empty() || state.refine(&culprits, 24).expect("refines") == 0 {
            break;
        }
    }
    for _ in 0..extra {
        let j = tracked[rng.random_range(0..tracked.len())];
        state.refine_vehicle(j, 24).expect("refines");
    }
    let mut sample = state.base().nominal().clone();
    let mut thetas = vec![None; sample.vehicles().len()];
    for &i in &tracked {
        let p = draw_theta(&mut rng, &theta);
        thetas[i] = Some(p);
        sample.vehicles_mut()[i].behavior = Behavior::Linear(p);
    }
    let reward = env.reward_model();
    let mut run =
        RefinedRun { lower: 0.0, point: 0.0, pieces: state.len(), checked: 0, failure: None };
    let (mut discount, mut interval_done, mut point_done) = (1.0, false, false);
    let duration = env.config().duration;
    for &a in &actions {
        // Every frame of the pieces that hold the sample's θ, stepped from the decision's start
        // (before the refined state is), against the sample's frames.
        // The bounds of frame f hold while no piece may have crashed the ego before it (a
        // possible crash changes that piece's ego, and the refined state is terminal).
        let mut piece_frames: Vec<(usize, Vec<Vec<StateBounds>>)> = Vec::new();
        let mut valid = FRAMES_PER_DECISION as usize;
        if !interval_done && !point_done {
            for (k, piece) in state.scenes().enumerate() {
                let holds = state.focus(k).is_none_or(|m| {
                    piece.parameter_box(m).zip(thetas[m]).is_some_and(|(b, p)| in_box(&b, &p))
                });
                let mut s = piece.clone();
                let (mut frames, mut frame) = (Vec::new(), 0);
                s.step_decision_with(a, FRAMES_PER_DECISION, DT, duration, |s| {
                    frame += 1;
                    if holds {
                        frames
                            .push(tracked.iter().map(|&i| s.bounds(i).expect("bounds")).collect());
                    }
                    if s.possibly_crashed() {
                        valid = valid.min(frame);
                    }
                });
                if holds {
                    piece_frames.push((k, frames));
                }
            }
        }
        if !interval_done {
            let o = mdp.predict_refined(&mut state, a);
            run.lower += discount * o.reward_lower;
            interval_done = o.maybe_terminal;
        }
        let mut sample_frames: Vec<Vec<Vehicle>> = Vec::new();
        if !point_done {
            sample.ego_act(a);
            for _ in 0..FRAMES_PER_DECISION {
                sample.act();
                sample.step(DT).expect("a valid time step");
                if ego_crashed(&sample) {
                    // (The bounds hold until the ego crashes: a terminal state.)
                    break;
                }
                sample_frames.push(tracked.iter().map(|&i| sample.vehicles()[i]).collect());
                if profile == Profile::V2018 && ego_crashed(&sample) {
                    break;
                }
            }
            run.point += discount * reward.reward(&sample, a).clamp(0.0, 1.0);
            point_done = ego_crashed(&sample);
        }
        discount *= gamma;
        for (k, frames) in &piece_frames {
            for (f, (bounds, vehicles)) in frames.iter().zip(&sample_frames).take(valid).enumerate()
            {
                run.checked += 1;
                for ((b, v), &i) in bounds.iter().zip(vehicles).zip(&tracked) {
                    if !b.contains(v) && run.failure.is_none() {
                        run.failure = Some(format!(
                            "{profile:?} seed {seed}: piece {k} (focus {:?}) misses vehicle {i} at frame {f}",
                            state.focus(*k)
                        ));
                    }
                }
            }
        }
    }
    run
}

/// Property 1 on refined states for one case (see the two property tests below).
fn check_refined(seed: u64, v2018: bool, rounds: usize, extra: usize) -> Result<(), TestCaseError> {
    let profile = if v2018 { Profile::V2018 } else { Profile::V1_12 };
    let run = refined_run(profile, seed, rounds, extra);
    prop_assert!(run.failure.is_none(), "{}", run.failure.unwrap_or_default());
    prop_assert!(run.lower <= run.point + 1e-12, "lower {} > point {}", run.lower, run.point);
    Ok(())
}

proptest! {
    // 10,000 cases in all, as two tests of 5,000 (even and odd seeds) that the test harness
    // runs on two threads: each case runs every piece of a refined state for 5 s.
    #![proptest_config(ProptestConfig { cases: 5_000, ..ProptestConfig::default() })]

    /// Property 1 on refined states: the minimum over the pieces of the reward lower bounds,
    /// summed, never exceeds the point return of the same actions with any θ ∈ Θ, and every
    /// piece whose box holds the sampled θ bounds the sample (even seeds).
    #[test]
    fn refined_rewards_lower_bound_the_point_return(
        seed in any::<u64>(),
        v2018 in any::<bool>(),
        rounds in 0_usize..4,
        extra in 0_usize..3,
    ) {
        check_refined(seed & !1, v2018, rounds, extra)?;
    }

    /// The same on odd seeds.
    #[test]
    fn refined_rewards_lower_bound_the_point_return_odd_seeds(
        seed in any::<u64>(),
        v2018 in any::<bool>(),
        rounds in 0_usize..4,
        extra in 0_usize..3,
    ) {
        check_refined(seed | 1, v2018, rounds, extra)?;
    }
}

/// The refined runs over fixed seeds: the pieces are used (refinement happens and the sample
/// is checked against pieces of refined vehicles), and Property 1 holds on each.
#[test]
fn refinement_happens_and_keeps_the_lower_bound() {
    let (mut refined, mut checked) = (0, 0);
    for seed in 0..60u64 {
        for profile in Profile::ALL {
            let run = refined_run(profile, seed, 3, 1);
            assert!(run.failure.is_none(), "{}", run.failure.unwrap_or_default());
            assert!(run.lower <= run.point + 1e-12, "{profile:?} seed {seed}");
            refined += usize::from(run.pieces > 1);
            checked += run.checked;
        }
    }
    assert_eq!(refined, 120, "every run refines at least one vehicle (the extra one)");
    assert!(checked > 5000, "{checked} piece-frames checked");
}
