//! Property tests of the mathematical claims: heading wrap, speed-index rounding, lane round
//! trips and predicates, and the pruned closest-lane search.

use std::f64::consts::PI;

use glam::DVec2;
use proptest::prelude::*;
use traffic::{Lane, LineType, Profile, Shape, SpeedGrid, roundabout_network, wrap_to_pi};

fn lane_strategy() -> impl Strategy<Value = Lane> {
    let pt = || (-200.0..200.0f64, -200.0..200.0f64).prop_map(|(x, y)| DVec2::new(x, y));
    let straight = (pt(), 5.0..200.0f64, -PI..PI).prop_map(|(s, len, a)| {
        Lane::new(
            Shape::Straight { start: s, end: s + len * DVec2::new(a.cos(), a.sin()) },
            4.0,
            None,
            false,
            [LineType::None; 2],
        )
    });
    let sine = (pt(), 5.0..200.0f64, -PI..PI, 0.0..6.0f64, 0.01..0.2f64, -PI..PI).prop_map(
        |(s, len, a, amp, w, ph)| {
            let end = s + len * DVec2::new(a.cos(), a.sin());
            Lane::new(
                Shape::Sine { start: s, end, amplitude: amp, pulsation: w, phase: ph },
                4.0,
                None,
                false,
                [LineType::None; 2],
            )
        },
    );
    let circ = (pt(), 10.0..50.0f64, -PI..PI, 0.1..2.5f64, prop::bool::ANY).prop_map(
        |(c, r, p0, span, cw)| {
            let k = if cw { 1.0 } else { -1.0 };
            let shape = Shape::Circular {
                center: c,
                radius: r,
                start_phase: p0,
                end_phase: p0 + k * span,
                direction: k,
            };
            Lane::new(shape, 4.0, None, false, [LineType::None; 2])
        },
    );
    prop_oneof![straight, sine, circ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn wrap_to_pi_lands_in_the_half_open_interval_and_keeps_the_angle(a in -1e3..1e3f64) {
        let w = wrap_to_pi(a);
        prop_assert!((-PI..PI).contains(&w));
        let turns = (a - w) / (2.0 * PI);
        prop_assert!((turns - turns.round()).abs() < 1e-9);
    }

    #[test]
    fn speed_index_rounds_to_the_nearest_grid_speed(n in 2usize..8, lo in -5.0..20.0f64, step in 1.0..10.0f64, u in -50.0..80.0f64) {
        let speeds: Vec<f64> = (0..n).map(|i| lo + step * i as f64).collect();
        let grid = SpeedGrid::new(&speeds).unwrap();
        for (i, s) in speeds.iter().enumerate() {
            prop_assert_eq!(grid.index_of(*s), i);
        }
        let i = grid.index_of(u);
        prop_assert!(i < n);
        let d = (u - speeds[i]).abs();
        // No other grid speed is strictly closer (ties may go either way: half-to-even).
        for s in &speeds {
            prop_assert!((u - s).abs() >= d - 1e-9);
        }
        prop_assert!(grid.index_of(u + 1.0) >= i);
    }

    #[test]
    fn lane_coordinates_round_trip(lane in lane_strategy(), fs in 0.0..1.0f64, r in -2.0..2.0f64) {
        let s = fs * lane.length();
        let (s2, r2) = lane.local_coordinates(lane.position(s, r));
        prop_assert!((s2 - s).abs() < 1e-7 && (r2 - r).abs() < 1e-7, "{s} {r} -> {s2} {r2}");
    }

    #[test]
    fn on_lane_predicates_agree_with_local_coordinates(lane in lane_strategy(), fs in 0.0..0.999f64, r in -6.0..6.0f64, margin in 0.0..1.5f64) {
        let s = fs * lane.length();
        let p = lane.position(s, r);
        let (_, r2) = lane.local_coordinates(p);
        prop_assume!((r2.abs() - (2.0 + margin)).abs() > 1e-6 && (r2.abs() - 8.0).abs() > 1e-6);
        prop_assert_eq!(lane.on_lane(p, margin), r2.abs() <= 2.0 + margin);
        prop_assert_eq!(lane.is_reachable_from(p), r2.abs() <= 8.0);
        prop_assert!(lane.distance(p) >= 0.0);
        prop_assert!((lane.distance(p) - r2.abs()).abs() < 1e-9);
    }

    #[test]
    fn pruned_closest_lane_search_finds_the_first_minimum(x in -220.0..220.0f64, y in -220.0..220.0f64, h in -PI..PI, v2018 in prop::bool::ANY) {
        let profile = if v2018 { Profile::V2018 } else { Profile::V1_12 };
        let net = roundabout_network(profile);
        let p = DVec2::new(x, y);
        let heading = if v2018 { None } else { Some(h) };
        let full = net.closest_lane(p, heading, None);
        let metric = |i: traffic::LaneIndex| heading.map_or(net.lane(i).distance(p), |h| net.lane(i).distance_with_heading(p, h));
        let brute = net.lanes_in_order().iter().copied().fold(None, |best: Option<(traffic::LaneIndex, f64)>, i| {
            let d = metric(i);
            match best { Some((_, bd)) if bd <= d => best, _ => Some((i, d)) }
        }).unwrap().0;
        prop_assert_eq!(full, brute);
        for hint in net.lanes_in_order().iter().step_by(5) {
            prop_assert_eq!(net.closest_lane(p, heading, Some(*hint)), brute);
        }
    }
}
