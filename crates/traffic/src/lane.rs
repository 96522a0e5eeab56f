//! Lane geometry: straight, sine and circular lanes, with highway-env's local coordinates and
//! predicates (highway-env `road/lane.py`, `AbstractLane` and its subclasses), plus the scalar
//! helpers every other module shares (highway-env `utils.py`: `wrap_to_pi`, `not_zero`, `lmap`).

use std::f64::consts::{PI, TAU};

/// Pad on a pruning threshold computed in round-to-nearest arithmetic (lane bounding boxes,
/// candidate-lane distances, the MOBIL gain test of the decision sets), used both relatively,
/// `x·(1 + PRUNE_PAD)`, and absolutely, `+ PRUNE_PAD`: far above the formulas' few rounding
/// errors, so a candidate the exact value would keep is never pruned; a pad only keeps more.
pub(crate) const PRUNE_PAD: f64 = 1e-9;

/// Pad on a bound of the sound predictor computed in plain floating point with libm calls
/// (`tan`, products of them) or from several rounded terms (collision reach, impact), used
/// relatively and absolutely as [`PRUNE_PAD`]: covers libm's few-ulp errors and the rounding
/// of the formula, so the bound encloses the exact value.
pub(crate) const SOUND_PAD: f64 = 1e-9;

/// Relative widening of one plain `sqrt`, quotient or product (rounding error at most 2⁻⁵³
/// relative each), so the widened value bounds the exact one: `x·(1 + ROUND_PAD)`.
pub(crate) const ROUND_PAD: f64 = 1e-12;

use glam::DVec2;

/// Length of a vehicle as used by the lane predicates (`VEHICLE_LENGTH`), in metres.
pub const VEHICLE_LENGTH: f64 = 5.0;
/// Default lane width, in metres.
pub const DEFAULT_WIDTH: f64 = 4.0;

/// `((a + π) mod 2π) − π` with floor-modulo semantics (Python `%`): the result lies in [−π, π).
#[must_use]
pub fn wrap_to_pi(a: f64) -> f64 {
    let m = a + PI;
    // Fast path, bit-identical: fmod leaves a value already in [0, 2π) unchanged.
    if (0.0..TAU).contains(&m) {
        return m - PI;
    }
    // fmod is exact, and within two turns it is a single exact subtraction (Sterbenz), so
    // these branches return the same bits as the general `%` below.
    let m = if m < 0.0 && m > -TAU {
        m
    } else if m <= -TAU && m > -2.0 * TAU {
        m + TAU
    } else if (TAU..2.0 * TAU).contains(&m) {
        m - TAU
    } else {
        m % TAU
    };
    let m = if m < 0.0 { m + TAU } else { m };
    m - PI
}

/// The reference formula of [`wrap_to_pi`] (always through `%`), for the bit-identity tests.
#[cfg(test)]
fn wrap_to_pi_reference(a: f64) -> f64 {
    let m = (a + PI) % TAU;
    let m = if m < 0.0 { m + TAU } else { m };
    m - PI
}

/// highway-env's `not_zero` with eps = 0.01. The two profiles disagree on the sign given to an
/// exact zero: 1.12.1 returns +eps for `x >= 0`, the 2018 code returns −eps for `x == 0`.
#[must_use]
pub(crate) fn not_zero(x: f64, zero_is_positive: bool) -> f64 {
    const EPS: f64 = 0.01;
    if x.abs() > EPS {
        x
    } else if x > 0.0 || (zero_is_positive && x >= 0.0) {
        EPS
    } else {
        -EPS
    }
}

/// Linear map of `v` from `[x0, x1]` to `[y0, y1]` (highway-env `lmap` / 2018 `remap`).
#[must_use]
pub fn lmap(v: f64, x: [f64; 2], y: [f64; 2]) -> f64 {
    y[0] + (v - x[0]) * (y[1] - y[0]) / (x[1] - x[0])
}

/// Line marking on one side of a lane (rendering only; kept for completeness).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
pub enum LineType {
    /// No marking.
    #[default]
    None,
    /// Dashed line.
    Striped,
    /// Solid line.
    Continuous,
    /// Solid line drawn as a polyline.
    ContinuousLine,
}

impl LineType {
    /// From highway-env's integer code (0 none, 1 striped, 2 continuous, 3 continuous_line).
    #[must_use]
    pub fn from_code(code: u64) -> Option<Self> {
        Some(match code {
            0 => Self::None,
            1 => Self::Striped,
            2 => Self::Continuous,
            3 => Self::ContinuousLine,
            _ => return None,
        })
    }
}

/// The centre-line shape of a lane.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Shape {
    /// A segment from `start` to `end`.
    Straight {
        /// Start point.
        start: DVec2,
        /// End point.
        end: DVec2,
    },
    /// A segment with a sinusoidal lateral offset `amplitude · sin(pulsation · s + phase)`.
    Sine {
        /// Start point of the underlying segment.
        start: DVec2,
        /// End point of the underlying segment.
        end: DVec2,
        /// Amplitude A, metres.
        amplitude: f64,
        /// Pulsation ω, rad/m.
        pulsation: f64,
        /// Phase φ, rad.
        phase: f64,
    },
    /// A circular arc.
    Circular {
        /// Centre.
        center: DVec2,
        /// Radius R.
        radius: f64,
        /// Phase at s = 0.
        start_phase: f64,
        /// Phase at the end.
        end_phase: f64,
        /// k = ±1 as used in the formulas (every roundabout arc has k = −1).
        direction: f64,
    },
}

/// One lane: a shape plus width, speed limit and access flags.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Lane {
    shape: Shape,
    width: f64,
    speed_limit: Option<f64>,
    forbidden: bool,
    line_types: [LineType; 2],
    // Cached straight-segment data (also used by sine lanes).
    heading: f64,
    length: f64,
    dir: DVec2,
    lat: DVec2,
    // Axis-aligned bounding box of the centre line [min, max] and the factor c such that the
    // Euclidean distance to the centre line is at most c times the L1 lane distance.
    bbox_min: DVec2,
    bbox_max: DVec2,
    bound_factor: f64,
}

impl Lane {
    /// A lane of the given shape. `speed_limit` is `None` in the 2018 profile.
    #[must_use]
    pub fn new(
        shape: Shape,
        width: f64,
        speed_limit: Option<f64>,
        forbidden: bool,
        line_types: [LineType; 2],
    ) -> Self {
        let (heading, length, dir, lat) = match shape {
            Shape::Straight { start, end } | Shape::Sine { start, end, .. } => {
                let d = end - start;
                let length = (d.x * d.x + d.y * d.y).sqrt();
                let dir = d / length;
                (d.y.atan2(d.x), length, dir, DVec2::new(-dir.y, dir.x))
            }
            Shape::Circular { radius, start_phase, end_phase, direction, .. } => {
                (0.0, radius * (end_phase - start_phase) * direction, DVec2::X, DVec2::Y)
            }
        };
        let (bbox_min, bbox_max, bound_factor) = match shape {
            Shape::Straight { start, end } => (start.min(end), start.max(end), 1.0),
            Shape::Sine { start, end, amplitude, pulsation, .. } => {
                let a = DVec2::splat(amplitude.abs());
                (start.min(end) - a, start.max(end) + a, 1.0 + (amplitude * pulsation).abs())
            }
            Shape::Circular { center, radius, start_phase, end_phase, .. } => {
                let (lo, hi) = if start_phase <= end_phase {
                    (start_phase, end_phase)
                } else {
                    (end_phase, start_phase)
                };
                let at = |phi: f64| center + radius * DVec2::new(phi.cos(), phi.sin());
                let mut mn = at(lo).min(at(hi));
                let mut mx = at(lo).max(at(hi));
                if hi - lo < TAU {
                    // Cardinal points inside the swept phase range: at most four in less than a
                    // turn (the cap only guards against rounding of huge phases).
                    let first = (lo / (PI / 2.0)).ceil() as i64;
                    let last = (hi / (PI / 2.0)).floor() as i64;
                    for k in (first..=last).take(5) {
                        let p = at(k as f64 * PI / 2.0);
                        mn = mn.min(p);
                        mx = mx.max(p);
                    }
                } else {
                    // A full turn or more (or a non-finite range): the whole circle, in O(1)
                    // however many turns the phases span.
                    let r = DVec2::splat(radius.abs());
                    mn = mn.min(center - r);
                    mx = mx.max(center + r);
                }
                let slack = DVec2::splat(PRUNE_PAD * (1.0 + radius));
                (mn - slack, mx + slack, 1.0)
            }
        };
        Self {
            shape,
            width,
            speed_limit,
            forbidden,
            line_types,
            heading,
            length,
            dir,
            lat,
            bbox_min,
            bbox_max,
            bound_factor,
        }
    }

    /// A straight lane of default width, no speed limit.
    #[must_use]
    pub fn straight(start: DVec2, end: DVec2) -> Self {
        Self::new(
            Shape::Straight { start, end },
            DEFAULT_WIDTH,
            None,
            false,
            [LineType::Striped; 2],
        )
    }

    /// A straight or sine lane's unit direction, lateral unit vector and heading, as
    /// `Lane::new` computed them (meaningless for circular lanes).
    pub(crate) fn segment(&self) -> (DVec2, DVec2, f64) {
        (self.dir, self.lat, self.heading)
    }

    /// The shape.
    #[must_use]
    pub fn shape(&self) -> &Shape {
        &self.shape
    }

    /// Lane length (arc length for circular lanes, segment length for sine lanes).
    #[must_use]
    pub fn length(&self) -> f64 {
        self.length
    }

    /// Lane width (constant along the lane).
    #[must_use]
    pub fn width(&self) -> f64 {
        self.width
    }

    /// Speed limit, if any.
    #[must_use]
    pub fn speed_limit(&self) -> Option<f64> {
        self.speed_limit
    }

    /// Whether the lane is forbidden (never reachable).
    #[must_use]
    pub fn forbidden(&self) -> bool {
        self.forbidden
    }

    /// Line types (left, right).
    #[must_use]
    pub fn line_types(&self) -> [LineType; 2] {
        self.line_types
    }

    /// World position of the lane point at longitudinal `s` and lateral `r` (left positive).
    #[must_use]
    pub fn position(&self, s: f64, r: f64) -> DVec2 {
        match self.shape {
            Shape::Straight { start, .. } => start + s * self.dir + r * self.lat,
            Shape::Sine { start, amplitude, pulsation, phase, .. } => {
                let r = r + amplitude * (pulsation * s + phase).sin();
                start + s * self.dir + r * self.lat
            }
            Shape::Circular { center, radius, start_phase, direction, .. } => {
                let phi = direction * s / radius + start_phase;
                center + (radius - r * direction) * DVec2::new(phi.cos(), phi.sin())
            }
        }
    }

    /// Local coordinates `(s, r)` of a world point.
    #[must_use]
    pub fn local_coordinates(&self, p: DVec2) -> (f64, f64) {
        match self.shape {
            Shape::Straight { start, .. } => {
                let d = p - start;
                (d.x * self.dir.x + d.y * self.dir.y, d.x * self.lat.x + d.y * self.lat.y)
            }
            Shape::Sine { start, amplitude, pulsation, phase, .. } => {
                let d = p - start;
                let s = d.x * self.dir.x + d.y * self.dir.y;
                let r = d.x * self.lat.x + d.y * self.lat.y;
                (s, r - amplitude * (pulsation * s + phase).sin())
            }
            Shape::Circular { center, radius, start_phase, direction, .. } => {
                let d = p - center;
                let phi = d.y.atan2(d.x);
                let phi = start_phase + wrap_to_pi(phi - start_phase);
                let rho = (d.x * d.x + d.y * d.y).sqrt();
                (direction * (phi - start_phase) * radius, direction * (radius - rho))
            }
        }
    }

    /// [`Lane::local_coordinates`], or `None` when |r| > `max_abs_r` — decided before the
    /// expensive part (the `atan2` of circular lanes). The values returned are identical to
    /// [`Lane::local_coordinates`]'s.
    #[must_use]
    pub fn local_coordinates_near(&self, p: DVec2, max_abs_r: f64) -> Option<(f64, f64)> {
        match self.shape {
            Shape::Circular { center, radius, start_phase, direction, .. } => {
                let d = p - center;
                let rho = (d.x * d.x + d.y * d.y).sqrt();
                let r = direction * (radius - rho);
                if r.abs() > max_abs_r {
                    return None;
                }
                let phi = d.y.atan2(d.x);
                let phi = start_phase + wrap_to_pi(phi - start_phase);
                Some((direction * (phi - start_phase) * radius, r))
            }
            _ => {
                let (s, r) = self.local_coordinates(p);
                (r.abs() <= max_abs_r).then_some((s, r))
            }
        }
    }

    /// The closest-lane metric ([`Lane::distance`], plus the heading term when `heading` is
    /// given), or `None` when it certainly exceeds `bound` (|r| alone does).
    #[must_use]
    pub fn metric_within(&self, p: DVec2, heading: Option<f64>, bound: f64) -> Option<f64> {
        let (s, r) = self.local_coordinates_near(p, bound)?;
        Some(self.metric_local(s, r, heading))
    }

    /// The closest-lane metric from already computed local coordinates `(s, r)`: the same
    /// operations, in the same order, as [`Lane::distance`] and [`Lane::distance_with_heading`].
    #[inline]
    pub(crate) fn metric_local(&self, s: f64, r: f64, heading: Option<f64>) -> f64 {
        let d = r.abs() + (s - self.length).max(0.0) + (0.0 - s).max(0.0);
        match heading {
            Some(h) => d + wrap_to_pi(h - self.heading_at(s)).abs(),
            None => d,
        }
    }

    /// Heading of the lane at longitudinal `s`.
    #[must_use]
    pub fn heading_at(&self, s: f64) -> f64 {
        match self.shape {
            Shape::Straight { .. } => self.heading,
            Shape::Sine { amplitude, pulsation, phase, .. } => {
                self.heading + (amplitude * pulsation * (pulsation * s + phase).cos()).atan()
            }
            Shape::Circular { radius, start_phase, direction, .. } => {
                let phi = direction * s / radius + start_phase;
                phi + PI / 2.0 * direction
            }
        }
    }

    /// `on_lane`: |r| ≤ w/2 + margin and −5 ≤ s < length + 5.
    #[must_use]
    pub fn on_lane(&self, p: DVec2, margin: f64) -> bool {
        let (s, r) = self.local_coordinates(p);
        self.on_lane_local(s, r, margin)
    }

    /// [`Lane::on_lane`] from already computed local coordinates.
    #[must_use]
    pub fn on_lane_local(&self, s: f64, r: f64, margin: f64) -> bool {
        r.abs() <= self.width / 2.0 + margin
            && -VEHICLE_LENGTH <= s
            && s < self.length + VEHICLE_LENGTH
    }

    /// A cheap necessary condition of [`Lane::on_lane`] with the same margin: the box
    /// `[min x, min y, max x, max y]` outside which the exact predicate is certainly false (the
    /// centre line's bounding box grown by the longitudinal slack, 5 m, plus w/2 + margin).
    #[inline]
    pub(crate) fn on_lane_box(&self, margin: f64) -> [f64; 4] {
        // 1 µm of slack absorbs the rounding of the computed local coordinates.
        let reach = VEHICLE_LENGTH + self.width / 2.0 + margin + 1e-6;
        let (lo, hi) = (self.bbox_min - reach, self.bbox_max + reach);
        [lo.x, lo.y, hi.x, hi.y]
    }

    /// `is_reachable_from`: not forbidden, |r| ≤ 2w and 0 ≤ s < length + 5.
    #[must_use]
    pub fn is_reachable_from(&self, p: DVec2) -> bool {
        if self.forbidden {
            return false;
        }
        let (s, r) = self.local_coordinates(p);
        r.abs() <= 2.0 * self.width && 0.0 <= s && s < self.length + VEHICLE_LENGTH
    }

    /// `after_end`: s > length − 2.5.
    #[must_use]
    pub fn after_end(&self, p: DVec2) -> bool {
        self.local_coordinates(p).0 > self.length - VEHICLE_LENGTH / 2.0
    }

    /// L1 lane distance |r| + max(s − length, 0) + max(−s, 0).
    #[must_use]
    pub fn distance(&self, p: DVec2) -> f64 {
        let (s, r) = self.local_coordinates(p);
        r.abs() + (s - self.length).max(0.0) + (0.0 - s).max(0.0)
    }

    /// [`Lane::distance`] plus |wrap_to_pi(ψ − heading_at(s))| (1.12.1's closest-lane metric).
    #[must_use]
    pub fn distance_with_heading(&self, p: DVec2, heading: f64) -> f64 {
        let (s, r) = self.local_coordinates(p);
        let angle = wrap_to_pi(heading - self.heading_at(s)).abs();
        r.abs() + (s - self.length).max(0.0) + (0.0 - s).max(0.0) + angle
    }

    /// A lower bound of [`Lane::distance`] (and so of the heading variant) that costs a few
    /// comparisons: the Euclidean distance to the centre line's bounding box, divided by the
    /// shape's factor. The closest-lane search uses its squared form ([`Lane::prune_box`]).
    #[cfg(test)]
    #[must_use]
    pub(crate) fn distance_lower_bound(&self, p: DVec2) -> f64 {
        let d = (self.bbox_min - p).max(p - self.bbox_max).max(DVec2::ZERO);
        (d.x * d.x + d.y * d.y).sqrt() / self.bound_factor
    }

    /// A lower bound, over every point `p` of the rectangle `[lo, hi]`, of the closest-lane
    /// metric as [`Lane::metric_within`] computes it in floating point (with or without the
    /// heading term, which only adds): the larger of the bounding-box bound
    /// ([`Lane::distance_lower_bound`]'s) and the shape's own bound on `|r|` (the annulus of a
    /// circular lane; the affine `r` and `s` of a straight lane; the affine lateral offset less
    /// the amplitude of a sine lane), lowered by a pad that covers the rounding of both the
    /// bound and the computed metric. Never negative.
    pub(crate) fn metric_lower_bound_over(&self, lo: DVec2, hi: DVec2) -> f64 {
        let gap = (self.bbox_min - hi).max(lo - self.bbox_max).max(DVec2::ZERO);
        let by_box = (gap.x * gap.x + gap.y * gap.y).sqrt() / self.bound_factor;
        let corners = [lo, DVec2::new(lo.x, hi.y), hi, DVec2::new(hi.x, lo.y)];
        // The range of an affine function over the rectangle: its values at the corners.
        let range = |f: &dyn Fn(DVec2) -> f64| {
            corners.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &c| {
                let v = f(c);
                (a.min(v), b.max(v))
            })
        };
        let above = |(a, b): (f64, f64), t: f64| (a - t).max(-t - b).max(0.0);
        let overshoot = |(a, b): (f64, f64)| (a - self.length).max(-b).max(0.0);
        let (by_shape, scale) = match self.shape {
            Shape::Straight { start, .. } | Shape::Sine { start, .. } => {
                let r = range(&|c| (c - start).dot(self.lat));
                let s = range(&|c| (c - start).dot(self.dir));
                let amplitude = match self.shape {
                    Shape::Sine { amplitude, .. } => amplitude.abs(),
                    _ => 0.0,
                };
                (above(r, amplitude) + overshoot(s), start.abs().max_element() + amplitude)
            }
            Shape::Circular { center, radius, .. } => {
                let near = center.clamp(lo, hi) - center;
                let far = (lo - center).abs().max((hi - center).abs());
                let (rho_lo, rho_hi) = ((near.x * near.x + near.y * near.y).sqrt(), far.length());
                ((rho_lo - radius).max(radius - rho_hi).max(0.0), center.abs().max_element())
            }
        };
        let scale = 1.0 + scale + self.length.abs() + lo.abs().max(hi.abs()).max_element();
        let bound = by_box.max(by_shape);
        // NaN geometry gives no bound.
        if bound.is_nan() { 0.0 } else { (bound * (1.0 - 1e-9) - 1e-9 * scale).max(0.0) }
    }

    /// The bounding box and bound factor, `[min x, min y, max x, max y, factor²]`.
    pub(crate) fn prune_box(&self) -> [f64; 5] {
        [
            self.bbox_min.x,
            self.bbox_min.y,
            self.bbox_max.x,
            self.bbox_max.y,
            self.bound_factor * self.bound_factor,
        ]
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::float_cmp)]
    use super::*;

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
                Some(20.0),
                false,
                [LineType::Continuous; 2],
            ),
            Lane::new(
                Shape::Circular {
                    center: DVec2::ZERO,
                    radius: 20.0,
                    start_phase: 66f64.to_radians(),
                    end_phase: 24f64.to_radians(),
                    direction: -1.0,
                },
                4.0,
                Some(20.0),
                false,
                [LineType::Continuous, LineType::Striped],
            ),
        ]
    }

    #[test]
    fn position_and_local_coordinates_round_trip() {
        for lane in lanes() {
            for i in 0..=20 {
                let s = lane.length() * f64::from(i) / 20.0;
                for r in [-1.5, 0.0, 0.7, 1.9] {
                    let (s2, r2) = lane.local_coordinates(lane.position(s, r));
                    assert!(
                        (s2 - s).abs() < 1e-9 && (r2 - r).abs() < 1e-9,
                        "{lane:?} {s} {r} -> {s2} {r2}"
                    );
                }
            }
        }
    }

    #[test]
    fn circular_lane_lengths_match_the_spec_table() {
        let arc = lanes()[2];
        assert!((arc.length() - 14.6608).abs() < 1e-4);
        // Heading on a k = −1 arc: phase − π/2.
        assert!((arc.heading_at(0.0) - (66f64.to_radians() - PI / 2.0)).abs() < 1e-12);
    }

    #[test]
    fn circular_lanes_with_huge_phases_are_built_in_constant_time() {
        for end_phase in [1e8, 1e300, -1e300] {
            let shape = Shape::Circular {
                center: DVec2::new(3.0, -2.0),
                radius: 20.0,
                start_phase: 0.0,
                end_phase,
                direction: 1.0,
            };
            let started = std::time::Instant::now();
            let lane = Lane::new(shape, 4.0, None, false, [LineType::None; 2]);
            let took = started.elapsed();
            assert!(took.as_millis() < 500, "end_phase {end_phase}: {took:?}");
            // Many turns sweep the whole circle.
            let [x0, y0, x1, y1, _] = lane.prune_box();
            let slack = 1e-9 * 21.0 + 1e-12;
            assert!((x0 - -17.0).abs() <= slack && (y0 - -22.0).abs() <= slack, "{x0} {y0}");
            assert!((x1 - 23.0).abs() <= slack && (y1 - 18.0).abs() <= slack, "{x1} {y1}");
        }
    }

    #[test]
    fn predicates_follow_the_definitions() {
        let lane = Lane::straight(DVec2::ZERO, DVec2::new(100.0, 0.0));
        assert!(lane.on_lane(DVec2::new(-4.9, 2.0), 0.0));
        assert!(!lane.on_lane(DVec2::new(-5.1, 0.0), 0.0));
        assert!(!lane.on_lane(DVec2::new(10.0, 2.5), 0.0));
        assert!(lane.on_lane(DVec2::new(10.0, 2.5), 1.0));
        assert!(lane.is_reachable_from(DVec2::new(0.0, 8.0)));
        assert!(!lane.is_reachable_from(DVec2::new(-0.1, 0.0)));
        assert!(lane.after_end(DVec2::new(97.6, 0.0)));
        assert!(!lane.after_end(DVec2::new(97.5, 0.0)));
        assert_eq!(lane.distance(DVec2::new(103.0, -2.0)), 5.0);
        assert_eq!(lane.distance(DVec2::new(-1.0, 1.0)), 2.0);
        assert!((lane.distance_with_heading(DVec2::new(50.0, 1.0), 0.5) - 1.5).abs() < 1e-15);
    }

    #[test]
    fn wrap_and_not_zero_conventions() {
        assert_eq!(wrap_to_pi(PI), -PI);
        assert!((wrap_to_pi(3.0 * PI + 0.1) - (-PI + 0.1)).abs() < 1e-12);
        assert_eq!(not_zero(0.0, true), 0.01);
        assert_eq!(not_zero(0.0, false), -0.01);
        assert_eq!(not_zero(-0.005, true), -0.01);
        assert_eq!(not_zero(3.0, false), 3.0);
        assert_eq!(lmap(0.5, [0.0, 1.0], [0.0, 10.0]), 5.0);
    }

    #[test]
    fn wrap_fast_paths_are_bit_identical_at_the_branch_edges() {
        let edges = [0.0, -TAU, -2.0 * TAU, TAU, 2.0 * TAU, -PI, PI, 3.0 * PI, -3.0 * PI];
        for e in edges {
            let mut x = e;
            for _ in 0..4 {
                x = x.next_down();
            }
            for _ in 0..9 {
                for a in [x - PI, x] {
                    assert_eq!(wrap_to_pi(a).to_bits(), wrap_to_pi_reference(a).to_bits(), "{a:e}");
                }
                x = x.next_up();
            }
        }
        for a in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY, 1e300, -1e300] {
            assert_eq!(wrap_to_pi(a).to_bits(), wrap_to_pi_reference(a).to_bits(), "{a:e}");
        }
    }

    proptest::proptest! {
        #[test]
        fn wrap_fast_paths_are_bit_identical(a in -40.0f64..40.0) {
            proptest::prop_assert_eq!(wrap_to_pi(a).to_bits(), wrap_to_pi_reference(a).to_bits());
        }

        #[test]
        fn metric_local_matches_the_distances(
            x in -60.0f64..60.0, y in -60.0f64..60.0, h in -10.0f64..10.0, k in 0usize..3
        ) {
            let lane = lanes()[k];
            let p = DVec2::new(x, y);
            let (s, r) = lane.local_coordinates(p);
            proptest::prop_assert_eq!(lane.metric_local(s, r, None).to_bits(), lane.distance(p).to_bits());
            proptest::prop_assert_eq!(
                lane.metric_local(s, r, Some(h)).to_bits(),
                lane.distance_with_heading(p, h).to_bits()
            );
        }
    }

    fn in_box(b: [f64; 4], p: DVec2) -> bool {
        b[0] <= p.x && p.x <= b[2] && b[1] <= p.y && p.y <= b[3]
    }

    #[test]
    fn the_on_lane_prefilter_never_rejects_a_point_on_the_lane() {
        for lane in lanes() {
            for i in -60..=60 {
                for j in -60..=60 {
                    let p = DVec2::new(f64::from(i) * 1.7, f64::from(j) * 1.9 + 30.0);
                    for margin in [0.0, 1.0] {
                        if lane.on_lane(p, margin) {
                            assert!(in_box(lane.on_lane_box(margin), p), "{lane:?} {p}");
                        }
                    }
                }
            }
            // Points built on the lane's edge, beyond both ends.
            for s in [-4.99, -2.0, 0.0, lane.length() / 2.0, lane.length() + 4.99] {
                for r in [-2.99, -1.99, 0.0, 1.99, 2.99] {
                    let p = lane.position(s, r);
                    let margin = 1.0;
                    if lane.on_lane(p, margin) {
                        assert!(in_box(lane.on_lane_box(margin), p), "{lane:?} {s} {r}");
                    }
                }
            }
        }
    }

    #[test]
    fn lower_bound_never_exceeds_the_distance() {
        for lane in lanes() {
            for i in -20..=20 {
                for j in -20..=20 {
                    let p = DVec2::new(f64::from(i) * 7.3, f64::from(j) * 9.1);
                    assert!(
                        lane.distance_lower_bound(p) <= lane.distance(p) + 1e-9,
                        "{lane:?} {p}"
                    );
                }
            }
        }
    }
}
