//! Collision tests between the exact ego and an interval vehicle: highway-env's worst-case
//! test (highway-env `vehicle/uncertainty/prediction.py`, `IntervalVehicle.check_collision`)
//! and a sound, conservative separating-axis test over the box.

use crate::lane::{ROUND_PAD, SOUND_PAD};
use glam::DVec2;

use interval::Interval;

use super::StateBounds;
use super::boxes::SoundBox;
use crate::profile::Profile;
use crate::scene::rotated_rectangles_intersect;
use crate::vehicle::{LENGTH, Vehicle, WIDTH};

/// Which worst-case collision test an interval scene applies after each frame.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum CollisionTest {
    /// Sound: flags a collision whenever *some* state of the box could make the point
    /// simulator's collision test fire (a separating-axis test over the box's positions,
    /// headings and speeds, with the swept displacement in 1.12.1). See
    /// [`possible_collision`].
    Sound,
    /// highway-env's `IntervalVehicle` worst-case test (highway-env
    /// `vehicle/uncertainty/prediction.py`, `IntervalVehicle.check_collision`), see
    /// [`worst_case_collision`]. Not sound: it uses the nominal heading.
    Reference,
    /// No worst-case test (only the nominal vehicles' own collisions), as highway-env 1.12.1
    /// behaves in practice.
    Off,
}

/// highway-env's worst-case test (`vehicle/uncertainty/prediction.py`,
/// `IntervalVehicle.check_collision`): skip unless the ego's position lies in the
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

/// Sound worst-case test: `true` unless **no** state of the box can collide with the ego
/// under the profile's point test (a separating-axis test over the box: `rectangles_may_touch`
/// in this module's source).
///
/// The 2018 test needs a corner or an edge midpoint of one rectangle (scaled to 0.9) inside the
/// other one *mirrored about its axis* (the reference's point-in-rectangle test rotates the
/// wrong way), so one of the two mirrored pairs must overlap; 1.12.1's `handle_collisions`
/// (a true separating-axis test) fires when the full-size
/// rectangles overlap, or will within `dt` once one is swept by the relative displacement
/// `(v_a − v_b)·dt`. Both are ruled out when some edge direction of either rectangle separates
/// the projections for every state of the box.
#[must_use]
pub fn possible_collision(ego: &Vehicle, bounds: &StateBounds, profile: Profile, dt: f64) -> bool {
    let point = |x: f64| Interval::point(x).unwrap_or(Interval::ENTIRE);
    let iv = |p: [f64; 2]| Interval::new(p[0], p[1]).unwrap_or(Interval::ENTIRE);
    let e = SoundBox {
        x: point(ego.position.x),
        y: point(ego.position.y),
        heading: point(ego.heading),
        speed: point(ego.speed),
    };
    let o = SoundBox {
        x: iv(bounds.x),
        y: iv(bounds.y),
        heading: iv(bounds.heading),
        speed: iv(bounds.speed),
    };
    match profile {
        // The point test's points of one rectangle are checked against the other rectangle
        // mirrored about its own axis (`point_in_rotated_rectangle` rotates by +α): a hit means
        // that one of the two mirrored pairs overlaps.
        Profile::V2018 => {
            let mirrored = |b: &SoundBox| SoundBox { heading: -b.heading, ..*b };
            rectangles_may_touch(&e, &mirrored(&o), 0.9, 0.0).is_some()
                || rectangles_may_touch(&mirrored(&e), &o, 0.9, 0.0).is_some()
        }
        Profile::V1_12 => rectangles_may_touch(&e, &o, 1.0, dt).is_some(),
    }
}

/// Whether two vehicles' rectangles (`scale`·L × `scale`·W, centred anywhere in the boxes `a`
/// and `b`, with headings and speeds in their intervals) may overlap, or, for `dt > 0`, may be
/// about to within `dt` (1.12.1's swept test, `handle_collision_sat`'s `will_intersect`); if so
/// a bound on the impact each may get, per position component (meaningful for 1.12.1's full
/// scale).
///
/// Necessary conditions of a hit: the quick reject (centres within the diagonal plus the speed
/// times dt), and, on each of the four edge directions `n` of the two rectangles that the
/// separating-axis test projects on, `|Δc·n| ≤ e_a(n) + e_b(n) + |disp·n|`, with `e(n)` the
/// projected half-extent `l/2·|u·n| + w/2·|w·n|` and `disp = (v_a − v_b)·dt` (evaluated over
/// the heading and speed intervals; 1e-9 m of slack for the point code's rounding). The
/// impact is half the smallest overlap on those axes (on each axis at most the longer of the
/// two projections, `2·e_a(n) + |disp·n|` or `2·e_b(n)`, and at most `e_a(n) + e_b(n) +
/// |disp·n| − |Δc·n|`), and at most half of `diagonal + |disp|`.
pub(crate) fn rectangles_may_touch(a: &SoundBox, b: &SoundBox, scale: f64, dt: f64) -> Option<f64> {
    let (length, width) = (scale * LENGTH, scale * WIDTH);
    let diagonal = (length * length + width * width).sqrt() * (1.0 + ROUND_PAD);
    let gap = |p: Interval, q: Interval| (p.lo() - q.hi()).max(q.lo() - p.hi()).max(0.0);
    let (gx, gy) = (gap(a.x, b.x), gap(a.y, b.y));
    let speeds = (a.speed.mag() + b.speed.mag()) * dt;
    let reach = diagonal + a.speed.mag().max(b.speed.mag()) * dt + SOUND_PAD;
    if (gx * gx + gy * gy).sqrt() > reach {
        return None;
    }
    let (dx, dy) = (b.x - a.x, b.y - a.y);
    let ((sa, ca), (sb, cb)) = (a.heading.sin_cos(), b.heading.sin_cos());
    // (u, w) of each rectangle: u = (cos ψ, sin ψ), w = (−sin ψ, cos ψ).
    let axes = [(ca, sa), (-sa, ca), (cb, sb), (-sb, cb)];
    let mut overlap = diagonal + speeds;
    for &(nx, ny) in &axes {
        let proj = dx * nx + dy * ny;
        let ext = |c: Interval, s: Interval| {
            (c * nx + s * ny).abs() * (length / 2.0) + (-s * nx + c * ny).abs() * (width / 2.0)
        };
        let disp = ((a.speed * ca - b.speed * cb) * nx + (a.speed * sa - b.speed * sb) * ny) * dt;
        let (ea, eb) = (ext(ca, sa), ext(cb, sb));
        let room = ea + eb + disp.abs();
        if proj.mig() > room.hi() + SOUND_PAD {
            return None;
        }
        // The overlap of two overlapping intervals is at most the longer one (the swept
        // projection of a, 2·e_a + |disp·n|, or that of b, 2·e_b), and at most the sum of
        // their half-extents less the distance of their centres (`room − |Δc·n|`).
        let longer = (ea * 2.0 + disp.abs()).hi().max((eb * 2.0).hi());
        let closer = (room - proj.abs()).hi();
        overlap = overlap.min(longer).min(closer.max(0.0));
    }
    // The impact is half the smallest overlap over the axes, along a unit axis.
    Some(0.5 * overlap * (1.0 + SOUND_PAD) + SOUND_PAD)
}

#[cfg(test)]
mod tests {
    use proptest::prelude::*;

    use super::*;

    fn vehicle(x: f64, y: f64, heading: f64, speed: f64) -> Vehicle {
        super::super::test_vehicle(Profile::V2018, x, y, heading, speed)
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 2000, ..ProptestConfig::default() })]

        /// Whenever a state of the box (position, heading, speed) makes the point simulator's
        /// collision code fire against the ego (2018's `check_collision`, in both orders;
        /// 1.12.1's `handle_collisions` with the ego first: a crash or an impact), the sound
        /// test fires too.
        #[test]
        fn sound_test_covers_every_point_collision(
            ex in -6.0..6.0f64, ey in -6.0..6.0f64, eh in -3.2..3.2f64, ev in 0.0..15.0f64,
            ox in -6.0..6.0f64, oy in -6.0..6.0f64, oh in -3.2..3.2f64,
            w in 0.0..3.0f64, h in 0.0..3.0f64, hw in 0.0..0.5f64, vw in 0.0..4.0f64,
            u in proptest::array::uniform4(0.0..1.0f64),
        ) {
            let dt = 1.0 / 15.0;
            let bounds = StateBounds {
                x: [ox, ox + w], y: [oy, oy + h], heading: [oh, oh + hw], speed: [8.0, 8.0 + vw],
            };
            for profile in [Profile::V2018, Profile::V1_12] {
                let mut ego = vehicle(ex, ey, eh, ev);
                let mut other = vehicle(ox + u[0] * w, oy + u[1] * h, oh + u[2] * hw, 8.0 + u[3] * vw);
                let hit = match profile {
                    Profile::V2018 => {
                        let (mut e2, mut o2) = (ego, other);
                        crate::scene::check_collision_2018(&mut ego, &mut other);
                        crate::scene::check_collision_2018(&mut o2, &mut e2);
                        ego.crashed || o2.crashed
                    }
                    Profile::V1_12 => {
                        crate::scene::handle_collision_sat(&mut ego, &mut other, dt);
                        ego.crashed || ego.impact.is_some()
                    }
                };
                if hit {
                    prop_assert!(possible_collision(&ego, &bounds, profile, dt), "{profile:?}");
                }
            }
            // The reference test looks at the projection of the ego on the box only.
            let _ = worst_case_collision(&vehicle(ex, ey, eh, ev), &bounds, oh, Profile::V1_12);
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 4000, ..ProptestConfig::default() })]

        /// Whenever two states of two boxes make 1.12.1's `handle_collisions` give an impact,
        /// the boxes may touch and each component of either impact is within the bound
        /// `rectangles_may_touch` returns (near-parallel and crossing pairs, tight and wide
        /// boxes).
        #[test]
        fn impacts_are_within_the_bound(
            ax in -1.0..1.0f64, ay in -1.0..1.0f64, ah in -3.2..3.2f64, av in 0.0..20.0f64,
            bx in -6.0..6.0f64, by in -3.0..3.0f64, parallel in proptest::bool::ANY,
            turn in -3.2..3.2f64, bv in 0.0..20.0f64,
            w in proptest::array::uniform4(0.0..2.0f64), hw in 0.0..0.3f64, vw in 0.0..3.0f64,
            u in proptest::array::uniform8(0.0..1.0f64),
        ) {
            let dt = 1.0 / 15.0;
            let bh = if parallel { ah + turn * 0.05 } else { ah + turn };
            let iv = |lo: f64, width: f64| Interval::new(lo, lo + width).expect("valid");
            let boxes = [
                SoundBox { x: iv(ax, w[0]), y: iv(ay, w[1]), heading: iv(ah, hw), speed: iv(av, vw) },
                SoundBox { x: iv(bx, w[2]), y: iv(by, w[3]), heading: iv(bh, hw), speed: iv(bv, vw) },
            ];
            let at = |b: &SoundBox, k: usize| {
                let p = |x: Interval, t: f64| x.lo() + t * x.width();
                vehicle(p(b.x, u[k]), p(b.y, u[k + 1]), p(b.heading, u[k + 2]), p(b.speed, u[k + 3]))
            };
            let (mut a, mut b) = (at(&boxes[0], 0), at(&boxes[1], 4));
            crate::scene::handle_collision_sat(&mut a, &mut b, dt);
            for d in [a.impact, b.impact].into_iter().flatten() {
                let m = rectangles_may_touch(&boxes[0], &boxes[1], 1.0, dt);
                prop_assert!(m.is_some(), "an impact {d:?} but no possible touch");
                let m = m.unwrap_or(0.0);
                prop_assert!(d.x.abs() <= m && d.y.abs() <= m, "impact {d:?} above {m}");
            }
        }
    }

    /// The separating-axis test tells apart a vehicle in the next lane (4 m aside, parallel),
    /// which a disc of the rectangles' reach around the ego would flag, from one that overlaps.
    #[test]
    fn a_vehicle_in_the_next_lane_is_not_a_possible_collision() {
        let ego = vehicle(0.0, 0.0, 0.0, 10.0);
        let beside = StateBounds {
            x: [-1.0, 1.0],
            y: [4.0, 4.1],
            heading: [-0.05, 0.05],
            speed: [9.0, 11.0],
        };
        let touching = StateBounds { y: [1.5, 1.6], ..beside };
        for profile in [Profile::V2018, Profile::V1_12] {
            assert!(!possible_collision(&ego, &beside, profile, 1.0 / 15.0), "{profile:?}");
            assert!(possible_collision(&ego, &touching, profile, 1.0 / 15.0), "{profile:?}");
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
