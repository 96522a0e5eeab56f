//! The segment frame of straight and sine lanes: the coordinates the predictor carries on
//! them (their steps are in [`super::local`]).
//!
//! The point code computes a straight lane's local coordinates as `s = (p − a)·d`,
//! `q = (p − a)·n` (start `a`, unit direction `d`, normal `n`), and a sine lane's as `s` and
//! `r = q − A·sin(ω·s + φ)`. In that frame the Euler step of the position is a translation:
//! `s′ = s + v·dt·cos(α − θ)`, `q′ = q + v·dt·sin(α − θ)` (`θ` the segment heading), so `(s, q)`
//! is carried exactly, with no rotation of an axis-aligned box (which widens `s` and `q` by
//! the other coordinate's width on a slanted lane). See [`super::local`] for the circular
//! lanes.
//!
//! **Rounding.** Every enclosure here holds for the point code's *floating-point* `s`, `q`
//! (and `r`): the real `(p − a)·d` differs from the float by a few ulps of `|p| + |a|`, the
//! float position update by a few ulps of `|p| + v·dt`, the float `d` from the unit vector at
//! angle `θ` by a few ulps; [`margin`] (1e-11 times those magnitudes) covers them with four
//! orders of magnitude to spare, as the circular lanes' margin does.

use glam::DVec2;
use interval::Interval;

use super::boxes::{PosBox, ftz};
use crate::lane::{Lane, Shape};

/// A straight or sine lane's segment frame.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Segment {
    pub(super) start: DVec2,
    dir: DVec2,
    lat: DVec2,
    pub(super) heading: f64,
    /// `(A, ω, φ)` of a sine lane.
    pub(super) sine: Option<(f64, f64, f64)>,
}

/// The segment frame of a straight or sine lane (`None` for circular lanes).
pub(crate) fn segment(lane: &Lane) -> Option<Segment> {
    let (dir, lat, heading) = lane.segment();
    match *lane.shape() {
        Shape::Straight { start, .. } => Some(Segment { start, dir, lat, heading, sine: None }),
        Shape::Sine { start, amplitude, pulsation, phase, .. } => {
            Some(Segment { start, dir, lat, heading, sine: Some((amplitude, pulsation, phase)) })
        }
        Shape::Circular { .. } => None,
    }
}

/// The rounding margin at this scale: `1e-11·(1 + |a| + |s| + |q| + v·dt)`.
pub(super) fn margin(start: DVec2, s: Interval, q: Interval, vdt: Interval) -> f64 {
    1e-11 * (1.0 + start.x.abs() + start.y.abs() + s.mag() + q.mag() + vdt.mag())
}

impl Segment {
    /// Encloses the point code's `(s, q)` of every point of the box (the same operations).
    pub(crate) fn coordinates_of(&self, b: PosBox) -> (Interval, Interval) {
        // (`ftz`: a box on the lane's start coordinate would otherwise carry subnormal bounds
        // into every product.)
        let (dx, dy) = (ftz(b.x - self.start.x), ftz(b.y - self.start.y));
        (dx * self.dir.x + dy * self.dir.y, dx * self.lat.x + dy * self.lat.y)
    }

    /// `A·sin(ω·s + φ)` over `s` (the point code's operations; 0 on straight lanes).
    pub(super) fn offset(&self, s: Interval) -> Interval {
        match self.sine {
            Some((a, w, phase)) => (s * w + phase).sin() * a,
            None => Interval::ZERO,
        }
    }

    /// Encloses the point code's `r = q − A·sin(ω·s + φ)` (`r = q` on straight lanes).
    pub(crate) fn r_of(&self, s: Interval, q: Interval) -> Interval {
        if self.sine.is_none() {
            return q;
        }
        q - self.offset(s)
    }

    /// The position box of every point whose frame coordinates lie in `(s, q)`.
    pub(crate) fn position_box(&self, s: Interval, q: Interval) -> Option<PosBox> {
        let m = margin(self.start, s, q, Interval::ZERO);
        let x = (s * self.dir.x + q * self.lat.x + self.start.x).inflate(m).ok()?;
        let y = (s * self.dir.y + q * self.lat.y + self.start.y).inflate(m).ok()?;
        Some(PosBox { x, y })
    }

    /// Re-expresses frame coordinates in another frame: `p − a₁ = (a₀ − a₁) + s·d₀ + q·n₀`
    /// projected on `d₁` and `n₁` (exact up to the margins: `d₀ ⟂ n₀`, unit up to rounding).
    pub(crate) fn transfer(&self, to: &Segment, s: Interval, q: Interval) -> (Interval, Interval) {
        let m = margin(self.start, s, q, Interval::ZERO) + margin(to.start, s, q, Interval::ZERO);
        let a = self.start - to.start;
        let proj = |u: DVec2| {
            let base = a.dot(u);
            let slack = 1e-11 * (1.0 + a.x.abs() + a.y.abs());
            (s * self.dir.dot(u) + q * self.lat.dot(u) + base).inflate(m + slack)
        };
        match (proj(to.dir), proj(to.lat)) {
            (Ok(s1), Ok(q1)) => (s1, q1),
            _ => (Interval::ENTIRE, Interval::ENTIRE),
        }
    }
}
