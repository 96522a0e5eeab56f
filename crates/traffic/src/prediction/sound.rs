//! The sound region-based predictor: interval commands of a linear vehicle over its state box
//! and parameter box, and one interval Euler step of each profile's kinematics.
//!
//! Each formula mirrors the point code of [`crate::Vehicle`] (`linear_steering`, the linear
//! acceleration law, `step`) operation by operation (except the monotone heading bound, which
//! bounds the point code's rounding explicitly, see [`heading_step`]), with [`Interval`]
//! operands: every primitive is rounded outwards, `sin`/`cos` are the sound quadrant-scan
//! versions, products are the tight interval product, `1/v` is only taken on speed boxes above
//! `not_zero`'s threshold (otherwise the steering falls back to its saturation range, which
//! bounds it anyway), and `wrap_to_pi` is enclosed by [`geometry::wrap`].

use crate::lane::{ROUND_PAD, SOUND_PAD};
use interval::{Dual, Interval};

pub(crate) use super::boxes::{SoundBox, ThetaBox, ftz};
use super::geometry;
use crate::lane::Lane;
use crate::profile::{DriverParams, Profile};
use crate::vehicle::{LENGTH, MAX_SPEED};

use super::boxes::symmetric;

/// `(−1.5, 1.5)` rad: inside `(−π/2, π/2)`, where `sin` and `tan` are increasing.
const MONOTONE: Interval = match Interval::new(-1.5, 1.5) {
    Ok(i) => i,
    Err(_) => Interval::ENTIRE,
};

/// `tan` of a steering interval (|δ| ≤ π/3 after the clip): on `(−1.5, 1.5)` rad it is
/// increasing, so the widened endpoint values bound it without the interval `tan`'s pole scan.
fn tan_small(x: Interval) -> Interval {
    x.map_increasing("tan", MONOTONE, interval::LIBM_ULPS, f64::tan)
        .or_else(|_| x.tan())
        .unwrap_or(Interval::ENTIRE)
}

/// `sin` of a slip angle (|β| < 0.72 rad): increasing on `(−1.5, 1.5)`, as [`tan_small`].
fn sin_small(x: Interval) -> Interval {
    x.map_increasing("sin", MONOTONE, interval::LIBM_ULPS, f64::sin).unwrap_or_else(|_| x.sin())
}

/// `not_zero`'s threshold: above it, `not_zero(v) = v`.
const NOT_ZERO_EPS: f64 = 0.01;

/// The heading-independent parts of the steering law of a box towards one lane: the lane
/// heading ahead `ψ_L` and, above `not_zero`'s threshold, the lateral feature `−r·L/v²`
/// (`None` for the documented slow-box fallback, or when the feature is unbounded).
#[derive(Clone, Copy, Debug)]
pub(crate) struct SteeringParts {
    psi_l: Interval,
    f1: Option<Interval>,
}

impl SteeringParts {
    /// The parts of `b` towards `lane`, given the box's local coordinates `(s, r)` there.
    pub(crate) fn new(
        b: &SoundBox,
        lane: &Lane,
        (s, r): (Interval, Interval),
        profile: Profile,
    ) -> Self {
        let c = profile.control();
        let psi_l = geometry::heading_at(lane, s + b.speed * c.pursuit_tau);
        let v = b.speed;
        // Documented fallback: 1/not_zero(v) is unbounded near 0; the clip bounds δ anyway.
        let f1 = if v.lo() <= NOT_ZERO_EPS { None } else { (-ftz(r) * LENGTH / (v * v)).ok() };
        Self { psi_l, f1 }
    }
}

/// Encloses `Vehicle::linear_steering` towards a lane (clipped to ±max steering) over the
/// box, from its [`SteeringParts`] there.
pub(crate) fn steering(
    b: &SoundBox,
    theta: &ThetaBox,
    parts: SteeringParts,
    profile: Profile,
) -> Interval {
    let clip = symmetric(profile.control().max_steering);
    let Some(f1) = parts.f1 else { return clip };
    let f0 = ftz(geometry::wrap(parts.psi_l - b.heading)) * LENGTH / b.speed;
    match f0 {
        Ok(f0) => (theta.b[0] * ftz(f0) + theta.b[1] * ftz(f1)).clamp(clip),
        Err(_) => clip,
    }
}

/// Encloses the linear acceleration law of `me` behind `front` (both boxes, with their
/// longitudinal coordinates `s_me`, `s_front` on the vehicle's current lane), before the ±a_max
/// clip.
pub(crate) fn acceleration(
    me: &SoundBox,
    s_me: Interval,
    target_speed: f64,
    front: Option<(&SoundBox, Interval)>,
    theta: &ThetaBox,
    params: &DriverParams,
    profile: Profile,
) -> Interval {
    let vt = ftz(target_speed - me.speed);
    if let Some(front) = front {
        let (dv, dp) = front_terms(me, s_me, front, params, profile);
        theta.a[0] * vt + theta.a[1] * dv + theta.a[2] * dp
    } else {
        // θ·0 = 0 exactly: the last two terms vanish without a front vehicle.
        theta.a[0] * vt
    }
}

/// The front terms `(min(v_f − v, 0), min(d − d_safe, 0))` of the linear law of `me` behind
/// `front` (boxes with their longitudinal coordinates on `me`'s current lane).
pub(crate) fn front_terms(
    me: &SoundBox,
    s_me: Interval,
    (f, s_f): (&SoundBox, Interval),
    params: &DriverParams,
    profile: Profile,
) -> (Interval, Interval) {
    let d_safe = match profile {
        Profile::V1_12 => {
            me.speed.max(Interval::ZERO) * params.time_wanted + params.distance_wanted
        }
        Profile::V2018 => me.speed * params.time_wanted + params.distance_wanted + LENGTH,
    };
    let d = s_f - s_me;
    let dv = ftz((f.speed - me.speed).min(Interval::ZERO));
    let dp = ftz((d - d_safe).min(Interval::ZERO));
    (dv, dp)
}

/// Clips an acceleration interval to ±a_max.
pub(crate) fn clip_acceleration(a: Interval, params: &DriverParams) -> Interval {
    a.clamp(symmetric(params.acc_max))
}

/// 1.12.1's slip angle `β = atan(tan δ / 2)`.
fn slip(steering: Interval) -> Interval {
    ftz((ftz(tan_small(ftz(steering))) * 0.5).atan())
}

/// One Euler step of the profile's kinematics over the box, with command intervals, and the
/// direction of motion `α` it used: the heading (2018), or the heading plus the slip angle
/// (1.12.1). `next_heading`, when given, is an enclosure of the next heading already computed
/// (see [`heading_step`]): it is used instead of the plain interval step of the heading.
pub(crate) fn kinematics(
    b: &SoundBox,
    steering: Interval,
    acceleration: Interval,
    dt: f64,
    profile: Profile,
    next_heading: Option<Interval>,
) -> (SoundBox, Interval) {
    let v = b.speed;
    let steering = ftz(steering);
    let acceleration = ftz(acceleration);
    match profile {
        Profile::V1_12 => {
            let mut a = acceleration;
            if v.hi() > MAX_SPEED {
                let limited = a.min(MAX_SPEED - v);
                a = if v.lo() > MAX_SPEED { limited } else { a.hull(limited) };
            }
            if v.lo() < -MAX_SPEED {
                let limited = a.max(-MAX_SPEED - v);
                a = if v.hi() < -MAX_SPEED { limited } else { a.hull(limited) };
            }
            let beta = slip(steering);
            let alpha = b.heading + beta;
            let [dx, dy] = travel(v, alpha, dt);
            let next = SoundBox {
                x: b.x + dx,
                y: b.y + dy,
                heading: next_heading.unwrap_or_else(|| b.heading + ftz(yaw_1_12(v, beta)) * dt),
                speed: v + a * dt,
            };
            (next, alpha)
        }
        Profile::V2018 => {
            let (sin, cos) = b.heading.sin_cos();
            let next = SoundBox {
                x: b.x + v * ftz(cos) * dt,
                y: b.y + v * ftz(sin) * dt,
                heading: next_heading
                    .unwrap_or_else(|| b.heading + ftz(yaw_2018(v, steering)) * dt),
                speed: v + acceleration * dt,
            };
            (next, b.heading)
        }
    }
}

/// 1.12.1's position increment `v·(cos α, sin α)·dt` of one Euler step, over the speeds `v`
/// and the directions of motion `α`, in the point code's order of operations (so each
/// component encloses the rounded product the point code adds to the position).
fn travel(v: Interval, alpha: Interval, dt: f64) -> [Interval; 2] {
    let (sin, cos) = alpha.sin_cos();
    [v * ftz(cos) * dt, v * ftz(sin) * dt]
}

/// 1.12.1: the position increment [`kinematics`] adds to the box `b` under the steering
/// commands `steering` (the same enclosure, alone).
pub(crate) fn displacement_1_12(b: &SoundBox, steering: Interval, dt: f64) -> [Interval; 2] {
    travel(b.speed, b.heading + slip(ftz(steering)), dt)
}

/// 1.12.1: the position increment of crashed trajectories (steering 0: the slip angle is
/// exactly 0, so the direction of motion is the heading) with headings `heading` and speeds
/// `speed`.
pub(crate) fn crashed_displacement_1_12(
    heading: Interval,
    speed: Interval,
    dt: f64,
) -> [Interval; 2] {
    travel(speed, heading + slip(Interval::ZERO), dt)
}

/// 1.12.1's slip angle over the steering commands (as [`kinematics`] computes it).
pub(crate) fn slip_1_12(steering: Interval) -> Interval {
    slip(ftz(steering))
}

/// 1.12.1's yaw rate over speeds and slip angles (as [`kinematics`] computes it).
pub(crate) fn yaw_1_12_over(v: Interval, beta: Interval) -> Interval {
    ftz(yaw_1_12(v, beta))
}

/// The speeds after a crashed step (`v + (−v)·dt`, increasing in `v` for `dt < 1`) over a
/// speed box: the endpoint values, widened by 8 ulps relative (the float rounding of the two
/// operations) and 1e-300 absolute.
pub(crate) fn crashed_speed(v: Interval, dt: f64) -> Interval {
    let g = |x: f64| x + (-x) * dt;
    let (lo, hi) = (g(v.lo()), g(v.hi()));
    let pad = |y: f64| 8.0 * f64::EPSILON * y.abs() + 1e-300;
    Interval::new(lo - pad(lo), hi + pad(hi)).unwrap_or(Interval::ENTIRE)
}

/// 1.12.1's yaw rate `v·sin β / (L/2)` from the slip angle.
fn yaw_1_12(v: Interval, beta: Interval) -> Interval {
    (v * ftz(sin_small(beta)) / (LENGTH / 2.0)).unwrap_or(Interval::ENTIRE)
}

/// 2018's yaw rate `v·tan δ / L`.
fn yaw_2018(v: Interval, steering: Interval) -> Interval {
    (v * ftz(tan_small(steering)) / LENGTH).unwrap_or(Interval::ENTIRE)
}

/// What [`heading_step`] evaluates at each heading: the real-arithmetic step
/// `g(ψ) = ψ + dt·Y(clip(θ_b0·wrap(ψ_L − ψ)·L/v + θ_b1·f1))` over every other variable of the
/// box, with the heading-independent factors computed once. (The point code's rounding is
/// covered by `heading_step`'s error bound, so these need not mirror its operations.)
struct HeadingMap {
    psi_l: Interval,
    /// The multiple of 2π `wrap` subtracts over the whole box (see `geometry::wrap_turns`).
    turns: Interval,
    /// `(L/v, θ_b1·f1)`; `None` for the slow-box fallback (`δ` ranges over the clip).
    law: Option<(Interval, Interval)>,
    theta0: Interval,
    /// 2018: `v/L`; 1.12.1: `v/(L/2)`.
    yaw_gain: Interval,
    clip: Interval,
    dt: f64,
    profile: Profile,
}

impl HeadingMap {
    fn new(
        b: &SoundBox,
        theta: &ThetaBox,
        parts: SteeringParts,
        turns: Interval,
        dt: f64,
        profile: Profile,
    ) -> Self {
        let half = match profile {
            Profile::V2018 => LENGTH,
            Profile::V1_12 => LENGTH / 2.0,
        };
        let law = parts.f1.and_then(|f1| Some(((LENGTH / b.speed).ok()?, theta.b[1] * ftz(f1))));
        Self {
            psi_l: parts.psi_l,
            turns,
            law,
            theta0: theta.b[0],
            yaw_gain: (b.speed / half).unwrap_or(Interval::ENTIRE),
            clip: symmetric(profile.control().max_steering),
            dt,
            profile,
        }
    }

    /// `g(psi)` for one heading `psi`. With `end` set, only that bound of the result is
    /// meant (`Some(true)`: the lower one): when the speed box is non-negative the yaw rate
    /// increases with `δ` (`tan`, and `sin β = x/√(1 + x²)` of `x = tan δ / 2`, increase), so
    /// its infimum (supremum) over the `δ` range is taken at `δ`'s lower (upper) end, a point:
    /// one `tan` instead of two, and for 1.12.1 the algebraic form of `sin(atan x)` instead of
    /// `atan` and `sin`.
    fn at(&self, psi: f64, end: Option<bool>) -> Interval {
        let d = match self.law {
            Some((l_over_v, lateral)) => {
                // wrap(ψ_L − ψ) = ψ_L − ψ − q·2π for every ψ of the box.
                let w = ftz(self.psi_l - psi - self.turns);
                ftz((self.theta0 * ftz(w * l_over_v) + lateral).clamp(self.clip))
            }
            None => self.clip,
        };
        let yaw = match end.filter(|_| self.yaw_gain.lo() >= 0.0) {
            Some(lower) => {
                let d = Interval::point(if lower { d.lo() } else { d.hi() });
                let t = ftz(d.and_then(Interval::tan).unwrap_or(Interval::ENTIRE));
                match self.profile {
                    Profile::V1_12 => {
                        let x = t * 0.5;
                        // x/√(1 + x²) lies between 0 and x; for tiny x (a straight steering,
                        // t = ±1e-300 after `ftz`) that hull is as tight and skips products
                        // that underflow into slow subnormals.
                        let sin_beta = if x.mag() < 1e-100 {
                            x.hull(Interval::ZERO)
                        } else {
                            (x / (x.sqr() + 1.0).sqrt().unwrap_or(Interval::ENTIRE))
                                .unwrap_or(Interval::UNIT)
                        };
                        ftz(sin_beta) * self.yaw_gain
                    }
                    Profile::V2018 => t * self.yaw_gain,
                }
            }
            None => {
                let t = ftz(tan_small(d));
                match self.profile {
                    Profile::V1_12 => ftz(sin_small(ftz((t * 0.5).atan()))) * self.yaw_gain,
                    Profile::V2018 => t * self.yaw_gain,
                }
            }
        };
        ftz(yaw) * self.dt + psi
    }
}

/// A bound on how far the point code's floating-point steering `δ` (before the clip) may be
/// from the real-arithmetic law at the same inputs, over the box (lateral coordinate `r`, lane
/// heading ahead `psi_l`): the first-order sum of relative errors of [`heading_step`]'s
/// documentation (the wrapped difference, the two features and their products and sum).
fn steering_rounding(b: &SoundBox, theta: &ThetaBox, psi_l: Interval, r: Interval) -> f64 {
    let eps = f64::EPSILON;
    let theta0 = theta.b[0].mag();
    let vz = b.speed.mig().max(NOT_ZERO_EPS);
    let t1 = theta0 * std::f64::consts::PI * LENGTH / vz;
    let t2 = theta.b[1].mag() * r.mag() * LENGTH / (vz * vz);
    16.0 * eps * (t1 + t2)
        + theta0 * LENGTH / vz * 16.0 * eps * (psi_l.mag() + b.heading.mag() + 8.0)
}

/// Encloses the next heading of every point of the box steering towards a lane (from its
/// [`SteeringParts`] and the box's lateral coordinate `r` there), by monotonicity in the
/// heading, or by the centred form when monotonicity cannot be established; `None` when
/// `wrap(ψ_L − ψ)` may jump over the box (then only the plain interval step applies). The flag
/// tells whether monotonicity held (the bound is then tighter than the plain step; the centred
/// form may not be, and is meant to be intersected with it).
///
/// `steering` is the enclosure of the clipped steering over the whole box.
///
/// **Why it holds.** Fix θ, the speed `v`, the local coordinates `(s, r)` (hence `ψ_L`) and
/// let `g(ψ) = ψ + dt·Y(δ(ψ))` be the real-arithmetic step of the point formulas, with
/// `δ(ψ) = clip(θ_b0·wrap(ψ_L − ψ)·L/nz(v) − θ_b1·r·L/nz(v)²)`. When `wrap(ψ_L − Ψ)` lies in
/// one period, `wrap` is a shift of slope 1 over the box, so `g` is continuous and, where the
/// clip is inactive, `g′(ψ) = 1 − dt·θ_b0·(L/nz(v))·∂Y/∂δ`. With `∂Y/∂δ = (v/L)·S(δ)`,
/// `S = sec²δ` (2018, `Y = v·tan δ/L`) or `S = cos β·sec²δ/(1 + tan²δ/4) ≤ (1+t)/(1+t/4)`,
/// `t = tan²δ` (1.12.1, `Y = 2v·sin β/L`, `β = atan(tan δ/2)`), and `|v/nz(v)| ≤ 1`:
/// `g′ ≥ 1 − dt·|θ_b0|·S(δ) ≥ 0` once `dt·mag(θ_b0)·S(mag δ) < 1` (S increases with `|δ|`);
/// where the clip is active `g′ = 1`. (When the condition fails, the centred form below
/// bounds `|g′|` instead.) So `g` is nondecreasing on the heading interval, and
/// `g(Ψ) ⊆ [inf g(ψ_lo), sup g(ψ_hi)]` over every other variable of the box: the interval
/// evaluations at the two heading bounds (no `ψ − ψ` dependency, which made the plain step
/// grow the heading width by `dt·θ_b0·L/v·∂Y/∂δ` per frame instead of shrinking it).
///
/// The point code evaluates `g` in floating point; its result differs from the real `g` at
/// the same inputs by at most `e` below, a first-order sum of relative errors `ε` (one per
/// operation, counted with factors ≥ 2 to spare): the wrapped difference has an absolute error
/// ≤ 16ε·(|ψ_L| + |ψ| + 8), scaled into δ by `|θ_b0|·L/|nz|`; each product/quotient term of δ
/// a relative 16ε; `tan`/`atan`/`sin` (libm, ≤ 2 ulps) and the products of `Y` a relative
/// 32ε, δ's error scaled into `Y` by `(|v|/L)·S`; the final sum a relative 16ε. The whole sum
/// is multiplied by 4. (Errors of the local coordinates are not counted here: the interval
/// `(s, r)` enclose the point code's own values.)
pub(crate) fn heading_step(
    b: &SoundBox,
    theta: &ThetaBox,
    parts: SteeringParts,
    r: Interval,
    steering: Interval,
    dt: f64,
    profile: Profile,
) -> Option<(Interval, bool)> {
    let c = profile.control();
    let psi_l = parts.psi_l;
    let (_, turns) = geometry::wrap_turns(psi_l - b.heading)?;
    let m = steering.mag().min(c.max_steering);
    let tm = m.tan() * (1.0 + SOUND_PAD);
    let t = tm * tm * (1.0 + SOUND_PAD);
    let slope = match profile {
        Profile::V2018 => 1.0 + t,
        Profile::V1_12 => (1.0 + t) / (1.0 + t / 4.0),
    } * (1.0 + SOUND_PAD);
    let theta0 = theta.b[0].mag();
    let gain = dt * theta0 * slope;
    if !gain.is_finite() {
        return None;
    }
    let (lo, hi, spread) = if gain < 0.999 {
        let g = HeadingMap::new(b, theta, parts, turns, dt, profile);
        (g.at(b.heading.lo(), Some(true)), g.at(b.heading.hi(), Some(false)), 0.0)
    } else {
        // Centred form: g(Ψ) ⊆ g(ψ_c) + K·[−ρ, ρ], K ≥ |g′| on the box (mean-value theorem;
        // g is continuous and piecewise differentiable). g′ ∈ [1 − gain, 1] when v > 0 and
        // θ_b0 ≥ 0 (then v/nz(v) ∈ (0, 1]), else g′ ∈ [1 − gain, 1 + gain].
        let k = if b.speed.lo() > 0.0 && theta.b[0].lo() >= 0.0 {
            (gain - 1.0).max(1.0)
        } else {
            1.0 + gain
        };
        let (l, h) = b.heading.bounds();
        let mid = 0.5 * (l + h);
        let rad = (h - mid).max(mid - l) * (1.0 + ROUND_PAD);
        let g = HeadingMap::new(b, theta, parts, turns, dt, profile).at(mid, None);
        (g, g, k * rad * (1.0 + ROUND_PAD))
    };
    // The floating-point error bound `e` of the documentation.
    let eps = f64::EPSILON;
    let (vm, psi_m) = (b.speed.mag(), b.heading.mag());
    let e_delta = steering_rounding(b, theta, psi_l, r);
    let e_yaw = 2.0 * vm / LENGTH * (slope * e_delta + 32.0 * eps * (1.0 + tm));
    let e = 4.0 * (16.0 * eps * (psi_m + dt * 2.0 * vm / LENGTH * (1.0 + tm)) + dt * e_yaw);
    if !e.is_finite() {
        return None;
    }
    Interval::new(lo.lo() - spread - e, hi.hi() + spread + e).ok().map(|h| (h, gain < 0.999))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn iv(lo: f64, hi: f64) -> Interval {
        Interval::new(lo, hi).expect("valid")
    }

    #[test]
    fn slow_boxes_fall_back_to_the_steering_clip() {
        let lane = Lane::straight(glam::DVec2::ZERO, glam::DVec2::new(100.0, 0.0));
        let b = SoundBox {
            x: iv(1.0, 2.0),
            y: iv(0.0, 0.5),
            heading: iv(0.0, 0.1),
            speed: iv(0.0, 3.0),
        };
        let t = ThetaBox { a: [iv(0.1, 0.2); 3], b: [iv(4.0, 6.0), iv(7.0, 9.0)] };
        let parts = SteeringParts::new(&b, &lane, (iv(1.0, 2.0), iv(0.0, 0.5)), Profile::V1_12);
        let d = steering(&b, &t, parts, Profile::V1_12);
        let m = Profile::V1_12.control().max_steering;
        assert_eq!((d.lo(), d.hi()), (-m, m));
    }

    #[test]
    fn speed_saturation_is_enclosed_when_the_box_straddles_it() {
        let b = SoundBox {
            x: iv(0.0, 0.0),
            y: iv(0.0, 0.0),
            heading: iv(0.0, 0.0),
            speed: iv(39.0, 41.0),
        };
        let (out, _) = kinematics(&b, Interval::ZERO, iv(1.0, 2.0), 0.1, Profile::V1_12, None);
        // v = 41 limits a to ≤ −1; v = 39 keeps a = 2.
        assert!(out.speed.contains(41.0 - 0.1) && out.speed.contains(39.0 + 0.2));
    }

    fn ring() -> Lane {
        crate::prediction::test_ring(glam::DVec2::ZERO, -1.0)
    }

    proptest::proptest! {
        /// Every point of the box and of Θ_b, stepped by the point code (the vehicle's own
        /// `linear_steering_at` and the profile's heading update), lands in `heading_step`,
        /// for boxes small enough to be monotone and large enough to saturate (centred form).
        #[test]
        fn the_heading_step_encloses_the_point_step(
            s0 in 0.0..30.0f64, r0 in -2.0..2.0f64, chi in -0.6..0.6f64, v0 in 0.0..15.0f64,
            hs in 0.0..1.0f64, hr in 0.0..1.0f64, hpsi in 0.0..0.8f64, hv in 0.0..3.0f64,
            u in proptest::array::uniform6(0.0..1.0f64), v1_12 in proptest::bool::ANY,
        ) {
            let profile = if v1_12 { Profile::V1_12 } else { Profile::V2018 };
            let lane = ring();
            let iv = |c: f64, h: f64| Interval::new(c - h, c + h).expect("valid");
            let theta = ThetaBox { a: [Interval::ZERO; 3], b: [iv(5.0, 2.5), iv(10.0, 5.0)] };
            let (s, r) = (iv(s0, hs), iv(r0, hr));
            let b = SoundBox {
                x: Interval::ZERO,
                y: Interval::ZERO,
                heading: iv(lane.heading_at(s0) + chi, hpsi),
                speed: iv(v0, hv),
            };
            let parts = SteeringParts::new(&b, &lane, (s, r), profile);
            let d = steering(&b, &theta, parts, profile);
            let Some((h, _)) = heading_step(&b, &theta, parts, r, d, 1.0 / 15.0, profile) else {
                return Ok(());
            };
            let at = |k: usize, x: Interval| x.lo() + u[k] * x.width();
            let net = crate::network::RoadNetwork::straight_road(1, 100.0, None);
            let mut v = crate::vehicle::Vehicle::new(
                &net,
                profile,
                glam::DVec2::ZERO,
                0.0,
                0.0,
                crate::vehicle::Behavior::Linear(crate::profile::LinearParams::nominal(profile)),
            );
            v.heading = at(0, b.heading);
            v.speed = at(1, b.speed);
            let tb = [at(2, theta.b[0]), at(3, theta.b[1])];
            let delta = v.linear_steering_at(tb, &lane, at(4, s), at(5, r), profile);
            let dt = 1.0 / 15.0;
            let next = match profile {
                Profile::V2018 => v.heading + v.speed * delta.tan() / LENGTH * dt,
                Profile::V1_12 => {
                    let beta = (0.5 * delta.tan()).atan();
                    v.heading + v.speed * beta.sin() / (LENGTH / 2.0) * dt
                }
            };
            proptest::prop_assert!(h.contains(next), "{h} {next}");
            proptest::prop_assert!(d.contains(delta), "{d} {delta}");
        }
    }

    /// A box exactly on a straight lane's centre line, heading along it: the steering is 0 at
    /// both ends, so the one-end evaluation meets `tan 0 = 0` (and, in 1.12.1, the tiny-`x`
    /// form of `sin β`); the bound must still hold the point step (heading unchanged) and be
    /// a few ulps wide, not a subnormal-free blow-up.
    #[test]
    fn the_heading_step_of_a_straight_steering_is_tight() {
        let lane = Lane::straight(glam::DVec2::ZERO, glam::DVec2::new(100.0, 0.0));
        let theta = ThetaBox { a: [Interval::ZERO; 3], b: [iv(2.0, 3.0), iv(4.0, 6.0)] };
        for profile in [Profile::V2018, Profile::V1_12] {
            let b = SoundBox {
                x: iv(10.0, 10.0),
                y: iv(0.0, 0.0),
                heading: iv(0.0, 0.0),
                speed: iv(8.0, 9.0),
            };
            let sr = (iv(10.0, 10.0), iv(0.0, 0.0));
            let parts = SteeringParts::new(&b, &lane, sr, profile);
            let d = steering(&b, &theta, parts, profile);
            let (h, monotone) =
                heading_step(&b, &theta, parts, sr.1, d, 1.0 / 15.0, profile).expect("one period");
            assert!(monotone && h.contains(0.0), "{profile:?} {h}");
            assert!(h.width() < 1e-12, "{profile:?} {h}");
        }
    }

    #[test]
    fn the_heading_step_is_tighter_than_the_plain_step() {
        let lane = ring();
        let iv = |c: f64, h: f64| Interval::new(c - h, c + h).expect("valid");
        let theta = ThetaBox { a: [Interval::ZERO; 3], b: [iv(5.0, 2.5), iv(10.0, 5.0)] };
        for profile in [Profile::V2018, Profile::V1_12] {
            // Small lateral spread: monotone; 0.4 m: partly saturated, centred form (fully
            // saturated boxes have a ψ-independent yaw, where the plain step is already exact).
            for hr in [0.05, 0.4] {
                let sr = (iv(10.0, 0.3), iv(0.2, hr));
                let b = SoundBox {
                    x: Interval::ZERO,
                    y: Interval::ZERO,
                    heading: iv(lane.heading_at(10.0) + 0.1, 0.2),
                    speed: iv(8.0, 0.5),
                };
                let parts = SteeringParts::new(&b, &lane, sr, profile);
                let d = steering(&b, &theta, parts, profile);
                let (h, _) =
                    heading_step(&b, &theta, parts, sr.1, d, 1.0 / 15.0, profile).expect("h");
                let plain = kinematics(&b, d, Interval::ZERO, 1.0 / 15.0, profile, None).0.heading;
                assert!(h.width() < plain.width(), "{profile:?} {hr} {h} {plain}");
            }
        }
    }
}

/// The 1.12.1 direction of motion `α = ψ + β`, `β = atan(tan δ / 2)`, with the steering law
/// `δ(ψ, r) = clip(θ_b0·wrap(ψ_L − ψ)·L/v − θ_b1·r·L/v²)` towards the lane the lateral coordinate
/// `r` is taken on, as a function of the two state variables it feeds back: the heading and `r`
/// (every other input an interval over the box). Used by the centred polar step
/// ([`super::local::step_centred`]), where the plain interval step loses that `α` and `r` move
/// together (a trajectory off to one side steers back).
#[derive(Clone, Copy, Debug)]
pub(crate) struct LateralLaw {
    psi_l: Interval,
    /// The multiple of 2π `wrap` subtracts over the whole box.
    turns: Interval,
    /// `θ_b0·L/v`.
    heading_gain: Interval,
    /// `−θ_b1·L/v²`.
    lateral_gain: Interval,
    clip: Interval,
    /// A bound on the distance between the point code's floating-point `α` and the real `α` at
    /// the same inputs.
    pub(crate) e_alpha: f64,
}

impl LateralLaw {
    /// The law of box `b` towards the lane of its [`SteeringParts`] `parts` (lateral coordinate
    /// `r` there); `None` in 2018 (no slip: `α = ψ` does not depend on `r`), for the slow-box
    /// fallback, or when `wrap(ψ_L − ψ)` may jump over the box.
    pub(crate) fn new(
        b: &SoundBox,
        theta: &ThetaBox,
        parts: SteeringParts,
        r: Interval,
        profile: Profile,
    ) -> Option<Self> {
        if profile != Profile::V1_12 {
            return None;
        }
        // (`f1` is `None` exactly for the slow boxes, where `not_zero` may not be the identity.)
        parts.f1?;
        let (_, turns) = geometry::wrap_turns(parts.psi_l - b.heading)?;
        let v = b.speed;
        let heading_gain = theta.b[0] * (LENGTH / v).ok()?;
        let lateral_gain = theta.b[1] * (-LENGTH / (v * v)).ok()?;
        // The point code's δ is within `steering_rounding` of the real law (before the clip,
        // which is exact and 1-Lipschitz); β has slope ≤ 2 in δ on |δ| ≤ π/3 (sec²δ/2 over
        // 1 + tan²δ/4), and tan, atan (≤ 2 ulps each) and the sum ψ + β add relative errors of
        // magnitudes ≤ 2 + |ψ|. Factors 2–4 to spare, as in `heading_step`.
        let eps = f64::EPSILON;
        let e_delta = steering_rounding(b, theta, parts.psi_l, r);
        let e_alpha = 4.0 * (2.0 * e_delta + 64.0 * eps * (4.0 + b.heading.mag()));
        e_alpha.is_finite().then_some(Self {
            psi_l: parts.psi_l,
            turns,
            heading_gain,
            lateral_gain,
            clip: symmetric(profile.control().max_steering),
            e_alpha,
        })
    }

    /// Over the box `ψ ∈ psi`, `r ∈ r`: the range of the real `α(ψ, r)` and enclosures of
    /// `∂α/∂ψ = 1 − β′·c·θ_b0·L/v` and `∂α/∂r = −β′·c·θ_b1·L/v²`, where
    /// `β′ = dβ/dδ = (1 + t²)/(2·(1 + t²/4))` (`t = tan δ`) and `c` is the clip's slope (1
    /// inside, 0 outside, Clarke's `[0, 1]` when the range reaches a bound). `None` as
    /// [`LateralLaw::alpha`].
    pub(crate) fn alpha_slopes(
        &self,
        psi: Interval,
        r: Interval,
    ) -> Option<(Interval, Interval, Interval)> {
        let raw = (self.psi_l - self.turns - psi) * self.heading_gain + r * self.lateral_gain;
        let clip = self.clip;
        let c = if raw.hi() < clip.lo() || raw.lo() > clip.hi() {
            Interval::ZERO
        } else if clip.lo() < raw.lo() && raw.hi() < clip.hi() {
            Interval::ONE
        } else {
            Interval::new(0.0, 1.0).ok()?
        };
        let t = tan_small(raw.clamp(clip));
        let t2 = t.sqr();
        let slope = (((t2 + 1.0) * 0.5) / (t2 * 0.25 + 1.0)).ok()? * c;
        let alpha = psi + (t * 0.5).atan();
        Some((alpha, 1.0 - slope * self.heading_gain, slope * self.lateral_gain))
    }

    /// The real-arithmetic `α(ψ, r)` on duals (`None` if `tan` may meet a pole, which the clip
    /// to ±π/3 excludes).
    pub(crate) fn alpha<const N: usize>(&self, psi: Dual<N>, r: Dual<N>) -> Option<Dual<N>> {
        let w = (-psi).shift(self.psi_l - self.turns);
        let delta = (w.times(self.heading_gain) + r.times(self.lateral_gain)).clamp(self.clip);
        // |δ| ≤ π/3: `tan` is increasing there (its derivative 1 + tan²).
        let t = tan_small(delta.value);
        let half = delta.chain(t, t.sqr() + 1.0) * 0.5;
        Some(psi + half.atan())
    }
}
