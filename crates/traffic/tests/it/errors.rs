//! Errors reach the caller as `TrafficError` values naming the offending input.

use traffic::{Profile, RoadNetwork, Roundabout, RoundaboutConfig, TrafficError, replay_text};

fn bad_field(text: &str) -> (String, String) {
    match replay_text("f.json", text, None) {
        Err(TrafficError::BadRecording { file, field, .. }) => (file, field),
        other => panic!("expected a bad-recording error, got {other:?}"),
    }
}

#[test]
fn bad_recordings_name_the_file_and_the_field() {
    assert_eq!(bad_field("{").1, "<root>");
    assert_eq!(bad_field("{}").1, "versions");
    assert_eq!(bad_field(r#"{"versions": {"highway-env": "0.1"}}"#).1, "versions.highway-env");
    let road = r#"{"versions": {"highway-env": "1.12.1"}, "road": [{"index": ["a", "b", 0], "width": 4, "kind": "straight", "start": [0, 0], "end": [1, "x"]}]}"#;
    assert_eq!(bad_field(road), ("f.json".to_owned(), "road[0].end[1]".to_owned()));
    let kind = road.replace(r#""kind": "straight""#, r#""kind": "spiral""#);
    assert_eq!(bad_field(&kind).1, "road[0].kind");
    let good_road = road.replace(r#"[1, "x"]"#, "[100, 0]");
    let no_initial = good_road.clone();
    assert_eq!(bad_field(&no_initial).1, "initial");
    let with_initial = good_road.trim_end_matches('}').to_owned()
        + r#", "initial": [{"x": 0, "y": 0, "heading": 0, "speed": 1, "crashed": false, "lane_index": ["a", "q", 0], "target_lane_index": ["a", "b", 0], "target_speed": 1, "params": {"class": "IDMVehicle"}}]}"#;
    let (_, field) = bad_field(&with_initial);
    assert_eq!(field, "initial[0].lane_index");
    let class =
        with_initial.replace("IDMVehicle", "Tram").replace(r#"["a", "q", 0]"#, r#"["a", "b", 0]"#);
    assert_eq!(bad_field(&class).1, "initial[0].params.class");
}

#[test]
fn long_non_ascii_values_are_cut_on_a_character_boundary() {
    let long_e = format!("\"{}\"", "é".repeat(30));
    let road = format!(r#"{{"versions": {{"highway-env": "1.12.1"}}, "road": {long_e}}}"#);
    // A valid road and initial vehicle, so that parsing reaches `dt`.
    let dt = format!(
        r#"{{"versions": {{"highway-env": "1.12.1"}}, "road": [{{"index": ["a", "b", 0], "width": 4, "kind": "straight", "start": [0, 0], "end": [100, 0]}}], "initial": [{{"x": 0, "y": 0, "heading": 0, "speed": 1, "crashed": false, "lane_index": ["a", "b", 0], "target_lane_index": ["a", "b", 0], "target_speed": 1, "params": {{"class": "IDMVehicle"}}}}], "dt": "{}"}}"#,
        "α".repeat(50)
    );
    // 30 two-byte characters: 60 bytes but 32 characters with the quotes, shown whole. 50 α: cut
    // after 40 characters (the quote and 39 α).
    let cases = [
        (road.as_str(), "road", long_e.clone()),
        (dt.as_str(), "dt", format!("\"{}...", "α".repeat(39))),
    ];
    for (text, field, shown) in cases {
        let Err(TrafficError::BadRecording { field: f, reason, .. }) =
            replay_text("f.json", text, None)
        else {
            panic!("expected a bad-recording error for {field}")
        };
        assert_eq!(f, field);
        assert!(reason.ends_with(&format!(", found {shown}")), "{reason}");
    }
}

#[test]
fn unknown_lanes_and_bad_configs_are_errors() {
    let net = RoadNetwork::straight_road(2, 100.0, None);
    assert!(matches!(net.lane_index("0", "1", 2), Err(TrafficError::UnknownLane { .. })));
    let msg = net.lane_index("0", "9", 0).unwrap_err().to_string();
    assert!(msg.contains('9'), "{msg}");
    let err = Roundabout::new(RoundaboutConfig {
        duration: 0,
        ..RoundaboutConfig::paper(Profile::V2018)
    })
    .unwrap_err();
    assert!(matches!(err, TrafficError::BadConfig { field: "duration", .. }));
    let err = Roundabout::new(RoundaboutConfig {
        incoming_destination: Some(3),
        ..RoundaboutConfig::paper(Profile::V1_12)
    })
    .unwrap_err();
    assert!(err.to_string().contains("incoming_destination"), "{err}");
    let long = vec![traffic::RouteStep::default(); traffic::ROUTE_CAPACITY + 1];
    assert!(matches!(traffic::Route::new(&long), Err(TrafficError::RouteTooLong { .. })));
}

mod scene_checks {
    use std::sync::Arc;

    use glam::DVec2;
    use traffic::{
        Behavior, CollisionTest, IntervalScene, LaneIndex, ParamBox, PredictionError, Predictor,
        Profile, RoadNetwork, Route, RouteStep, Scene, SpeedGrid, TrafficError, Vehicle,
    };

    fn road(limit: Option<f64>) -> Arc<RoadNetwork> {
        Arc::new(RoadNetwork::straight_road(2, 500.0, limit))
    }

    fn car(net: &RoadNetwork, x: f64) -> Vehicle {
        Vehicle::new(net, Profile::V1_12, DVec2::new(x, 0.0), 0.0, 10.0, Behavior::Idm)
    }

    fn invalid(e: Result<(), TrafficError>) -> (usize, &'static str, String) {
        match e {
            Err(TrafficError::InvalidVehicle { index, field, value, .. }) => (index, field, value),
            other => panic!("expected an invalid-vehicle error, got {other:?}"),
        }
    }

    #[test]
    fn push_rejects_vehicles_the_network_cannot_step() {
        let net = road(None);
        let mut scene = Scene::new(net.clone(), Profile::V1_12, SpeedGrid::default(), 0);
        scene.push(car(&net, 10.0)).expect("a vehicle of the network");
        // A lane the network does not have, named with the vehicle's index.
        let mut v = car(&net, 40.0);
        v.lane = LaneIndex { road: 0, id: 5 };
        let (index, field, value) = invalid(scene.push(v));
        assert_eq!((index, field, value.as_str()), (1, "lane", "(road 0, lane 5)"));
        let mut v = car(&net, 40.0);
        v.target_lane = LaneIndex { road: 3, id: 0 };
        assert_eq!(invalid(scene.push(v)).1, "target_lane");
        // A route through a road of another network.
        let mut v = car(&net, 40.0);
        v.route = Route::new(&[RouteStep { road: 7, lane: None }]).expect("short route");
        let (_, field, value) = invalid(scene.push(v));
        assert_eq!(field, "route");
        assert!(value.contains("road 7"), "{value}");
        // Parameters outside the laws' domains.
        let mut v = car(&net, 40.0);
        v.params.acc_max = -1.0;
        let e = scene.push(v).expect_err("negative acceleration bound");
        assert!(e.to_string().contains("params.acc_max") && e.to_string().contains("-1"), "{e}");
        let mut v = car(&net, 40.0);
        v.speed = f64::NAN;
        assert_eq!(invalid(scene.push(v)).1, "speed");
        let mut v = car(&net, 40.0);
        v.behavior = Behavior::Ego { speed_index: 9 };
        assert_eq!(invalid(scene.push(v)).1, "behavior.speed_index");
        // Nothing invalid was added, and the scene still steps.
        assert_eq!(scene.vehicles().len(), 1);
        scene.validate().expect("valid scene");
        scene.step(1.0 / 15.0).expect("a valid time step");
    }

    #[test]
    fn a_vehicle_too_far_away_is_named_by_its_position() {
        let net = road(None);
        let mut scene = Scene::new(net.clone(), Profile::V1_12, SpeedGrid::default(), 0);
        // At x = 1e308 the default timer (x + y)·π overflows: the error must name the position.
        for (x, y, field) in [
            (1e308, 0.0, "position.x"),
            (-2e9, 0.0, "position.x"),
            (0.0, 1e300, "position.y"),
            (f64::NAN, 0.0, "position.x"),
            (0.0, f64::NEG_INFINITY, "position.y"),
        ] {
            let v = Vehicle::new(&net, Profile::V1_12, DVec2::new(x, y), 0.0, 10.0, Behavior::Idm);
            let (index, f, value) = invalid(scene.push(v));
            assert_eq!((index, f), (0, field), "({x}, {y})");
            assert_eq!(value, if field == "position.x" { x } else { y }.to_string());
            let message = scene.push(v).expect_err("far away").to_string();
            assert!(message.contains("within ±1e9 m"), "{message}");
        }
        // At the bound itself, a vehicle is accepted.
        let edge = Vehicle::new(
            &net,
            Profile::V1_12,
            DVec2::new(traffic::MAX_COORDINATE, 0.0),
            0.0,
            10.0,
            Behavior::Idm,
        );
        scene.push(edge).expect("on the bound");
    }

    #[test]
    fn a_time_step_that_is_not_finite_and_positive_is_refused() {
        let net = road(None);
        let mut scene = Scene::new(net.clone(), Profile::V2018, SpeedGrid::default(), 0);
        scene.push(car(&net, 10.0)).expect("a vehicle of the network");
        let before = format!("{:?}", scene.vehicles());
        for dt in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY, -0.1, 0.0, -0.0] {
            let e = scene.step(dt).expect_err("bad dt");
            assert!(
                matches!(&e, TrafficError::BadConfig { field: "dt", value, .. } if *value == dt.to_string()),
                "{e:?}"
            );
            assert!(e.to_string().contains(&format!("`dt` = {dt}")), "{e}");
            let e = traffic::simulate_decision(
                &mut scene,
                traffic::MetaAction::Idle,
                15,
                dt,
                u32::MAX,
                |_| {},
            )
            .expect_err("bad dt");
            assert!(matches!(e, TrafficError::BadConfig { field: "dt", .. }), "{e:?}");
        }
        assert_eq!(format!("{:?}", scene.vehicles()), before, "nothing moved");
        assert_eq!(scene.decisions(), 0, "no decision counted");
        scene.step(1.0 / 15.0).expect("a valid time step");
        assert_ne!(format!("{:?}", scene.vehicles()), before);
    }

    #[test]
    fn a_vehicle_on_an_empty_network_is_rejected() {
        let net = Arc::new(RoadNetwork::new());
        let mut scene = Scene::new(net.clone(), Profile::V2018, SpeedGrid::default(), 0);
        assert_eq!(invalid(scene.push(car(&net, 0.0))).1, "lane");
    }

    #[test]
    fn bad_speed_limits_are_reported_with_their_lane() {
        for limit in [-5.0, f64::NAN] {
            let net = road(Some(limit));
            let mut scene = Scene::new(net.clone(), Profile::V1_12, SpeedGrid::default(), 0);
            match scene.push(car(&net, 10.0)) {
                Err(TrafficError::BadConfig { field: "speed_limit", value, .. }) => {
                    assert!(value.contains("on lane (0, 1, 0)"), "{value}");
                }
                other => panic!("expected a speed-limit error, got {other:?}"),
            }
        }
    }

    #[test]
    fn changes_through_vehicles_mut_are_caught_by_validate_and_the_predictor() {
        let net = road(None);
        let mut scene = Scene::new(net.clone(), Profile::V1_12, SpeedGrid::default(), 0);
        scene.push(car(&net, 10.0)).expect("valid");
        scene.vehicles_mut()[0].lane = LaneIndex { road: 0, id: 5 };
        assert_eq!(invalid(scene.validate()).1, "lane");
        let e = IntervalScene::new(
            &scene,
            ParamBox::nominal(Profile::V1_12),
            Predictor::Sound,
            CollisionTest::Sound,
        )
        .expect_err("invalid scene");
        assert!(matches!(e, PredictionError::Scene(TrafficError::InvalidVehicle { .. })), "{e}");
        assert!(e.to_string().starts_with("invalid scene: vehicle 0: `lane`"), "{e}");
    }

    #[test]
    fn queries_with_foreign_indices_return_errors_or_nothing() {
        let net = road(None);
        let mut scene = Scene::new(net.clone(), Profile::V1_12, SpeedGrid::default(), 0);
        scene.push(car(&net, 10.0)).expect("valid");
        assert_eq!(
            scene.neighbours(99, None),
            Err(TrafficError::UnknownVehicle { index: 99, count: 1 })
        );
        let foreign = LaneIndex { road: 4, id: 0 };
        assert!(matches!(
            scene.neighbours(0, Some(foreign)),
            Err(TrafficError::UnknownLane { .. })
        ));
        assert_eq!(scene.neighbours(0, None), Ok((None, None)));
        assert!(net.get_lane(foreign).is_none());
        assert!(net.get_lane(LaneIndex { road: 0, id: 1 }).is_some());
        assert_eq!(net.road_count(), 1);
        assert_eq!(net.describe(foreign), ("road 4?".to_owned(), "?".to_owned(), 0));
        // A route of another network: no intersection on it, and nothing changes.
        let mut route = Route::new(&[RouteStep { road: 7, lane: None }]).expect("short route");
        let before = route;
        assert!(!net.set_route_at_intersection(&mut route, 1));
        assert_eq!(route, before);
        assert_eq!(net.branches_at_next_intersection(&route), 0);
    }
}

/// A copied 2018 recording, as JSON, for mutation.
fn roundabout_recording() -> serde_json::Value {
    let path = crate::data_dir().join("highway-env-2018/c_roundabout_idm_seed2.json");
    let text = std::fs::read_to_string(path).expect("recording");
    serde_json::from_str(&text).expect("json")
}

fn replay_error(v: &serde_json::Value) -> (String, String) {
    match replay_text("f.json", &v.to_string(), None) {
        Err(TrafficError::BadRecording { field, reason, .. }) => (field, reason),
        other => panic!("expected a bad-recording error, got {:?}", other.map(|r| r.passes(1e-6))),
    }
}

#[test]
fn a_recording_without_frames_is_an_error_not_a_pass() {
    let mut v = roundabout_recording();
    v["frames"] = serde_json::json!([]);
    let (field, reason) = replay_error(&v);
    assert_eq!(field, "frames");
    assert!(reason.contains("at least one frame"), "{reason}");
}

#[test]
fn a_bad_speed_grid_names_the_bound_at_fault() {
    let mut v = roundabout_recording();
    v["initial"][0]["params"]["SPEED_MAX"] = serde_json::json!(-3.0);
    let (field, reason) = replay_error(&v);
    assert_eq!(field, "initial[0].params.SPEED_MAX");
    assert!(reason.contains("-3") && reason.contains("above SPEED_MIN"), "{reason}");
    let mut v = roundabout_recording();
    v["initial"][0]["params"]["SPEED_COUNT"] = serde_json::json!(12);
    let (field, reason) = replay_error(&v);
    assert_eq!(field, "initial[0].params.SPEED_COUNT");
    assert!(reason.starts_with("12"), "{reason}");
}

#[test]
fn speed_grids_must_be_finite() {
    assert!(traffic::SpeedGrid::new(&[1.0, f64::NAN]).is_none());
    assert!(traffic::SpeedGrid::new(&[f64::NEG_INFINITY, 1.0]).is_none());
    assert!(traffic::SpeedGrid::new(&[0.0, 8.0, 16.0]).is_some());
}
