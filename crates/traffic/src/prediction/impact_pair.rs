//! 1.12.1: two interval vehicles that may touch each other and nothing else, followed as a pair
//! through their impacts (see [`ImpactPair`]).

use interval::Interval;

use super::boxes::symmetric;
use super::collision::rectangles_may_touch;
use super::sound::{self, SoundBox};
use crate::lane::{ROUND_PAD, SOUND_PAD};
use crate::vehicle::{LENGTH, WIDTH};

/// 1.12.1: two vehicles A (the lower tracked index) and B that, at every crash test since the
/// pair formed, may have touched each other and nothing else (no other vehicle, not the ego).
///
/// # What the point code guarantees
/// Only the pair's own test can give either vehicle an impact, and it gives `t/2` to A and
/// exactly `−t/2` to B (applied at the next step, which also marks them crashed). So:
/// * the sum of their positions moves by the sum of their displacements alone;
/// * the difference `R = c_A − c_B` moves by the difference of the displacements plus `t`;
///   `t` is `o·n`, where `n` is one of the four edge directions of the two rectangles (an
///   *axis family*), oriented along `R·n` (away from B), and `o` the smallest swept overlap
///   over the families (so at most each family's), given only when `|R|` is within the
///   coarse test's reach;
/// * after a frame, on some family the two rectangles overlap by at most the *slack*
///   `|n·Δv|·dt + |δ| + rot` of that frame: the family of the impact (the push leaves the
///   swept intervals touching), or one that separated them (a test without an impact). `Δv` is
///   the relative velocity the test used, `δ` the part of the step's displacements off that
///   velocity (the slip angle's), `rot` what the rotation of the rectangles in the step
///   changes. Crashed vehicles do not turn and have no slip: their slack is `|n·Δv|·dt`;
/// * a crashed vehicle's heading stays and its speed decays by `1 − dt` per step, so the
///   relative velocity of two crashed vehicles decays by the same factor.
///
/// # What the pair keeps
/// The trajectories with no impact since the pair formed (*free*: the same ones for both
/// vehicles) by the two vehicles' positions; the impacted ones (*crashed*, in *parts*) by the
/// sum of the positions and their difference in a frame turned to B's heading at the pair's
/// start (so that pushes along one family stay one-signed), with their headings, speeds and
/// relative velocity. Each vehicle's position is then in its free positions or in
/// `(sum ± difference)/2`; the pushes are bounded by the slack and the overlaps, the
/// differences clamped by the separation the slack leaves. This bounds the positions by the
/// pair's own geometry, where inflating each box by the impact bound at every frame (and the
/// boxes that may touch go on touching) grows without end.
#[derive(Clone, Copy, Debug)]
pub(super) struct ImpactPair {
    /// The tracked index of B.
    pub(super) partner: usize,
    /// The frame the differences are also kept in.
    frame: Frame,
    /// The positions `[x, y]` of A's and of B's free trajectories (`None`: there are none).
    free: Option<[[Interval; 2]; 2]>,
    /// The trajectories impacted before the last step (crashed dynamics in the next one).
    crashed: Option<Part>,
    /// The trajectories first impacted by the last test (their own dynamics in the last step).
    fresh: Option<Part>,
    /// What the last test may have done: pushes of the crashed part's trajectories (`[0]`) and
    /// first impacts of free ones (`[1]`), to apply at the next step.
    pending: [Option<Pending>; 2],
    /// The slack of the last step, for the crashed part (`[0]`) and every trajectory (`[1]`),
    /// once a step has run.
    slack: Option<[f64; 2]>,
}

/// Where an [`ImpactPair`]'s trajectories may be after a step.
#[derive(Clone, Copy, Debug)]
pub(super) struct PairCut {
    /// A's and B's positions `[x, y]`.
    pub(super) positions: [[Interval; 2]; 2],
    /// When every trajectory is crashed: A's and B's headings, and their speeds.
    pub(super) state: Option<([Interval; 2], [Interval; 2])>,
}

/// Impacted trajectories of an [`ImpactPair`].
#[derive(Clone, Copy, Debug)]
struct Part {
    /// `c_A + c_B`, world frame.
    sum: [Interval; 2],
    /// `c_A − c_B`, world frame and pair frame (two enclosures of the same set, each cut by
    /// the other).
    rel: Rel,
    /// A's and B's headings, world.
    heading: [Interval; 2],
    /// A's and B's speeds, before the next step.
    speed: [Interval; 2],
    /// `v_A·u_A − v_B·u_B`, world frame, before the next step.
    relvel: [Interval; 2],
}

/// A set of differences `c_A − c_B` in the world frame and in the pair frame.
#[derive(Clone, Copy, Debug)]
struct Rel {
    world: [Interval; 2],
    pair: [Interval; 2],
}

impl Rel {
    fn hull(&self, o: &Self) -> Self {
        Self { world: hull2(self.world, o.world), pair: hull2(self.pair, o.pair) }
    }
}

/// A test's possible impacts on some trajectories: their positions' sum (world) and their
/// difference once pushed (pair frame), before the step's displacements.
#[derive(Clone, Copy, Debug)]
struct Pending {
    sum: [Interval; 2],
    rel: Rel,
}

/// The swept tests' view of some trajectories of the pair: the difference of the positions
/// (pair frame), the headings in the pair frame, the speeds and relative velocity.
struct View {
    rel: [Interval; 2],
    heading: [Interval; 2],
    speed: [Interval; 2],
    relvel: [Interval; 2],
}

fn pad(x: Interval) -> Interval {
    x.inflate(SOUND_PAD + ROUND_PAD * x.mag()).unwrap_or(Interval::ENTIRE)
}

fn hull2(a: [Interval; 2], b: [Interval; 2]) -> [Interval; 2] {
    [a[0].hull(b[0]), a[1].hull(b[1])]
}

fn add2(a: [Interval; 2], b: [Interval; 2]) -> [Interval; 2] {
    [a[0] + b[0], a[1] + b[1]]
}

fn sub2(a: [Interval; 2], b: [Interval; 2]) -> [Interval; 2] {
    [a[0] - b[0], a[1] - b[1]]
}

/// `|v|` over a box of vectors.
fn norm(v: [Interval; 2]) -> f64 {
    (v[0].mag() * v[0].mag() + v[1].mag() * v[1].mag()).sqrt() * (1.0 + ROUND_PAD)
}

impl Part {
    /// The hull of two parts.
    fn hull(&self, o: &Self) -> Self {
        Self {
            sum: hull2(self.sum, o.sum),
            rel: self.rel.hull(&o.rel),
            heading: hull2(self.heading, o.heading),
            speed: hull2(self.speed, o.speed),
            relvel: hull2(self.relvel, o.relvel),
        }
    }
}

/// The pair frame: turned by `angle` (B's heading when the pair formed) from the world frame.
#[derive(Clone, Copy, Debug)]
struct Frame {
    angle: f64,
    /// `(cos, sin)` of `angle`.
    cs: [f64; 2],
}

impl Frame {
    /// World → pair frame (padded: the float frame is unit only to rounding).
    fn in_pair(&self, v: [Interval; 2]) -> [Interval; 2] {
        let [c, s] = self.cs;
        [pad(v[0] * c + v[1] * s), pad(v[1] * c - v[0] * s)]
    }

    /// Pair frame → world.
    fn in_world(&self, v: [Interval; 2]) -> [Interval; 2] {
        let [c, s] = self.cs;
        [pad(v[0] * c - v[1] * s), pad(v[0] * s + v[1] * c)]
    }

    /// Both frames' enclosures of a set of differences, each cut by the other's.
    fn rel(&self, world: [Interval; 2], pair: [Interval; 2]) -> Rel {
        let cut = |a: [Interval; 2], b: [Interval; 2]| {
            [a[0].intersect(b[0]).unwrap_or(a[0]), a[1].intersect(b[1]).unwrap_or(a[1])]
        };
        let world = cut(world, self.in_world(pair));
        let pair = cut(pair, self.in_pair(world));
        Rel { world, pair }
    }

    /// The two views (world, pair frame) of some trajectories.
    fn views(
        &self,
        rel: &Rel,
        heading: [Interval; 2],
        speed: [Interval; 2],
        relvel: [Interval; 2],
    ) -> [View; 2] {
        [
            View { rel: rel.world, heading, speed, relvel },
            View {
                rel: rel.pair,
                heading: heading.map(|h| turned(h, self.angle)),
                speed,
                relvel: self.in_pair(relvel),
            },
        ]
    }

    fn part_views(&self, p: &Part) -> [View; 2] {
        self.views(&p.rel, p.heading, p.speed, p.relvel)
    }

    /// `f` on both views, joined into one set of differences.
    fn both(&self, [w, p]: &[View; 2], f: impl Fn(&View) -> [Interval; 2]) -> Rel {
        self.rel(f(w), f(p))
    }

    /// A set of differences from world coordinates.
    fn rel_of(&self, world: [Interval; 2]) -> Rel {
        self.rel(world, self.in_pair(world))
    }

    /// [`separate`] on both views; `None` if no trajectory can be there.
    fn separated(&self, [w, p]: &[View; 2], slack: f64) -> Option<Rel> {
        Some(self.rel(separate(w, slack)?, separate(p, slack)?))
    }
}

impl ImpactPair {
    /// A pair formed at a test, from A's and B's boxes then.
    pub(super) fn new(partner: usize, a: &SoundBox, b: &SoundBox) -> Self {
        let angle = 0.5 * (b.heading.lo() + b.heading.hi());
        let angle = if angle.is_finite() { angle } else { 0.0 };
        let (s, c) = angle.sin_cos();
        Self {
            partner,
            frame: Frame { angle, cs: [c, s] },
            free: Some([[a.x, a.y], [b.x, b.y]]),
            crashed: None,
            fresh: None,
            pending: [None, None],
            slack: None,
        }
    }

    /// `v_A·u_A − v_B·u_B` over boxes, world.
    fn relvel_of(a: &SoundBox, b: &SoundBox) -> [Interval; 2] {
        let (sa, ca) = a.heading.sin_cos();
        let (sb, cb) = b.heading.sin_cos();
        [a.speed * ca - b.speed * cb, a.speed * sa - b.speed * sb]
    }

    /// The test of a frame on the pair, with A's and B's boxes `a` and `b` now: the crashed
    /// parts are clamped by the last step's separation and joined, and the impacts the test
    /// may give are recorded for the next step. Returns a bound on the impact of each vehicle
    /// per position component, or `None` if no trajectory of the pair may touch.
    pub(super) fn test(&mut self, a: &SoundBox, b: &SoundBox, dt: f64) -> Option<f64> {
        self.cut_by_boxes(a, b);
        let box_relvel = Self::relvel_of(a, b);
        if let Some([crashed, all]) = self.slack {
            // Every trajectory overlaps by at most the slack on some family: a part with no
            // room left for that holds no trajectory.
            self.crashed = self.crashed.and_then(|mut c| {
                c.rel = self.frame.separated(&self.frame.part_views(&c), crashed)?;
                Some(c)
            });
            self.fresh = self.fresh.and_then(|mut f| {
                f.rel = self.frame.separated(&self.frame.part_views(&f), all)?;
                Some(f)
            });
            self.free = self.free.and_then(|[fa, fb]| {
                let rel = self.frame.rel_of(sub2(fa, fb));
                let views =
                    self.frame.views(&rel, [a.heading, b.heading], [a.speed, b.speed], box_relvel);
                let rel = self.frame.separated(&views, all)?.world;
                // (a = b + R and b = a − R for every free trajectory.)
                let cut = |x: [Interval; 2], y: [Interval; 2]| {
                    Some([x[0].intersect(y[0])?, x[1].intersect(y[1])?])
                };
                let fa = cut(fa, add2(fb, rel))?;
                let fb = cut(fb, sub2(fa, rel))?;
                Some([fa, fb])
            });
        }
        let fresh = self.fresh.take();
        let recent = fresh.is_some();
        self.crashed = match (self.crashed, fresh) {
            (Some(c), Some(f)) => Some(c.hull(&f)),
            (c, f) => c.or(f),
        };
        // The crashed part's slack: its own if every one of them was crashed in the last step.
        let slack = self.slack.map(|[c, all]| if recent { all } else { c });
        let crashed = self.crashed.and_then(|c| {
            let views = self.frame.part_views(&c);
            let o = impact(&views[1], slack, dt)?.min(impact(&views[0], slack, dt)?);
            Some((o, Pending { sum: c.sum, rel: self.frame.both(&views, |v| push(v, o, dt)) }))
        });
        let free_slack = self.slack.map(|s| s[1]);
        let free = self.free.and_then(|[fa, fb]| {
            let rel = self.frame.rel_of(sub2(fa, fb));
            let views =
                self.frame.views(&rel, [a.heading, b.heading], [a.speed, b.speed], box_relvel);
            let o = impact(&views[1], free_slack, dt)?.min(impact(&views[0], free_slack, dt)?);
            Some((
                o,
                Pending { sum: add2(fa, fb), rel: self.frame.both(&views, |v| push(v, o, dt)) },
            ))
        });
        self.pending = [crashed.map(|c| c.1), free.map(|f| f.1)];
        let o = match (crashed, free) {
            (None, None) => return None,
            (c, f) => c.map_or(0.0, |c| c.0).max(f.map_or(0.0, |f| f.0)),
        };
        Some(0.5 * o * (1.0 + ROUND_PAD) + SOUND_PAD)
    }

    /// Every trajectory's positions are in the vehicles' boxes: cuts the free positions, and
    /// the parts' sums and differences.
    fn cut_by_boxes(&mut self, a: &SoundBox, b: &SoundBox) {
        let cut = |x: Interval, y: Interval| x.intersect(y).unwrap_or(x);
        self.free = self.free.map(|f| {
            [[cut(f[0][0], a.x), cut(f[0][1], a.y)], [cut(f[1][0], b.x), cut(f[1][1], b.y)]]
        });
        let sum = [a.x + b.x, a.y + b.y];
        let diff = [a.x - b.x, a.y - b.y];
        let frame = self.frame;
        for part in [&mut self.crashed, &mut self.fresh].into_iter().flatten() {
            part.sum = [cut(part.sum[0], sum[0]), cut(part.sum[1], sum[1])];
            let world = [cut(part.rel.world[0], diff[0]), cut(part.rel.world[1], diff[1])];
            part.rel = frame.rel(world, part.rel.pair);
        }
    }

    /// One step of the pair, with A's and B's boxes before it (`a`, `b`) and their steering
    /// commands: returns the positions `[x, y]` each vehicle's trajectories may have after it
    /// (`None` if the pair holds no trajectory: a contradiction the caller ignores).
    pub(super) fn step(
        &mut self,
        (a, steer_a): (&SoundBox, Interval),
        (b, steer_b): (&SoundBox, Interval),
        dt: f64,
    ) -> Option<PairCut> {
        let da = sound::displacement_1_12(a, steer_a, dt);
        let db = sound::displacement_1_12(b, steer_b, dt);
        let all = slack(a, steer_a, b, steer_b, dt);
        let crashed =
            self.crashed.map_or(0.0, |c| norm(c.relvel) * dt * (1.0 + ROUND_PAD) + SOUND_PAD);
        self.slack = Some([crashed, all]);
        self.free = self.free.map(|f| [add2(f[0], da), add2(f[1], db)]);
        // Crashed trajectories: no turn, no slip; their difference moves by the relative
        // velocity, which decays with the speeds.
        let crashed_step = |p: Part| {
            let ca = sound::crashed_displacement_1_12(p.heading[0], p.speed[0], dt);
            let cb = sound::crashed_displacement_1_12(p.heading[1], p.speed[1], dt);
            let moved = p.relvel.map(|r| pad(r * dt));
            let world = add2(p.rel.world, moved);
            let world = [
                world[0].intersect(p.rel.world[0] + (ca[0] - cb[0])).unwrap_or(world[0]),
                world[1].intersect(p.rel.world[1] + (ca[1] - cb[1])).unwrap_or(world[1]),
            ];
            let pair = add2(p.rel.pair, self.frame.in_pair(moved));
            Part {
                sum: [pad(p.sum[0] + ca[0] + cb[0]), pad(p.sum[1] + ca[1] + cb[1])],
                rel: self.frame.rel(world.map(pad), pair),
                speed: p.speed.map(|v| sound::crashed_speed(v, dt)),
                relvel: p.relvel.map(|r| pad(r * (1.0 - dt))),
                heading: p.heading,
            }
        };
        let mut next = self.crashed.map(crashed_step);
        if let (Some(c), Some(p)) = (self.crashed, self.pending[0]) {
            let pushed = crashed_step(Part { sum: p.sum, rel: p.rel, ..c });
            next = next.map(|x| x.hull(&pushed));
        }
        // First impacts: free trajectories, with their own dynamics in this step.
        let fresh = self.pending[1].map(|p| {
            let d = sub2(da, db);
            Part {
                sum: [pad(p.sum[0] + da[0] + db[0]), pad(p.sum[1] + da[1] + db[1])],
                rel: self.frame.rel(add2(p.rel.world, d), add2(p.rel.pair, self.frame.in_pair(d))),
                heading: [Interval::ENTIRE; 2],
                speed: [Interval::ENTIRE; 2],
                relvel: [Interval::ENTIRE; 2],
            }
        });
        self.crashed = next;
        self.fresh = fresh;
        self.pending = [None, None];
        let mut out: Option<[[Interval; 2]; 2]> = self.free;
        // With no free trajectory left and none first impacted in this step, every trajectory
        // is crashed: their headings and speeds are the crashed part's.
        let state = match (self.free, self.fresh, self.crashed) {
            (None, None, Some(c)) => Some((c.heading, c.speed)),
            _ => None,
        };
        for p in [self.crashed, self.fresh].into_iter().flatten() {
            let r = p.rel.world;
            let half = |x: Interval| x * 0.5;
            let a = [half(p.sum[0] + r[0]), half(p.sum[1] + r[1])];
            let b = [half(p.sum[0] - r[0]), half(p.sum[1] - r[1])];
            out = Some(out.map_or([a, b], |[pa, pb]| [hull2(pa, a), hull2(pb, b)]));
        }
        out.map(|positions| PairCut { positions, state })
    }

    /// After the step: the trajectories first impacted by the last test have A's and B's
    /// headings, speeds and velocities of the boxes after it, `a` and `b`.
    pub(super) fn settle(&mut self, a: &SoundBox, b: &SoundBox) {
        if let Some(f) = self.fresh.as_mut() {
            f.heading = [a.heading, b.heading];
            f.speed = [a.speed, b.speed];
            f.relvel = Self::relvel_of(a, b);
        }
    }
}

/// The slack of a step for every trajectory of boxes `a` and `b` (before it) under steering
/// commands `steer_a` and `steer_b`: the relative velocity the test used, the slip's part of
/// the displacements, the rotations (for pairs closer than the diagonal; farther ones are apart
/// on some family).
fn slack(a: &SoundBox, steer_a: Interval, b: &SoundBox, steer_b: Interval, dt: f64) -> f64 {
    let relvel = ImpactPair::relvel_of(a, b);
    let slip = |bx: &SoundBox, steering: Interval| {
        let beta = sound::slip_1_12(steering);
        let yaw = sound::yaw_1_12_over(bx.speed, beta) * dt;
        (bx.speed.mag() * dt * beta.mag(), yaw.mag())
    };
    let ((off_a, turn_a), (off_b, turn_b)) = (slip(a, steer_a), slip(b, steer_b));
    let diagonal = (LENGTH * LENGTH + WIDTH * WIDTH).sqrt();
    // (Each rectangle's extents on a fixed axis change by at most diagonal/2 per radian of its
    // turn; the family's axis turns with its rectangle, which changes both extents and `R·n`,
    // `|R| <` the diagonal, by as much again.)
    let rot = 0.5 * diagonal * (turn_a + turn_b) + 2.0 * diagonal * turn_a.max(turn_b);
    (norm(relvel) * dt + off_a + off_b + rot) * (1.0 + ROUND_PAD) + SOUND_PAD
}

/// A heading turned to a frame at `angle`.
fn turned(h: Interval, angle: f64) -> Interval {
    pad(h - angle)
}

/// The four axis families of the two rectangles (pair frame): A's heading and its normal,
/// B's heading and its normal, as `(cos, sin)` intervals.
fn families(v: &View) -> [[Interval; 2]; 4] {
    let (sa, ca) = v.heading[0].sin_cos();
    let (sb, cb) = v.heading[1].sin_cos();
    [[ca, sa], [-sa, ca], [cb, sb], [-sb, cb]]
}

/// The projected half-extents of A's and of B's rectangles on the unit axis `n`.
fn extents_of(v: &View, n: [Interval; 2]) -> [Interval; 2] {
    let ext = |h: Interval| {
        let (s, c) = h.sin_cos();
        (c * n[0] + s * n[1]).abs() * (LENGTH / 2.0) + (c * n[1] - s * n[0]).abs() * (WIDTH / 2.0)
    };
    [ext(v.heading[0]), ext(v.heading[1])]
}

/// Their sum, the overlap's room on `n`.
fn extents(v: &View, n: [Interval; 2]) -> Interval {
    let [a, b] = extents_of(v, n);
    a + b
}

/// The bound on the smallest swept overlap `o` of the trajectories of `v` at a test, if they
/// may be about to intersect: the geometric one (every family's overlap, see
/// [`rectangles_may_touch`]), and the last step's slack plus this test's relative
/// displacement.
fn impact(v: &View, slack: Option<f64>, dt: f64) -> Option<f64> {
    let a = SoundBox { x: v.rel[0], y: v.rel[1], heading: v.heading[0], speed: v.speed[0] };
    let b =
        SoundBox { x: Interval::ZERO, y: Interval::ZERO, heading: v.heading[1], speed: v.speed[1] };
    // (The test reads the difference of the centres only.)
    let m = rectangles_may_touch(&a, &b, 1.0, dt)?;
    let geometric = 2.0 * m;
    // On the family where a trajectory overlaps by at most the slack, its swept overlap is at
    // most the slack plus this test's relative displacement; below the shortest projection
    // of a rectangle (its width) that is also the distance the point code reads there (the
    // other end's would exceed the width), and the smallest one is at most it.
    let relative = slack
        .map(|s| (s + norm(v.relvel) * dt) * (1.0 + ROUND_PAD) + SOUND_PAD)
        .filter(|&r| r < WIDTH - SOUND_PAD)
        .unwrap_or(f64::INFINITY);
    Some(geometric.min(relative))
}

/// The differences of the trajectories of `v` that a test with overlaps at most `o` may push,
/// after the push: those within the coarse test's reach, moved by `o'·n` for `o' ∈ [0, o]`
/// along a family `n` that may have the smallest overlap, oriented along `R·n`.
fn push(v: &View, o: f64, dt: f64) -> [Interval; 2] {
    let diagonal = (LENGTH * LENGTH + WIDTH * WIDTH).sqrt();
    let fastest = v.speed[0].hi().max(v.speed[1].hi()).max(0.0);
    let reach = (diagonal + fastest * dt) * (1.0 + ROUND_PAD) + SOUND_PAD;
    let near = symmetric(reach);
    let rel = v.rel.map(|d| d.intersect(near).unwrap_or(d));
    let sweep = norm(v.relvel) * dt * (1.0 + ROUND_PAD) + SOUND_PAD;
    // The trajectories not pushed are not in the result (they stay where they are).
    let mut out: Option<[Interval; 2]> = None;
    for n in families(v) {
        let proj = rel[0] * n[0] + rel[1] * n[1];
        let [ea, eb] = extents_of(v, n);
        let room = ea + eb;
        // A family whose overlap (at least the room less |R·n|) surely exceeds `o` is not the
        // smallest one.
        if room.lo() - proj.abs().hi() > o {
            continue;
        }
        let diff = ea - eb;
        // The push's orientation is R·n's (a tiny |R·n| may round either way).
        for positive in [true, false] {
            if (positive && proj.hi() < -SOUND_PAD) || (!positive && proj.lo() > SOUND_PAD) {
                continue;
            }
            let size = if positive { Interval::new(0.0, o) } else { Interval::new(-o, 0.0) };
            let size = size.unwrap_or(Interval::ENTIRE);
            let slid = [pad(rel[0] + size * n[0]), pad(rel[1] + size * n[1])];
            // Where A's swept projection starts on the side of its centre (the push then
            // leaves the swept projections touching), the push lands `R·n` in
            // [room, room + |p|] (or its negative), with p the test's relative displacement.
            let lands =
                if positive { proj.lo() >= diff.hi() + sweep } else { proj.hi() < diff.lo() };
            let (inner, outer) = (room.lo() - SOUND_PAD, room.hi() + sweep + SOUND_PAD);
            let landed = if !lands {
                Some(slid)
            } else if positive {
                above(slid, n, inner).and_then(|r| below(r, n, outer))
            } else {
                below(slid, n, -inner).and_then(|r| above(r, n, -outer))
            };
            if let Some(r) = landed {
                out = Some(out.map_or(r, |x| hull2(x, r)));
            }
        }
    }
    // (Some family always has the smallest overlap; keep the slid box if the cuts say none.)
    out.unwrap_or_else(|| {
        let o = symmetric(o);
        [pad(rel[0] + o), pad(rel[1] + o)]
    })
}

/// The differences of `v` once separated: on some family every trajectory overlaps by at most
/// `slack`, so `|R·n| ≥ e_A(n) + e_B(n) − slack` on one of the families; the hull of those
/// cuts (`None`: no difference of `v` satisfies any, so `v` holds no trajectory).
fn separate(v: &View, slack: f64) -> Option<[Interval; 2]> {
    let mut out: Option<[Interval; 2]> = None;
    for n in families(v) {
        let need = extents(v, n).lo() - slack;
        if need <= 0.0 {
            return Some(v.rel);
        }
        for side in [need, -need] {
            if let Some(r) = beyond(v.rel, n, side) {
                out = Some(out.map_or(r, |o| hull2(o, r)));
            }
        }
    }
    out
}

/// `rel` cut by `rel·n ≥ c`, one contraction pass; `None` if empty.
fn above(rel: [Interval; 2], n: [Interval; 2], c: f64) -> Option<[Interval; 2]> {
    contract(rel, n, c, true)
}

/// `rel` cut by `rel·n ≤ c`, one contraction pass; `None` if empty.
fn below(rel: [Interval; 2], n: [Interval; 2], c: f64) -> Option<[Interval; 2]> {
    contract(rel, n, c, false)
}

/// `rel` cut by `rel·n ≥ c` (`c > 0`) or `rel·n ≤ c` (`c < 0`).
fn beyond(rel: [Interval; 2], n: [Interval; 2], c: f64) -> Option<[Interval; 2]> {
    contract(rel, n, c, c > 0.0)
}

/// `rel` cut by `rel·n ≥ c` (`at_least`) or `rel·n ≤ c`: each component by the constraint
/// solved for it over the other's interval; `None` if empty.
fn contract(rel: [Interval; 2], n: [Interval; 2], c: f64, at_least: bool) -> Option<[Interval; 2]> {
    let mut r = rel;
    for k in 0..2 {
        let other = r[1 - k] * n[1 - k];
        // n_k·r_k ≥ c − other (or ≤).
        let target = pad(Interval::point(c).ok()? - other);
        let Ok(q) = target / n[k] else { continue };
        let cut = if at_least == (n[k].lo() > 0.0) {
            // r_k ≥ q (n_k > 0 and ≥, or n_k < 0 and ≤).
            Interval::new(q.lo(), f64::INFINITY)
        } else {
            Interval::new(f64::NEG_INFINITY, q.hi())
        };
        r[k] = r[k].intersect(cut.ok()?)?;
    }
    let proj = r[0] * n[0] + r[1] * n[1];
    let ok = if at_least { proj.hi() >= c } else { proj.lo() <= c };
    ok.then_some(r)
}

#[cfg(test)]
mod tests {
    use proptest::prelude::*;

    use super::*;
    use crate::profile::Profile;
    use crate::vehicle::Vehicle;

    fn vehicle(x: f64, y: f64, heading: f64, speed: f64) -> Vehicle {
        super::super::test_vehicle(Profile::V1_12, x, y, heading, speed)
    }

    fn point(x: f64) -> Interval {
        Interval::point(x).expect("finite")
    }

    fn state(v: &Vehicle) -> SoundBox {
        SoundBox {
            x: point(v.position.x),
            y: point(v.position.y),
            heading: point(v.heading),
            speed: point(v.speed),
        }
    }

    /// 1.12.1's step of one vehicle with its steering and acceleration commands.
    fn step(v: &mut Vehicle, dt: f64) {
        v.integrate_begin(dt, Profile::V1_12);
        let beta = (0.5 * v.steering.tan()).atan();
        v.integrate_end_1_12(dt, beta);
    }

    /// The view of two point vehicles in the world frame.
    fn view(a: &Vehicle, b: &Vehicle) -> View {
        let (sa, sb) = (state(a), state(b));
        View {
            rel: [
                point(a.position.x) - point(b.position.x),
                point(a.position.y) - point(b.position.y),
            ],
            heading: [sa.heading, sb.heading],
            speed: [sa.speed, sb.speed],
            relvel: ImpactPair::relvel_of(&sa, &sb),
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 20_000, ..ProptestConfig::default() })]

        /// The pair's lemmas against the point code, for two vehicles near contact, crashed or
        /// not, steering anywhere: after a test and a step, the difference of their positions
        /// satisfies the separation the slack leaves (`separate` keeps it); the next test's
        /// impact is within `impact`'s bound; a test's push lands where `push` says.
        #[test]
        fn pushes_separations_and_impact_bounds_hold_for_point_vehicles(
            bx in -6.0..6.0f64, by in -4.0..4.0f64, ah in -3.2..3.2f64, turn in -3.2..3.2f64,
            parallel in proptest::bool::ANY, av in 0.0..20.0f64, bv in 0.0..20.0f64,
            steer in proptest::array::uniform2(-1.05..1.05f64),
            crashed in proptest::array::uniform2(proptest::bool::ANY),
            acc in proptest::array::uniform2(-5.0..5.0f64),
        ) {
            let dt = 1.0 / 15.0;
            let bh = if parallel { ah + turn * 0.05 } else { ah + turn };
            let (mut a, mut b) = (vehicle(0.0, 0.0, ah, av), vehicle(bx, by, bh, bv));
            for (v, k) in [(&mut a, 0), (&mut b, 1)] {
                v.steering = steer[k];
                v.acceleration = acc[k];
                v.crashed = crashed[k];
            }
            // The test: a push of the difference, within `impact`'s bound (no slack known).
            let before = view(&a, &b);
            crate::scene::handle_collision_sat(&mut a, &mut b, dt);
            if let Some(t) = a.impact {
                let o = impact(&before, None, dt);
                prop_assert!(o.is_some(), "an impact {t:?} but no possible touch");
                let o = o.unwrap_or(0.0);
                prop_assert!(2.0 * t.x.abs().max(t.y.abs()) <= o + 1e-9, "impact {t:?} above {o}");
                let pushed = push(&before, o, dt);
                let r = [before.rel[0].mid() + 2.0 * t.x, before.rel[1].mid() + 2.0 * t.y];
                prop_assert!(
                    pushed[0].contains(r[0]) && pushed[1].contains(r[1]),
                    "pushed difference {r:?} outside {pushed:?}"
                );
            }
            // The step, with the commands the point code uses (crashed: none).
            let (sa, sb) = (state(&a), state(&b));
            let steering = |v: &Vehicle| point(if v.crashed { 0.0 } else { v.steering });
            let s = slack(&sa, steering(&a), &sb, steering(&b), dt);
            step(&mut a, dt);
            step(&mut b, dt);
            let after = view(&a, &b);
            let r = [after.rel[0].mid(), after.rel[1].mid()];
            let kept = separate(&after, s);
            prop_assert!(kept.is_some(), "no family within slack {s}");
            let kept = kept.unwrap_or(after.rel);
            prop_assert!(kept[0].contains(r[0]) && kept[1].contains(r[1]), "{r:?} cut by slack {s}");
            // The next test: its impact within the bound the slack gives.
            crate::scene::handle_collision_sat(&mut a, &mut b, dt);
            if let Some(t) = a.impact {
                let o = impact(&after, Some(s), dt).unwrap_or(-1.0);
                prop_assert!(2.0 * t.x.abs().max(t.y.abs()) <= o + 1e-9, "next impact {t:?} above {o} (slack {s})");
            }
        }
    }
}
