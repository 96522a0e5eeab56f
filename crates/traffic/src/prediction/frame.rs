//! Lane-local coordinates carried on straight and sine lanes, in the lane's segment frame.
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
use interval::{Dual, Interval, centred};

use super::geometry::{self, PosBox};
use super::sound::{LateralLaw, ftz};
use crate::lane::{Lane, Shape};

/// A straight or sine lane's segment frame.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Frame {
    start: DVec2,
    dir: DVec2,
    lat: DVec2,
    heading: f64,
    /// `(A, ω, φ)` of a sine lane.
    sine: Option<(f64, f64, f64)>,
}

/// The frame of a straight or sine lane (`None` for circular lanes).
pub(crate) fn frame(lane: &Lane) -> Option<Frame> {
    let (dir, lat, heading) = lane.segment();
    match *lane.shape() {
        Shape::Straight { start, .. } => Some(Frame { start, dir, lat, heading, sine: None }),
        Shape::Sine { start, amplitude, pulsation, phase, .. } => {
            Some(Frame { start, dir, lat, heading, sine: Some((amplitude, pulsation, phase)) })
        }
        Shape::Circular { .. } => None,
    }
}

/// The rounding margin at this scale: `1e-11·(1 + |a| + |s| + |q| + v·dt)`.
fn margin(start: DVec2, s: Interval, q: Interval, vdt: Interval) -> f64 {
    1e-11 * (1.0 + start.x.abs() + start.y.abs() + s.mag() + q.mag() + vdt.mag())
}

impl Frame {
    /// Encloses the point code's `(s, q)` of every point of the box (the same operations).
    pub(crate) fn coordinates_of(&self, b: PosBox) -> (Interval, Interval) {
        // (`ftz`: a box on the lane's start coordinate would otherwise carry subnormal bounds
        // into every product.)
        let (dx, dy) = (ftz(b.x - self.start.x), ftz(b.y - self.start.y));
        (dx * self.dir.x + dy * self.dir.y, dx * self.lat.x + dy * self.lat.y)
    }

    /// `A·sin(ω·s + φ)` over `s` (the point code's operations; 0 on straight lanes).
    fn offset(&self, s: Interval) -> Interval {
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

    /// One Euler step `p′ = p + v·dt·(cos α, sin α)` of the frame coordinates, over the
    /// direction-of-motion interval `alpha` and the speed interval (see the module docs).
    pub(crate) fn step(
        &self,
        s: Interval,
        q: Interval,
        alpha: Interval,
        speed: Interval,
        dt: f64,
    ) -> Option<(Interval, Interval)> {
        let vdt = speed * dt;
        let m = margin(self.start, s, q, vdt);
        let (sin, cos) = (alpha - self.heading).sin_cos();
        let s1 = (s + vdt * ftz(cos)).inflate(m).ok()?;
        let q1 = (q + vdt * ftz(sin)).inflate(m).ok()?;
        Some((s1, q1))
    }

    /// Re-expresses frame coordinates in another frame: `p − a₁ = (a₀ − a₁) + s·d₀ + q·n₀`
    /// projected on `d₁` and `n₁` (exact up to the margins: `d₀ ⟂ n₀`, unit up to rounding).
    pub(crate) fn transfer(&self, to: &Frame, s: Interval, q: Interval) -> (Interval, Interval) {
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

    /// [`Frame::step`] in 1.12.1 as a centred form in the heading and `q`, with the direction
    /// of motion from the steering law towards this lane (`law`), as
    /// [`super::local::step_centred`] does on circles: `None` where the law does not apply.
    ///
    /// **Why it holds.** The real map `(ψ, q) ↦ (v·dt·cos(α − θ), q + v·dt·sin(α − θ))`,
    /// `α = α(ψ, r)` with `r = q − A·sin(ω·s + φ)` (every other input an interval), is Lipschitz
    /// on the box; the point code's `r` differs from `q − A·sin(…)` at its own floats by the
    /// final subtraction's rounding (added to the offset), and its `α` from the real law by at
    /// most `law.e_alpha` (added to the angle). The centred form then encloses it
    /// ([`interval::centred`]), and the margins cover the step's own rounding.
    pub(crate) fn step_centred(
        &self,
        (s, q): (Interval, Interval),
        heading: Interval,
        speed: Interval,
        law: &LateralLaw,
        dt: f64,
    ) -> Option<(Interval, Interval)> {
        let vdt = speed * dt;
        let m = margin(self.start, s, q, vdt);
        let off = self.offset(s);
        let e_r = 4.0 * f64::EPSILON * (q.mag() + off.mag());
        let off = off.inflate(e_r).ok()?;
        // (The float direction vector's angle is within a few ulps of the float heading; over
        // v·dt that is far inside the margin `m` added to the results.)
        let angle = Interval::point(self.heading)
            .ok()?
            .inflate(law.e_alpha + geometry::ANGLE_MARGIN)
            .ok()?;
        // The map at the centre (every other input an interval).
        let eval = |psi: Dual<0>, q: Dual<0>| -> Option<(Dual<0>, Dual<0>)> {
            let r = if self.sine.is_some() { q.shift(-off) } else { q };
            let alpha = law.alpha(psi, r)?;
            let (sin, cos) = alpha.shift(-angle).sin_cos();
            Some((cos.times(vdt), q + sin.times(vdt)))
        };
        let (cpsi, cq) = (heading.mid(), q.mid());
        let at = eval(
            Dual::constant(Interval::point(cpsi).ok()?),
            Dual::constant(Interval::point(cq).ok()?),
        )?;
        // The gradients over the box: with `u = α − θ`, `∂(L·cos u)/∂u = −L·sin u`,
        // `∂(q + L·sin u)/∂u = L·cos u`, chained with `LateralLaw::alpha_slopes` (`∂r/∂q = 1`).
        let r_box = if self.sine.is_some() { q - off } else { q };
        let (alpha, da_psi, da_r) = law.alpha_slopes(heading, r_box)?;
        let (sin, cos) = (alpha - angle).sin_cos();
        let (dsin, dcos) = (-(vdt * sin), vdt * cos);
        let g_s = [dsin * da_psi, dsin * da_r];
        let g_q = [dcos * da_psi, dcos * da_r + 1.0];
        let (x, c) = ([heading, q], [cpsi, cq]);
        let ds = centred(at.0.value, &g_s, &x, &c).ok()?;
        let q1 = centred(at.1.value, &g_q, &x, &c).ok()?;
        Some(((s + ds).inflate(m).ok()?, q1.inflate(m).ok()?))
    }
}

#[cfg(test)]
mod tests {
    use proptest::prelude::*;

    use super::*;
    use crate::prediction::sound::{SoundBox, SteeringParts, ThetaBox};
    use crate::profile::Profile;

    fn iv(c: f64, h: f64) -> Interval {
        Interval::new(c - h, c + h).expect("valid")
    }

    fn lane(sine: bool, angle: f64) -> Lane {
        let start = DVec2::new(3.0, -7.0);
        let end = start + 40.0 * DVec2::new(angle.cos(), angle.sin());
        let shape = if sine {
            Shape::Sine { start, end, amplitude: 5.0, pulsation: 0.13, phase: -1.2 }
        } else {
            Shape::Straight { start, end }
        };
        Lane::new(shape, 4.0, None, false, [crate::lane::LineType::Striped; 2])
    }

    proptest! {
        /// Every point of the boxes stepped by the point code's Euler formula (heading,
        /// speed, steering, θ_b in their boxes) has its point local coordinates in the plain
        /// and (1.12.1) the centred steps' enclosures; the position boxes and the transfer to
        /// another frame enclose the point and its coordinates there.
        #[test]
        fn the_frame_steps_enclose_the_point_step(
            s0 in -5.0..45.0f64, r0 in -3.0..3.0f64, chi in -0.4..0.4f64, v0 in 0.5..20.0f64,
            hs in 0.0..2.0f64, hr in 0.0..1.0f64, hpsi in 0.0..0.2f64, hv in 0.0..2.0f64,
            angle in -3.2..3.2f64, sine in any::<bool>(), v1_12 in any::<bool>(),
            t0 in 1.0..8.0f64, t1 in 2.0..15.0f64, wt in 0.0..0.5f64,
            u in proptest::array::uniform6(0.0..1.0f64),
        ) {
            let profile = if v1_12 { Profile::V1_12 } else { Profile::V2018 };
            let lane = lane(sine, angle);
            let f = frame(&lane).expect("frame");
            let at = |k: usize, b: Interval| b.lo() + u[k] * b.width();
            let (s, r) = (iv(s0, hs), iv(r0, hr));
            let p = lane.position(at(0, s), at(1, r));
            let (ps, pr) = lane.local_coordinates(p);
            // The frame coordinates of a position box around p enclose the point's.
            let pb = PosBox { x: iv(p.x, 1e-9), y: iv(p.y, 1e-9) };
            let (bs, bq) = f.coordinates_of(pb);
            prop_assert!(bs.contains(ps) && f.r_of(bs, bq).contains(pr));
            let back = f.position_box(bs, bq).expect("box");
            prop_assert!(back.x.contains(p.x) && back.y.contains(p.y));
            let other = frame(&self::lane(!sine, angle + 0.7)).expect("frame");
            let (ts, tq) = f.transfer(&other, bs, bq);
            let (os, oq) = other.coordinates_of(pb);
            prop_assert!(ts.overlaps(os) && tq.overlaps(oq), "{ts} {os} {tq} {oq}");
            // One step.
            let psi0 = lane.heading_at(ps) + chi;
            let (heading, speed) = (iv(psi0, hpsi), iv(v0 + hv, hv));
            let tb = [iv(t0 * (1.0 + wt / 2.0), t0 * wt / 2.0), iv(t1 * (1.0 + wt / 2.0), t1 * wt / 2.0)];
            let theta_b = [at(4, tb[0]), at(5, tb[1])];
            let dt = 1.0 / 15.0;
            let psi_v = (at(2, heading), at(3, speed));
            let q = crate::prediction::test_steered_step(&lane, p, psi_v, theta_b, profile, dt);
            let (qs, qr) = lane.local_coordinates(q);
            let b = SoundBox { x: Interval::ENTIRE, y: Interval::ENTIRE, heading, speed };
            let theta = ThetaBox { a: [Interval::ZERO; 3], b: tb };
            let rr = f.r_of(bs, bq);
            let parts = SteeringParts::new(&b, &lane, (bs, rr), profile);
            let steering = crate::prediction::sound::steering(&b, &theta, parts, profile);
            let alpha = crate::prediction::sound::kinematics(
                &b, steering, Interval::ZERO, dt, profile, None,
            ).1;
            if let Some((s1, q1)) = f.step(bs, bq, alpha, speed, dt) {
                prop_assert!(s1.contains(qs) && f.r_of(s1, q1).contains(qr), "plain {s1} {qs}");
            }
            if let Some(law) = LateralLaw::new(&b, &theta, parts, rr, profile)
                && let Some((s1, q1)) = f.step_centred((bs, bq), heading, speed, &law, dt)
            {
                let r1 = f.r_of(s1, q1);
                prop_assert!(s1.contains(qs) && r1.contains(qr), "centred {s1} {r1} {qs} {qr}");
            }
        }
    }

    #[test]
    fn circles_have_no_frame_and_a_slanted_box_stays_narrow() {
        let ring = crate::prediction::test_ring(DVec2::ZERO, 1.0);
        assert!(frame(&ring).is_none());
        // On a lane at 45°, an axis-aligned box of a point set spread along the lane is as
        // wide laterally as along; the carried frame coordinates are not.
        let f = frame(&lane(false, std::f64::consts::FRAC_PI_4)).expect("frame");
        let (s, q) = (iv(10.0, 1.0), iv(0.0, 0.05));
        let b = f.position_box(s, q).expect("box");
        let (_, bq) = f.coordinates_of(b);
        let heading = iv(std::f64::consts::FRAC_PI_4, 0.0);
        let (_, q1) = f.step(s, q, heading, iv(10.0, 0.0), 0.1).expect("step");
        assert!(bq.width() > 1.4, "{bq}");
        assert!(q1.width() < 0.1 + 1e-6, "{q1}");
    }
}
