//! Collision tests between the exact ego and an interval vehicle: highway-env's worst-case
//! test (spec §12.4) and a sound, conservative disc test.

use glam::DVec2;

use super::StateBounds;
use crate::profile::Profile;
use crate::scene::rotated_rectangles_intersect;
use crate::vehicle::{LENGTH, Vehicle, WIDTH};

/// Which worst-case collision test an interval scene applies after each frame.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum CollisionTest {
    /// Sound: flags a collision whenever *some* position of the box could make the point
    /// simulator's collision test fire (centre distance within the rectangles' reach, plus the
    /// swept displacement in 1.12.1). See [`possible_collision`].
    Sound,
    /// highway-env's `IntervalVehicle` worst-case test (spec §12.4), see
    /// [`worst_case_collision`]. Not sound: it uses the nominal heading.
    Reference,
    /// No worst-case test (only the nominal vehicles' own collisions), as highway-env 1.12.1
    /// behaves in practice.
    Off,
}

/// highway-env's worst-case test (spec §12.4): skip unless the ego's position lies in the
/// position box enlarged by ±L; project the ego's position onto the box; test the rectangles
/// (projection, L, W, the interval vehicle's nominal heading) and (ego, 0.9L, 0.9W, ego
/// heading) with the profile's `rotated_rectangles_intersect`.
///
/// The reference 1.12.1 simulator never calls it (the ego is first in the list and only pairs
/// i < j are checked, so the ego's plain test runs instead); the 2018 tree calls it for every
/// interval vehicle against the ego. Here it is live in both profiles.
#[must_use]
pub fn worst_case_collision(
    ego: &Vehicle,
    bounds: &StateBounds,
    nominal_heading: f64,
    profile: Profile,
) -> bool {
    let p = ego.position;
    let inside = bounds.x[0] - LENGTH <= p.x
        && p.x <= bounds.x[1] + LENGTH
        && bounds.y[0] - LENGTH <= p.y
        && p.y <= bounds.y[1] + LENGTH;
    if !inside {
        return false;
    }
    // np.minimum(np.maximum(p, lo), hi): not `clamp`, which rejects inverted bounds.
    let projection =
        DVec2::new(p.x.max(bounds.x[0]).min(bounds.x[1]), p.y.max(bounds.y[0]).min(bounds.y[1]));
    rotated_rectangles_intersect(
        (projection, LENGTH, WIDTH, nominal_heading),
        (p, 0.9 * LENGTH, 0.9 * WIDTH, ego.heading),
        profile,
    )
}

/// Sound worst-case test: `true` unless **no** position of the box can collide with the ego
/// under the profile's point test.
///
/// Two rectangles of half-diagonal ρ can only touch when their centres are within 2ρ; the
/// 2018 test scales both to 0.9; the 1.12.1 separating-axis test also sweeps one rectangle by
/// the relative displacement `(v_a − v_b)·dt`, at most `(|v_ego| + max |v|)·dt` long. The test
/// compares the distance from the ego's centre to the box with that reach (plus 1e-9 m).
#[must_use]
pub fn possible_collision(ego: &Vehicle, bounds: &StateBounds, profile: Profile, dt: f64) -> bool {
    let p = ego.position;
    let gap = |lo: f64, hi: f64, x: f64| (lo.min(hi) - x).max(x - lo.max(hi)).max(0.0);
    let dx = gap(bounds.x[0], bounds.x[1], p.x);
    let dy = gap(bounds.y[0], bounds.y[1], p.y);
    let distance = (dx * dx + dy * dy).sqrt();
    let diagonal = (LENGTH * LENGTH + WIDTH * WIDTH).sqrt();
    let reach = match profile {
        Profile::V2018 => 0.9 * diagonal,
        Profile::V1_12 => {
            let v = bounds.speed[0].abs().max(bounds.speed[1].abs());
            diagonal + (ego.speed.abs() + v) * dt
        }
    };
    distance <= reach + 1e-9
}

#[cfg(test)]
mod tests {
    use proptest::prelude::*;

    use super::*;
    use crate::vehicle::Behavior;

    fn vehicle(x: f64, y: f64, heading: f64, speed: f64) -> Vehicle {
        let net = crate::network::RoadNetwork::straight_road(1, 100.0, None);
        let mut v =
            Vehicle::new(&net, Profile::V2018, DVec2::new(x, y), heading, speed, Behavior::Idm);
        v.position = DVec2::new(x, y);
        v
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 2000, ..ProptestConfig::default() })]

        /// Whenever a position of the box makes the point rectangle test fire (2018 at 0.9
        /// scale, 1.12.1 at full scale), the sound test fires too.
        #[test]
        fn sound_test_covers_every_point_collision(
            ex in -6.0..6.0f64, ey in -6.0..6.0f64, eh in -3.2..3.2f64,
            ox in -6.0..6.0f64, oy in -6.0..6.0f64, oh in -3.2..3.2f64,
            w in 0.0..3.0f64, h in 0.0..3.0f64, u in 0.0..1.0f64, t in 0.0..1.0f64,
        ) {
            let ego = vehicle(ex, ey, eh, 10.0);
            let bounds = StateBounds { x: [ox, ox + w], y: [oy, oy + h], heading: [oh, oh], speed: [8.0, 12.0] };
            let p = DVec2::new(ox + u * w, oy + t * h);
            for (profile, scale) in [(Profile::V2018, 0.9), (Profile::V1_12, 1.0)] {
                let hit = rotated_rectangles_intersect(
                    (p, scale * LENGTH, scale * WIDTH, oh),
                    (ego.position, scale * LENGTH, scale * WIDTH, ego.heading),
                    profile,
                );
                if hit {
                    prop_assert!(possible_collision(&ego, &bounds, profile, 1.0 / 15.0));
                }
            }
            // The reference test looks at the projection of the ego on the box only.
            let _ = worst_case_collision(&ego, &bounds, oh, Profile::V1_12);
        }
    }

    #[test]
    fn reference_test_uses_the_projection_and_the_nominal_heading() {
        let ego = vehicle(0.0, 0.0, 0.0, 10.0);
        let far =
            StateBounds { x: [20.0, 21.0], y: [0.0, 0.5], heading: [0.0, 0.0], speed: [5.0, 5.0] };
        assert!(!worst_case_collision(&ego, &far, 0.0, Profile::V2018));
        assert!(!possible_collision(&ego, &far, Profile::V2018, 0.1));
        let near = StateBounds { x: [3.0, 21.0], y: [0.0, 0.5], ..far };
        assert!(worst_case_collision(&ego, &near, 0.0, Profile::V2018));
        assert!(possible_collision(&ego, &near, Profile::V1_12, 0.1));
    }
}
