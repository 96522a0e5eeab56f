//! The sound box predictor's frame over an interval scene: each interval vehicle's discrete
//! decisions as sets, its interval commands towards every possible target, the crash model
//! between interval vehicles, and the interval step with the carried local coordinates (see
//! the [`Predictor`](super::Predictor) docs).

use interval::Interval;

use super::affine::{self, AffineCells};
use super::collision::rectangles_may_touch;
use super::decide::{self, Agent, LaneSet, Modes, Quantifier, Timers, View};
use super::geometry;
use super::impact_pair::ImpactPair;
use super::interval_scene::{
    FramePredictor, IntervalScene, Tracked, bounds_of, point, sound_box, symmetric,
};
use super::local::{self, Local};
use super::segment;
use super::sound::{self, SoundBox};
use super::{FrameDecision, StateBounds};
use crate::lane::{SOUND_PAD, VEHICLE_LENGTH};
use crate::network::{LaneIndex, Route};
use crate::profile::Profile;
use crate::vehicle::{LENGTH, Vehicle};

/// The sound box predictor's state of one vehicle.
#[derive(Clone, Debug)]
pub(super) struct SoundVehicle {
    /// Lanes some trajectory may be on (its closest lane).
    lanes: LaneSet,
    /// Target lanes some trajectory may follow, with their route offsets.
    modes: Modes,
    /// The route the offsets of `modes` apply to.
    route: Route,
    /// The lane-change timers the trajectories may have, s.
    timer: Timers,
    /// Whether some trajectory may have crashed (into any vehicle).
    maybe_crashed: bool,
    /// 1.12.1: a bound on the impact some trajectory may have pending (applied at the next
    /// step), per position component; 0 if none.
    pending_impact: f64,
    steering: Interval,
    acceleration: Interval,
    /// The next heading by monotonicity in the heading (see [`sound::heading_step`]), when
    /// established for every candidate target lane.
    heading: Option<Interval>,
    /// Whether `heading` came from monotonicity for every target (then it replaces the plain
    /// step; the centred form is intersected with it).
    heading_monotone: bool,
    /// Local coordinates on the nominal's current lane, when it is circular (see `local`).
    local: Option<Local>,
    /// 1.12.1: the steering law towards the carried lane, when it is the only target, for the
    /// centred polar step (see `local::step_centred`).
    lateral_law: Option<sound::LateralLaw>,
    /// 2018: the lowest speed a crash within this frame may give before the step.
    speed_floor: Option<Interval>,
    /// Whether this frame's step may use the crashed dynamics (no steering, braking by the
    /// speed).
    crash_step: bool,
    /// 2018: the lowest speed a crash within this frame may give after the step.
    crash_floor: Option<Interval>,
    /// The θ-keeping forms of the state (see `affine`), one branch per target lane (see
    /// [`Branch`]), when they hold for the current parameter box.
    branches: Vec<Branch>,
    /// Whether the branches hold for the vehicle's states (else they restart from the box
    /// before their next use; the storage of the first is kept).
    affine_live: bool,
    /// Whether this frame's commands on the forms are set (the frame is regular).
    affine_ready: bool,
    /// 1.12.1: whether the crash test flagged the vehicle at the end of this frame.
    crash_hit: bool,
    /// 2018: a box of the trajectories that have not crashed (`None`: none), which the forms
    /// follow; with `crashed_box`, the vehicle's box is their hull.
    free_box: Option<SoundBox>,
    /// 2018: a box of the trajectories that may have crashed (`None`: none), stepped with the
    /// crashed dynamics (no steering, braking by the speed), so that a possible crash does not
    /// end the forms of the others.
    crashed_box: Option<SoundBox>,
    /// 1.12.1: the tracked index of the vehicle this one forms an [`ImpactPair`] with.
    partner: Option<usize>,
    /// 1.12.1: the pair's state, kept by the pair's lower tracked index.
    pair: Option<Box<ImpactPair>>,
}

/// The most tracked vehicles the impact pairs are kept for (every scene of the paper has 4).
const MAX_PAIRED: usize = 16;

/// 1.12.1: ends the [`ImpactPair`] of tracked vehicle `k`, if any (its partner's too).
pub(super) fn end_pair(tracked: &mut [Tracked], k: usize) {
    let Some(p) = tracked[k].model.sound().and_then(|ts| ts.partner) else { return };
    for j in [k, p] {
        if let Some(ts) = tracked[j].model.sound_mut() {
            ts.partner = None;
            ts.pair = None;
        }
    }
}

impl SoundVehicle {
    /// 2018: the vehicle's box after a frame from its parts. `all` encloses every trajectory
    /// (the plain step of the whole box, with the crashed dynamics and the floors of a
    /// possible crash hulled in), `free` the trajectories that have not crashed when the forms
    /// followed them, and `floors` are the speed floors (before, after the step) of a crash
    /// the test flagged this frame. The crashed part steps with the crashed dynamics, and
    /// gains, on a flagged frame, the trajectories that may crash in it: from the free part,
    /// with either dynamics and the floors. The result is the hull of both parts, cut by `all`.
    fn split_2018(
        &mut self,
        all: &SoundBox,
        free: Option<SoundBox>,
        floors: (Option<Interval>, Option<Interval>),
        dt: f64,
    ) -> SoundBox {
        let (before, after) = floors;
        let lower = |mut b: SoundBox, floor: Option<Interval>| {
            if let Some(f) = floor {
                b.speed = b.speed.hull(f);
            }
            b
        };
        // The crashed dynamics: steering 0 (the heading stays), acceleration −v.
        let crashed_step = |b: SoundBox| {
            let (mut s, _) =
                sound::kinematics(&b, Interval::ZERO, -b.speed, dt, Profile::V2018, None);
            s.speed = sound::crashed_speed(b.speed, dt);
            s
        };
        let free_new = self.free_box.map(|_| free.unwrap_or(*all));
        let mut crashed = self.crashed_box.map(|c| lower(crashed_step(lower(c, before)), after));
        if after.is_some() {
            // Trajectories that may crash in this frame: free before it, stepped with either
            // dynamics (the crash may come before their own step), then at most the floor.
            let newly = match (free_new, self.free_box) {
                (Some(n), Some(f)) => Some(lower(n.hull(&crashed_step(lower(f, before))), after)),
                _ => None,
            };
            crashed = match (crashed, newly) {
                (Some(c), Some(n)) => Some(c.hull(&n)),
                (c, n) => c.or(n),
            };
        }
        // (Both parts are enclosures of trajectories that `all` encloses too.)
        let cut = |b: SoundBox| affine::cut_box(all, &b).unwrap_or(*all);
        self.free_box = free_new.map(cut);
        self.crashed_box = crashed.map(cut);
        match (self.free_box, self.crashed_box) {
            (Some(f), Some(c)) => f.hull(&c),
            (Some(x), None) | (None, Some(x)) => x,
            (None, None) => *all,
        }
    }

    pub(super) fn new(v: &Vehicle) -> Self {
        Self {
            lanes: LaneSet::one(v.lane),
            modes: Modes::one(v.target_lane, v.route.offset()),
            route: v.route,
            timer: Timers::one(v.timer),
            maybe_crashed: v.crashed,
            pending_impact: v
                .impact
                .map_or(0.0, |d| (d.x.abs().max(d.y.abs()) + SOUND_PAD) * (1.0 + SOUND_PAD)),
            steering: Interval::ZERO,
            acceleration: Interval::ZERO,
            heading: None,
            heading_monotone: false,
            local: None,
            lateral_law: None,
            speed_floor: None,
            crash_step: false,
            crash_floor: None,
            branches: Vec::new(),
            affine_live: false,
            affine_ready: false,
            crash_hit: false,
            free_box: (!v.crashed).then(|| sound_box(&StateBounds::point(v))),
            crashed_box: v.crashed.then(|| sound_box(&StateBounds::point(v))),
            partner: None,
            pair: None,
        }
    }
}

/// One branch of a vehicle's θ-keeping forms: cells enclosing the states of the trajectories
/// whose targets (with route offsets) are in `modes` and whose lane-change timers are in
/// `timer`. Every trajectory the vehicle's box encloses is in some branch, so the hull of the
/// branches' ranges encloses its states.
///
/// Each frame every branch takes the discrete decisions of its own trajectories
/// ([`IntervalScene::decide`] on its modes and timers: sound for any subset of the vehicle's
/// trajectories), and splits into one branch per possible target; past the cap (see
/// [`successors`]) branches are joined cell by cell. A branch then steers towards one lane
/// (a crashed one does not steer), so the forms keep
/// the dependence on θ where a hull of the steering towards two lanes (a possible lane change,
/// a possible switch to the next lane) would forget it.
#[derive(Clone, Debug)]
struct Branch {
    modes: Modes,
    timer: Timers,
    cells: AffineCells,
    /// 1.12.1: whether these are crashed trajectories (they skip their decisions, steer 0 and
    /// brake by their speed); see [`IntervalScene::spawn_crashed`].
    crashed: bool,
}

/// At most this many branches per vehicle, and at most [`MAX_BRANCH_CELLS`] cells in all (the
/// cost of a frame is linear in the cells): beyond, successors are joined (see [`successors`]).
const MAX_BRANCHES: usize = 8;
/// At most this many cells over a vehicle's branches.
const MAX_BRANCH_CELLS: usize = 32;

/// A branch's successor in one frame: its modes and timers, the branches it comes from (a bit
/// mask over [`MAX_BRANCHES`]), and the hull of their position ranges.
#[derive(Clone, Copy, Debug)]
struct Successor {
    modes: Modes,
    timer: Timers,
    parents: u8,
    reach: [Interval; 2],
    crashed: bool,
}

impl Successor {
    fn absorb(&mut self, o: &Self) {
        self.modes.union(&o.modes);
        self.timer.union(&o.timer);
        self.parents |= o.parents;
        self.reach = [self.reach[0].hull(o.reach[0]), self.reach[1].hull(o.reach[1])];
    }
}

/// Successors considered before joining: each branch's own per target.
const SUCCESSORS: usize = MAX_BRANCHES * decide::SET_CAPACITY;

/// The successors of a vehicle's branches this frame (see [`Branch`]) from each branch's
/// decisions and position range, in the branches' order, or `None` when some branch's
/// decisions are not complete (the forms then restart from the box). Each branch has one
/// successor per target; while there are more than `cap` (at most [`MAX_BRANCHES`]), the two
/// with the same
/// target whose ranges are closest are joined (the join of two distant groups, say the two
/// lanes of a road reaching the same exit, would forget both), and when no two share a target,
/// all are joined into one. A crashed branch (the third item) is its own successor and is
/// never joined with the others (their dynamics differ).
fn successors(
    parents: &mut dyn Iterator<Item = (Decided, [Interval; 2], bool)>,
    cap: usize,
) -> Option<([Successor; MAX_BRANCHES], usize)> {
    let cap = cap.clamp(1, MAX_BRANCHES);
    let none = Successor {
        modes: Modes::one(LaneIndex::default(), 0),
        timer: Timers::one(0.0),
        parents: 0,
        reach: [Interval::ZERO; 2],
        crashed: false,
    };
    let mut all = [none; SUCCESSORS];
    let mut n = 0;
    for (p, (d, reach, crashed)) in parents.enumerate() {
        if !d.modes.complete || p >= MAX_BRANCHES {
            return None;
        }
        let parents = 1 << p;
        if crashed {
            all[n] = Successor { modes: d.modes, timer: d.timer, parents, reach, crashed };
            n += 1;
            continue;
        }
        for &(c, offset) in d.modes.iter() {
            // (At most SET_CAPACITY modes per branch.)
            let modes = Modes::one(c, offset);
            all[n] = Successor { modes, timer: d.timer, parents, reach, crashed };
            n += 1;
        }
    }
    if n == 0 {
        return None;
    }
    let same = |a: &Successor, b: &Successor| {
        !a.crashed && !b.crashed && a.modes.iter().eq(b.modes.iter())
    };
    let spread = |a: &Successor, b: &Successor| {
        let w = |k: usize| a.reach[k].hull(b.reach[k]).width();
        w(0) + w(1)
    };
    while n > cap {
        let mut best: Option<(usize, usize, f64)> = None;
        for a in 0..n {
            for b in a + 1..n {
                let w = spread(&all[a], &all[b]);
                if same(&all[a], &all[b]) && best.is_none_or(|x| w < x.2) {
                    best = Some((a, b, w));
                }
            }
        }
        match best {
            Some((a, b, _)) => {
                let o = all[b];
                all[a].absorb(&o);
                all[b] = all[n - 1];
                n -= 1;
            }
            None => {
                // Every branch that is not crashed into one (the crashed one stays apart).
                let first = all[..n].iter().position(|s| !s.crashed)?;
                let mut joined = all[first];
                let mut rest = [none; MAX_BRANCHES];
                let mut m = 0;
                for (k, s) in all[..n].iter().enumerate() {
                    if s.crashed {
                        rest[m] = *s;
                        m += 1;
                    } else if k != first {
                        joined.absorb(s);
                    }
                }
                if m + 1 > cap {
                    return None;
                }
                all[0] = joined;
                all[1..=m].copy_from_slice(&rest[..m]);
                n = m + 1;
            }
        }
    }
    if !all[..n].iter().all(|s| s.modes.complete) {
        return None;
    }
    let mut out = [none; MAX_BRANCHES];
    out[..n].copy_from_slice(&all[..n]);
    Some((out, n))
}

/// Replaces `branches` by their successors `succ` (see [`successors`]; when `fresh`, one
/// parent restarted from box `me` for parameter box `theta`), each successor's cells the join
/// of its parents', and sets each one's commands with `decide` (its modes, its cells). `false`
/// when the forms cannot be used this frame (a box is unbounded, the cells do not match, some
/// cell has no commands).
fn split_branches(
    branches: &mut Vec<Branch>,
    fresh: usize,
    succ: &[Successor],
    (me, theta): (&SoundBox, &sound::ThetaBox),
    mut decide: impl FnMut(&Modes, bool, &mut AffineCells) -> bool,
) -> bool {
    if fresh > 0 {
        // `fresh` parents from the box (the second one crashed), reusing the first branch's
        // storage.
        branches.truncate(1);
        match branches.first_mut() {
            Some(b) => {
                if !b.cells.restart(me, theta) {
                    branches.clear();
                    return false;
                }
                b.crashed = false;
            }
            None => {
                let Some(cells) = AffineCells::from_box(me, theta) else { return false };
                let (modes, timer) = (succ[0].modes, succ[0].timer);
                branches.push(Branch { modes, timer, cells, crashed: false });
            }
        }
        if fresh > 1 {
            let mut c = branches[0].clone();
            c.crashed = true;
            branches.push(c);
        }
    }
    let mut old: Vec<Option<Branch>> = std::mem::take(branches).into_iter().map(Some).collect();
    let mut ok = true;
    for (k, s) in succ.iter().enumerate() {
        let first = s.parents.trailing_zeros() as usize;
        // A parent with this one successor gives its storage, the others a copy.
        let sole = s.parents.count_ones() == 1
            && succ.iter().enumerate().all(|(j, t)| j == k || t.parents & s.parents == 0);
        let cells = if sole {
            old.get_mut(first).and_then(Option::take).map(|b| b.cells)
        } else {
            old.get(first).and_then(Option::as_ref).map(|b| b.cells.clone())
        };
        let Some(mut cells) = cells else { return false };
        for p in first + 1..MAX_BRANCHES {
            if s.parents & (1 << p) != 0 {
                match old.get(p).and_then(Option::as_ref) {
                    Some(o) => ok &= cells.join(&o.cells),
                    None => return false,
                }
            }
        }
        ok &= decide(&s.modes, s.crashed, &mut cells);
        branches.push(Branch { modes: s.modes, timer: s.timer, cells, crashed: s.crashed });
    }
    ok
}

/// Steps every branch (see [`AffineCells::advance`]) and returns `b` cut by the hull of their
/// ranges, each branch then meeting the cut box and its timers one frame on; `None` when some
/// branch cannot be stepped (the forms then restart from the box).
fn step_branches(
    branches: &mut Vec<Branch>,
    b: &SoundBox,
    dt: f64,
    profile: Profile,
    impact: f64,
) -> Option<SoundBox> {
    for br in branches.iter_mut() {
        br.cells.advance(dt, profile)?;
    }
    if impact > 0.0 {
        // 1.12.1: trajectories with a pending impact are pushed by at most `impact` per
        // position component after this step, and crashed from then on: the crashed branch
        // takes every other branch, widened by it.
        let mut crashed: Option<Branch> = None;
        for br in branches.iter() {
            // (A crashed vehicle still takes impacts.)
            let mut c = br.clone();
            c.cells.widen_position(impact)?;
            match crashed.as_mut() {
                None => {
                    c.crashed = true;
                    crashed = Some(c);
                }
                Some(x) => {
                    if !x.cells.join(&c.cells) {
                        return None;
                    }
                    x.modes.union(&c.modes);
                    x.timer.union(&c.timer);
                }
            }
        }
        branches.retain(|br| !br.crashed);
        branches.push(crashed?);
    }
    let mut hull: Option<SoundBox> = None;
    for br in branches.iter_mut() {
        let r = br.cells.bounds();
        hull = Some(hull.map_or(r, |h| h.hull(&r)));
    }
    let cut = affine::cut_box(b, &hull?)?;
    for br in branches.iter_mut() {
        br.cells.meet(&cut)?;
        br.timer.advance(dt);
    }
    Some(cut)
}

/// What [`IntervalScene::decide`] returns.
#[derive(Clone, Copy)]
struct Decided {
    modes: Modes,
    timer: Timers,
    /// Whether some trajectories may draw from the scene's random stream this frame while
    /// others do not.
    draw_spread: bool,
}

/// Runs `f` on a buffer of `n` copies of `init`: on the stack for up to 16 elements (every
/// scene of the paper), on the heap beyond.
pub(super) fn with_buf<T: Copy, R>(n: usize, init: T, f: impl FnOnce(&mut [T]) -> R) -> R {
    const STACK: usize = 16;
    if n <= STACK {
        let mut a = [init; STACK];
        f(&mut a[..n])
    } else {
        let mut v = vec![init; n];
        f(&mut v)
    }
}

/// The sound predictor's frame ([`FramePredictor`]).
pub(super) struct SoundFrame;

impl FramePredictor for SoundFrame {
    fn frame(scene: &mut IntervalScene, dt: f64) {
        scene.check_ego_draw();
        with_buf(scene.nominal.vehicles().len(), Agent::PLACEHOLDER, |agents| {
            scene.fill_agents(agents);
            scene.nominal.act();
            scene.sound_frame(dt, agents);
        });
    }
}

impl IntervalScene {
    /// Every vehicle before `act()`: interval vehicles with their boxes and sets, the others
    /// as points (their target lanes after `act()` are added once it ran).
    pub(super) fn fill_agents(&self, agents: &mut [Agent]) {
        let mut k = 0;
        for ((j, v), slot) in self.nominal.vehicles().iter().enumerate().zip(agents.iter_mut()) {
            let t = self.tracked.get(k).filter(|t| t.index == j);
            *slot = match t {
                Some(t) => {
                    k += 1;
                    let (lanes, targets) = t
                        .model
                        .sound()
                        .map_or((LaneSet::one(v.lane), LaneSet::one(v.target_lane)), |ts| {
                            (ts.lanes, ts.modes.lanes())
                        });
                    Agent {
                        id: j as u16,
                        bx: sound_box(&t.bounds),
                        lanes,
                        targets,
                        target_speed: v.target_speed,
                        local: None,
                    }
                }
                None => Agent {
                    id: j as u16,
                    bx: sound_box(&StateBounds::point(v)),
                    lanes: LaneSet::one(v.lane),
                    targets: LaneSet::one(v.target_lane),
                    target_speed: v.target_speed,
                    local: None,
                },
            };
        }
    }

    /// The carried local coordinates of tracked vehicle `k` on its nominal's current lane
    /// (transferred from the previous lane when it is on the same circle or both are segment
    /// frames, else derived from the box), intersected with the box-derived ones.
    fn local_of(&self, k: usize, me: &SoundBox) -> Option<Local> {
        let t = &self.tracked[k];
        let ts = t.model.sound()?;
        let net = self.nominal.network();
        // The lane the steering law looks at when there is one target (then the centred
        // steps apply), else the nominal's current lane.
        let mut targets = ts.modes.iter().map(|&(c, _)| c);
        let lane_ix = match (ts.modes.complete, targets.next(), targets.next()) {
            (true, Some(c), None) => c,
            _ => self.nominal.vehicles()[t.index].lane,
        };
        let lane = net.lane(lane_ix);
        if let Some(f) = segment::segment(lane) {
            let (gs, gq) = f.coordinates_of(me.position());
            let carried = ts.local.and_then(|l| {
                if l.lane == lane_ix {
                    Some((l.s, l.q))
                } else {
                    segment::segment(net.lane(l.lane)).map(|from| from.transfer(&f, l.s, l.q))
                }
            });
            let (s, q) = match carried {
                Some((s, q)) => (s.intersect(gs).unwrap_or(s), q.intersect(gq).unwrap_or(q)),
                None if gs.is_bounded() && gq.is_bounded() => (gs, gq),
                None => return None,
            };
            return Some(Local { lane: lane_ix, s, r: f.r_of(s, q), q });
        }
        if !local::is_circular(lane) {
            return None;
        }
        let (gs, gr) = geometry::local_coordinates(lane, me.position());
        let carried = ts.local.and_then(|l| {
            if l.lane == lane_ix {
                Some(l)
            } else {
                local::transfer(net.lane(l.lane), lane, l.s, l.r)
            }
        });
        let (s, r) = match carried {
            Some(l) => (l.s.intersect(gs).unwrap_or(l.s), l.r.intersect(gr).unwrap_or(l.r)),
            None if gs.is_bounded() && gr.is_bounded() => (gs, gr),
            None => return None,
        };
        // (A transfer re-expresses the same positions on the next lane of the circle.)
        Some(Local { lane: lane_ix, s, r, q: r })
    }

    pub(super) fn sound_frame(&mut self, dt: f64, agents: &mut [Agent]) {
        let profile = self.nominal.profile();
        let net = self.nominal.network().clone();
        // Point vehicles may be seen before or after their own decision this frame.
        for (j, v) in self.nominal.vehicles().iter().enumerate() {
            if !self.tracked.iter().any(|t| t.index == j) {
                agents[j].targets.insert(v.target_lane);
            }
        }
        // The carried local coordinates (tighter than the box's) seed the memo.
        let memo = std::cell::RefCell::new(decide::Memo::new());
        for k in 0..self.tracked.len() {
            let me = sound_box(&self.tracked[k].bounds);
            let local = self.local_of(k, &me);
            if let Some(l) = local {
                memo.borrow_mut().seed(self.tracked[k].index as u16, l.lane, (l.s, l.r));
            }
            agents[self.tracked[k].index].local = local;
            if let Some(ts) = self.tracked[k].model.sound_mut() {
                ts.local = local;
            }
        }
        for k in 0..self.tracked.len() {
            let t = &self.tracked[k];
            let Some(ts) = t.model.sound() else { continue };
            let i = t.index;
            let v = &self.nominal.vehicles()[i];
            let me = sound_box(&t.bounds);
            let theta = t.theta_box;
            let lanes = ts.lanes;
            let d = self.decide(k, &me, (&ts.modes, &ts.timer), agents, &net, &memo);
            // The θ-keeping forms apply to a regular frame: known targets. 1.12.1 carries the
            // crashed trajectories in a branch of their own; 2018's forms follow those that
            // have not crashed, while some may remain (`split_2018`).
            let crash_branches = profile == Profile::V1_12;
            let regular = d.modes.complete && (crash_branches || ts.free_box.is_some());
            // Only for the vehicles the scene reports (a refined piece's scene watches one):
            // the others' boxes stay sound without them, and a refined state holds many scenes.
            let affine_on = regular && self.watches(i);
            // The forms' branches' successors this frame; branches that do not hold restart
            // from the box, as one branch with the vehicle's modes and timers (decisions `d`),
            // and a crashed one beside it if some trajectory may be crashed.
            let live =
                ts.affine_live && ts.branches.first().is_some_and(|b| b.cells.is_for(&theta));
            let cap = MAX_BRANCH_CELLS / AffineCells::count(&theta);
            let plan = if !affine_on {
                None
            } else if live {
                successors(
                    &mut ts.branches.iter().map(|b| {
                        // (Crashed trajectories skip their decisions.)
                        let d = if b.crashed {
                            Decided { modes: b.modes, timer: b.timer, draw_spread: false }
                        } else {
                            // (A branch's range holds its trajectories: its own box decides
                            // where they are, e.g. past the end of their lane.)
                            let own = affine::cut_box(&me, &b.cells.bounds()).unwrap_or(me);
                            self.decide(k, &own, (&b.modes, &b.timer), agents, &net, &memo)
                        };
                        (d, b.cells.position_range(), b.crashed)
                    }),
                    cap,
                )
            } else {
                let kept = Decided { modes: ts.modes, timer: ts.timer, draw_spread: false };
                let crashed = (kept, [me.x, me.y], true);
                let n = if ts.maybe_crashed && crash_branches { 2 } else { 1 };
                successors(&mut [(d, [me.x, me.y], false), crashed].into_iter().take(n), cap)
            };
            let fresh = match (live, ts.maybe_crashed && crash_branches) {
                (true, _) => 0,
                (false, false) => 1,
                (false, true) => 2,
            };
            // Where the forms restart: 2018's not-crashed trajectories, else the box.
            let restart = if crash_branches { me } else { ts.free_box.unwrap_or(me) };
            self.draws_spread |= d.draw_spread;
            let targets = d.modes.lanes();
            agents[i].targets = targets;
            let view = View { net: &net, profile, agents, memo: &memo };
            let at = |lane: LaneIndex| view.local(&agents[i], lane);
            let full_acc = symmetric(v.params.acc_max);
            // The law's front terms alone (θ_a0 = 0), for the forms' acceleration.
            let theta_front =
                sound::ThetaBox { a: [Interval::ZERO, theta.a[1], theta.a[2]], ..theta };
            let mut front_ok = affine_on;
            let mut front: Option<Interval> = None;
            let mut hull_front =
                |a: Interval| front = Some(front.map_or(a, |x: Interval| x.hull(a)));
            // The longitudinal law on each possible lane behind each possible front; 1.12.1
            // also takes the minimum with the law behind each front on a different target.
            let mut acc: Option<Interval> = None;
            let mut hull = |a: Interval| acc = Some(acc.map_or(a, |x: Interval| x.hull(a)));
            if !lanes.is_complete() || !d.modes.complete {
                hull(full_acc);
                front_ok = false;
            } else {
                for l in lanes.iter() {
                    let mut mine = agents[i];
                    mine.lanes = LaneSet::one(l);
                    let (fronts, _) = view.neighbours(i, at(l).0, l);
                    if !fronts.complete {
                        hull(full_acc);
                        front_ok = false;
                        continue;
                    }
                    let ahead = |c: &decide::Cands, th: &sound::ThetaBox| {
                        let (fronts, n) = view.options(c);
                        view.law_over(th, &v.params, &[Some(&mine)], &fronts[..n])
                    };
                    let a_lane = ahead(&fronts, &theta);
                    let f_lane =
                        if front_ok { ahead(&fronts, &theta_front) } else { Interval::ZERO };
                    if profile == Profile::V2018 {
                        hull(a_lane);
                        hull_front(f_lane);
                        continue;
                    }
                    for &(c, _) in d.modes.iter() {
                        if c == l {
                            hull(a_lane);
                            hull_front(f_lane);
                            continue;
                        }
                        let (target_fronts, _) = view.neighbours(i, at(c).0, c);
                        if target_fronts.complete {
                            hull(a_lane.min(ahead(&target_fronts, &theta)));
                            if front_ok {
                                hull_front(f_lane.min(ahead(&target_fronts, &theta_front)));
                            }
                        } else {
                            hull(full_acc);
                            front_ok = false;
                        }
                    }
                }
            }
            let acceleration = sound::clip_acceleration(acc.unwrap_or(full_acc), &v.params);
            let front = front.filter(|_| front_ok);
            // The steering towards each possible target, and each one's monotone heading bound.
            let clip = symmetric(profile.control().max_steering);
            let mut steering: Option<Interval> = None;
            let mut heading: Option<Interval> = None;
            let mut monotone = true;
            let mut lateral_law = None;
            if d.modes.complete {
                // The steering law's parts towards each target, computed once for both uses.
                let mut parts = [None; decide::SET_CAPACITY];
                for (slot, &(c, _)) in parts.iter_mut().zip(d.modes.iter()) {
                    let sr = at(c);
                    let p = sound::SteeringParts::new(&me, net.lane(c), sr, profile);
                    let s = sound::steering(&me, &theta, p, profile);
                    steering = Some(steering.map_or(s, |x| x.hull(s)));
                    *slot = Some((p, sr.1));
                    // (On a circle, r is the same number on every lane of the circle.)
                    let on_circle = |l: &Local| {
                        l.lane == c || local::same_circle(net.lane(l.lane), net.lane(c))
                    };
                    if d.modes.iter().count() == 1
                        && !ts.maybe_crashed
                        && ts.local.is_some_and(|l| on_circle(&l))
                    {
                        lateral_law = sound::LateralLaw::new(&me, &theta, p, sr.1, profile);
                    }
                }
                if let Some(st) = steering {
                    for &(p, r) in parts.iter().flatten() {
                        let Some((n, mono)) =
                            sound::heading_step(&me, &theta, p, r, st, dt, profile)
                        else {
                            heading = None;
                            break;
                        };
                        monotone &= mono;
                        heading = Some(heading.map_or(n, |h: Interval| h.hull(n)));
                    }
                }
            }
            let mut steering = steering.unwrap_or(clip);
            if ts.maybe_crashed {
                // A crashed vehicle steers 0 (its heading stays) and brakes by its speed
                // (`integrate_begin`; the speed is hulled after the step, see `crashed_speed`).
                steering = steering.hull(Interval::ZERO);
                heading = heading.map(|h| h.hull(me.heading));
            }
            let tr = &mut self.tracked[k];
            let Some(ts) = tr.model.sound_mut() else { continue };
            ts.crash_step = ts.maybe_crashed;
            ts.lateral_law = lateral_law;
            let maybe_crashed = ts.maybe_crashed;
            ts.modes = d.modes;
            ts.timer = d.timer;
            ts.steering = steering;
            ts.acceleration = acceleration;
            ts.heading = heading;
            ts.heading_monotone = monotone;
            ts.affine_ready = false;
            match (front, plan) {
                (Some(front), Some((succ, n))) => {
                    let v = &self.nominal.vehicles()[i];
                    let (speed, acc_max) = (v.target_speed, v.params.acc_max);
                    ts.affine_ready = split_branches(
                        &mut ts.branches,
                        fresh,
                        &succ[..n],
                        (&restart, &theta),
                        |modes, crashed, cells| {
                            if crashed {
                                return cells.decide_crashed(profile);
                            }
                            let mut lanes = [net.lane(v.target_lane); decide::SET_CAPACITY];
                            let mut n = 0;
                            for (slot, &(c, _)) in lanes.iter_mut().zip(modes.iter()) {
                                *slot = net.lane(c);
                                n += 1;
                            }
                            cells.decide(&lanes[..n], speed, front, acc_max, profile)
                        },
                    );
                    ts.affine_live = ts.affine_ready;
                }
                _ => ts.affine_live = false,
            }
            tr.decision = FrameDecision { lanes, targets, maybe_crashed };
        }
        self.nominal.step_unchecked(dt);
        if profile == Profile::V2018 {
            self.crashes_2018(agents, dt);
        }
        // 1.12.1: where the trajectories of each vehicle of an impact pair may be after the
        // step (the pairs' displacements are those of the vehicles' boxes, as below).
        let mut pair_cuts = [None::<([Interval; 2], Option<[Interval; 2]>)>; MAX_PAIRED];
        for a in 0..self.tracked.len().min(MAX_PAIRED) {
            // (Taken out while the two vehicles are read, then put back.)
            let Some(mut pair) = self.tracked[a].model.sound_mut().and_then(|ts| ts.pair.take())
            else {
                continue;
            };
            let b = pair.partner;
            let side = |k: usize| {
                let t = &self.tracked[k];
                let steering = t.model.sound().map_or(Interval::ENTIRE, |ts| ts.steering);
                (sound_box(&t.bounds), steering)
            };
            let ((ba, sa), (bb, sb)) = (side(a), side(b));
            if let Some(cut) = pair.step((&ba, sa), (&bb, sb), dt) {
                let [ca, cb] = cut.positions;
                let state = |k: usize| cut.state.map(|(h, v)| [h[k], v[k]]);
                (pair_cuts[a], pair_cuts[b]) = (Some((ca, state(0))), Some((cb, state(1))));
            }
            if let Some(ts) = self.tracked[a].model.sound_mut() {
                ts.pair = Some(pair);
            }
        }
        for (k, t) in self.tracked.iter_mut().enumerate() {
            let Some(ts) = t.model.sound_mut() else { continue };
            let mut old = sound_box(&t.bounds);
            // 2018: the floors of a crash the test flagged this frame (the crashed part's).
            let floors = (ts.speed_floor, ts.crash_floor);
            if let Some(floor) = ts.speed_floor.take() {
                // A 2018 crash within the frame may lower the speed the step integrates with.
                old.speed = old.speed.hull(floor);
            }
            // A monotone heading bound replaces the plain step; a centred one is intersected
            // with it (both enclose the next heading).
            let replacement = ts.heading.filter(|_| ts.heading_monotone);
            let (mut b, alpha) =
                sound::kinematics(&old, ts.steering, ts.acceleration, dt, profile, replacement);
            if replacement.is_none()
                && let Some(h) = ts.heading.and_then(|h| h.intersect(b.heading))
            {
                b.heading = h;
            }
            let mut impact = 0.0;
            if ts.pending_impact > 0.0 {
                // 1.12.1 applies a pending impact in this step, and the vehicle is crashed from
                // then on.
                let m = std::mem::take(&mut ts.pending_impact);
                impact = m;
                b.x = b.x.inflate(m).unwrap_or(Interval::ENTIRE);
                b.y = b.y.inflate(m).unwrap_or(Interval::ENTIRE);
                ts.local = None;
                ts.maybe_crashed = true;
            }
            // The carried local coordinates, one step on.
            // 1.12.1 steps them by the centred form when the steering law towards the carried
            // lane is known (it keeps the law's feedback on r, and it is intersected with the
            // plain evaluation), else by the plain polar step.
            let law = ts.lateral_law.take();
            let stepped = ts.local.and_then(|l| {
                local::step_carried(net.lane(l.lane), l, law.as_ref(), &old, alpha, dt)
            });
            ts.local = stepped.map(|(l, _)| l);
            // Centred coordinates are tighter than the box: their position box cuts it (the
            // plain ones enclose the same positions as the box, so they do not cut it).
            if let Some(pb) = stepped.and_then(|(_, cut)| cut) {
                b.x = b.x.intersect(pb.x).unwrap_or(b.x);
                b.y = b.y.intersect(pb.y).unwrap_or(b.y);
            }
            // An impact pair's positions cut the box (both enclose every trajectory's).
            if let Some(([x, y], state)) = pair_cuts.get(k).copied().flatten() {
                b.x = b.x.intersect(x).unwrap_or(b.x);
                b.y = b.y.intersect(y).unwrap_or(b.y);
                if let Some([h, v]) = state {
                    b.heading = b.heading.intersect(h).unwrap_or(b.heading);
                    b.speed = b.speed.intersect(v).unwrap_or(b.speed);
                }
            }
            if std::mem::take(&mut ts.crash_step) {
                b.speed = b.speed.hull(sound::crashed_speed(old.speed, dt));
            }
            if let Some(floor) = ts.crash_floor.take() {
                // A 2018 crash after the step sets the speed to the minimum of the two.
                b.speed = b.speed.hull(floor);
            }
            // The θ-keeping forms, one step on, cut the box (both enclose the next states of
            // the trajectories they follow: in 2018 those that have not crashed); a frame they
            // do not cover (an unknown target) restarts them from the box at the next one.
            let ready = std::mem::take(&mut ts.affine_ready);
            let stepped =
                if ready { step_branches(&mut ts.branches, &b, dt, profile, impact) } else { None };
            if stepped.is_none() {
                // (The storage is kept for the restart.)
                ts.affine_live = false;
            }
            b = match profile {
                Profile::V1_12 => stepped.unwrap_or(b),
                Profile::V2018 => ts.split_2018(&b, stepped, floors, dt),
            };
            t.bounds = bounds_of(&b);
            ts.timer.advance(dt);
            let carried = ts.local.map(|l| (l.lane, (l.s, l.r)));
            ts.lanes = decide::closest_lanes(&net, &b, profile, &ts.lanes, carried);
        }
        if profile == Profile::V1_12 {
            for a in 0..self.tracked.len().min(MAX_PAIRED) {
                let Some(b) = self.tracked[a]
                    .model
                    .sound()
                    .and_then(|ts| ts.pair.as_deref())
                    .map(|p| p.partner)
                else {
                    continue;
                };
                let (ba, bb) =
                    (sound_box(&self.tracked[a].bounds), sound_box(&self.tracked[b].bounds));
                if let Some(pair) =
                    self.tracked[a].model.sound_mut().and_then(|ts| ts.pair.as_mut())
                {
                    pair.settle(&ba, &bb);
                }
            }
            self.crashes_1_12(dt);
            self.spawn_crashed();
        }
    }

    /// 1.12.1: the trajectories of every vehicle that the crash test just flagged may be
    /// crashed from now on (intersecting now; those about to intersect take their impact at the
    /// next step, see [`step_branches`]): a copy of each of its branches joins its crashed
    /// branch. Without room for one more branch the forms restart (with a crashed branch) at
    /// the next frame.
    fn spawn_crashed(&mut self) {
        for t in &mut self.tracked {
            let Some(ts) = t.model.sound_mut() else { continue };
            if !std::mem::take(&mut ts.crash_hit) || !ts.affine_live {
                continue;
            }
            let cap = MAX_BRANCH_CELLS / AffineCells::count(&t.theta_box);
            let mut crashed: Option<Branch> = None;
            let mut ok = true;
            for br in &ts.branches {
                match crashed.as_mut() {
                    None => {
                        let mut c = br.clone();
                        c.crashed = true;
                        crashed = Some(c);
                    }
                    Some(c) => {
                        ok &= c.cells.join(&br.cells);
                        c.modes.union(&br.modes);
                        c.timer.union(&br.timer);
                    }
                }
            }
            ts.branches.retain(|b| !b.crashed);
            match crashed {
                Some(c) if ok && ts.branches.len() < cap.clamp(1, MAX_BRANCHES) => {
                    ts.branches.push(c);
                }
                _ => ts.affine_live = false,
            }
        }
    }

    /// The discrete decisions of tracked vehicle `k` this frame (`follow_road`, then the lane
    /// change policy), as sets, for the trajectories whose state is in `me` and whose targets
    /// and timers before the frame are in `prev` (the vehicle's, or a subset of them: one
    /// branch of its forms).
    fn decide(
        &self,
        k: usize,
        me: &SoundBox,
        prev: (&Modes, &Timers),
        agents: &[Agent],
        net: &crate::network::RoadNetwork,
        memo: &std::cell::RefCell<decide::Memo>,
    ) -> Decided {
        let t = &self.tracked[k];
        let i = t.index;
        let v = &self.nominal.vehicles()[i];
        let Some(ts) = t.model.sound() else {
            let (modes, timer) =
                (Modes::one(v.target_lane, v.route.offset()), Timers::one(v.timer));
            return Decided { modes, timer, draw_spread: false };
        };
        let profile = self.nominal.profile();
        let view = View { net, profile, agents, memo };
        // follow_road: trajectories past the switching point of their target take the next
        // lane (every branch the box and a draw allow), the others keep it.
        let (prev_modes, prev_timer) = prev;
        let whole = &agents[i].bx;
        let narrower = me.x.lo() > whole.x.lo()
            || me.x.hi() < whole.x.hi()
            || me.y.lo() > whole.y.lo()
            || me.y.hi() < whole.y.hi();
        let mut modes = prev_modes.empty_like();
        // Whether some (every) trajectory draws from the random stream in `next_lane`.
        let (mut may_draw, mut sure_draw) = (!prev_modes.complete, prev_modes.complete);
        for &(c, offset) in prev_modes.iter() {
            // The vehicle's coordinates (carried ones included), cut by those of `me` where it
            // is narrower than the vehicle's box (a branch's trajectories are in both).
            let s = view.local(&agents[i], c).0;
            let s = if narrower {
                s.intersect(geometry::local_coordinates(net.lane(c), me.position()).0).unwrap_or(s)
            } else {
                s
            };
            let switch = net.lane(c).length() - VEHICLE_LENGTH / 2.0;
            let mut drew = false;
            if s.hi() > switch {
                let route = ts.route.at_offset(offset);
                drew = decide::next_lanes(net, c, route, me, profile, &mut modes);
                may_draw |= drew;
            }
            sure_draw &= drew && s.lo() > switch;
            // (Interval bounds are never NaN.)
            if s.lo() <= switch {
                modes.insert(c, offset);
            }
        }
        let mut timer = *prev_timer;
        if v.enable_lane_change {
            if ts.lanes.is_complete() && modes.complete {
                let after_road = modes;
                let delay = v.params.lane_change_delay;
                let (mut may_reset, mut sure_reset) = (false, !ts.maybe_crashed);
                // Modes that every trajectory holding them leaves this frame (MOBIL surely sends
                // it to a side), and modes the abort rule may restore (kept whatever MOBIL does).
                let (mut leaving, mut restored) = (Modes::EMPTY, Modes::EMPTY);
                for l in ts.lanes.iter() {
                    for &(c, offset) in after_road.iter() {
                        if l != c {
                            sure_reset = false;
                            if l.road == c.road && view.may_abort(i, l, c, &v.params) {
                                modes.insert(l, offset);
                                restored.insert(l, offset);
                            }
                            continue;
                        }
                        if !timer.may_exceed(delay) {
                            continue;
                        }
                        may_reset = true;
                        // Every trajectory with this mode is on `l` and runs MOBIL.
                        let all_run = ts.lanes.is_only(l) && timer.must_exceed(delay);
                        let route = ts.route.at_offset(offset);
                        let preferred = route
                            .first()
                            .and_then(|s| s.lane)
                            .filter(|&id| profile == Profile::V1_12 || id != 0);
                        // The target the sign test sees: this lane, or (for the second side) the
                        // first side if MOBIL may have taken it (`sure_first`: surely has).
                        let mut seen = [l.id, l.id];
                        let (mut n_seen, mut sure_first) = (1, false);
                        let (sides, n) = net.side_lanes(l);
                        for &side in &sides[..n] {
                            if !decide::may_reach(net.lane(side), me) {
                                continue;
                            }
                            if profile == Profile::V1_12 && me.speed.mag() < 1.0 {
                                continue;
                            }
                            let pref = preferred.map(|id| (id, &seen[..n_seen]));
                            let (theta, params) = (&t.theta_box, &v.params);
                            if view.mobil(i, (l, side), theta, params, pref, Quantifier::Some) {
                                modes.insert(side, offset);
                                // Whether every trajectory with this mode changes to `side`
                                // (or to a later side that overrides it). If the first side
                                // is surely taken, the target the test sees is it.
                                let seen_now =
                                    if sure_first { &seen[1..2] } else { &seen[..n_seen] };
                                let pref_now = preferred.map(|id| (id, seen_now));
                                let sure = all_run
                                    && decide::must_reach(net.lane(side), me)
                                    && (profile == Profile::V2018 || me.speed.mig() >= 1.0)
                                    && view.mobil(
                                        i,
                                        (l, side),
                                        theta,
                                        params,
                                        pref_now,
                                        Quantifier::Every,
                                    );
                                if sure {
                                    leaving.insert(l, offset);
                                }
                                sure_first = n_seen == 1 && sure;
                                seen[1] = side.id;
                                n_seen = 2;
                            }
                        }
                    }
                }
                for &(l, offset) in leaving.iter() {
                    if !restored.contains(l, offset) {
                        modes.remove(l, offset);
                    }
                }
                if may_reset {
                    timer.reset(delay, sure_reset);
                }
            } else {
                modes.complete = false;
                timer.reset(v.params.lane_change_delay, false);
            }
        }
        if ts.maybe_crashed {
            // A crashed vehicle skips its decisions.
            modes.union(prev_modes);
            timer.union(prev_timer);
            sure_draw = false;
        }
        Decided { modes, timer, draw_spread: may_draw && !sure_draw }
    }

    /// 2018 collisions (each vehicle checks every other right after its own step): for every
    /// pair that may touch within the frame, both may be crashed from now on, may integrate
    /// this step with crashed dynamics, and may leave it with the other's speed.
    fn crashes_2018(&mut self, agents: &[Agent], dt: f64) {
        let n = agents.len();
        let a_max = self.tracked.iter().map(|t| self.nominal.vehicles()[t.index].params.acc_max);
        let a_max = a_max.fold(0.0f64, f64::max);
        // Where each vehicle may be during the frame, the lowest speed it may have, and
        // whether it may crash.
        let ego = self.nominal.vehicles().iter().position(Vehicle::is_ego);
        // The steering bound of each vehicle this frame (tracked: its interval steering; the
        // others are points, their headings before and after the step known).
        let mut steering = [None::<f64>; 64];
        for t in &self.tracked {
            if let (Some(slot), Some(ts)) = (steering.get_mut(t.index), t.model.sound()) {
                *slot = Some(ts.steering.mag());
            }
        }
        // (Past 64 vehicles, every heading is possible.)
        let steer = |j: usize| steering.get(j).copied().unwrap_or(Some(f64::INFINITY));
        let start = (Interval::ZERO, Interval::ZERO, 0.0f64, false, Interval::ZERO);
        with_buf(n, start, |reach| {
            for ((j, a), r) in agents.iter().enumerate().zip(reach.iter_mut()) {
                let post = self.nominal.vehicles()[j];
                let lo = a.bx.speed.lo();
                // A step brakes by at most a_max·dt, or by the speed times dt when crashed.
                let low = lo.min(post.speed);
                let floor = low - if low > 0.0 { low.max(a_max) } else { a_max } * dt - SOUND_PAD;
                r.2 = floor;
            }
            type Reach = (Interval, Interval, f64, bool, Interval);
            // The coarse test (centres within L), then the fine one: a test point of one
            // 0.9-scaled rectangle inside the other mirrored about its axis (see
            // `possible_collision`), over the positions and headings of the frame.
            let close = |p: &Reach, q: &Reach| {
                let gap =
                    |p: Interval, q: Interval| (p.lo() - q.hi()).max(q.lo() - p.hi()).max(0.0);
                let (dx, dy) = (gap(p.0, q.0), gap(p.1, q.1));
                if dx * dx + dy * dy > LENGTH * LENGTH * (1.0 + SOUND_PAD) + SOUND_PAD {
                    return false;
                }
                let at = |r: &Reach, mirror: bool| SoundBox {
                    x: r.0,
                    y: r.1,
                    heading: if mirror { -r.4 } else { r.4 },
                    speed: Interval::ZERO,
                };
                rectangles_may_touch(&at(p, false), &at(q, true), 0.9, 0.0).is_some()
                    || rectangles_may_touch(&at(p, true), &at(q, false), 0.9, 0.0).is_some()
            };
            // A crash before a vehicle's own step can make it integrate with a speed down to
            // its group's floor, which moves it farther: the reach is recomputed until the
            // floors and the crash flags are stable (they only decrease, each to one of the n
            // initial floors, and only turn on: at most n² + n changes).
            for _ in 0..n * n + n + 2 {
                for ((j, a), r) in agents.iter().enumerate().zip(reach.iter_mut()) {
                    let post = self.nominal.vehicles()[j];
                    let (lo, hi) = a.bx.speed.bounds();
                    let v = lo.abs().max(hi.abs()).max(r.2.abs());
                    let ds = (v + a_max * dt) * dt + SOUND_PAD;
                    let grow = |x: Interval, p: f64| {
                        x.inflate(ds).unwrap_or(Interval::ENTIRE).hull(point(p))
                    };
                    r.0 = grow(a.bx.x, post.position.x);
                    r.1 = grow(a.bx.y, post.position.y);
                    // Headings before and after the step: 2018's yaw is v·tan δ / L · dt.
                    let post_heading = point(post.heading);
                    r.4 = match steer(j) {
                        Some(m) if m < std::f64::consts::FRAC_PI_2 => {
                            let yaw = v * m.tan() / LENGTH * dt * (1.0 + 1e-9) + SOUND_PAD;
                            a.bx.heading.inflate(yaw).unwrap_or(Interval::ENTIRE)
                        }
                        Some(_) => Interval::ENTIRE,
                        None => a.bx.heading,
                    }
                    .hull(post_heading);
                }
                // Speeds propagate along chains of crashes: the floor of a connected group is
                // its minimum.
                let mut changed_any = false;
                for _ in 0..n {
                    let mut changed = false;
                    for t in &self.tracked {
                        let a = t.index;
                        for b in 0..n {
                            // A crash with the ego ends the guarantee (the state is terminal).
                            if a != b && Some(b) != ego && close(&reach[a], &reach[b]) {
                                changed |= !reach[a].3;
                                reach[a].3 = true;
                                let m = reach[a].2.min(reach[b].2);
                                changed |= m < reach[a].2 || m < reach[b].2;
                                reach[a].2 = m;
                                reach[b].2 = m;
                            }
                        }
                    }
                    changed_any |= changed;
                    if !changed {
                        break;
                    }
                }
                if !changed_any {
                    break;
                }
            }
            for t in &mut self.tracked {
                let (_, _, floor, hit, _) = reach[t.index];
                let heading = sound_box(&t.bounds).heading;
                if let (true, Some(ts)) = (hit, t.model.sound_mut()) {
                    ts.maybe_crashed = true;
                    let f = point(floor);
                    ts.speed_floor = Some(f);
                    ts.crash_floor = Some(f);
                    ts.crash_step = true;
                    ts.steering = ts.steering.hull(Interval::ZERO);
                    ts.heading = ts.heading.map(|h| h.hull(heading));
                }
            }
        });
    }

    /// 1.12.1 collisions (pairs after every step): a pair whose rectangles may intersect or be
    /// about to may be crashed from now on, with an impact pending for the next step.
    #[expect(
        clippy::needless_range_loop,
        reason = "the pairs a < b index a triangular matrix by both vehicles"
    )]
    fn crashes_1_12(&mut self, dt: f64) {
        // Every non-ego vehicle is an interval vehicle (the sound predictor refuses others), and
        // a crash with the ego ends the guarantee (the state is terminal then): the pairs are
        // the interval vehicles'.
        // Each trajectory is in one of its vehicle's branches, when they hold: a pair may touch
        // only if two of their branches' ranges may (else the two boxes).
        let pieces = |tracked: &[Tracked], k: usize| {
            let t = &tracked[k];
            let bx = sound_box(&t.bounds);
            let mut out = [bx; MAX_BRANCHES];
            let mut n = 1;
            if let Some(ts) = t.model.sound()
                && ts.affine_live
                && (1..=MAX_BRANCHES).contains(&ts.branches.len())
            {
                // (A branch's range cut by the box; one disjoint from it holds no trajectory.)
                n = 0;
                for br in &ts.branches {
                    if let Some(c) = affine::cut_box(&bx, &br.cells.bounds()) {
                        out[n] = c;
                        n += 1;
                    }
                }
                if n == 0 {
                    // (Two enclosures of a non-empty set are never disjoint: the box, to be safe.)
                    n = 1;
                }
            }
            (out, n)
        };
        let n = self.tracked.len();
        // The bound on the impact of every pair that may touch (a < b), from the pieces, or
        // from the impact pair the two form.
        let mut pair_m = [[None::<f64>; MAX_PAIRED]; MAX_PAIRED];
        let paired = n <= MAX_PAIRED;
        with_buf(n, None::<f64>, |hits| {
            let hit = |hits: &mut [Option<f64>], (a, b): (usize, usize), m: f64| {
                for k in [a, b] {
                    hits[k] = Some(hits[k].map_or(m, |h: f64| h.max(m)));
                }
            };
            for a in 0..n {
                let (qa, na) = pieces(&self.tracked, a);
                for b in a + 1..n {
                    let (qb, nb) = pieces(&self.tracked, b);
                    let mut pair: Option<f64> = None;
                    for pa in &qa[..na] {
                        for pb in &qb[..nb] {
                            if let Some(m) = rectangles_may_touch(pa, pb, 1.0, dt) {
                                pair = Some(pair.map_or(m, |h: f64| h.max(m)));
                            }
                        }
                    }
                    match pair {
                        _ if paired => pair_m[a][b] = pair,
                        Some(m) => hit(hits, (a, b), m),
                        None => {}
                    }
                }
            }
            if paired {
                self.pair_tests(&mut pair_m, dt);
                for a in 0..n {
                    for b in a + 1..n {
                        if let Some(m) = pair_m[a][b] {
                            hit(hits, (a, b), m);
                        }
                    }
                }
            }
            for (t, hit) in self.tracked.iter_mut().zip(hits.iter()) {
                if let (Some(m), Some(ts)) = (*hit, t.model.sound_mut()) {
                    ts.maybe_crashed = true;
                    ts.pending_impact = ts.pending_impact.max(m);
                    ts.crash_hit = true;
                }
            }
        });
        if !paired {
            for k in 0..n {
                end_pair(&mut self.tracked, k);
            }
        }
    }

    /// 1.12.1: the impact pairs at a crash test, given the pieces' impact bounds `pair_m`
    /// (a < b): each pair's own test replaces its bound; a pair lasts while each of its vehicles
    /// may touch the other one at most; two vehicles that may touch only each other form one.
    #[expect(
        clippy::needless_range_loop,
        reason = "the pairs a < b index a triangular matrix by both vehicles"
    )]
    fn pair_tests(&mut self, pair_m: &mut [[Option<f64>; MAX_PAIRED]; MAX_PAIRED], dt: f64) {
        let n = self.tracked.len();
        let boxes = |tracked: &[Tracked], k: usize| sound_box(&tracked[k].bounds);
        // (A bound of the pieces' test stays one: the tighter of the two, none if either is.)
        let tighter = |p: Option<f64>, q: Option<f64>| Some(p?.min(q?));
        for a in 0..n {
            let Some(b) =
                self.tracked[a].model.sound().and_then(|ts| ts.pair.as_deref()).map(|p| p.partner)
            else {
                continue;
            };
            let (ba, bb) = (boxes(&self.tracked, a), boxes(&self.tracked, b));
            if let Some(pair) = self.tracked[a].model.sound_mut().and_then(|ts| ts.pair.as_mut()) {
                pair_m[a][b] = tighter(pair.test(&ba, &bb, dt), pair_m[a][b]);
            }
        }
        let mut touches = [0u64; MAX_PAIRED];
        for a in 0..n {
            for b in a + 1..n {
                if pair_m[a][b].is_some() {
                    touches[a] |= 1 << b;
                    touches[b] |= 1 << a;
                }
            }
        }
        let only =
            |a: usize, b: usize| touches[a] & !(1u64 << b) == 0 && touches[b] & !(1u64 << a) == 0;
        for a in 0..n {
            match self.tracked[a].model.sound().and_then(|ts| ts.partner) {
                Some(b) if b > a && !only(a, b) => end_pair(&mut self.tracked, a),
                None if touches[a].count_ones() == 1 => {
                    let b = touches[a].trailing_zeros() as usize;
                    let single =
                        self.tracked[b].model.sound().is_some_and(|ts| ts.partner.is_none());
                    if b > a && only(a, b) && single {
                        let (ba, bb) = (boxes(&self.tracked, a), boxes(&self.tracked, b));
                        let mut pair = ImpactPair::new(b, &ba, &bb);
                        pair_m[a][b] = tighter(pair.test(&ba, &bb, dt), pair_m[a][b]);
                        for (j, p) in [(a, b), (b, a)] {
                            if let Some(ts) = self.tracked[j].model.sound_mut() {
                                ts.partner = Some(p);
                            }
                        }
                        if let Some(ts) = self.tracked[a].model.sound_mut() {
                            ts.pair = Some(Box::new(pair));
                        }
                    }
                }
                _ => {}
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use proptest::prelude::*;

    use super::*;

    fn iv(lo: f64, hi: f64) -> Interval {
        Interval::new(lo, hi).expect("valid")
    }

    /// A box `[c − h, c + h]` per component (x, y, heading, speed).
    fn sbox(c: [f64; 4], h: [f64; 4]) -> SoundBox {
        let i = |k: usize| iv(c[k] - h[k], c[k] + h[k]);
        SoundBox { x: i(0), y: i(1), heading: i(2), speed: i(3) }
    }

    /// The point at fractions `u` of box `b`.
    fn at(b: &SoundBox, u: [f64; 4]) -> [f64; 4] {
        let p = |x: Interval, t: f64| (x.lo() + t * (x.hi() - x.lo())).clamp(x.lo(), x.hi());
        [p(b.x, u[0]), p(b.y, u[1]), p(b.heading, u[2]), p(b.speed, u[3])]
    }

    fn inside(b: &SoundBox, p: [f64; 4]) -> bool {
        b.x.contains(p[0])
            && b.y.contains(p[1])
            && b.heading.contains(p[2])
            && b.speed.contains(p[3])
    }

    /// 2018's crashed step of a point (steering 0, acceleration −v), integrating with speed
    /// `v`, as the point code computes it.
    fn crashed_point_step(p: [f64; 4], v: f64, dt: f64) -> [f64; 4] {
        [p[0] + v * p[2].cos() * dt, p[1] + v * p[2].sin() * dt, p[2], v + (-v) * dt]
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 4000, ..ProptestConfig::default() })]
        /// 2018's split into a free and a crashed part (`split_2018`): the result holds every
        /// state the frame can give. A crashed state steps with the crashed dynamics. A state
        /// of the free part after the frame stays. On a flagged frame, a state of the free
        /// part before the frame may crash: it steps with the crashed dynamics, or it is one
        /// of the free states after the frame. Its speed may be lowered, down to the floor,
        /// before the step and after it; so may a crashed state's.
        #[test]
        fn the_2018_parts_enclose_every_state_of_the_frame(
            cf in proptest::array::uniform4(-20.0..20.0f64),
            hf in proptest::array::uniform4(0.0..2.0f64),
            cc in proptest::array::uniform4(-20.0..20.0f64),
            hc in proptest::array::uniform4(0.0..2.0f64),
            cn in proptest::array::uniform4(-20.0..20.0f64),
            hn in proptest::array::uniform4(0.0..2.0f64),
            u in proptest::array::uniform4(0.0..1.0f64),
            w in 0.0..1.0f64, z in 0.0..1.0f64,
            flagged in any::<bool>(), floor in -5.0..25.0f64, part in 0usize..3,
        ) {
            let dt = 1.0 / 15.0;
            let scene = crate::Roundabout::new(crate::RoundaboutConfig::paper(Profile::V2018))
                .expect("config")
                .reset(0);
            let mut sv = SoundVehicle::new(&scene.vehicles()[1]);
            // Positive speeds for the three parts (the crashed dynamics brake towards 0).
            let pos = |mut c: [f64; 4], h: [f64; 4]| { c[3] = c[3].abs() + h[3]; sbox(c, h) };
            let (free_old, crashed_old, free_new) = (pos(cf, hf), pos(cc, hc), pos(cn, hn));
            sv.free_box = Some(free_old);
            sv.crashed_box = Some(crashed_old);
            let all = sbox([0.0; 4], [1e3, 1e3, 1e2, 1e3]);
            let f = point(floor);
            let floors = if flagged { (Some(f), Some(f)) } else { (None, None) };
            let out = sv.split_2018(&all, Some(free_new), floors, dt);
            // A speed lowered to anything down to the floor (only on a flagged frame).
            let lowered = |v: f64, t: f64| if flagged && floor < v { v - t * (v - floor) } else { v };
            let state = match part {
                // A crashed state.
                0 => {
                    let p = at(&crashed_old, u);
                    let mut q = crashed_point_step(p, lowered(p[3], w), dt);
                    q[3] = lowered(q[3], z);
                    q
                }
                // A free state after the frame (lowered if it crashed at its end).
                1 => {
                    let mut q = at(&free_new, u);
                    if flagged {
                        q[3] = lowered(q[3], z);
                    }
                    q
                }
                // A free state that crashed before its own step (flagged frames only).
                _ if flagged => {
                    let p = at(&free_old, u);
                    let mut q = crashed_point_step(p, lowered(p[3], w), dt);
                    q[3] = lowered(q[3], z);
                    q
                }
                _ => at(&free_new, u),
            };
            prop_assert!(inside(&out, state), "{state:?} outside {out:?}");
        }
    }

    fn lane(road: u16, id: u16) -> LaneIndex {
        LaneIndex { road, id }
    }

    fn decided(modes: &[(LaneIndex, u8)], t: f64) -> Decided {
        let mut m = Modes::one(modes[0].0, modes[0].1);
        for &(l, o) in &modes[1..] {
            m.insert(l, o);
        }
        Decided { modes: m, timer: Timers::one(t), draw_spread: false }
    }

    fn target(s: &Successor) -> (LaneIndex, u8) {
        let mut it = s.modes.iter();
        let first = *it.next().expect("a mode");
        assert!(it.next().is_none(), "one target per successor");
        first
    }

    /// Each branch gets one successor per target, each with its own parent; a parent with an
    /// incomplete decision stops the forms.
    #[test]
    fn every_branch_splits_per_target() {
        let (a, b, c) = (lane(0, 1), lane(0, 0), lane(14, 0));
        let far = [iv(0.0, 1.0), iv(0.0, 1.0)];
        let near = [iv(4.0, 5.0), iv(0.0, 1.0)];
        let parents =
            [(decided(&[(a, 2), (b, 2)], 1.0), far, false), (decided(&[(b, 2)], 0.0), near, false)];
        let (out, n) = successors(&mut parents.into_iter(), MAX_BRANCHES).expect("complete");
        assert_eq!(n, 3);
        let got: Vec<_> = out[..n].iter().map(|s| (target(s), s.parents)).collect();
        assert_eq!(got, [((a, 2), 0b01), ((b, 2), 0b01), ((b, 2), 0b10)]);
        let mut incomplete = decided(&[(c, 3)], 0.0);
        incomplete.modes.complete = false;
        assert!(successors(&mut [(incomplete, far, false)].into_iter(), MAX_BRANCHES).is_none());
    }

    /// Beyond the cap, the closest two successors with the same target are joined (their
    /// parents and timers with them); with no shared target, everything is one successor.
    #[test]
    fn successors_beyond_the_cap_join_the_closest_with_the_same_target() {
        let (a, b, c) = (lane(0, 1), lane(0, 0), lane(14, 0));
        let at = |x: f64| [iv(x, x + 1.0), iv(0.0, 1.0)];
        let parents = [
            (decided(&[(a, 2), (c, 3)], 1.0), at(0.0), false),
            (decided(&[(b, 2), (c, 3)], 2.0), at(4.0), false),
            (decided(&[(c, 3)], 3.0), at(4.5), false),
        ];
        let (out, n) = successors(&mut parents.into_iter(), 4).expect("complete");
        assert_eq!(n, 4);
        let joined: Vec<_> = out[..n].iter().filter(|s| target(s) == (c, 3)).collect();
        assert_eq!(joined.len(), 2);
        // Parents 1 and 2 (ranges 4–5 and 4.5–5.5) are the closest pair reaching c.
        assert!(joined.iter().any(|s| s.parents == 0b110));
        assert!(joined.iter().any(|s| s.parents == 0b001));
        let j = joined.iter().find(|s| s.parents == 0b110).expect("joined");
        assert!(j.timer.may_exceed(2.5) && !j.timer.may_exceed(3.0));
        assert_eq!(j.reach[0].bounds(), (4.0, 5.5));
        let distinct = [(decided(&[(a, 2), (b, 2), (c, 3)], 0.0), at(0.0), false)];
        let (out, n) = successors(&mut distinct.into_iter(), 2).expect("complete");
        assert_eq!(n, 1);
        assert_eq!(out[0].modes.iter().count(), 3);
    }

    /// A crashed branch keeps its modes (no decisions), and is never joined with the others:
    /// past the cap the others are joined around it, and without room for both it fails.
    #[test]
    fn a_crashed_branch_stays_apart() {
        let (a, b, c) = (lane(0, 1), lane(0, 0), lane(14, 0));
        let r = [iv(0.0, 1.0), iv(0.0, 1.0)];
        let parents = [
            (decided(&[(a, 2), (b, 2)], 1.0), r, false),
            (decided(&[(c, 3), (a, 2)], 2.0), r, true),
        ];
        let (out, n) = successors(&mut parents.into_iter(), 4).expect("complete");
        assert_eq!(n, 3);
        let crashed: Vec<_> = out[..n].iter().filter(|s| s.crashed).collect();
        assert_eq!(crashed.len(), 1);
        assert_eq!(crashed[0].modes.iter().count(), 2, "the crashed branch keeps both modes");
        assert_eq!(crashed[0].parents, 0b10);
        let (out, n) = successors(&mut parents.into_iter(), 2).expect("room for two");
        assert_eq!(n, 2);
        assert!(out[..n].iter().any(|s| s.crashed && s.parents == 0b10));
        assert!(out[..n].iter().any(|s| !s.crashed && s.parents == 0b01));
        assert!(successors(&mut parents.into_iter(), 1).is_none());
    }

    /// The join of two branches' cells encloses both: every cell's range holds the ranges of
    /// the two cells it joins.
    #[test]
    fn joined_cells_enclose_both_branches() {
        let theta = sound::ThetaBox {
            a: [iv(0.15, 0.45), iv(0.07, 0.21), iv(0.4, 1.2)],
            b: [iv(2.5, 7.5), iv(5.0, 15.0)],
        };
        let one = SoundBox {
            x: iv(1.0, 1.2),
            y: iv(2.0, 2.1),
            heading: iv(0.3, 0.31),
            speed: iv(8.0, 8.2),
        };
        let two = SoundBox { x: iv(4.0, 4.5), heading: iv(0.2, 0.25), ..one };
        let a = AffineCells::from_box(&one, &theta).expect("bounded");
        let b = AffineCells::from_box(&two, &theta).expect("bounded");
        let mut j = a.clone();
        assert!(j.join(&b));
        let [jx, jy] = j.position_range();
        for r in [a.position_range(), b.position_range()] {
            assert!(jx.contains_interval(r[0]) && jy.contains_interval(r[1]), "{r:?} {jx:?}");
        }
        let other = sound::ThetaBox { b: [iv(2.5, 7.0), iv(5.0, 15.0)], ..theta };
        let c = AffineCells::from_box(&one, &other).expect("bounded");
        assert!(!j.join(&c), "cells of another parameter box");
    }
}
