//! Lane-local coordinates carried alongside the state box (against the wrapping effect).
//!
//! On an arc of the ring, an axis-aligned position box of a vehicle whose uncertainty lies
//! along the lane has a lateral extent `r` as wide as the box itself: the box's corners are
//! off the lane, so the steering law (which feeds back `r`) sees a huge lateral error, the
//! heading spreads, the box grows, and within 1–2 s it covers the ring. Carrying an enclosure
//! of the point code's local coordinates `(s, r)` on a circular lane, propagated with the
//! exact polar form of the Euler step, keeps `r` as narrow as the true lateral spread; the
//! steering, lane-distance and front-gap evaluations on that lane use `(s, r)` intersected
//! with the ones derived from the box. Straight and sine lanes carry their segment-frame
//! coordinates ([`super::segment`]). The carried lane is the vehicle's target lane when it has
//! one (the lane its steering law looks at), else the nominal's current lane.
//!
//! In 1.12.1 the direction of motion `α = ψ + β` depends, through the slip angle, on the
//! steering law, which feeds back `r` and `ψ`: [`step_centred`] steps the coordinates as a
//! centred form in `(ψ, r)` with the law inside, which keeps that feedback (the plain step
//! pairs the largest `r` with the `β` of the other side, so `r` grows where the trajectories
//! converge). Its coordinates then also cut the position box; the plain coordinates do not
//! narrow it once the heading bound is monotone, so they are not used for that cut.

use std::f64::consts::PI;

use glam::DVec2;
use interval::{Dual, Interval, centred};

use super::geometry::{self, PosBox};
use super::segment::{self, Segment};
use super::sound::{LateralLaw, SoundBox, ftz};
use crate::lane::{Lane, Shape};
use crate::network::LaneIndex;

/// An enclosure of the point code's `lane.local_coordinates(position)` of a vehicle, and on
/// straight and sine lanes of its segment-frame lateral coordinate `q` (see
/// [`super::segment`]; `q = r` on other lanes).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Local {
    pub(crate) lane: LaneIndex,
    pub(crate) s: Interval,
    pub(crate) r: Interval,
    pub(crate) q: Interval,
}

/// A circular lane's centre, radius, start phase and direction.
fn circle(lane: &Lane) -> Option<(DVec2, f64, f64, f64)> {
    match *lane.shape() {
        Shape::Circular { center, radius, start_phase, direction, .. } => {
            Some((center, radius, start_phase, direction))
        }
        _ => None,
    }
}

/// Whether `a` and `b` are circular lanes of the same circle (centre, radius and direction):
/// then the point code's lateral coordinates of a position on both are the same number.
pub(crate) fn same_circle(a: &Lane, b: &Lane) -> bool {
    match (circle(a), circle(b)) {
        #[allow(clippy::float_cmp)]
        (Some((c0, r0, _, k0)), Some((c1, r1, _, k1))) => c0 == c1 && r0 == r1 && k0 == k1,
        _ => false,
    }
}

/// Whether `lane` is a circular lane (the only shape carried).
pub(crate) fn is_circular(lane: &Lane) -> bool {
    circle(lane).is_some()
}

/// The rounding margin of the point code's local coordinates at this scale (see
/// [`step`]): `1e-11·(1 + |c| + R + ρ + v·dt)`.
fn margin(center: DVec2, radius: f64, rho: Interval, vdt: Interval) -> f64 {
    1e-11 * (1.0 + center.x.abs() + center.y.abs() + radius + rho.mag() + vdt.mag())
}

/// The widening of the polar angle: the rounding `margin` (a length, which covers the point
/// code's rounding of `p − c`, a few ulps of `|p| + |c|` sideways) seen from the centre at the
/// box's smallest radius, plus [`geometry::ANGLE_MARGIN`] for `atan2`; the whole circle when
/// the box may reach the centre.
fn angle_slack(margin: f64, radius: f64, rho: Interval) -> f64 {
    let near = rho.lo().min(radius.max(1.0));
    if near > 0.0 { margin / near + geometry::ANGLE_MARGIN } else { f64::INFINITY }
}

/// `ρ = R − k·r` and the polar angle `φ = start + s/(k·R)` (up to 2π) of every point with local
/// coordinates in `(s, r)`, widened by `margin` and [`angle_slack`] (the point code's rounding).
fn polar(
    (radius, start, direction): (f64, f64, f64),
    s: Interval,
    r: Interval,
    margin: f64,
) -> Option<(Interval, Interval)> {
    let rho = (radius - r * direction).inflate(margin).ok()?;
    let w = (s / (direction * radius)).ok()?;
    let phi = (w + start).inflate(angle_slack(margin, radius, rho)).ok()?;
    Some((rho, phi))
}

/// The position box of every point whose local coordinates on circular `lane` lie in `(s, r)`.
///
/// The point code computes `r = k·(R − ρ)` and `s = k·R·wrap(φ − start)` from the float
/// position, with relative rounding errors below 1e-15 of the magnitudes involved; so the
/// real `ρ` and `φ` of the position lie in `R − k·r` and `start + s/(k·R)` (mod 2π) widened by
/// [`margin`], and the position in `c + ρ·(cos φ, sin φ)`.
pub(crate) fn position_box(lane: &Lane, s: Interval, r: Interval) -> Option<PosBox> {
    let (center, radius, start, direction) = circle(lane)?;
    let m = margin(center, radius, Interval::ZERO, Interval::ZERO);
    let (rho, phi) = polar((radius, start, direction), s, r, m)?;
    if rho.lo() <= 0.0 {
        return None;
    }
    let (sin, cos) = phi.sin_cos();
    Some(PosBox { x: rho * cos + center.x, y: rho * sin + center.y })
}

/// Carries `(s, r)` through one Euler step
/// `p′ = p + v·dt·(cos α, sin α)` of the position, over the state box (direction of motion
/// `alpha`: `ψ` in 2018, `ψ + β` in 1.12.1, as `sound::kinematics` returns it; speed
/// `speed`). `None` if the polar form does not apply (the box near the centre, or the new `s`
/// may cross the angle cut of `local_coordinates`).
///
/// **Why it holds.** Write `d = p − c = ρ·(cos φ, sin φ)` and `L = v·dt`. Then
/// `d′ = d + L·(cos α, sin α)`, and in the frame rotated by `φ`:
/// `d′ = (ρ + L·cos(α − φ), L·sin(α − φ))`, so `ρ′ = √((ρ + L cos(α−φ))² + (L sin(α−φ))²)`
/// and, while `ρ + L cos(α − φ) > 0`, `φ′ = φ + atan(L sin(α−φ) / (ρ + L cos(α−φ)))` with no
/// 2π jump. Then `r′ = k·(R − ρ′)` and `s′ = s + k·R·(φ′ − φ)` while `s′/(k·R)` stays inside
/// `(−π, π)` (no wrap in the point code's `wrap(φ′ − start)`). Every quantity is evaluated in
/// interval arithmetic from enclosures of `ρ`, `φ` (from `(s, r)`), `α` and `L`, so it encloses
/// the real values; the point code's own rounding (of `v·cos α·dt`, of the position sum, and
/// of `local_coordinates`: a few ulps of magnitudes ≤ `|c| + R + ρ + L`, and `atan2`'s ≤ 2
/// ulps) is covered by widening `ρ`, `φ` and the result by [`margin`], four orders of
/// magnitude above it.
pub(crate) fn step(
    lane: &Lane,
    s: Interval,
    r: Interval,
    alpha: Interval,
    speed: Interval,
    dt: f64,
) -> Option<(Interval, Interval)> {
    let (center, radius, start, direction) = circle(lane)?;
    let vdt = speed * dt;
    let m = margin(center, radius, Interval::ZERO, vdt);
    let (rho, phi) = polar((radius, start, direction), s, r, m)?;
    let m = margin(center, radius, rho, vdt);
    let (sin, cos) = (alpha - phi).sin_cos();
    let along = rho + vdt * ftz(cos);
    if along.lo() <= 0.0 {
        return None;
    }
    let across = vdt * ftz(sin);
    let rho_next = (along.sqr() + ftz(across).sqr()).sqrt().ok()?;
    let turn = (across / along).ok()?.atan();
    let r_next = ((radius - rho_next) * direction).inflate(m).ok()?;
    let s_next = (s + turn * (direction * radius)).inflate(m).ok()?;
    // The point code's s = k·R·wrap(φ − start) must not wrap.
    let w = (s_next / (direction * radius)).ok()?;
    if w.lo() <= -PI + 1e-6 || w.hi() >= PI - 1e-6 {
        return None;
    }
    Some((s_next, r_next))
}

/// The real-arithmetic map of [`step_centred`] from the heading and the lateral coordinate to
/// the next `ρ` and the turn `φ′ − φ` (every other input an interval).
struct PolarMap<'a> {
    law: &'a LateralLaw,
    direction: f64,
    radius: f64,
    /// The rounding margin of `ρ`, as an interval.
    slack: Interval,
    /// The polar angle of `s`, widened (margins and `law.e_alpha`).
    phi: Interval,
    vdt: Interval,
}

impl PolarMap<'_> {
    /// Enclosures of the gradients of `(ρ′, turn)` with respect to `(ψ, r)` over the box: with
    /// `u = α − φ`, `A = ρ + L·cos u`, `C = L·sin u`, `ρ′ = √(A² + C²)`:
    /// `∂ρ′/∂u = −L·ρ·sin u/ρ′`, `∂ρ′/∂ρ = A/ρ′`, `∂turn/∂u = L·(ρ·cos u + L)/ρ′²`,
    /// `∂turn/∂ρ = −C/ρ′²`, chained with `∂ρ/∂r = −k` and [`LateralLaw::alpha_slopes`].
    fn gradient(&self, heading: Interval, r: Interval) -> Option<([Interval; 2], [Interval; 2])> {
        let (alpha, da_psi, da_r) = self.law.alpha_slopes(heading, r)?;
        let rho = r * -self.direction + self.radius + self.slack;
        let (sin, cos) = (alpha - self.phi).sin_cos();
        let l = self.vdt;
        let along = rho + l * cos;
        if along.lo() <= 0.0 {
            return None;
        }
        let across = l * sin;
        let rho2 = along.sqr() + across.sqr();
        let rho_next = rho2.sqrt().ok()?;
        let drho_du = (-(l * rho * sin) / rho_next).ok()?;
        let drho_drho = (along / rho_next).ok()?;
        let dturn_du = ((l * (rho * cos + l)) / rho2).ok()?;
        let dturn_drho = (-across / rho2).ok()?;
        let k = -self.direction;
        Some((
            [drho_du * da_psi, drho_drho * k + drho_du * da_r],
            [dturn_du * da_psi, dturn_drho * k + dturn_du * da_r],
        ))
    }

    fn eval<const N: usize>(&self, psi: Dual<N>, r: Dual<N>) -> Option<(Dual<N>, Dual<N>)> {
        let alpha = self.law.alpha(psi, r)?;
        let rho = (r * -self.direction + self.radius).shift(self.slack);
        let (sin, cos) = alpha.shift(-self.phi).sin_cos();
        let along = rho + cos.times(self.vdt);
        if along.value.lo() <= 0.0 {
            return None;
        }
        let across = sin.times(self.vdt);
        let rho_next = (along.sqr() + across.sqr()).sqrt().ok()?;
        let turn = (across / along).ok()?.atan();
        Some((rho_next, turn))
    }
}

/// [`step`] in 1.12.1 as a centred form in the heading and the lateral coordinate, with the
/// direction of motion computed from them by the steering law (`law`) instead of taken as an
/// interval: `None` where [`step`] would be `None` or the law does not apply.
///
/// **Why it is tighter.** The plain step evaluates `r′` from the interval `α = ψ + β`, and `β`
/// from the steering interval over the whole box: a trajectory off to one side (large `r`)
/// steers back (`β` of the other sign), but the interval step pairs the largest `r` with the
/// `β` of the opposite side, so `r`'s width grows by about `(v·dt/2)·θ_b1·L/v²·w_r` per frame
/// where the trajectories converge. The centred form keeps the cancellation: its width is
/// `|∂r′/∂r|·w_r + |∂r′/∂ψ|·w_ψ` (plus second-order terms), with the partial derivatives of the
/// composed map.
///
/// **Why it holds.** Write `F(ψ, r)` for the real-arithmetic map from the point code's heading
/// and lateral coordinate to its next `(s′, r′)` (every other input in its interval: `s`, `v`,
/// θ, `ψ_L`, and the perturbations below). The point code's `α` is within `law.e_alpha` of
/// the real `α(ψ, r)`, which is added to the polar angle's widening; the polar step's own
/// rounding is covered by the margins of [`step`]. `F` is Lipschitz on the box, so by the
/// mean-value theorem `F(x) ∈ F(c) + ∂F(X)·(x − c)` for the box centre `c`, with `∂F(X)`
/// enclosed by the interval evaluation of its hand-derived partials over the box
/// (`PolarMap::gradient`; a test checks them against forward-mode [`Dual`] differentiation)
/// and `F(c)` by evaluating `F` at the centre ([`interval::centred`]).
pub(crate) fn step_centred(
    lane: &Lane,
    (s, r): (Interval, Interval),
    heading: Interval,
    speed: Interval,
    law: &LateralLaw,
    dt: f64,
) -> Option<(Interval, Interval)> {
    let (center, radius, start, direction) = circle(lane)?;
    let vdt = speed * dt;
    let m0 = margin(center, radius, Interval::ZERO, vdt);
    let (rho_box, _) = polar((radius, start, direction), s, r, m0)?;
    let m = margin(center, radius, rho_box, vdt);
    let slack = Interval::new(-m0, m0).ok()?;
    let w = (s / (direction * radius)).ok()?;
    let phi = (w + start).inflate(angle_slack(m0, radius, rho_box) + law.e_alpha).ok()?;
    let map = PolarMap { law, direction, radius, slack, phi, vdt };
    let (cpsi, cr) = (heading.mid(), r.mid());
    let at = map.eval::<0>(
        Dual::constant(Interval::point(cpsi).ok()?),
        Dual::constant(Interval::point(cr).ok()?),
    )?;
    let (g_rho, g_turn) = map.gradient(heading, r)?;
    let x = [heading, r];
    let c = [cpsi, cr];
    let rho_next = centred(at.0.value, &g_rho, &x, &c).ok()?;
    let turn = centred(at.1.value, &g_turn, &x, &c).ok()?;
    let r_next = ((radius - rho_next) * direction).inflate(m).ok()?;
    let s_next = (s + turn * (direction * radius)).inflate(m).ok()?;
    let w = (s_next / (direction * radius)).ok()?;
    if w.lo() <= -PI + 1e-6 || w.hi() >= PI - 1e-6 {
        return None;
    }
    Some((s_next, r_next))
}

/// One Euler step of carried coordinates `l` on their `lane` (polar on a circle, the segment
/// frame on straight and sine lanes, [`super::segment`]): the centred step when `law` is given
/// and applies, else the plain step with the direction of motion `alpha` (the box's heading
/// and speed from `b`). After a centred step, also the position box of the new coordinates
/// (tighter than the state box, which it then cuts). `None` where no step applies.
pub(crate) fn step_carried(
    lane: &Lane,
    l: Local,
    law: Option<&LateralLaw>,
    b: &SoundBox,
    alpha: Interval,
    dt: f64,
) -> Option<(Local, Option<PosBox>)> {
    if let Some(f) = segment::segment(lane) {
        let centred = law.and_then(|law| f.step_centred((l.s, l.q), b.heading, b.speed, law, dt));
        let (s, q) = match centred {
            Some(next) => next,
            None => f.step(l.s, l.q, alpha, b.speed, dt)?,
        };
        let cut = centred.and_then(|_| f.position_box(s, q));
        return Some((Local { lane: l.lane, s, r: f.r_of(s, q), q }, cut));
    }
    let centred = law.and_then(|law| step_centred(lane, (l.s, l.r), b.heading, b.speed, law, dt));
    let (s, r) = match centred {
        Some(next) => next,
        None => step(lane, l.s, l.r, alpha, b.speed, dt)?,
    };
    let cut = centred.and_then(|_| position_box(lane, s, r));
    Some((Local { lane: l.lane, s, r, q: r }, cut))
}

/// How many pieces [`coordinates_on`] cuts the carried `s` into.
const STRIP_PIECES: usize = 4;

/// Encloses the point code's `to.local_coordinates(position)` for every position whose
/// carried coordinates on their own lane `from` lie in `c` and which lies in the box `p`.
///
/// The carried coordinates describe a strip along `from` (narrow across, long along), which
/// an axis-aligned box wraps loosely where the lane is slanted or curved; so the strip is cut
/// into [`STRIP_PIECES`] along `s`, each piece's position box (cut by `p`) goes through the
/// box evaluation of `local_coordinates`, and the pieces' results are joined. On a lane of
/// the same circle, the exact [`transfer`] is used instead. `None` when no piece applies
/// (the caller keeps the box's evaluation).
pub(crate) fn coordinates_on(
    from: &Lane,
    c: &Local,
    to: &Lane,
    p: PosBox,
) -> Option<(Interval, Interval)> {
    if let Some(l) = transfer(from, to, c.s, c.r) {
        return Some((l.s, l.r));
    }
    let frame = segment::segment(from);
    if frame.is_none() && !is_circular(from) {
        return None;
    }
    let mut out: Option<(Interval, Interval)> = None;
    for k in 0..STRIP_PIECES {
        let (lo, hi) = super::boxes::cut(c.s.lo(), c.s.hi(), k, STRIP_PIECES);
        let piece = Interval::new(lo, hi).ok()?;
        let b = match &frame {
            Some(f) => f.position_box(piece, c.q)?,
            None => position_box(from, piece, c.r)?,
        };
        // (A piece outside the box holds no position.)
        let (Some(x), Some(y)) = (b.x.intersect(p.x), b.y.intersect(p.y)) else { continue };
        let (s, r) = geometry::local_coordinates(to, PosBox { x, y });
        out = Some(out.map_or((s, r), |(s0, r0)| (s0.hull(s), r0.hull(r))));
    }
    out
}

/// Re-expresses local coordinates on circular lane `from` on circular lane `to` of the same
/// circle (same centre, radius and direction): `r` is unchanged and
/// `s′ = k·R·wrap(start_from + s/(k·R) − start_to)`, enclosed by [`geometry::wrap_shift`];
/// `None` for other lanes or when the range may wrap. (Both values are the point code's
/// formulas of the same position; the margin covers their rounding, as in [`position_box`].)
pub(crate) fn transfer(from: &Lane, to: &Lane, s: Interval, r: Interval) -> Option<Local> {
    let (c0, r0, start0, k0) = circle(from)?;
    let (c1, r1, start1, k1) = circle(to)?;
    #[allow(clippy::float_cmp)]
    if c0 != c1 || r0 != r1 || k0 != k1 {
        return None;
    }
    let m = margin(c0, r0, Interval::ZERO, Interval::ZERO);
    let (_, phi) = polar((r0, start0, k0), s, r, m)?;
    let w = geometry::wrap_shift(phi - start1)?;
    if w.lo() <= -PI + 1e-6 || w.hi() >= PI - 1e-6 {
        return None;
    }
    let s1 = (w * (k1 * r1)).inflate(m).ok()?;
    let r = r.inflate(m).ok()?;
    Some(Local { lane: LaneIndex::default(), s: s1, r, q: r })
}

/// The steps of the carried segment-frame coordinates (straight and sine lanes).
impl Segment {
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
        let m = segment::margin(self.start, s, q, vdt);
        let (sin, cos) = (alpha - self.heading).sin_cos();
        let s1 = (s + vdt * ftz(cos)).inflate(m).ok()?;
        let q1 = (q + vdt * ftz(sin)).inflate(m).ok()?;
        Some((s1, q1))
    }

    /// [`Segment::step`] in 1.12.1 as a centred form in the heading and `q`, with the direction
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
        let m = segment::margin(self.start, s, q, vdt);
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

    fn ring(direction: f64) -> Lane {
        crate::prediction::test_ring(DVec2::new(3.0, -2.0), direction)
    }

    fn iv(c: f64, h: f64) -> Interval {
        Interval::new(c - h, c + h).expect("valid")
    }

    /// The direction of motion `sound::kinematics` uses for these boxes.
    fn direction(heading: Interval, steering: Interval, profile: Profile) -> Interval {
        let b = crate::prediction::sound::SoundBox {
            x: Interval::ZERO,
            y: Interval::ZERO,
            heading,
            speed: Interval::ZERO,
        };
        crate::prediction::sound::kinematics(&b, steering, Interval::ZERO, 0.1, profile, None).1
    }

    /// A 1.12.1 box (heading, speed; local coordinates `(s, r)` on `lane`; no position) with
    /// steering gains in `tb`, its steering parts there, and its lateral law.
    fn law_of(
        lane: &Lane,
        (s, r): (Interval, Interval),
        heading: Interval,
        speed: Interval,
        tb: [Interval; 2],
    ) -> (SoundBox, ThetaBox, SteeringParts, Option<LateralLaw>) {
        let profile = Profile::V1_12;
        let theta = ThetaBox { a: [Interval::ZERO; 3], b: tb };
        let b = SoundBox { x: Interval::ENTIRE, y: Interval::ENTIRE, heading, speed };
        let parts = SteeringParts::new(&b, lane, (s, r), profile);
        let law = LateralLaw::new(&b, &theta, parts, r, profile);
        (b, theta, parts, law)
    }

    proptest! {
        /// Every position of a carried strip on one roundabout lane (a straight, sine or
        /// circular lane: its segment-frame `(s, q)` or its `(s, r)` in the carried intervals)
        /// has its point local coordinates on any other lane in `coordinates_on`'s result.
        #[test]
        fn coordinates_on_another_lane_enclose_the_strip(
            from_k in 0usize..64, to_k in 0usize..64, s0 in -5.0..40.0f64, q0 in -3.0..3.0f64,
            hs in 0.0..3.0f64, hq in 0.0..0.5f64, u in 0.0..1.0f64, w in 0.0..1.0f64,
        ) {
            let scene = crate::Roundabout::new(crate::RoundaboutConfig::paper(Profile::V1_12))
                .expect("config")
                .reset(0);
            let net = scene.network();
            let lanes = net.lanes_in_order();
            let (from_ix, to_ix) = (lanes[from_k % lanes.len()], lanes[to_k % lanes.len()]);
            let (from, to) = (net.lane(from_ix), net.lane(to_ix));
            let (s, q) = (iv(s0, hs), iv(q0, hq));
            let c = Local { lane: from_ix, s, r: q, q };
            let (ps, pq) = (s.lo() + u * s.width(), q.lo() + w * q.width());
            let (p, bx) = match segment::segment(from) {
                Some(f) => {
                    let (dir, lat, _) = from.segment();
                    (f.start + dir * ps + lat * pq, f.position_box(s, q))
                }
                None => (from.position(ps, pq), position_box(from, s, q)),
            };
            let Some(bx) = bx else { return Ok(()) };
            let (ts, tr) = to.local_coordinates(p);
            if let Some((es, er)) = coordinates_on(from, &c, to, bx) {
                prop_assert!(es.contains(ts), "s {ts} outside {es:?} ({from_ix:?} → {to_ix:?})");
                prop_assert!(er.contains(tr), "r {tr} outside {er:?} ({from_ix:?} → {to_ix:?})");
            }
        }

        /// Every point of the boxes (position from local coordinates in (s, r), heading,
        /// speed, steering) stepped by the point code's Euler formula has its point local
        /// coordinates in `step`'s enclosure, and its position in `position_box`.
        #[test]
        fn the_polar_step_encloses_the_point_step(
            s0 in 0.0..30.0f64, r0 in -3.0..3.0f64, chi in -0.5..0.5f64, v0 in 0.0..20.0f64,
            d0 in -1.0..1.0f64, hs in 0.0..2.0f64, hr in 0.0..1.0f64, hpsi in 0.0..0.3f64,
            hv in 0.0..2.0f64, hd in 0.0..0.04f64, u in proptest::array::uniform5(0.0..1.0f64),
            dir_pos in any::<bool>(), v1_12 in any::<bool>(),
        ) {
            let lane = ring(if dir_pos { 1.0 } else { -1.0 });
            let profile = if v1_12 { Profile::V1_12 } else { Profile::V2018 };
            let psi0 = lane.heading_at(s0) + chi;
            let (s, r) = (iv(s0, hs), iv(r0, hr));
            let (heading, speed, steering) = (iv(psi0, hpsi), iv(v0, hv), iv(d0, hd));
            let at = |k: usize, b: Interval| b.lo() + u[k] * b.width();
            let p = lane.position(at(0, s), at(1, r));
            let (ps, pr) = lane.local_coordinates(p);
            let pb = position_box(&lane, s, r).expect("box");
            prop_assert!(pb.x.contains(p.x) && pb.y.contains(p.y), "{pb:?} {p}");
            let dt = 1.0 / 15.0;
            let (s_in, r_in) = (iv(ps, 0.0).hull(s), iv(pr, 0.0).hull(r));
            let alpha = direction(heading, steering, profile);
            let Some((s1, r1)) = step(&lane, s_in, r_in, alpha, speed, dt) else {
                return Ok(());
            };
            let (psi, v, d) = (at(2, heading), at(3, speed), at(4, steering));
            let a = match profile {
                Profile::V2018 => psi,
                Profile::V1_12 => psi + (0.5 * d.tan()).atan(),
            };
            let mut q = p;
            q.x += v * a.cos() * dt;
            q.y += v * a.sin() * dt;
            let (qs, qr) = lane.local_coordinates(q);
            prop_assert!(s1.contains(qs) && r1.contains(qr), "{s1} {r1} {qs} {qr}");
        }
    }

    proptest! {
        /// The centred step (1.12.1, steering law inside) encloses the point code's next local
        /// coordinates for every point of the boxes and every θ_b of the box.
        #[test]
        fn the_centred_step_encloses_the_point_step(
            s0 in 0.0..30.0f64, r0 in -3.0..3.0f64, chi in -0.3..0.3f64, v0 in 0.5..20.0f64,
            hs in 0.0..2.0f64, hr in 0.0..1.0f64, hpsi in 0.0..0.2f64, hv in 0.0..2.0f64,
            t0 in 1.0..8.0f64, t1 in 2.0..15.0f64, wt in 0.0..0.5f64,
            u in proptest::array::uniform6(0.0..1.0f64), dir_pos in any::<bool>(),
        ) {
            let profile = Profile::V1_12;
            let lane = ring(if dir_pos { 1.0 } else { -1.0 });
            let psi0 = lane.heading_at(s0) + chi;
            let (s, r) = (iv(s0, hs), iv(r0, hr));
            let (heading, speed) = (iv(psi0, hpsi), iv(v0 + hv, hv));
            let tb = [iv(t0 * (1.0 + wt / 2.0), t0 * wt / 2.0), iv(t1 * (1.0 + wt / 2.0), t1 * wt / 2.0)];
            let at = |k: usize, b: Interval| b.lo() + u[k] * b.width();
            let p = lane.position(at(0, s), at(1, r));
            let (ps, pr) = lane.local_coordinates(p);
            let (s_in, r_in) = (iv(ps, 0.0).hull(s), iv(pr, 0.0).hull(r));
            let (_, _, _, Some(law)) = law_of(&lane, (s_in, r_in), heading, speed, tb) else {
                return Ok(());
            };
            let dt = 1.0 / 15.0;
            let Some((s1, r1)) = step_centred(&lane, (s_in, r_in), heading, speed, &law, dt) else {
                return Ok(());
            };
            let theta_b = [at(4, tb[0]), at(5, tb[1])];
            let psi_v = (at(2, heading), at(3, speed));
            let q = crate::prediction::test_steered_step(&lane, p, psi_v, theta_b, profile, dt);
            let (qs, qr) = lane.local_coordinates(q);
            prop_assert!(s1.contains(qs) && r1.contains(qr), "{s1} {r1} {qs} {qr}");
        }
    }

    proptest! {
        /// The hand-derived gradients of the polar map agree with forward-mode
        /// differentiation (`Dual`) of the same map: both enclose the gradient over the box, so
        /// every component pair overlaps.
        #[test]
        fn the_polar_gradients_agree_with_forward_mode(
            s0 in 0.0..30.0f64, r0 in -3.0..3.0f64, chi in -0.3..0.3f64, v0 in 0.5..20.0f64,
            hs in 0.0..2.0f64, hr in 0.0..1.0f64, hpsi in 0.0..0.2f64, hv in 0.0..2.0f64,
            dir_pos in any::<bool>(),
        ) {
            let lane = ring(if dir_pos { 1.0 } else { -1.0 });
            let (s, r) = (iv(s0, hs), iv(r0, hr));
            let (heading, speed) = (iv(lane.heading_at(s0) + chi, hpsi), iv(v0 + hv, hv));
            let tb = [iv(5.0, 0.07), iv(8.33, 1.5)];
            let (_, _, _, Some(law)) = law_of(&lane, (s, r), heading, speed, tb) else {
                return Ok(());
            };
            let (_, radius, start, direction) = circle(&lane).expect("circle");
            let vdt = speed * 0.1;
            let w = (s / (direction * radius)).expect("radius");
            let map = PolarMap {
                law: &law, direction, radius, slack: iv(0.0, 1e-9), phi: w + start, vdt,
            };
            let (Some((g_rho, g_turn)), Some((d_rho, d_turn))) = (
                map.gradient(heading, r),
                map.eval::<2>(Dual::variable(heading, 0), Dual::variable(r, 1)),
            ) else {
                return Ok(());
            };
            for (a, d) in g_rho.iter().zip(d_rho.grad).chain(g_turn.iter().zip(d_turn.grad)) {
                prop_assert!(a.overlaps(d), "{a} vs {d}");
            }
        }
    }

    /// On a converging trajectory set the centred step keeps r narrower than the plain one:
    /// trajectories off to one side steer back.
    #[test]
    fn the_centred_step_keeps_the_feedback() {
        let profile = Profile::V1_12;
        let lane = ring(1.0);
        let (s, r) = (iv(10.0, 0.05), iv(0.0, 0.3));
        let heading = iv(lane.heading_at(10.0), 0.02);
        let speed = iv(16.0, 0.0);
        let (b, theta, parts, law) =
            law_of(&lane, (s, r), heading, speed, [iv(5.0, 0.07), iv(8.33, 1.5)]);
        let law = law.expect("law");
        let dt = 1.0 / 15.0;
        let (_, rc) = step_centred(&lane, (s, r), heading, speed, &law, dt).expect("centred");
        let steering = crate::prediction::sound::steering(&b, &theta, parts, profile);
        let alpha = direction(heading, steering, profile);
        let (_, rp) = step(&lane, s, r, alpha, speed, dt).expect("plain");
        // Plain: r grows by about v·dt·(w(ψ) + w(β)); centred: by less than the plain growth's
        // tenth (the feedback through β cancels most of it).
        assert!(rp.width() > r.width() + 0.1, "{rp}");
        assert!(rc.width() < r.width() + 0.015, "{rc} vs plain {rp}");
    }

    #[test]
    fn the_polar_step_stays_narrow_along_the_lane() {
        let lane = ring(-1.0);
        let (s, r) = (iv(10.0, 0.5), iv(0.0, 0.1));
        let psi = iv(lane.heading_at(10.0), 0.01);
        let (s1, r1) = step(&lane, s, r, psi, iv(8.0, 0.0), 0.1).expect("step");
        // r grows by at most v·dt·(w(ψ) + w(φ)) = 0.8·(0.02 + 1/20) (plus curvature rounding);
        // the box-derived r of the same rotated region would be ~1 m wide.
        assert!(r1.width() < 0.2 + 0.8 * (0.02 + 0.05) + 1e-3, "{r1}");
        assert!((s1.mid() - 10.8).abs() < 0.01 && s1.width() < 1.1, "{s1}");
    }

    #[test]
    fn other_shapes_and_circles_are_not_carried() {
        let straight = Lane::straight(DVec2::ZERO, DVec2::new(10.0, 0.0));
        assert!(!is_circular(&straight));
        assert!(transfer(&ring(-1.0), &straight, iv(1.0, 0.1), iv(0.0, 0.1)).is_none());
        assert!(transfer(&ring(-1.0), &ring(1.0), iv(1.0, 0.1), iv(0.0, 0.1)).is_none());
        let t = transfer(&ring(-1.0), &ring(-1.0), iv(1.0, 0.1), iv(0.0, 0.1)).expect("same");
        assert!(t.s.contains(1.0) && t.s.width() < 0.2 + 1e-6);
    }
}

#[cfg(test)]
mod segment_tests {
    use proptest::prelude::*;

    use super::*;
    use crate::lane::{Lane, Shape};
    use crate::prediction::segment::segment;
    use crate::prediction::sound::{SoundBox, SteeringParts, ThetaBox};
    use crate::profile::Profile;
    use glam::DVec2;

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
            let f = segment(&lane).expect("frame");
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
            let other = segment(&self::lane(!sine, angle + 0.7)).expect("frame");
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
        assert!(segment(&ring).is_none());
        // On a lane at 45°, an axis-aligned box of a point set spread along the lane is as
        // wide laterally as along; the carried frame coordinates are not.
        let f = segment(&lane(false, std::f64::consts::FRAC_PI_4)).expect("frame");
        let (s, q) = (iv(10.0, 1.0), iv(0.0, 0.05));
        let b = f.position_box(s, q).expect("box");
        let (_, bq) = f.coordinates_of(b);
        let heading = iv(std::f64::consts::FRAC_PI_4, 0.0);
        let (_, q1) = f.step(s, q, heading, iv(10.0, 0.0), 0.1).expect("step");
        assert!(bq.width() > 1.4, "{bq}");
        assert!(q1.width() < 0.1 + 1e-6, "{q1}");
    }
}
