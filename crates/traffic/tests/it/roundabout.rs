//! The roundabout: geometry against the recorded roads, spawning, the MDP loop (rewards,
//! termination, available actions) and the ambiguity hooks.

use std::sync::Arc;

use mdp::{DeterministicMdp, checked_step};
use traffic::{
    Behavior, MetaAction, OtherVehicles, ParamBox, Profile, Roundabout, RoundaboutConfig, SceneRng,
    Shape, roundabout_network,
};

use super::recording;

fn c_file(profile: Profile) -> traffic::Recording {
    match profile {
        Profile::V2018 => recording("highway-env-2018", "c_roundabout_idm_seed2.json"),
        Profile::V1_12 => recording("highway-env-1.12", "c_roundabout_idm_seed2_default.json"),
    }
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-12 * (1.0 + a.abs())
}

fn same_shape(a: &Shape, b: &Shape) -> bool {
    match (a, b) {
        (Shape::Straight { start: s1, end: e1 }, Shape::Straight { start: s2, end: e2 }) => {
            s1.abs_diff_eq(*s2, 1e-12) && e1.abs_diff_eq(*e2, 1e-12)
        }
        (
            Shape::Sine { start: s1, end: e1, amplitude: a1, pulsation: w1, phase: p1 },
            Shape::Sine { start: s2, end: e2, amplitude: a2, pulsation: w2, phase: p2 },
        ) => {
            s1.abs_diff_eq(*s2, 1e-12)
                && e1.abs_diff_eq(*e2, 1e-12)
                && close(*a1, *a2)
                && close(*w1, *w2)
                && close(*p1, *p2)
        }
        (
            Shape::Circular {
                center: c1,
                radius: r1,
                start_phase: a1,
                end_phase: b1,
                direction: d1,
            },
            Shape::Circular {
                center: c2,
                radius: r2,
                start_phase: a2,
                end_phase: b2,
                direction: d2,
            },
        ) => {
            c1.abs_diff_eq(*c2, 1e-12)
                && close(*r1, *r2)
                && close(*a1, *a2)
                && close(*b1, *b2)
                && close(*d1, *d2)
        }
        _ => false,
    }
}

#[test]
fn code_built_networks_match_the_recorded_roads_lane_by_lane() {
    for profile in Profile::ALL {
        let recorded = c_file(profile);
        let recorded = recorded.scene.network();
        let built = roundabout_network(profile);
        assert_eq!(built.len(), recorded.len(), "{profile:?}: lane count");
        assert_eq!(built.len(), if profile == Profile::V2018 { 28 } else { 32 });
        for (a, b) in built.lanes_in_order().iter().zip(recorded.lanes_in_order()) {
            assert_eq!(built.describe(*a), recorded.describe(*b), "{profile:?}: graph order");
            let (la, lb) = (built.lane(*a), recorded.lane(*b));
            assert!(
                same_shape(la.shape(), lb.shape()),
                "{profile:?} {:?}: {:?} vs {:?}",
                built.describe(*a),
                la,
                lb
            );
            assert_eq!(la.speed_limit(), lb.speed_limit());
            assert_eq!(la.line_types(), lb.line_types(), "{:?}", built.describe(*a));
            assert!(close(la.width(), lb.width()));
        }
        // Exit nodes list the ring continuation first, the exit spur second.
        let ex = built.node("ex").unwrap();
        let names: Vec<_> = built
            .outgoing(ex)
            .iter()
            .map(|&r| built.node_name(built.road_nodes(r).1).to_owned())
            .collect();
        assert_eq!(names, ["ee", "exs"]);
    }
}

#[test]
fn reset_places_the_ego_as_the_env_does_and_is_seeded() {
    for profile in Profile::ALL {
        let env = Roundabout::new(RoundaboutConfig {
            other_vehicles: OtherVehicles::Idm,
            ..RoundaboutConfig::paper(profile)
        })
        .unwrap();
        let scene = env.reset(3);
        let recorded = c_file(profile);
        let (ego, rec) = (&scene.vehicles()[0], &recorded.scene.vehicles()[0]);
        assert!(
            ego.position.abs_diff_eq(rec.position, 1e-12),
            "{profile:?}: {} vs {}",
            ego.position,
            rec.position
        );
        assert!(
            close(ego.heading, rec.heading)
                && close(ego.speed, rec.speed)
                && close(ego.target_speed, rec.target_speed)
        );
        assert_eq!(ego.behavior, rec.behavior);
        assert_eq!(ego.route.len(), rec.route.len());
        assert_eq!(scene.vehicles().len(), 5);
        // Same seed, same scene; another seed, another one.
        assert_eq!(env.reset(3).vehicles(), scene.vehicles());
        assert_ne!(env.reset(4).vehicles()[1].position, scene.vehicles()[1].position);
        // Every other vehicle has a route to one of the three destinations.
        let net = env.network();
        for v in &scene.vehicles()[1..] {
            let last = v.route.steps().last().expect("a planned route");
            let end = net.node_name(net.road_nodes(last.road).1).to_owned();
            assert!(traffic::DESTINATIONS.contains(&end.as_str()), "{end}");
        }
    }
}

#[test]
fn linear_traffic_gets_parameters_inside_the_box() {
    for profile in Profile::ALL {
        let env = Roundabout::new(RoundaboutConfig::paper(profile)).expect("config");
        let bounds = ParamBox::nominal(profile);
        for seed in 0..20 {
            let params = env.reset(seed).true_parameters();
            assert_eq!(params[0], None);
            for p in &params[1..] {
                assert!(bounds.contains(&p.expect("linear")), "{p:?}");
            }
        }
    }
}

#[test]
fn episodes_end_after_the_duration_and_2018_rewards_stay_in_the_unit_interval() {
    for profile in Profile::ALL {
        let env = Roundabout::new(RoundaboutConfig::paper(profile)).expect("config");
        for seed in 0..10 {
            let mut scene = env.reset(seed);
            let mut buf = Vec::new();
            let mut decisions = 0;
            loop {
                buf.clear();
                env.actions(&scene, &mut buf);
                assert_eq!(buf[0], MetaAction::Idle, "IDLE first");
                let outcome = match profile {
                    Profile::V2018 => checked_step(&env, &mut scene, MetaAction::Idle)
                        .expect("2018 rewards lie in [0, 1]"),
                    Profile::V1_12 => env.step(&mut scene, MetaAction::Idle),
                };
                decisions += 1;
                let crashed = scene.ego().unwrap().crashed;
                if outcome.terminal || env.is_truncated(&scene) {
                    assert!(
                        crashed || decisions == 11,
                        "{profile:?} seed {seed}: ended after {decisions}"
                    );
                    break;
                }
                assert!(decisions < 11);
            }
        }
    }
}

#[test]
fn available_actions_follow_the_env_order() {
    let env = Roundabout::new(RoundaboutConfig::paper(Profile::V1_12)).expect("config");
    let mut scene = env.reset(0);
    let mut buf = Vec::new();
    env.actions(&scene, &mut buf);
    assert_eq!(buf, [MetaAction::Idle, MetaAction::Faster, MetaAction::Slower]);
    // At the top speed there is no FASTER.
    env.step(&mut scene, MetaAction::Faster);
    buf.clear();
    env.actions(&scene, &mut buf);
    assert_eq!(buf, [MetaAction::Idle, MetaAction::Slower]);
}

#[test]
fn route_models_set_the_branch_at_the_next_exit() {
    let env = Roundabout::new(RoundaboutConfig::paper(Profile::V2018)).unwrap();
    let net = env.network();
    let scene = env.reset(1);
    let stay = scene.with_route_branch(0);
    let leave = scene.with_route_branch(1);
    assert!(Arc::ptr_eq(stay.network(), scene.network()), "the network is shared, not copied");
    let mut changed = 0;
    for ((s, l), orig) in stay.vehicles().iter().zip(leave.vehicles()).zip(scene.vehicles()).skip(1)
    {
        if net.branches_at_next_intersection(&orig.route) == 0 {
            continue;
        }
        let end = |r: &traffic::Route| {
            net.node_name(net.road_nodes(r.steps().last().unwrap().road).1).to_owned()
        };
        let (es, el) = (end(&s.route), end(&l.route));
        // Branch 0 continues on the ring (a two-letter ring node), branch 1 takes the spur.
        assert_eq!(es.len(), 2, "{es}");
        assert!(el.ends_with('s') && el.len() == 3, "{el}");
        changed += 1;
    }
    assert!(changed > 0);
    // The ego's route is never touched.
    assert_eq!(stay.vehicles()[0].route, scene.vehicles()[0].route);
    // Random routes: each vehicle picks one of the branches.
    let mut rng = SceneRng::seed_from_u64(9);
    let random = scene.with_random_routes(&mut rng);
    for (r, (s, l)) in
        random.vehicles().iter().zip(stay.vehicles().iter().zip(leave.vehicles())).skip(1)
    {
        assert!(r.route == s.route || r.route == l.route);
    }
}

/// The route models (every branch, and random ones) are valid scenes in both profiles: no route
/// step names a lane its road lacks (highway-env's `set_route_at_intersection` copies the
/// current lane's id onto the next road, which may have fewer lanes), they simulate, and they
/// give interval states.
#[test]
fn route_models_are_valid_scenes_in_both_profiles() {
    let mut foreign_ids = 0;
    for profile in Profile::ALL {
        let env = Roundabout::new(RoundaboutConfig::paper(profile)).expect("config");
        let net = env.network();
        let mdp = traffic::IntervalRoundabout::sound(env.clone(), ParamBox::nominal(profile))
            .expect("valid box");
        for seed in 0..20 {
            let scene = env.reset(seed);
            let mut rng = SceneRng::seed_from_u64(seed);
            for mut model in [
                scene.with_route_branch(0),
                scene.with_route_branch(1),
                scene.with_random_routes(&mut rng),
            ] {
                model.validate().expect("a valid scene");
                mdp.interval_state(&model).expect("an interval state");
                foreign_ids += model
                    .vehicles()
                    .iter()
                    .flat_map(|v| v.route.steps())
                    .filter(|st| st.lane.is_some_and(|l| usize::from(l) >= net.lane_count(st.road)))
                    .count();
                for _ in 0..3 {
                    checked_step(&env, &mut model, MetaAction::Idle).expect("steps");
                }
            }
        }
    }
    assert_eq!(foreign_ids, 0, "route steps naming a lane their road does not have");
}

#[test]
fn resampled_behaviours_stay_in_the_box_and_change() {
    let env = Roundabout::new(RoundaboutConfig::paper(Profile::V1_12)).expect("config");
    let scene = env.reset(5);
    let bounds = ParamBox::nominal(Profile::V1_12);
    let mut rng = SceneRng::seed_from_u64(1);
    let other = scene.with_resampled_behaviors(&mut rng, &bounds).expect("a valid box");
    for (a, b) in other.true_parameters().iter().zip(scene.true_parameters()).skip(1) {
        let (a, b) = (a.unwrap(), b.unwrap());
        assert!(bounds.contains(&a));
        assert_ne!(a, b);
    }
    // Positions are untouched; only parameters moved.
    assert_eq!(other.vehicles()[1].position, scene.vehicles()[1].position);
    let nominal = scene.with_parameters(traffic::LinearParams::nominal(Profile::V1_12));
    assert!(nominal.vehicles()[1..].iter().all(|v| v.behavior == Behavior::Linear(traffic::LinearParams::nominal(Profile::V1_12))));
}

#[test]
fn resampling_in_an_invalid_box_is_an_error() {
    let env = Roundabout::new(RoundaboutConfig::paper(Profile::V1_12)).expect("config");
    let scene = env.reset(5);
    let nominal = ParamBox::nominal(Profile::V1_12);
    let mut nan = nominal;
    nan.lo.theta_a[1] = f64::NAN;
    let mut reversed = nominal;
    reversed.hi.theta_b[0] = reversed.lo.theta_b[0] - 1.0;
    let mut infinite = nominal;
    infinite.hi.theta_b[1] = f64::INFINITY;
    for (bounds, component) in
        [(nan, "theta_a[1]"), (reversed, "theta_b[0]"), (infinite, "theta_b[1]")]
    {
        let mut rng = SceneRng::seed_from_u64(1);
        let e = scene.with_resampled_behaviors(&mut rng, &bounds).expect_err("invalid box");
        assert!(
            matches!(e, traffic::TrafficError::InvalidParameterBox { component: c, .. } if c == component),
            "{e:?}"
        );
        assert!(e.to_string().contains(component), "{e}");
        // The stream is untouched: the next valid draw is the first one.
        let first = scene.with_resampled_behaviors(&mut rng, &nominal).expect("valid");
        let again = scene
            .with_resampled_behaviors(&mut SceneRng::seed_from_u64(1), &nominal)
            .expect("valid");
        assert_eq!(first.true_parameters(), again.true_parameters());
    }
}

#[test]
fn clones_replay_identically() {
    for profile in Profile::ALL {
        let env = Roundabout::new(RoundaboutConfig::paper(profile)).expect("config");
        let scene = env.reset(11);
        let (mut a, mut b) = (scene.clone(), scene.clone());
        for action in
            [MetaAction::Faster, MetaAction::Idle, MetaAction::LaneLeft, MetaAction::Slower]
        {
            let oa = env.step(&mut a, action);
            let ob = env.step(&mut b, action);
            assert_eq!(oa, ob);
        }
        assert_eq!(a.vehicles(), b.vehicles());
        assert_ne!(a.vehicles(), scene.vehicles());
    }
}

#[test]
fn straight_road_builder_matches_the_recorded_roads() {
    for (era, profile) in
        [("highway-env-2018", Profile::V2018), ("highway-env-1.12", Profile::V1_12)]
    {
        let rec = recording(era, "a_idm_three_lanes.json");
        let limit = if profile == Profile::V2018 { None } else { Some(30.0) };
        let built = traffic::RoadNetwork::straight_road(3, 10000.0, limit);
        let recorded = rec.scene.network();
        assert_eq!(built.len(), recorded.len());
        for (a, b) in built.lanes_in_order().iter().zip(recorded.lanes_in_order()) {
            assert_eq!(built.describe(*a), recorded.describe(*b));
            let (la, lb) = (built.lane(*a), recorded.lane(*b));
            assert!(same_shape(la.shape(), lb.shape()));
            assert_eq!(la.speed_limit(), lb.speed_limit());
            if profile == Profile::V1_12 {
                assert_eq!(la.line_types(), lb.line_types());
            }
        }
    }
}

#[test]
fn collisions_follow_each_profile() {
    use glam::DVec2;
    use traffic::{Scene, SpeedGrid, Vehicle};
    for profile in Profile::ALL {
        let net = Arc::new(traffic::RoadNetwork::straight_road(1, 1000.0, None));
        let make = |x: f64, speed: f64| {
            Vehicle::new(&net, profile, DVec2::new(x, 0.0), 0.0, speed, Behavior::Idm)
        };
        // Overlapping now: both crash within the step, in both profiles.
        let mut scene = Scene::new(net.clone(), profile, SpeedGrid::default(), 0);
        scene.push(make(10.0, 10.0)).expect("valid vehicle");
        scene.push(make(13.0, 5.0)).expect("valid vehicle");
        scene.step(1.0 / 15.0).expect("a valid time step");
        assert!(scene.vehicles().iter().all(|v| v.crashed), "{profile:?}");
        // Closing in, 5.67 m apart after the step (beyond L, within the 1.12.1 sweep): 1.12.1
        // schedules impacts and marks the crash at the next step; 2018 sees no overlap.
        let mut scene = Scene::new(net.clone(), profile, SpeedGrid::default(), 0);
        scene.push(make(10.0, 20.0)).expect("valid vehicle");
        scene.push(make(17.0, 0.0)).expect("valid vehicle");
        scene.step(1.0 / 15.0).expect("a valid time step");
        assert!(scene.vehicles().iter().all(|v| !v.crashed), "{profile:?}");
        match profile {
            Profile::V1_12 => {
                assert!(scene.vehicles().iter().all(|v| v.impact.is_some()));
                scene.step(1.0 / 15.0).expect("a valid time step");
                // The impacts were applied (and crashed set); the pair may schedule new ones.
                assert!(scene.vehicles().iter().all(|v| v.crashed));
            }
            Profile::V2018 => assert!(scene.vehicles().iter().all(|v| v.impact.is_none())),
        }
    }
}

#[test]
fn the_normalised_reward_keeps_1_12_crashes_during_lane_changes_in_the_unit_interval() {
    use traffic::{RewardModel, RewardScale};
    let env = Roundabout::new(RoundaboutConfig::paper(Profile::V1_12)).expect("paper config");
    assert_eq!(env.config().reward, RewardScale::Normalised);
    let mut scene = env.reset(1);
    let reference = RewardModel::new(Profile::V1_12, RewardScale::Reference);
    let normalised = env.reward_model();
    for crashed in [false, true] {
        for index in 0..3_u8 {
            let ego = &mut scene.vehicles_mut()[0];
            ego.crashed = crashed;
            ego.behavior = Behavior::Ego { speed_index: index };
            for action in [MetaAction::Idle, MetaAction::LaneLeft] {
                let r = normalised.reward(&scene, action);
                assert!(
                    (0.0..=1.0).contains(&r),
                    "crashed {crashed}, index {index}, {action:?}: {r}"
                );
            }
        }
    }
    // The reference 1.12.1 mapping gives −0.04 to a crash during a lane change (at speed index 0);
    // the 2018 mapping gives 0.
    let ego = &mut scene.vehicles_mut()[0];
    ego.crashed = true;
    ego.behavior = Behavior::Ego { speed_index: 0 };
    assert!((reference.reward(&scene, MetaAction::LaneLeft) - (-0.05 / 1.2)).abs() < 1e-12);
    assert!(normalised.reward(&scene, MetaAction::LaneLeft).abs() < 1e-12);
    // Without a crash at top speed both give 1.
    let ego = &mut scene.vehicles_mut()[0];
    ego.crashed = false;
    ego.behavior = Behavior::Ego { speed_index: 2 };
    assert!((reference.reward(&scene, MetaAction::Idle) - 1.0).abs() < 1e-12);
    assert!((normalised.reward(&scene, MetaAction::Idle) - 1.0).abs() < 1e-12);
}

#[test]
fn every_route_branch_gives_a_valid_scene() {
    // The exit roads have one lane, the ring two: a route's lane id on the ring must not be
    // copied onto an exit (the scene would fail `validate`, and could not be stepped in general).
    for profile in Profile::ALL {
        let env = Roundabout::new(RoundaboutConfig::paper(profile)).expect("config");
        for seed in 0..20 {
            let scene = env.reset(seed);
            assert!(
                scene.vehicles().iter().all(|v| matches!(
                    env.network().branches_at_next_intersection(&v.route),
                    0 | 2
                )),
                "every intersection of the roundabout has two branches"
            );
            let mut rng = SceneRng::seed_from_u64(seed);
            let random = scene.with_random_routes(&mut rng);
            random.validate().unwrap_or_else(|e| panic!("{profile:?} seed {seed} random: {e}"));
            for k in [0, 1, 2, 3, 99, usize::MAX] {
                let s = scene.with_route_branch(k);
                s.validate().unwrap_or_else(|e| panic!("{profile:?} seed {seed} branch {k}: {e}"));
                let same = scene.with_route_branch(k % 2);
                let routes =
                    |s: &traffic::Scene| s.vehicles().iter().map(|v| v.route).collect::<Vec<_>>();
                assert_eq!(routes(&s), routes(&same), "branch {k} is branch {}", k % 2);
                // And it steps.
                let mut stepped = s.clone();
                for _ in 0..15 {
                    stepped.act();
                    stepped.step(0.1).expect("a valid time step");
                }
                stepped
                    .validate()
                    .unwrap_or_else(|e| panic!("{profile:?} seed {seed} branch {k} stepped: {e}"));
            }
        }
    }
}

/// A parsed scene numbers its roads in file order; the action set must come from its own
/// network, equal to that of the same scene on the roundabout's network.
#[test]
fn a_parsed_scene_gets_the_action_sets_of_its_own_roads() {
    let env = Roundabout::new(RoundaboutConfig::paper(Profile::V2018)).expect("valid");
    let recording = c_file(Profile::V2018);
    let (parsed_net, own_net) = (recording.scene.network().clone(), env.network().clone());
    // The file lists `ex → exs` right after `ex → ee`: its road numbers differ from the
    // roundabout's, on the ring as on the ego's entry.
    let renumbered = |from: &str, to: &str| {
        parsed_net.road_index(from, to).expect("parsed")
            != own_net.road_index(from, to).expect("own")
    };
    assert!(renumbered("ex", "exs") && renumbered("ser", "ses") && renumbered("sx", "se"));

    let mut scene = recording.scene.clone();
    let (mut parsed, mut twin_actions) = (Vec::new(), Vec::new());
    let mut lane_changes_offered = 0;
    for (k, &action) in recording.actions.iter().enumerate() {
        // The same scene built on the roundabout's network: the ego's lanes renamed into it.
        let mut twin = env.reset(0);
        let mut ego = *scene.ego().expect("ego");
        for lane in [&mut ego.lane, &mut ego.target_lane] {
            let (from, to, id) = parsed_net.describe(*lane);
            *lane = own_net.lane_index(&from, &to, id).expect("same roads");
        }
        twin.vehicles_mut()[0] = ego;
        parsed.clear();
        twin_actions.clear();
        env.actions(&scene, &mut parsed);
        env.actions(&twin, &mut twin_actions);
        assert_eq!(parsed, twin_actions, "decision {k}");
        lane_changes_offered += parsed.iter().filter(|a| a.is_lane_change()).count();
        if checked_step(&env, &mut scene, action).expect("in range").terminal {
            break;
        }
    }
    assert!(lane_changes_offered > 0, "the run offers lane changes somewhere");
}
