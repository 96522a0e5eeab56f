//! The discrete decisions of the interval vehicles, as sets: which lane a vehicle may be on
//! (the closest-lane search over the box), which lanes it may be heading to (`follow_road`,
//! MOBIL lane changes and their abort rule, every branch a route or a random draw may take),
//! and which vehicles may be in front of or behind it on a lane (`neighbour_vehicles` over
//! the boxes).
//!
//! Every function returns a **superset** of what the point code can decide for some point of
//! the boxes (and some θ ∈ Θ): a decision that depends on a comparison is kept when the
//! comparison may go either way over the boxes. Sets are small fixed-capacity lists; one that
//! would overflow becomes *incomplete* ("any lane", "any vehicle"), and the callers fall back
//! to bounds that hold whatever the decision (the steering and acceleration clips).

use crate::lane::PRUNE_PAD;
use interval::Interval;

use super::geometry::{self, PosBox};
use super::local::{self, Local};
use super::sound::{self, SoundBox, ThetaBox};
use crate::lane::{Lane, VEHICLE_LENGTH};
use crate::network::{LaneIndex, RoadNetwork, Route};
use crate::profile::{DriverParams, Profile};
use crate::vehicle::LENGTH;

/// Capacity of a decision set; beyond it the set becomes incomplete.
pub const SET_CAPACITY: usize = 8;

/// A set of lanes some trajectory of an interval vehicle may have; or, when not
/// [complete](LaneSet::is_complete), an unknown set (any lane).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct LaneSet {
    lanes: [LaneIndex; SET_CAPACITY],
    len: u8,
    complete: bool,
}

impl LaneSet {
    /// The empty (complete) set.
    pub(crate) const EMPTY: Self =
        Self { lanes: [LaneIndex { road: 0, id: 0 }; SET_CAPACITY], len: 0, complete: true };

    /// The set of one lane.
    #[must_use]
    pub(crate) fn one(lane: LaneIndex) -> Self {
        let mut s = Self::EMPTY;
        s.insert(lane);
        s
    }

    /// Adds a lane (the set becomes incomplete if full).
    pub(crate) fn insert(&mut self, lane: LaneIndex) {
        if self.listed(lane) {
            return;
        }
        if usize::from(self.len) == SET_CAPACITY {
            self.complete = false;
            return;
        }
        self.lanes[usize::from(self.len)] = lane;
        self.len += 1;
    }

    /// Makes the set unknown.
    pub(crate) fn forget(&mut self) {
        self.complete = false;
    }

    fn listed(&self, lane: LaneIndex) -> bool {
        self.lanes[..usize::from(self.len)].contains(&lane)
    }

    /// The listed lanes (all of them when complete).
    pub fn iter(&self) -> impl Iterator<Item = LaneIndex> + '_ {
        self.lanes[..usize::from(self.len)].iter().copied()
    }

    /// Number of listed lanes.
    #[must_use]
    pub fn len(&self) -> usize {
        usize::from(self.len)
    }

    /// Whether no lane is listed (and the set is complete).
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.len == 0 && self.complete
    }

    /// Whether the listed lanes are all the possible ones (false: any lane is possible).
    #[must_use]
    pub fn is_complete(&self) -> bool {
        self.complete
    }

    /// Whether `lane` may be in the set.
    #[must_use]
    pub fn may_contain(&self, lane: LaneIndex) -> bool {
        !self.complete || self.listed(lane)
    }

    /// Whether the set is certainly `{lane}`.
    #[must_use]
    pub fn is_only(&self, lane: LaneIndex) -> bool {
        self.complete && self.len == 1 && self.lanes[0] == lane
    }
}

/// Which trajectories a decision test over the boxes speaks of.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Quantifier {
    /// Some trajectory: whether the decision may be taken.
    Some,
    /// Every trajectory: whether the decision is surely taken.
    Every,
}

/// The target lanes an interval vehicle may follow, each with the offset of its route (routes
/// only ever lose their first step, so one base route and an offset give each branch's route).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Modes {
    items: [(LaneIndex, u8); SET_CAPACITY],
    len: u8,
    pub(crate) complete: bool,
}

impl Modes {
    /// The empty (complete) set.
    pub(crate) const EMPTY: Self =
        Self { items: [(LaneIndex { road: 0, id: 0 }, 0); SET_CAPACITY], len: 0, complete: true };

    pub(crate) fn one(lane: LaneIndex, offset: u8) -> Self {
        let mut m =
            Self { items: [(LaneIndex::default(), 0); SET_CAPACITY], len: 0, complete: true };
        m.insert(lane, offset);
        m
    }

    pub(crate) fn empty_like(&self) -> Self {
        Self { items: self.items, len: 0, complete: self.complete }
    }

    pub(crate) fn insert(&mut self, lane: LaneIndex, offset: u8) {
        if self.items[..usize::from(self.len)].contains(&(lane, offset)) {
            return;
        }
        if usize::from(self.len) == SET_CAPACITY {
            self.complete = false;
            return;
        }
        self.items[usize::from(self.len)] = (lane, offset);
        self.len += 1;
    }

    /// Removes an entry (a complete set stays complete: the entry is no one's mode).
    pub(crate) fn remove(&mut self, lane: LaneIndex, offset: u8) {
        let n = usize::from(self.len);
        if let Some(k) = self.items[..n].iter().position(|&e| e == (lane, offset)) {
            self.items.copy_within(k + 1..n, k);
            self.len -= 1;
        }
    }

    /// Whether `(lane, offset)` is listed.
    pub(crate) fn contains(&self, lane: LaneIndex, offset: u8) -> bool {
        self.iter().any(|&e| e == (lane, offset))
    }

    pub(crate) fn union(&mut self, other: &Self) {
        self.complete &= other.complete;
        for &(l, o) in other.iter() {
            self.insert(l, o);
        }
    }

    pub(crate) fn iter(&self) -> std::slice::Iter<'_, (LaneIndex, u8)> {
        self.items[..usize::from(self.len)].iter()
    }

    /// The target lanes as a set.
    pub(crate) fn lanes(&self) -> LaneSet {
        let mut s = LaneSet::EMPTY;
        for &(l, _) in self.iter() {
            s.insert(l);
        }
        if !self.complete {
            s.forget();
        }
        s
    }
}

/// The lane-change timers some trajectories of a vehicle may have: a few disjoint-ish
/// intervals (trajectories that reset at different frames have different timers; one interval
/// for all would keep MOBIL possibly running every frame once any reset may have happened).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Timers {
    items: [[f64; 2]; TIMER_CAPACITY],
    len: u8,
}

const TIMER_CAPACITY: usize = 4;

impl Timers {
    pub(crate) fn one(t: f64) -> Self {
        Self { items: [[t, t]; TIMER_CAPACITY], len: 1 }
    }

    fn items(&self) -> &[[f64; 2]] {
        &self.items[..usize::from(self.len)]
    }

    /// Whether some trajectory's timer may exceed `delay`.
    pub(crate) fn may_exceed(&self, delay: f64) -> bool {
        self.items().iter().any(|t| t[1] > delay)
    }

    /// Whether every trajectory's timer exceeds `delay` (`do_every` fires for all).
    pub(crate) fn must_exceed(&self, delay: f64) -> bool {
        self.items().iter().all(|t| t[0] > delay)
    }

    /// Adds an interval of timers (merging the two closest intervals when full).
    pub(crate) fn add(&mut self, t: [f64; 2]) {
        if self.items().iter().any(|u| u[0] <= t[0] && t[1] <= u[1]) {
            return;
        }
        if usize::from(self.len) == TIMER_CAPACITY {
            // Merge the pair whose hull is the narrowest (a superset).
            let n = TIMER_CAPACITY;
            let mut best = (0, 1, f64::INFINITY);
            for a in 0..n {
                for b in a + 1..n {
                    let (x, y) = (self.items[a], self.items[b]);
                    let w = x[1].max(y[1]) - x[0].min(y[0]);
                    if w < best.2 {
                        best = (a, b, w);
                    }
                }
            }
            let (a, b, _) = best;
            let (x, y) = (self.items[a], self.items[b]);
            self.items[a] = [x[0].min(y[0]), x[1].max(y[1])];
            self.items[b] = self.items[n - 1];
            self.len -= 1;
        }
        self.items[usize::from(self.len)] = t;
        self.len += 1;
    }

    /// The timers after a possible MOBIL run: trajectories whose timer exceeds `delay` may
    /// reset it to 0; when `sure`, every trajectory runs it, so those timers do.
    pub(crate) fn reset(&mut self, delay: f64, sure: bool) {
        if !self.may_exceed(delay) {
            return;
        }
        let old = *self;
        self.len = 0;
        for &t in old.items() {
            // Kept: timers that cannot reset, and all of them when the reset is not sure.
            if t[1] <= delay || !sure {
                self.add(t);
            } else if t[0] <= delay {
                // Timers at most `delay` do not reset.
                self.add([t[0], delay]);
            }
        }
        self.add([0.0, 0.0]);
    }

    /// Every timer one frame on (the same float addition as the point code, which is
    /// monotone, so the interval ends stay enclosures).
    pub(crate) fn advance(&mut self, dt: f64) {
        let n = usize::from(self.len);
        for t in &mut self.items[..n] {
            *t = [t[0] + dt, t[1] + dt];
        }
    }

    /// The union with `other`.
    pub(crate) fn union(&mut self, other: &Self) {
        for &t in other.items() {
            self.add(t);
        }
    }
}

/// What the decisions of one vehicle can see of another: its box, its possible current and
/// target lanes, its target speed.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Agent {
    /// Its index in the scene (the key of its memoised local coordinates).
    pub(crate) id: u16,
    pub(crate) bx: SoundBox,
    pub(crate) lanes: LaneSet,
    pub(crate) targets: LaneSet,
    pub(crate) target_speed: f64,
    /// Its carried local coordinates on its own lane, when it has them (tighter than the box
    /// on other lanes too, see [`local::coordinates_on`]).
    pub(crate) local: Option<Local>,
}

/// Vehicles that may be the front (or rear) neighbour on a lane: indices into the scene, and
/// whether there may be none. Incomplete when too many are possible.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Cands {
    items: [u16; SET_CAPACITY],
    len: u8,
    pub(crate) none: bool,
    pub(crate) complete: bool,
}

impl Agent {
    /// A filler for buffers.
    pub(crate) const PLACEHOLDER: Self = Self {
        id: 0,
        bx: SoundBox {
            x: Interval::ZERO,
            y: Interval::ZERO,
            heading: Interval::ZERO,
            speed: Interval::ZERO,
        },
        lanes: LaneSet::EMPTY,
        targets: LaneSet::EMPTY,
        target_speed: 0.0,
        local: None,
    };
}

impl Cands {
    const EMPTY: Self = Self { items: [0; SET_CAPACITY], len: 0, none: true, complete: true };

    fn push(&mut self, j: usize) {
        if usize::from(self.len) == SET_CAPACITY {
            self.complete = false;
            return;
        }
        self.items[usize::from(self.len)] = j as u16;
        self.len += 1;
    }

    /// The possible neighbours, `None` standing for "no neighbour".
    pub(crate) fn options(&self) -> impl Iterator<Item = Option<usize>> + Clone + '_ {
        self.items[..usize::from(self.len)]
            .iter()
            .map(|&j| Some(usize::from(j)))
            .chain(self.none.then_some(None))
    }
}

/// The scene as the decisions of one frame see it.
pub(crate) struct View<'a> {
    pub(crate) net: &'a RoadNetwork,
    pub(crate) profile: Profile,
    pub(crate) agents: &'a [Agent],
    pub(crate) memo: &'a std::cell::RefCell<Memo>,
}

const MEMO_SLOTS: usize = 64;
const MEMO_EMPTY: u64 = u64::MAX;

/// The local coordinates of the agents' boxes on lanes, memoised for one decision phase (the
/// boxes do not move while vehicles decide): a small open-addressing table.
pub(crate) struct Memo {
    keys: [u64; MEMO_SLOTS],
    values: [(Interval, Interval); MEMO_SLOTS],
}

impl Memo {
    pub(crate) fn new() -> Self {
        Self {
            keys: [MEMO_EMPTY; MEMO_SLOTS],
            values: [(Interval::ZERO, Interval::ZERO); MEMO_SLOTS],
        }
    }

    fn key(agent: u16, lane: LaneIndex) -> u64 {
        (u64::from(agent) << 32) | (u64::from(lane.road) << 16) | u64::from(lane.id)
    }

    fn slot(key: u64) -> usize {
        (key.wrapping_mul(0x9E37_79B9_7F4A_7C15) >> 58) as usize
    }

    /// Records `(s, r)` of `agent` on `lane` (a tighter enclosure than the box's, say).
    pub(crate) fn seed(&mut self, agent: u16, lane: LaneIndex, sr: (Interval, Interval)) {
        let key = Self::key(agent, lane);
        let mut at = Self::slot(key);
        for _ in 0..MEMO_SLOTS {
            if self.keys[at] == MEMO_EMPTY || self.keys[at] == key {
                self.keys[at] = key;
                self.values[at] = sr;
                return;
            }
            at = (at + 1) % MEMO_SLOTS;
        }
    }

    fn get(&self, key: u64) -> Option<(Interval, Interval)> {
        let mut at = Self::slot(key);
        for _ in 0..8 {
            if self.keys[at] == key {
                return Some(self.values[at]);
            }
            if self.keys[at] == MEMO_EMPTY {
                return None;
            }
            at = (at + 1) % MEMO_SLOTS;
        }
        None
    }
}

/// Encloses the closest-lane metric of the profile over the box: the L1 lane distance, plus
/// the heading difference in 1.12.1.
pub(crate) fn lane_metric(
    lane: &Lane,
    (s, r): (Interval, Interval),
    b: &SoundBox,
    profile: Profile,
) -> Interval {
    let d = l1(lane, s, r);
    match profile {
        Profile::V2018 => d,
        Profile::V1_12 => d + geometry::wrap(b.heading - geometry::heading_at(lane, s)).abs(),
    }
}

/// The L1 lane distance `|r| + max(s − length, 0) + max(−s, 0)`.
fn l1(lane: &Lane, s: Interval, r: Interval) -> Interval {
    r.abs() + (s - lane.length()).max(Interval::ZERO) + (-s).max(Interval::ZERO)
}

/// Squared distance between a position box and an axis-aligned box `[x0, y0, x1, y1]`.
fn box_gap2(p: &PosBox, b: [f64; 4]) -> f64 {
    let dx = (b[0] - p.x.hi()).max(p.x.lo() - b[2]).max(0.0);
    let dy = (b[1] - p.y.hi()).max(p.y.lo() - b[3]).max(0.0);
    dx * dx + dy * dy
}

/// Every lane that may be the closest lane (`RoadNetwork::closest_lane`: the first minimum of
/// the profile's metric over every lane) of some point of the box: the lanes whose metric's
/// lower bound does not exceed the smallest upper bound. `hint` only speeds the search up.
pub(crate) fn closest_lanes(
    net: &RoadNetwork,
    b: &SoundBox,
    profile: Profile,
    hint: &LaneSet,
    carried: Option<(LaneIndex, (Interval, Interval))>,
) -> LaneSet {
    let p = b.position();
    // Local coordinates: the carried (tighter) ones on their lane, else the box's.
    let local = |l: LaneIndex| match carried {
        Some((c, sr)) if c == l => sr,
        _ => geometry::local_coordinates(net.lane(l), p),
    };
    let mut known = [(LaneIndex::default(), Interval::ZERO); SET_CAPACITY];
    let mut n_known = 0;
    let mut best = f64::INFINITY;
    for l in hint.iter() {
        let m = lane_metric(net.lane(l), local(l), b, profile);
        known[n_known] = (l, m);
        n_known += 1;
        best = best.min(m.hi());
    }
    let mut found = [(LaneIndex::default(), 0.0f64); 2 * SET_CAPACITY];
    let mut n = 0;
    let mut overflow = false;
    // Lanes beyond `best` of the whole box are pruned below; the spatial index drops most of
    // them at once (it lists a superset of the lanes the pruning test keeps).
    let (lo, hi) = (glam::DVec2::new(p.x.lo(), p.y.lo()), glam::DVec2::new(p.x.hi(), p.y.hi()));
    for (l, pb) in net.candidates_near_box(lo, hi, best * (1.0 + PRUNE_PAD) + PRUNE_PAD) {
        let lane = net.lane(l);
        let m = if let Some(&(_, m)) = known[..n_known].iter().find(|k| k.0 == l) {
            m
        } else {
            // The metric is at least the distance to the centre line's bounding box over the
            // shape's factor (`Lane::prune_box`), with a relative margin against rounding.
            let gap2 = box_gap2(&p, [pb[0], pb[1], pb[2], pb[3]]);
            if gap2 > best * best * pb[4] * (1.0 + PRUNE_PAD) + PRUNE_PAD {
                continue;
            }
            // The metric is at least |r| (cheap on circular lanes: no polar angle).
            if geometry::lateral_gap(lane, p) > best {
                continue;
            }
            lane_metric(lane, local(l), b, profile)
        };
        best = best.min(m.hi());
        if m.lo() <= best {
            if n == found.len() {
                overflow = true;
            } else {
                found[n] = (l, m.lo());
                n += 1;
            }
        }
    }
    let mut out = LaneSet::EMPTY;
    for &(l, lo) in &found[..n] {
        if lo <= best {
            out.insert(l);
        }
    }
    if overflow || out.is_empty() {
        out.forget();
    }
    out
}

/// Every outcome `(lane, route offset)` of `RoadNetwork::next_lane` from `current` with
/// `route` for some point of the box (and any random draw): added to `out`. Returns whether
/// the point code draws from the scene's random stream there (2018, no route step ahead).
pub(crate) fn next_lanes(
    net: &RoadNetwork,
    current: LaneIndex,
    mut route: Route,
    b: &SoundBox,
    profile: Profile,
    out: &mut Modes,
) -> bool {
    let to = net.road_nodes(current.road).1;
    let next = net.route_step(current, &mut route);
    let offset = route.offset();
    let successors = net.outgoing(to);
    let current_count = net.lane_count(current.road);
    // The ids of `road` whose L1 distance to the position box may be the smallest.
    let closest_ids = |road: u16, p: PosBox, ids: &mut [bool; 64]| {
        let count = net.lane_count(road).min(64);
        let mut d = [Interval::ENTIRE; 64];
        let mut best = f64::INFINITY;
        for (id, d) in d.iter_mut().enumerate().take(count) {
            let lane = net.lane(LaneIndex { road, id: id as u16 });
            let (s, r) = geometry::local_coordinates(lane, p);
            *d = l1(lane, s, r);
            best = best.min(d.hi());
        }
        for id in 0..count {
            ids[id] = d[id].lo() <= best;
        }
        count
    };
    match profile {
        Profile::V2018 => {
            let mut roads = [0u16; 64];
            let n_roads = match next {
                Some((road, _)) => {
                    roads[0] = road;
                    1
                }
                None if successors.is_empty() => {
                    out.insert(current, offset);
                    return false;
                }
                None => {
                    // A random draw: every successor.
                    let n = successors.len().min(64);
                    roads[..n].copy_from_slice(&successors[..n]);
                    if successors.len() > 64 {
                        out.complete = false;
                    }
                    n
                }
            };
            for &road in &roads[..n_roads] {
                if net.lane_count(road) > 64 {
                    out.complete = false;
                }
                if net.lane_count(road) == current_count {
                    out.insert(LaneIndex { road, id: current.id }, offset);
                } else {
                    let mut ids = [false; 64];
                    let count = closest_ids(road, b.position(), &mut ids);
                    for (id, _) in ids.iter().enumerate().take(count).filter(|x| *x.1) {
                        out.insert(LaneIndex { road, id: id as u16 }, offset);
                    }
                }
            }
            next.is_none()
        }
        Profile::V1_12 => {
            let lane = net.lane(current);
            let (s, _) = geometry::local_coordinates(lane, b.position());
            let Some(projected) = position(lane, s) else {
                out.complete = false;
                return false;
            };
            // (road, id, distance) of `pick` for one road: every id it may pick.
            let mut picks = [(0u16, 0u16, Interval::ENTIRE); 64];
            let mut n_picks = 0;
            let mut pick = |road: u16, given: Option<u16>| {
                let mut push = |id: u16| {
                    if n_picks < picks.len() {
                        let l = net.lane(LaneIndex { road, id });
                        let (s, r) = geometry::local_coordinates(l, projected);
                        picks[n_picks] = (road, id, l1(l, s, r));
                        n_picks += 1;
                    }
                };
                if net.lane_count(road) > 64 {
                    out.complete = false;
                }
                if net.lane_count(road) == current_count {
                    push(given.unwrap_or(current.id));
                } else {
                    let mut ids = [false; 64];
                    let count = closest_ids(road, projected, &mut ids);
                    for (id, _) in ids.iter().enumerate().take(count).filter(|x| *x.1) {
                        push(id as u16);
                    }
                }
            };
            match next {
                Some((road, given)) => pick(road, given),
                None if successors.is_empty() => {
                    out.insert(current, offset);
                    return false;
                }
                None => {
                    for &road in successors {
                        pick(road, None);
                    }
                }
            }
            if n_picks == picks.len() {
                out.complete = false;
            }
            let picks = &picks[..n_picks];
            // With a route step every pick is possible; without one, the (road, id) whose
            // distance may be the smallest.
            let best = picks.iter().map(|p| p.2.hi()).fold(f64::INFINITY, f64::min);
            for &(road, id, d) in picks {
                if next.is_some() || d.lo() <= best {
                    out.insert(LaneIndex { road, id }, offset);
                }
            }
            false
        }
    }
}

/// Encloses `lane.position(s, 0)` over `s` (widened by 1e-9 m for the point code's rounding).
fn position(lane: &Lane, s: Interval) -> Option<PosBox> {
    let p = match *lane.shape() {
        crate::lane::Shape::Straight { start, .. } => {
            let (dir, _, _) = lane.segment();
            PosBox { x: s * dir.x + start.x, y: s * dir.y + start.y }
        }
        crate::lane::Shape::Sine { start, amplitude, pulsation, phase, .. } => {
            let (dir, lat, _) = lane.segment();
            let r = (s * pulsation + phase).sin() * amplitude;
            PosBox { x: s * dir.x + r * lat.x + start.x, y: s * dir.y + r * lat.y + start.y }
        }
        crate::lane::Shape::Circular { .. } => super::local::position_box(lane, s, Interval::ZERO)?,
    };
    Some(PosBox { x: p.x.inflate(PRUNE_PAD).ok()?, y: p.y.inflate(PRUNE_PAD).ok()? })
}

impl<'a> View<'a> {
    /// Encloses `lane.local_coordinates` over agent `a`'s box, cut by its carried coordinates
    /// (memoised).
    pub(crate) fn local(&self, a: &Agent, lane: LaneIndex) -> (Interval, Interval) {
        let key = Memo::key(a.id, lane);
        if let Some(v) = self.memo.borrow().get(key) {
            return v;
        }
        let to = self.net.lane(lane);
        let (mut s, mut r) = geometry::local_coordinates(to, a.bx.position());
        let carried = a
            .local
            .filter(|c| c.lane != lane)
            .and_then(|c| local::coordinates_on(self.net.lane(c.lane), &c, to, a.bx.position()));
        if let Some((cs, cr)) = carried {
            // Both enclose the same coordinates.
            s = s.intersect(cs).unwrap_or(s);
            r = r.intersect(cr).unwrap_or(r);
        }
        self.memo.borrow_mut().seed(a.id, lane, (s, r));
        (s, r)
    }

    /// `neighbour_vehicles(me, lane)` over the boxes: the vehicles that may be the front (the
    /// smallest `s ≥ s_me` among the vehicles on the lane) and the rear (the largest
    /// `s < s_me`). `s_me` encloses the decider's own coordinate on the lane.
    pub(crate) fn neighbours(
        &self,
        me: usize,
        s_me: Interval,
        lane_ix: LaneIndex,
    ) -> (Cands, Cands) {
        let lane = self.net.lane(lane_ix);
        let margin = match self.profile {
            Profile::V1_12 => 1.0,
            Profile::V2018 => 0.0,
        };
        let lane_end = self.net.road_nodes(lane_ix.road).1;
        let bbox = lane.on_lane_box(margin);
        let half = lane.width() / 2.0 + margin;
        // Possible candidates: (index, s interval, certainly on the lane).
        let mut possible = [(0usize, Interval::ZERO, false); 4 * SET_CAPACITY];
        let mut n = 0;
        let (mut front, mut rear) = (Cands::EMPTY, Cands::EMPTY);
        for (j, a) in self.agents.iter().enumerate() {
            if j == me {
                continue;
            }
            let mut filter_certain = true;
            if self.profile == Profile::V2018 {
                let passes = |l: LaneIndex| {
                    l == lane_ix
                        || (l.id == lane_ix.id && self.net.road_nodes(l.road).0 == lane_end)
                };
                if a.lanes.is_complete() {
                    let count = a.lanes.iter().filter(|&l| passes(l)).count();
                    if count == 0 {
                        continue;
                    }
                    filter_certain = count == a.lanes.len();
                } else {
                    filter_certain = false;
                }
            }
            let p = a.bx.position();
            if box_gap2(&p, bbox) > 0.0 {
                continue;
            }
            let inside = bbox[0] <= p.x.lo()
                && p.x.hi() <= bbox[2]
                && bbox[1] <= p.y.lo()
                && p.y.hi() <= bbox[3];
            let (s, r) = self.local(a, lane_ix);
            let len = lane.length();
            let may = r.mig() <= half && s.hi() >= -VEHICLE_LENGTH && s.lo() < len + VEHICLE_LENGTH;
            if !may {
                continue;
            }
            let sure = filter_certain
                && inside
                && r.mag() <= half
                && s.lo() >= -VEHICLE_LENGTH
                && s.hi() < len + VEHICLE_LENGTH;
            if n == possible.len() {
                front.complete = false;
                rear.complete = false;
                continue;
            }
            possible[n] = (j, s, sure);
            n += 1;
        }
        let possible = &possible[..n];
        // The nearest vehicle certainly on the lane and certainly ahead (behind) bounds where
        // the front (rear) can be.
        let mut nearest_ahead = f64::INFINITY;
        let mut nearest_behind = f64::NEG_INFINITY;
        for &(_, s, sure) in possible {
            if sure && s.lo() >= s_me.hi() {
                nearest_ahead = nearest_ahead.min(s.hi());
            }
            if sure && s.hi() < s_me.lo() {
                nearest_behind = nearest_behind.max(s.lo());
            }
        }
        front.none = nearest_ahead == f64::INFINITY;
        rear.none = nearest_behind == f64::NEG_INFINITY;
        for &(j, s, _) in possible {
            if s.hi() >= s_me.lo() && s.lo() <= nearest_ahead {
                front.push(j);
            }
            if s.lo() < s_me.hi() && s.hi() >= nearest_behind {
                rear.push(j);
            }
        }
        (front, rear)
    }

    /// The caller's (θ, constants) linear longitudinal law applied to `ego` behind `front`,
    /// with the distance measured on `ego`'s current lanes (`None` ego: 0, as the point code).
    pub(crate) fn law(
        &self,
        theta: &ThetaBox,
        params: &DriverParams,
        ego: Option<&Agent>,
        front: Option<&Agent>,
    ) -> Interval {
        let Some(ego) = ego else { return Interval::ZERO };
        let Some(front) = front else {
            return sound::acceleration(
                &ego.bx,
                Interval::ZERO,
                ego.target_speed,
                None,
                theta,
                params,
                self.profile,
            );
        };
        if !ego.lanes.is_complete() {
            return Interval::ENTIRE;
        }
        let mut out: Option<Interval> = None;
        for l in ego.lanes.iter() {
            let s_ego = self.local(ego, l).0;
            let s_front = self.local(front, l).0;
            let a = sound::acceleration(
                &ego.bx,
                s_ego,
                ego.target_speed,
                Some((&front.bx, s_front)),
                theta,
                params,
                self.profile,
            );
            out = Some(out.map_or(a, |o| o.hull(a)));
        }
        out.unwrap_or(Interval::ENTIRE)
    }

    /// Hull of [`View::law`] over the candidate egos and fronts (`None`: no vehicle).
    pub(crate) fn law_over(
        &self,
        theta: &ThetaBox,
        params: &DriverParams,
        egos: &[Option<&Agent>],
        fronts: &[Option<&Agent>],
    ) -> Interval {
        hull_pairs(egos, fronts, |e, f| self.law(theta, params, e, f))
    }

    /// The agents of a candidate set (`None`: no neighbour), in a small buffer.
    pub(crate) fn options(&self, c: &Cands) -> ([Option<&'a Agent>; SET_CAPACITY + 1], usize) {
        let mut out = [None; SET_CAPACITY + 1];
        let mut n = 0;
        for (slot, j) in out.iter_mut().zip(c.options()) {
            *slot = j.map(|j| &self.agents[j]);
            n += 1;
        }
        (out, n)
    }

    /// IDM's desired gap d* (the caller's constants) of `ego` behind `front`.
    fn desired_gap(&self, p: &DriverParams, ego: &SoundBox, front: &SoundBox) -> Interval {
        let ab = -p.comfort_acc_max * p.comfort_acc_min;
        let (d0, dv) = match self.profile {
            Profile::V1_12 => {
                let ((se, ce), (sf, cf)) = (ego.heading.sin_cos(), front.heading.sin_cos());
                let rx = ego.speed * ce - front.speed * cf;
                let ry = ego.speed * se - front.speed * sf;
                (p.distance_wanted, rx * ce + ry * se)
            }
            Profile::V2018 => {
                (p.distance_wanted + LENGTH / 2.0 + LENGTH / 2.0, ego.speed - front.speed)
            }
        };
        let half = 2.0 * ab.sqrt();
        let gap = (ego.speed * dv / half).unwrap_or(Interval::ENTIRE);
        ego.speed * p.time_wanted + d0 + gap
    }

    /// Whether the lane-change abort rule may send vehicle `me` (on lane `lane`, heading to
    /// `target` on the same road) back to its lane: some other vehicle may be heading to
    /// `target` from another lane, within the desired gap ahead.
    pub(crate) fn may_abort(
        &self,
        me: usize,
        lane: LaneIndex,
        target: LaneIndex,
        params: &DriverParams,
    ) -> bool {
        let mine = &self.agents[me];
        let s_me = self.local(mine, lane).0;
        for (j, u) in self.agents.iter().enumerate() {
            if j == me || u.lanes.is_only(target) || !u.targets.may_contain(target) {
                continue;
            }
            let d = self.local(u, lane).0 - s_me;
            let d_star = self.desired_gap(params, &mine.bx, &u.bx);
            if d.hi() > 0.0 && d.lo() < d_star.hi() {
                return true;
            }
        }
        false
    }

    /// MOBIL's test of vehicle `me` (on `lane`, which is its target, θ and constants given)
    /// towards `side`, over the boxes: with [`Quantifier::Some`], whether it may pass for some
    /// point of the boxes and some θ; with [`Quantifier::Every`], whether it passes for every
    /// one (each comparison must then hold at the far end of its interval, padded for
    /// rounding; false when unknown). `preferred` is the route's lane preference (as the point
    /// code filters it) and the ids the target may have when the test runs (the lane itself,
    /// and for the second side the first side if that may have been taken).
    pub(crate) fn mobil(
        &self,
        me: usize,
        (lane, side): (LaneIndex, LaneIndex),
        theta: &ThetaBox,
        params: &DriverParams,
        preferred: Option<(u16, &[u16])>,
        quantifier: Quantifier,
    ) -> bool {
        let sure = quantifier == Quantifier::Every;
        // Whether `x ≥ min` holds for every (some) value of `x`. 1e-9 m/s² covers the float
        // rounding of the laws and of the sums, which the differences of real values (the
        // MOBIL gain below) do not see.
        let passes = |x: Interval, min: f64| {
            if sure { x.lo() - PRUNE_PAD >= min } else { x.hi() + PRUNE_PAD >= min }
        };
        let b = params.lane_change_max_braking_imposed;
        let mut mine = self.agents[me];
        mine.lanes = LaneSet::one(lane);
        let s_side = self.local(&mine, side).0;
        let (nf, nr) = self.neighbours(me, s_side, side);
        if !(nf.complete && nr.complete) {
            return !sure;
        }
        let me_only = [Some(&mine)];
        let (nf_buf, nr_buf) = (self.options(&nf), self.options(&nr));
        let (nfs, nrs) = (&nf_buf.0[..nf_buf.1], &nr_buf.0[..nr_buf.1]);
        let new_rear_pred = self.law_over(theta, params, nrs, &me_only);
        if !passes(new_rear_pred, -b) {
            return false;
        }
        if let Some((route_id, targets)) = preferred {
            // Towards the route's lane only: sign(side − target) = sign(route − target).
            let sign = |x: i64| x.signum();
            let toward = |&t: &u16| {
                let t = i64::from(t);
                sign(i64::from(side.id) - t) == sign(i64::from(route_id) - t)
            };
            let toward = if sure { targets.iter().all(toward) } else { targets.iter().any(toward) };
            let self_pred = self.law_over(theta, params, &me_only, nfs);
            return toward && passes(self_pred, -b);
        }
        let s_lane = self.local(&mine, lane).0;
        let (of, or) = self.neighbours(me, s_lane, lane);
        if !(of.complete && or.complete) {
            return !sure;
        }
        let (of_buf, or_buf) = (self.options(&of), self.options(&or));
        let (ofs, ors) = (&of_buf.0[..of_buf.1], &or_buf.0[..or_buf.1]);
        // Each difference compares one ego behind two fronts: the target-speed term cancels,
        // and only the front terms (θ_a1·Δdv + θ_a2·Δdp) remain.
        let delta =
            |egos: &[Option<&Agent>], firsts: &[Option<&Agent>], seconds: &[Option<&Agent>]| {
                hull_pairs(egos, firsts, |e, f1| {
                    hull_pairs(&[None], seconds, |_, f2| self.law_delta(theta, params, e, f1, f2))
                })
            };
        // self_pred − self_a, new_rear_pred − new_rear_a, old_rear_pred − old_rear_a.
        let d_self = delta(&me_only, nfs, ofs);
        let d_new = delta(nrs, &me_only, nfs);
        let d_old = delta(ors, ofs, &me_only);
        let jerk = d_self + (d_new + d_old) * params.politeness;
        passes(jerk, params.lane_change_min_acc_gain)
    }

    /// `law(ego, f1) − law(ego, f2)` of one ego behind two fronts (`None`: no front), over the
    /// ego's lanes: `θ_a1·(dv₁ − dv₂) + θ_a2·(dp₁ − dp₂)`, the target-speed term cancelling.
    fn law_delta(
        &self,
        theta: &ThetaBox,
        params: &DriverParams,
        ego: Option<&Agent>,
        f1: Option<&Agent>,
        f2: Option<&Agent>,
    ) -> Interval {
        let Some(ego) = ego else { return Interval::ZERO };
        // The same front twice (or none twice): the point code makes the same call twice, so
        // the difference of its floats is exactly 0 (two interval evaluations would not cancel).
        if f1.map(|f| f.id) == f2.map(|f| f.id) {
            return Interval::ZERO;
        }
        if !ego.lanes.is_complete() {
            return Interval::ENTIRE;
        }
        let mut out: Option<Interval> = None;
        for l in ego.lanes.iter() {
            let (dv1, dp1) = self.front_terms(params, ego, l, f1);
            let (dv2, dp2) = self.front_terms(params, ego, l, f2);
            let d = theta.a[1] * (dv1 - dv2) + theta.a[2] * (dp1 - dp2);
            out = Some(out.map_or(d, |o| o.hull(d)));
        }
        out.unwrap_or(Interval::ENTIRE)
    }

    /// The front terms `(dv, dp)` of the linear law of `ego` behind `front` on lane `l`
    /// (`(0, 0)` without a front), as the point code computes them.
    fn front_terms(
        &self,
        params: &DriverParams,
        ego: &Agent,
        l: LaneIndex,
        front: Option<&Agent>,
    ) -> (Interval, Interval) {
        let Some(f) = front else { return (Interval::ZERO, Interval::ZERO) };
        let (s_ego, s_front) = (self.local(ego, l).0, self.local(f, l).0);
        sound::front_terms(&ego.bx, s_ego, (&f.bx, s_front), params, self.profile)
    }
}

/// The hull of `f` over every pair of `a × b` (`ENTIRE` if one is empty).
fn hull_pairs(
    a: &[Option<&Agent>],
    b: &[Option<&Agent>],
    f: impl Fn(Option<&Agent>, Option<&Agent>) -> Interval,
) -> Interval {
    let mut out: Option<Interval> = None;
    for &x in a {
        for &y in b {
            let v = f(x, y);
            out = Some(out.map_or(v, |o| o.hull(v)));
        }
    }
    out.unwrap_or(Interval::ENTIRE)
}

/// Whether a side lane may be reachable from some point of the box (`is_reachable_from`:
/// not forbidden, |r| ≤ 2w, 0 ≤ s < length + 5).
pub(crate) fn may_reach(lane: &Lane, b: &SoundBox) -> bool {
    if lane.forbidden() {
        return false;
    }
    let (s, r) = geometry::local_coordinates(lane, b.position());
    r.mig() <= 2.0 * lane.width() && s.hi() >= 0.0 && s.lo() < lane.length() + VEHICLE_LENGTH
}

/// Whether a side lane is reachable from every point of the box (the test of
/// [`may_reach`] holding over the whole enclosure of the local coordinates).
pub(crate) fn must_reach(lane: &Lane, b: &SoundBox) -> bool {
    if lane.forbidden() {
        return false;
    }
    let (s, r) = geometry::local_coordinates(lane, b.position());
    r.mag() <= 2.0 * lane.width() && s.lo() >= 0.0 && s.hi() < lane.length() + VEHICLE_LENGTH
}

#[cfg(test)]
mod tests {
    use proptest::prelude::*;

    use super::*;

    impl Timers {
        fn contains(&self, t: f64) -> bool {
            self.items().iter().any(|u| u[0] <= t && t <= u[1])
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 2000, ..ProptestConfig::default() })]

        /// Trajectories that run MOBIL (reset when their timer exceeds the delay) or not, frame
        /// after frame: every trajectory's timer stays in the timer set.
        #[test]
        fn timers_enclose_every_trajectory(
            start in 0.0..1.0f64,
            runs in proptest::collection::vec(proptest::collection::vec(any::<bool>(), 6), 1..60),
        ) {
            let (delay, dt) = (1.0, 1.0 / 15.0);
            let mut timers = Timers::one(start);
            let mut ts = [start; 6];
            for frame in &runs {
                let sure = frame.iter().all(|&r| r);
                if frame.iter().any(|&r| r) {
                    timers.reset(delay, sure);
                }
                for (t, &run) in ts.iter_mut().zip(frame) {
                    if run && *t > delay {
                        *t = 0.0;
                    }
                    *t += dt;
                }
                timers.advance(dt);
                for &t in &ts {
                    prop_assert!(timers.contains(t), "{t} not in {timers:?}");
                }
            }
        }
    }

    #[test]
    fn a_sure_reset_leaves_only_the_timers_below_the_delay() {
        let mut t = Timers::one(0.5);
        t.add([1.2, 1.4]);
        t.reset(1.0, true);
        assert_eq!(t.items(), &[[0.5, 0.5], [0.0, 0.0]]);
        t.reset(1.0, false);
        assert_eq!(t.items(), &[[0.5, 0.5], [0.0, 0.0]]);
    }
}
