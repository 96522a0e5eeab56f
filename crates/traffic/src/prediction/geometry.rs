//! Sound lane geometry over a position box: local coordinates `(s, r)`, the lane heading at an
//! interval of longitudinal positions, and `wrap_to_pi` of an interval.
//!
//! Every function encloses the value the point code of [`crate::Lane`] computes in floating
//! point for **every** point of the box. The formulas mirror the point code operation by
//! operation, so that outward rounding of each interval primitive also covers the rounding of
//! the point computation (rounding to nearest is monotone). The one exception is the polar
//! angle of circular lanes, bounded around the box centre's angle by the box's angular radius
//! and widened by [`ANGLE_MARGIN`].

use crate::lane::ROUND_PAD;
use std::f64::consts::{PI, TAU};

use interval::Interval;

pub(crate) use super::boxes::PosBox;
use super::boxes::ftz;
use crate::lane::{Lane, Shape, wrap_to_pi};

/// Widening of the polar angle range of a circular lane (covers libm's `atan2` error and the
/// rounding of the point code's `start + wrap(φ − start) − start`), rad.
pub(crate) const ANGLE_MARGIN: f64 = 1e-12;

/// `[−π, π]` with the float constant: the range of the point `wrap_to_pi`.
const FULL_TURN: Interval = match Interval::new(-PI, PI) {
    Ok(i) => i,
    Err(_) => Interval::ENTIRE,
};

/// Encloses `lane.local_coordinates(p)` for every `p` of the box. Returns the entire line for
/// `s` when a circular lane's box contains the centre or straddles the angle cut.
pub(crate) fn local_coordinates(lane: &Lane, b: PosBox) -> (Interval, Interval) {
    match *lane.shape() {
        Shape::Straight { .. } | Shape::Sine { .. } => match super::segment::segment(lane) {
            Some(f) => {
                let (s, q) = f.coordinates_of(b);
                (s, f.r_of(s, q))
            }
            None => (Interval::ENTIRE, Interval::ENTIRE),
        },
        Shape::Circular { center, radius, start_phase, direction, .. } => {
            let (dx, dy) = (ftz(b.x - center.x), ftz(b.y - center.y));
            let rho = (dx.sqr() + dy.sqr()).sqrt().unwrap_or(Interval::ENTIRE);
            let r = direction * (radius - rho);
            let s = polar_offset(dx, dy, start_phase)
                .map_or(Interval::ENTIRE, |phi| phi * direction * radius);
            (s, r)
        }
    }
}

/// A lower bound of `|r|` over the box for a circular lane (the radial distance to the
/// centre line; no polar angle needed), `0` for other shapes.
pub(crate) fn lateral_gap(lane: &Lane, b: PosBox) -> f64 {
    match *lane.shape() {
        Shape::Circular { center, radius, .. } => {
            let (dx, dy) = (b.x - center.x, b.y - center.y);
            let rho = (dx.sqr() + dy.sqr()).sqrt().unwrap_or(Interval::ENTIRE);
            (radius - rho).mig()
        }
        _ => 0.0,
    }
}

/// The range of `wrap_to_pi(atan2(dy, dx) − start)` over the box, widened by [`ANGLE_MARGIN`];
/// `None` if the box may contain the centre or the range may cross the cut at ±π.
///
/// Every point of the box lies within the half-diagonal `h` of the box centre `c`, so seen
/// from the lane's centre its polar angle differs from `c`'s by at most `asin(h/|c|)`, which
/// is bounded by `x/√(1 − x²)` with `x = h/|c|` (one `atan2` instead of four corners).
fn polar_offset(dx: Interval, dy: Interval, start: f64) -> Option<Interval> {
    if !(dx.is_bounded() && dy.is_bounded()) {
        return None;
    }
    let (cx, cy) = (0.5 * (dx.lo() + dx.hi()), 0.5 * (dy.lo() + dy.hi()));
    let (hx, hy) = ((dx.hi() - cx).max(cx - dx.lo()), (dy.hi() - cy).max(cy - dy.lo()));
    // Overestimate h and underestimate |c| by a relative 1e-12 to cover their rounding.
    let h = (hx * hx + hy * hy).sqrt() * (1.0 + ROUND_PAD);
    let rho = (cx * cx + cy * cy).sqrt() * (1.0 - ROUND_PAD);
    let x = h / rho;
    if x.is_nan() || x >= 0.5 {
        return None;
    }
    let spread = x / (1.0 - x * x).sqrt() * (1.0 + ROUND_PAD);
    let w = wrap_to_pi(cy.atan2(cx) - start);
    let (lo, hi) = (w - spread - ANGLE_MARGIN, w + spread + ANGLE_MARGIN);
    // The cut at ±π must not lie inside the range.
    if lo <= -PI || hi >= PI {
        return None;
    }
    Interval::new(lo, hi).ok()
}

/// Encloses `lane.heading_at(s)` for every `s` of the interval.
pub(crate) fn heading_at(lane: &Lane, s: Interval) -> Interval {
    match *lane.shape() {
        Shape::Straight { .. } => Interval::point(lane.segment().2).unwrap_or(Interval::ENTIRE),
        Shape::Sine { amplitude, pulsation, phase, .. } => {
            let heading = lane.segment().2;
            ((s * pulsation + phase).cos() * (amplitude * pulsation)).atan() + heading
        }
        Shape::Circular { radius, start_phase, direction, .. } => {
            let phi = (s * direction / radius).unwrap_or(Interval::ENTIRE) + start_phase;
            phi + PI / 2.0 * direction
        }
    }
}

/// Encloses the point `wrap_to_pi(a)` (floor-modulo with the float π and 2π) for every `a` of
/// the interval: a shift by a multiple of 2π when the whole interval lies in one period, else
/// `[−π, π]`.
pub(crate) fn wrap(a: Interval) -> Interval {
    wrap_shift(a).unwrap_or(FULL_TURN)
}

/// [`wrap`] when the whole interval lies in one period, where the point `wrap_to_pi` is the
/// continuous shift `a − 2π·q` (slope 1); `None` otherwise.
pub(crate) fn wrap_shift(a: Interval) -> Option<Interval> {
    wrap_turns(a).map(|(m, _)| m - PI)
}

/// For an interval in one period of `wrap_to_pi`: `(m, k)` with `m = a + π − k` (in
/// `[0, 2π)`) and `k` an enclosure of the multiple `q·2π` the point code subtracts from every
/// point of `a` (so the real `wrap_to_pi(x) = x − q·2π` there); `None` otherwise.
pub(crate) fn wrap_turns(a: Interval) -> Option<(Interval, Interval)> {
    if !a.is_bounded() {
        return None;
    }
    let t = a + PI;
    // ⌊x⌋, with the two common cases without libm's `floor` (no rounding instruction on
    // baseline x86-64).
    let x = t.lo() / TAU;
    let q = if (0.0..1.0).contains(&x) {
        0.0
    } else if (-1.0..0.0).contains(&x) {
        -1.0
    } else {
        x.floor()
    };
    if !q.is_finite() {
        return None;
    }
    // m = t − q·2π must lie in [0, 2π) for every point: then the point code's remainder is
    // exactly t − q·2π (or its rounding, for negative t), which this enclosure contains.
    // (`scale` keeps q = 0 an exact 0, without subnormal bounds.)
    let k = Interval::new(q, q).map_or(Interval::ENTIRE, |q| q * TAU);
    let m = t - k;
    (m.lo() >= 0.0 && m.hi() < TAU).then_some((m, k))
}

#[cfg(test)]
mod tests {
    use glam::DVec2;

    use super::*;
    use crate::lane::LineType;

    fn iv(lo: f64, hi: f64) -> Interval {
        Interval::new(lo, hi).expect("valid")
    }

    fn lanes() -> Vec<Lane> {
        vec![
            Lane::straight(DVec2::new(2.0, 170.0), DVec2::new(2.0, 42.5)),
            Lane::new(
                Shape::Sine {
                    start: DVec2::new(7.0, 42.5),
                    end: DVec2::new(7.0, 25.5),
                    amplitude: 5.0,
                    pulsation: 2.0 * PI / 85.0,
                    phase: -PI / 2.0,
                },
                4.0,
                None,
                false,
                [LineType::Continuous; 2],
            ),
            crate::prediction::test_ring(DVec2::ZERO, -1.0),
        ]
    }

    #[test]
    fn boxes_enclose_every_sampled_point() {
        for lane in lanes() {
            for k in 0..40 {
                let s0 = lane.length() * f64::from(k) / 40.0;
                let c = lane.position(s0, 0.7);
                let b = PosBox { x: iv(c.x - 0.8, c.x + 0.3), y: iv(c.y - 0.2, c.y + 1.1) };
                let (s, r) = local_coordinates(&lane, b);
                let h = heading_at(&lane, s);
                for i in 0..=6 {
                    for j in 0..=6 {
                        let p = DVec2::new(
                            b.x.lo() + b.x.width() * f64::from(i) / 6.0,
                            b.y.lo() + b.y.width() * f64::from(j) / 6.0,
                        );
                        let (ps, pr) = lane.local_coordinates(p);
                        assert!(s.contains(ps) && r.contains(pr), "{lane:?} {p} {s} {r}");
                        assert!(h.contains(lane.heading_at(ps)), "{lane:?} {ps} {h}");
                    }
                }
            }
        }
    }

    #[test]
    fn wrap_encloses_the_point_wrap() {
        for (lo, hi) in [(-0.3, 0.4), (3.0, 3.2), (-7.0, -6.5), (12.0, 12.1), (-3.2, -3.1)] {
            let w = wrap(iv(lo, hi));
            for k in 0..=50 {
                let a = lo + (hi - lo) * f64::from(k) / 50.0;
                assert!(w.contains(wrap_to_pi(a)), "{lo} {hi} {a} {w}");
            }
            assert!(w.width() < hi - lo + 1e-12 || w == FULL_TURN, "{w}");
        }
        assert_eq!(wrap(iv(3.0, 3.2)), FULL_TURN);
        assert!(wrap(iv(12.0, 12.1)).hi() < PI);
    }
}
