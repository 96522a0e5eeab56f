//! The θ-keeping tightening of the sound predictor: each interval vehicle's state as affine
//! forms ([`interval::Affine`]) in noise symbols shared by its four components, three of them
//! its own parameters θ_a0, θ_b0, θ_b1.
//!
//! A box forgets which trajectory has which θ, and the lane-keeping loop `(r, ψ − ψ_L)` rotates
//! its box every frame (the wrapping effect), so the box grows where every trajectory
//! converges. Affine forms keep both: linear operations act exactly on the symbols, and the
//! loop's bilinear terms `θ·state` keep their first-order dependence on θ. Each frame the step
//! below is evaluated on the forms, for the vehicles whose frame is *regular*: known target
//! lanes (1.12.1 carries crashed trajectories in branches of their own, with
//! [`AffineState::crashed_commands`]; 2018 follows only those that have not crashed, the others
//! going on in a box of their own), a speed box above `not_zero`'s threshold (and
//! below 1.12.1's saturation),
//! a heading difference to the lane inside one period of `wrap_to_pi`. The ranges of the
//! resulting forms are intersected with the box of the box predictor, and the forms with the box
//! (a component whose box is narrower restarts from it). Elsewhere the forms restart from the
//! box. Both are enclosures of the same states, so their intersection is one: the tightening
//! cannot lose soundness, only fail to tighten.
//!
//! **Soundness with respect to the point code.** The forms enclose the point code's
//! *floating-point* states. Each operation of the point code ([`crate::Vehicle`]'s
//! `linear_steering_at` and `integrate`, [`crate::Lane`]'s `local_coordinates` and
//! `heading_at`, the linear acceleration law) is mirrored on the forms: the form of the exact
//! operation on the enclosed operands, then [`rounded`] (a correctly rounded primitive is within
//! `u·|z|` of its exact value `z`, `u = 2⁻⁵³`, plus an underflow term) or [`libm`] (within
//! [`interval::LIBM_ULPS`] ulps). By induction over the operations, every float the point code
//! computes lies in the form mirroring it. Two places bound a composite instead, each with its
//! reason: the polar angle of a circular lane (`start + wrap(atan2 − start) − start`, within
//! [`ANGLE_MARGIN`] of its real value) and `wrap_to_pi`'s shift by `2π·k` (exact in floating
//! point for the two turns it is used on).
//!
//! **Symbols.** 0–2 are θ_a0, θ_b0, θ_b1 over the vehicle's parameter box (the forms record
//! the box they were made with; a changed box restarts them). The others carry the errors the
//! steps add: after each step every component's anonymous error becomes a symbol of its own
//! (so the next frame's linear operations act on it exactly), and Girard's reduction boxes the
//! least important symbols when the capacity would be exceeded.

use std::f64::consts::{PI, TAU};

use interval::{Affine, Interval};

use super::boxes::{SoundBox, ThetaBox, symmetric};
use super::geometry::ANGLE_MARGIN;
use crate::lane::{Lane, Shape};
use crate::profile::Profile;
use crate::vehicle::{LENGTH, MAX_SPEED};

/// Symbols per vehicle.
pub(crate) const SYMBOLS: usize = 16;
/// One affine form of a vehicle.
pub(crate) type Form = Affine<SYMBOLS>;
/// The θ symbols (θ_a0, θ_b0, θ_b1), never reduced.
const THETA_SYMBOLS: usize = 3;
/// Symbols kept by the reduction before a step's four errors are promoted.
const KEEP: usize = SYMBOLS - THETA_SYMBOLS - 4;
/// `not_zero`'s threshold: above it, `not_zero(v) = v`.
const NOT_ZERO_EPS: f64 = 0.01;

/// A component's form restarts from the box when the box is narrower than this fraction of the
/// form's range.
const REPLACE: f64 = 0.5;

/// The unit roundoff `2⁻⁵³`.
const U: f64 = f64::EPSILON / 2.0;

/// Adds the error of one correctly rounded primitive to the form of its exact result `z`:
/// `|fl(z) − z| ≤ u·|z|` for normal results, and at most half the smallest subnormal below
/// (covered by the absolute term).
fn rounded(z: Form) -> Form {
    let m = z.mag();
    z.widen((m * U).next_up() + f64::MIN_POSITIVE)
}

/// Adds the error of a libm function (within [`interval::LIBM_ULPS`] ulps: an ulp of `y` is at
/// most `2⁻⁵²·|y|` for normal `y`) to the form of its exact result.
fn libm(z: Form) -> Form {
    let m = z.mag();
    let rel = interval::LIBM_ULPS as f64 * f64::EPSILON;
    z.widen((m * rel).next_up().next_up() + f64::MIN_POSITIVE)
}

/// `a ± b` then rounded.
fn add(a: &Form, b: &Form) -> Form {
    rounded(a.add(b))
}
fn sub(a: &Form, b: &Form) -> Form {
    rounded(a.sub(b))
}
fn mul(a: &Form, b: &Form) -> Form {
    rounded(a.mul(b))
}
fn scale(a: &Form, s: f64) -> Form {
    rounded(a.scale(s))
}
fn shift(a: &Form, s: f64) -> Form {
    rounded(a.shift(s))
}
fn div(a: &Form, b: &Form) -> Option<Form> {
    Some(rounded(a.div(b).ok()?))
}
/// `a / c` for a constant `c` (the point code divides; a product by `1/c` would be another
/// number).
fn div_const(a: &Form, c: f64) -> Option<Form> {
    // a / c = a · (1/c) in real arithmetic, with 1/c enclosed.
    Some(rounded(a.mul_interval(Interval::point(c).ok()?.recip().ok()?)))
}

/// The form of a vehicle's state, and the parameter box its θ symbols were made with.
#[derive(Clone, Copy, Debug)]
pub(crate) struct AffineState {
    pub(crate) x: Form,
    pub(crate) y: Form,
    pub(crate) heading: Form,
    pub(crate) speed: Form,
    theta: ThetaBox,
}

/// The commands of one regular frame, as forms in the state's symbols.
#[derive(Clone, Copy, Debug)]
pub(crate) struct AffineCommands {
    steering: Form,
    acceleration: Form,
}

fn same_box(a: &ThetaBox, b: &ThetaBox) -> bool {
    let same = |x: Interval, y: Interval| x.bounds() == y.bounds();
    a.a.iter().zip(&b.a).all(|(x, y)| same(*x, *y))
        && a.b.iter().zip(&b.b).all(|(x, y)| same(*x, *y))
}

impl AffineState {
    /// Forms holding the box (no θ dependence yet), for parameter box `theta`; each
    /// component's width becomes a symbol of its own. `None` if the box is unbounded.
    pub(crate) fn from_box(b: &SoundBox, theta: &ThetaBox) -> Option<Self> {
        let mut s = Self {
            x: Form::from_interval(b.x).ok()?,
            y: Form::from_interval(b.y).ok()?,
            heading: Form::from_interval(b.heading).ok()?,
            speed: Form::from_interval(b.speed).ok()?,
            theta: *theta,
        };
        s.promote_errors();
        Some(s)
    }

    fn forms(&mut self) -> [&mut Form; 4] {
        [&mut self.x, &mut self.y, &mut self.heading, &mut self.speed]
    }

    /// Reduces to [`KEEP`] error symbols, then gives each component's anonymous error a symbol
    /// of its own (free in every component, so the promotion is sound).
    fn promote_errors(&mut self) {
        let mut f = [self.x, self.y, self.heading, self.speed];
        Form::reduce(&mut f, THETA_SYMBOLS, KEEP);
        for k in 0..4 {
            if f[k].error() > 0.0
                && let Some(i) = Form::free_symbol(&f, THETA_SYMBOLS)
            {
                // (A free symbol exists: at most KEEP + k < SYMBOLS − THETA_SYMBOLS are used.)
                let _ = f[k].promote(i);
            }
        }
        [self.x, self.y, self.heading, self.speed] = f;
    }

    /// The box of the forms' ranges.
    pub(crate) fn bounds(&self) -> SoundBox {
        SoundBox {
            x: self.x.range(),
            y: self.y.range(),
            heading: self.heading.range(),
            speed: self.speed.range(),
        }
    }

    /// Intersects the forms with box `b` and returns `b` cut by the forms' ranges. A component
    /// whose box is narrower than the form's range restarts from the box (`None` if they are
    /// disjoint, which two enclosures of a non-empty set never are).
    pub(crate) fn meet(&mut self, b: &SoundBox) -> Option<SoundBox> {
        let boxes = [b.x, b.y, b.heading, b.speed];
        let mut out = [Interval::ZERO; 4];
        for (k, f) in self.forms().into_iter().enumerate() {
            let range = f.range();
            out[k] = range.intersect(boxes[k])?;
            // The form keeps its symbols (the correlation with the other components) unless
            // the box is much narrower.
            if boxes[k].width() < REPLACE * range.width() {
                *f = Form::from_interval(out[k]).ok()?;
            }
        }
        self.promote_errors();
        Some(SoundBox { x: out[0], y: out[1], heading: out[2], speed: out[3] })
    }

    /// The θ symbols' forms.
    fn theta_forms(&self) -> Option<[Form; 3]> {
        Some([
            Form::symbol(0, self.theta.a[0]).ok()?,
            Form::symbol(1, self.theta.b[0]).ok()?,
            Form::symbol(2, self.theta.b[1]).ok()?,
        ])
    }

    /// The commands of a regular frame towards `lanes` (every target some trajectory may
    /// follow; the steering is the hull of the linear steering law towards each) and the
    /// acceleration `θ_a0·(v_t − v) + front`, where `front` encloses the law's front terms
    /// `θ_a1·dv + θ_a2·dp` over every front and lane the box predictor considered (exactly 0
    /// when no front can act), clipped to ±`acc_max`. `None` when the frame is not regular.
    pub(crate) fn commands(
        &self,
        lanes: &[&Lane],
        target_speed: f64,
        front: Interval,
        acc_max: f64,
        profile: Profile,
    ) -> Option<AffineCommands> {
        let v = &self.speed;
        let vr = v.range();
        if lanes.is_empty()
            || vr.lo() <= NOT_ZERO_EPS
            || (profile == Profile::V1_12 && vr.hi() > MAX_SPEED)
        {
            return None;
        }
        let [ta0, tb0, tb1] = self.theta_forms()?;
        let c = profile.control();
        let mut steering: Option<Form> = None;
        for lane in lanes {
            let (s, r) = local_coordinates(lane, &self.x, &self.y)?;
            let ahead = add(&s, &scale(v, c.pursuit_tau));
            let psi_l = heading_at(lane, &ahead)?;
            // f0 = wrap(ψ_L − ψ)·L/v, f1 = −r·L/(v·v): nz(v) = v above the threshold.
            let w = wrap_to_pi(&sub(&psi_l, &self.heading))?;
            let f0 = div(&scale(&w, LENGTH), v)?;
            let f1 = div(&scale(&r.neg(), LENGTH), &rounded(v.sqr()))?;
            let raw = add(&mul(&tb0, &f0), &mul(&tb1, &f1));
            let d = raw.clamp(-c.max_steering, c.max_steering).ok()?;
            steering = Some(steering.map_or(d, |x| x.hull(&d)));
        }
        let steering = steering?;
        // vt = v_t − v; the law's sum θ_a0·vt + B + C, with B + C in `front`: two roundings of
        // magnitude at most u·(|θ_a0·vt| + |front|) each (none when front is exactly 0).
        let vt = rounded(v.neg().shift(target_speed));
        let a = mul(&ta0, &vt);
        let acc = if front.lo() == 0.0 && front.hi() == 0.0 {
            // θ_a1·0 + θ_a2·0: the sums are exact.
            a
        } else {
            // dv, dp ≤ 0: with θ_a1, θ_a2 ≥ 0 both terms are ≤ 0, so |B| + |C| = |B + C|
            // ≤ mag(front), which bounds the two roundings.
            if self.theta.a[1].lo() < 0.0 || self.theta.a[2].lo() < 0.0 {
                return None;
            }
            let m = a.range().mag() + front.mag();
            let pad = (2.0 * U * m * (1.0 + 4.0 * f64::EPSILON)).next_up() + f64::MIN_POSITIVE;
            a.add_interval(front).add_interval(symmetric(pad))
        };
        let acceleration = acc.clamp(-acc_max, acc_max).ok()?;
        Some(AffineCommands { steering, acceleration })
    }

    /// The commands of a crashed vehicle (`clip_actions`: steering 0, acceleration `−v`; the
    /// point code's speed cap does not act below [`MAX_SPEED`], which is checked).
    pub(crate) fn crashed_commands(&self, profile: Profile) -> Option<AffineCommands> {
        let vr = self.speed.range();
        if vr.hi() > MAX_SPEED || vr.lo() < -MAX_SPEED || (profile == Profile::V2018) {
            return None;
        }
        Some(AffineCommands { steering: Form::constant(0.0).ok()?, acceleration: self.speed.neg() })
    }

    /// One Euler step of the profile's kinematics with the commands (the point code's
    /// `integrate` for a vehicle that is not crashed and, in 1.12.1, below the speed
    /// saturation, which [`AffineState::commands`] checked). The result's components keep their
    /// anonymous errors: [`AffineState::meet`] promotes them.
    pub(crate) fn step(&self, cmd: &AffineCommands, dt: f64, profile: Profile) -> Option<Self> {
        let (x, y, psi, v) = (&self.x, &self.y, &self.heading, &self.speed);
        let t = libm(cmd.steering.tan().ok()?);
        let (alpha, yaw) = match profile {
            // heading += v·tan δ / L · dt
            Profile::V2018 => (*psi, scale(&div_const(&mul(v, &t), LENGTH)?, dt)),
            Profile::V1_12 => {
                // β = atan(0.5·tan δ); α = ψ + β; heading += v·sin β / (L/2) · dt
                let beta = libm(scale(&t, 0.5).atan());
                let alpha = add(psi, &beta);
                let yaw = mul(v, &libm(beta.sin()));
                (alpha, scale(&div_const(&yaw, LENGTH / 2.0)?, dt))
            }
        };
        let dx = scale(&mul(v, &libm(alpha.cos())), dt);
        let dy = scale(&mul(v, &libm(alpha.sin())), dt);
        Some(Self {
            x: add(x, &dx),
            y: add(y, &dy),
            heading: add(psi, &yaw),
            speed: add(v, &scale(&cmd.acceleration, dt)),
            theta: self.theta,
        })
    }
}

/// Relative half-width of a cell of the steering gains: each gain's range is cut into as many
/// parts as make every part's half-width at most this fraction of its centre.
const CELL_SPREAD: f64 = 0.125;
/// At most this many parts per gain.
const MAX_PARTS: usize = 4;

/// How many parts the gain range `x` is cut into (see [`CELL_SPREAD`]).
fn parts(x: Interval) -> usize {
    let rel = x.rad() / x.mid().abs().max(f64::MIN_POSITIVE);
    if !rel.is_finite() {
        return MAX_PARTS;
    }
    // (A float in [0, MAX_PARTS]: the cast is exact.)
    (rel / CELL_SPREAD).ceil().clamp(1.0, MAX_PARTS as f64) as usize
}

/// Part `part` of `x` cut into `parts` ([`super::boxes::cut`]: the parts cover `x`).
fn cut(x: Interval, part: usize, parts: usize) -> Option<Interval> {
    let (lo, hi) = super::boxes::cut(x.lo(), x.hi(), part, parts);
    Interval::new(lo, hi).ok()
}

/// One cell's forms and this frame's commands on them.
#[derive(Clone, Copy, Debug)]
struct Cell {
    state: AffineState,
    commands: Option<AffineCommands>,
}

/// The θ-keeping forms of one vehicle on each cell of its steering gains θ_b (a grid of at most
/// [`MAX_PARTS`]² cells, see [`CELL_SPREAD`]): the union of the cells' parameter boxes is the
/// vehicle's, so the hull of the cells' ranges encloses its states. The loop's bilinear terms
/// `θ_b·state` leave the forms as first-order errors proportional to the gains' spread; on the
/// whole 2018 box (±50 %) they outgrow the loop's contraction, on cells they do not.
#[derive(Clone, Debug)]
pub(crate) struct AffineCells {
    cells: Box<[Cell]>,
    theta: ThetaBox,
}

impl AffineCells {
    /// The number of cells for parameter box `theta`.
    pub(crate) fn count(theta: &ThetaBox) -> usize {
        parts(theta.b[0]) * parts(theta.b[1])
    }

    /// Every cell holding the box (see [`AffineState::from_box`]).
    pub(crate) fn from_box(b: &SoundBox, theta: &ThetaBox) -> Option<Self> {
        let n = Self::count(theta);
        let cell = Cell { state: AffineState::from_box(b, theta)?, commands: None };
        let mut cells = Self { cells: vec![cell; n].into_boxed_slice(), theta: *theta };
        cells.refill(b).then_some(cells)
    }

    /// Restarts every cell from box `b` for parameter box `theta`, in place when the number
    /// of cells is unchanged; `false` (and `self` unusable) if the box is unbounded.
    pub(crate) fn restart(&mut self, b: &SoundBox, theta: &ThetaBox) -> bool {
        let n = parts(theta.b[0]) * parts(theta.b[1]);
        if self.cells.len() != n {
            return match Self::from_box(b, theta) {
                Some(c) => {
                    *self = c;
                    true
                }
                None => false,
            };
        }
        self.theta = *theta;
        self.refill(b)
    }

    /// Sets every cell's forms to box `b` with its part of `self.theta`.
    fn refill(&mut self, b: &SoundBox) -> bool {
        let theta = self.theta;
        let (n0, n1) = (parts(theta.b[0]), parts(theta.b[1]));
        for (k, cell) in self.cells.iter_mut().enumerate() {
            let (i, j) = (k / n1, k % n1);
            let (Some(b0), Some(b1)) = (cut(theta.b[0], i, n0), cut(theta.b[1], j, n1)) else {
                return false;
            };
            let part = ThetaBox { a: theta.a, b: [b0, b1] };
            let Some(state) = AffineState::from_box(b, &part) else { return false };
            *cell = Cell { state, commands: None };
        }
        true
    }

    /// Whether the cells were made for parameter box `theta`.
    pub(crate) fn is_for(&self, theta: &ThetaBox) -> bool {
        same_box(&self.theta, theta)
    }

    /// Sets each cell's commands ([`AffineState::commands`]); `false` if some cell has none
    /// (the frame is then not tightened).
    pub(crate) fn decide(
        &mut self,
        lanes: &[&Lane],
        target_speed: f64,
        front: Interval,
        acc_max: f64,
        profile: Profile,
    ) -> bool {
        let mut all = true;
        for c in self.cells.iter_mut() {
            c.commands = c.state.commands(lanes, target_speed, front, acc_max, profile);
            all &= c.commands.is_some();
        }
        all
    }

    /// Joins `other`'s forms into these, cell by cell (each joined cell encloses both
    /// cells' sets: the two families are read at the same noise values, see
    /// [`Affine::hull`]); `false` if the two were made for different parameter boxes.
    pub(crate) fn join(&mut self, other: &Self) -> bool {
        if !self.is_for(&other.theta) || self.cells.len() != other.cells.len() {
            return false;
        }
        for (c, o) in self.cells.iter_mut().zip(other.cells.iter()) {
            let (a, b) = (&mut c.state, &o.state);
            a.x = a.x.hull(&b.x);
            a.y = a.y.hull(&b.y);
            a.heading = a.heading.hull(&b.heading);
            a.speed = a.speed.hull(&b.speed);
            a.promote_errors();
        }
        true
    }

    /// Sets each cell's commands to a crashed vehicle's ([`AffineState::crashed_commands`]);
    /// `false` if some cell has none.
    pub(crate) fn decide_crashed(&mut self, profile: Profile) -> bool {
        let mut all = true;
        for c in self.cells.iter_mut() {
            c.commands = c.state.crashed_commands(profile);
            all &= c.commands.is_some();
        }
        all
    }

    /// Steps every cell with its commands. `None` when some cell has no commands or its step
    /// fails: the cells must then restart from the box.
    pub(crate) fn advance(&mut self, dt: f64, profile: Profile) -> Option<()> {
        for c in self.cells.iter_mut() {
            c.state = c.state.step(&c.commands.take()?, dt, profile)?;
        }
        Some(())
    }

    /// The hull of the cells' ranges.
    pub(crate) fn bounds(&self) -> SoundBox {
        let mut hull: Option<SoundBox> = None;
        for c in self.cells.iter() {
            let r = c.state.bounds();
            hull = Some(hull.map_or(r, |h| h.hull(&r)));
        }
        hull.unwrap_or(SoundBox {
            x: Interval::ENTIRE,
            y: Interval::ENTIRE,
            heading: Interval::ENTIRE,
            speed: Interval::ENTIRE,
        })
    }

    /// Widens every cell's x and y by `m` (a displacement of at most `m` per component);
    /// `None` if `m` is not a finite non-negative number.
    pub(crate) fn widen_position(&mut self, m: f64) -> Option<()> {
        if !(m.is_finite() && m >= 0.0) {
            return None;
        }
        for c in self.cells.iter_mut() {
            c.state.x = c.state.x.widen(m);
            c.state.y = c.state.y.widen(m);
        }
        Some(())
    }

    /// The hull of the cells' x and y ranges.
    pub(crate) fn position_range(&self) -> [Interval; 2] {
        let mut out: Option<[Interval; 2]> = None;
        for c in self.cells.iter() {
            let r = [c.state.x.range(), c.state.y.range()];
            out = Some(out.map_or(r, |o| [o[0].hull(r[0]), o[1].hull(r[1])]));
        }
        out.unwrap_or([Interval::ENTIRE; 2])
    }

    /// Every cell meets box `b` (see [`AffineState::meet`]); `None` if some cell's range is
    /// disjoint from it.
    pub(crate) fn meet(&mut self, b: &SoundBox) -> Option<()> {
        for c in self.cells.iter_mut() {
            c.state.meet(b)?;
        }
        Some(())
    }
}

/// `b` cut by `h` (`None` if they are disjoint).
pub(crate) fn cut_box(b: &SoundBox, h: &SoundBox) -> Option<SoundBox> {
    Some(SoundBox {
        x: b.x.intersect(h.x)?,
        y: b.y.intersect(h.y)?,
        heading: b.heading.intersect(h.heading)?,
        speed: b.speed.intersect(h.speed)?,
    })
}

/// Encloses the point code's `wrap_to_pi(a)` for every `a` of the form. The point code
/// computes `m = a + π`; for `m` in `[0, 2π)` it returns `m − π`; for `m` in `[2π, 4π)` it
/// subtracts `2π` first, for `m` in `[−2π, 0)` it adds `2π` (each one rounded operation), then
/// `− π`. Over the form `m` must stay in one of those three periods, else `None`.
fn wrap_to_pi(a: &Form) -> Option<Form> {
    let m = shift(a, PI);
    let r = m.range();
    let k = (r.lo() / TAU).floor();
    if !(-1.0..=1.0).contains(&k) || r.lo() < k * TAU || r.hi() >= (k + 1.0) * TAU {
        return None;
    }
    let m = if k == 0.0 { m } else { shift(&m, -k * TAU) };
    Some(shift(&m, -PI))
}

/// The real `atan2(dy, dx)` over the forms, on a branch chosen by their signs (any branch:
/// the caller wraps the angle), or `None` when the point `(0, 0)` may be in the set.
fn atan2(dy: &Form, dx: &Form) -> Option<Form> {
    let (rx, ry) = (dx.range(), dy.range());
    let half_pi = Interval::new(
        std::f64::consts::FRAC_PI_2.next_down(),
        std::f64::consts::FRAC_PI_2.next_up(),
    )
    .ok()?;
    let pi = Interval::new(PI.next_down(), PI.next_up()).ok()?;
    if rx.lo() > 0.0 {
        Some(dy.div(dx).ok()?.atan())
    } else if rx.hi() < 0.0 {
        Some(dy.div(dx).ok()?.atan().add_interval(pi))
    } else if ry.lo() > 0.0 {
        Some(dx.div(dy).ok()?.atan().neg().add_interval(half_pi))
    } else if ry.hi() < 0.0 {
        Some(dx.div(dy).ok()?.atan().neg().add_interval(-half_pi))
    } else {
        None
    }
}

/// Encloses the point code's `lane.local_coordinates(p)` for every `p` of the forms.
pub(crate) fn local_coordinates(lane: &Lane, x: &Form, y: &Form) -> Option<(Form, Form)> {
    match *lane.shape() {
        Shape::Straight { start, .. } | Shape::Sine { start, .. } => {
            let (dir, lat, _) = lane.segment();
            let dx = shift(x, -start.x);
            let dy = shift(y, -start.y);
            let s = add(&scale(&dx, dir.x), &scale(&dy, dir.y));
            let q = add(&scale(&dx, lat.x), &scale(&dy, lat.y));
            if let Shape::Sine { amplitude, pulsation, phase, .. } = *lane.shape() {
                let arg = shift(&scale(&s, pulsation), phase);
                let off = scale(&libm(arg.sin()), amplitude);
                return Some((s, sub(&q, &off)));
            }
            Some((s, q))
        }
        Shape::Circular { center, radius, start_phase, direction, .. } => {
            let dx = shift(x, -center.x);
            let dy = shift(y, -center.y);
            // φ − start = wrap(atan2(dy, dx) − start) in real arithmetic, which the point
            // code's `start + wrap(atan2 − start) − start` meets within ANGLE_MARGIN (libm's
            // atan2 and four roundings of magnitudes below 4π).
            let phi = atan2(&dy, &dx)?;
            let w = real_wrap(&phi.shift(-start_phase))?.add_interval(symmetric(ANGLE_MARGIN));
            let s = scale(&scale(&w, direction), radius);
            let rho2 = add(&rounded(dx.sqr()), &rounded(dy.sqr()));
            let rho = rounded(rho2.sqrt().ok()?);
            let r = scale(&rounded(rho.neg().shift(radius)), direction);
            Some((s, r))
        }
    }
}

/// How far from the cut at ±π (rad) the range of a polar angle must stay for [`real_wrap`] to
/// take one multiple of 2π for all of it: far above the float `π`'s distance from the real one
/// (≈ 1.2e-16) and the point code's rounding of the angle (within `ANGLE_MARGIN`).
const CUT_MARGIN: f64 = 1e-9;

/// The real `wrap_to_pi(a) = a − 2π·k` (`k` one integer over the form), else `None`.
fn real_wrap(a: &Form) -> Option<Form> {
    let two_pi = Interval::new(TAU.next_down(), TAU.next_up()).ok()?;
    let r = a.range();
    // Real π lies strictly between the float π and its successor.
    let k = ((r.lo() + PI) / TAU).floor();
    let lo = k * TAU - PI;
    if k.is_nan() || k.abs() > 4.0 || r.lo() < lo + CUT_MARGIN || r.hi() > lo + TAU - CUT_MARGIN {
        return None;
    }
    Some(a.add_interval(two_pi * (-k)))
}

/// Encloses the point code's `lane.heading_at(s)` for every `s` of the form.
fn heading_at(lane: &Lane, s: &Form) -> Option<Form> {
    let (_, _, heading) = lane.segment();
    match *lane.shape() {
        Shape::Straight { .. } => Form::constant(heading).ok(),
        Shape::Sine { amplitude, pulsation, phase, .. } => {
            let arg = shift(&scale(s, pulsation), phase);
            let g = scale(&libm(arg.cos()), amplitude * pulsation);
            Some(shift(&libm(g.atan()), heading))
        }
        Shape::Circular { radius, start_phase, direction, .. } => {
            // phi = direction·s / radius + start_phase; heading = phi + π/2·direction
            let phi = shift(&div_const(&scale(s, direction), radius)?, start_phase);
            Some(shift(&phi, PI / 2.0 * direction))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DVec2;

    fn iv(c: f64, h: f64) -> Interval {
        Interval::new(c - h, c + h).expect("valid")
    }

    fn lanes() -> Vec<Lane> {
        use crate::lane::LineType;
        let sine = Lane::new(
            Shape::Sine {
                start: DVec2::new(-3.0, 40.0),
                end: DVec2::new(60.0, 10.0),
                amplitude: 2.0,
                pulsation: 0.09,
                phase: 0.4,
            },
            4.0,
            None,
            false,
            [LineType::Continuous, LineType::Striped],
        );
        vec![
            Lane::straight(DVec2::new(-10.0, 5.0), DVec2::new(80.0, 35.0)),
            sine,
            crate::prediction::test_ring(DVec2::new(3.0, -2.0), -1.0),
            crate::prediction::test_ring(DVec2::ZERO, 1.0),
        ]
    }

    proptest::proptest! {
        /// Every point of a box, stepped by the point code towards a lane (its steering law,
        /// the linear acceleration law without a front, and the profile's kinematics), lands
        /// in the forms' step from that box; the local coordinates enclose the point code's.
        #[test]
        fn the_forms_step_encloses_the_point_step(
            which in 0usize..4, s0 in 2.0..25.0f64, r0 in -1.5..1.5f64, chi in -0.5..0.5f64,
            v0 in 3.0..15.0f64, h in 0.0..0.3f64, hpsi in 0.0..0.1f64, hv in 0.0..1.0f64,
            u in proptest::array::uniform7(0.0..1.0f64), v1_12 in proptest::bool::ANY,
        ) {
            let profile = if v1_12 { Profile::V1_12 } else { Profile::V2018 };
            let lane = lanes()[which];
            let p = lane.position(s0, r0);
            let psi0 = lane.heading_at(s0) + chi;
            let b = SoundBox { x: iv(p.x, h), y: iv(p.y, h), heading: iv(psi0, hpsi), speed: iv(v0, hv) };
            let theta = ThetaBox {
                a: [iv(0.3, 0.1), iv(0.5, 0.2), iv(0.4, 0.1)],
                b: [iv(5.0, 2.5), iv(10.0, 5.0)],
            };
            let Some(state) = AffineState::from_box(&b, &theta) else { return Ok(()) };
            let at = |k: usize, x: Interval| x.lo() + u[k] * x.width();
            let q = DVec2::new(at(0, b.x), at(1, b.y));
            let (s, r) = lane.local_coordinates(q);
            if let Some((fs, fr)) = local_coordinates(&lane, &state.x, &state.y) {
                proptest::prop_assert!(fs.range().contains(s) && fr.range().contains(r), "{fs:?} {fr:?} {s} {r}");
            }
            let Some(cmd) = state.commands(&[&lane], 12.0, Interval::ZERO, 6.0, profile) else {
                return Ok(());
            };
            let Some(next) = state.step(&cmd, 1.0 / 15.0, profile) else { return Ok(()) };
            let net = crate::network::RoadNetwork::straight_road(1, 100.0, None);
            let mut veh = crate::Vehicle::new(&net, profile, q, 0.0, 0.0, crate::Behavior::Idm);
            (veh.position, veh.heading, veh.speed) = (q, at(2, b.heading), at(3, b.speed));
            let tb = [at(4, theta.b[0]), at(5, theta.b[1])];
            veh.steering = veh.linear_steering_at(tb, &lane, s, r, profile);
            let ta0 = at(6, theta.a[0]);
            veh.acceleration = (ta0 * (12.0 - veh.speed) + 0.5 * 0.0 + 0.4 * 0.0).clamp(-6.0, 6.0);
            veh.integrate(1.0 / 15.0, profile);
            let nb = next.bounds();
            proptest::prop_assert!(nb.x.contains(veh.position.x), "x {:?} {}", nb.x, veh.position.x);
            proptest::prop_assert!(nb.y.contains(veh.position.y), "y {:?} {}", nb.y, veh.position.y);
            proptest::prop_assert!(nb.heading.contains(veh.heading), "psi {:?} {}", nb.heading, veh.heading);
            proptest::prop_assert!(nb.speed.contains(veh.speed), "v {:?} {}", nb.speed, veh.speed);
        }
    }

    /// The cells' parameter boxes cover the vehicle's (every θ_b lies in some cell, the
    /// vertices included), their count follows the gains' spread, and every cell keeps θ_a.
    #[test]
    fn cells_cover_the_parameter_box() {
        let wide = ThetaBox {
            a: [iv(0.3, 0.15), iv(0.5, 0.2), iv(0.4, 0.1)],
            b: [iv(5.0, 2.5), iv(10.0, 5.0)],
        };
        let narrow = ThetaBox { b: [iv(5.0, 0.07), iv(8.3, 1.5)], ..wide };
        let b = SoundBox {
            x: iv(1.0, 0.1),
            y: iv(2.0, 0.1),
            heading: iv(0.3, 0.01),
            speed: iv(8.0, 0.2),
        };
        for (theta, count) in [(wide, 16), (narrow, 2)] {
            let cells = AffineCells::from_box(&b, &theta).expect("bounded box");
            assert_eq!(cells.cells.len(), count);
            for c in cells.cells.iter() {
                assert!(same_box(&ThetaBox { b: theta.b, ..c.state.theta }, &theta));
            }
            for u0 in [0.0, 0.13, 0.5, 0.77, 1.0] {
                for u1 in [0.0, 0.31, 0.5, 0.9, 1.0] {
                    let t = [
                        theta.b[0].lo() + u0 * theta.b[0].width(),
                        theta.b[1].lo() + u1 * theta.b[1].width(),
                    ];
                    let t = [t[0].min(theta.b[0].hi()), t[1].min(theta.b[1].hi())];
                    assert!(
                        cells.cells.iter().any(|c| c.state.theta.b[0].contains(t[0])
                            && c.state.theta.b[1].contains(t[1])),
                        "{t:?} in no cell"
                    );
                }
            }
        }
    }
}
