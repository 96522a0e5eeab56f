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
