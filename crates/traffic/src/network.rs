//! The road network: a graph from node to node to a list of lanes, with highway-env's
//! insertion-order semantics (highway-env `road/road.py`, `RoadNetwork`), compact lane indices and compact routes.

use crate::lane::{PRUNE_PAD, ROUND_PAD};
use glam::DVec2;

use crate::{Lane, Profile, TrafficError};

/// A node of the road graph, by position in the network's node table.
pub type NodeId = u16;

/// A lane: road (by position in the network's road table) and lane id on that road.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub struct LaneIndex {
    /// Road id.
    pub road: u16,
    /// Lane id on the road (0 = first inserted, the left-most in highway-env's convention).
    pub id: u16,
}

/// One step of a route: a road and optionally a specific lane on it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct RouteStep {
    /// Road id.
    pub road: u16,
    /// Lane id, or `None` for "any lane of that road".
    pub lane: Option<u16>,
}

/// Routes hold at most this many steps (the longest roundabout route has 11).
pub const ROUTE_CAPACITY: usize = 14;

/// A compact, fixed-capacity route (a queue of road steps), `Copy` so that vehicles are.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct Route {
    steps: [RouteStep; ROUTE_CAPACITY],
    start: u8,
    end: u8,
}

impl Route {
    /// A route from steps.
    ///
    /// # Errors
    /// [`TrafficError::RouteTooLong`] beyond [`ROUTE_CAPACITY`] steps.
    pub fn new(steps: &[RouteStep]) -> Result<Self, TrafficError> {
        if steps.len() > ROUTE_CAPACITY {
            return Err(TrafficError::RouteTooLong { len: steps.len(), max: ROUTE_CAPACITY });
        }
        let mut route = Self::default();
        route.steps[..steps.len()].copy_from_slice(steps);
        route.end = steps.len() as u8;
        Ok(route)
    }

    /// Steps in order.
    #[must_use]
    pub fn steps(&self) -> &[RouteStep] {
        &self.steps[usize::from(self.start)..usize::from(self.end)]
    }

    /// Number of steps.
    #[must_use]
    pub fn len(&self) -> usize {
        usize::from(self.end - self.start)
    }

    /// Whether the route is empty (highway-env treats `None` and `[]` alike).
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.start == self.end
    }

    /// First step.
    #[must_use]
    pub fn first(&self) -> Option<RouteStep> {
        self.steps().first().copied()
    }

    /// How many steps have been popped from the front (see [`Route::at_offset`]).
    pub(crate) fn offset(&self) -> u8 {
        self.start
    }

    /// The route with its first `offset` steps popped (routes only lose steps at the front,
    /// so a base route and an offset name every later state).
    pub(crate) fn at_offset(&self, offset: u8) -> Self {
        let mut r = *self;
        r.start = offset.clamp(r.start, r.end);
        r
    }

    pub(crate) fn pop_front(&mut self) {
        if self.start < self.end {
            self.start += 1;
        }
    }

    /// Keeps the first `keep` steps and appends `step` (capacity permitting: the last step is
    /// overwritten when full, which cannot happen for `keep` < 3 used by the intersection rule).
    pub(crate) fn truncate_and_push(&mut self, keep: usize, step: RouteStep) {
        let len = self.len().min(keep);
        // Compact to the front first so that capacity is not lost to popped steps.
        let start = usize::from(self.start);
        self.steps.copy_within(start..start + len, 0);
        self.start = 0;
        let at = len.min(ROUTE_CAPACITY - 1);
        self.steps[at] = step;
        self.end = (at + 1) as u8;
    }
}

#[derive(Clone, Debug)]
struct Road {
    from: NodeId,
    to: NodeId,
    lanes: Vec<Lane>,
}

/// The road graph. Build with [`RoadNetwork::add_lane`]; share behind an `Arc`.
#[derive(Clone, Debug, Default)]
pub struct RoadNetwork {
    nodes: Vec<String>,
    roads: Vec<Road>,
    lane_total: usize,
    // Outgoing roads of each node in insertion order of their to-node.
    out: Vec<Vec<u16>>,
    // Nodes in order of their first use as a from-node (Python dict order of `graph`).
    from_order: Vec<NodeId>,
    // Every lane in graph iteration order (the closest-lane scan order), with a contiguous copy
    // of the lanes and of their pruning boxes in that order.
    scan: Vec<LaneIndex>,
    scan_lanes: Vec<Lane>,
    scan_boxes: Vec<[f64; 5]>,
    // Spatial index of the scan, built on first use.
    grid: std::sync::OnceLock<LaneGrid>,
}

/// A uniform grid over the network: each cell lists (in scan order) the lanes whose pruning
/// box lies within `reach · factor` of the cell, so a query whose cap is at most `reach` only
/// needs that list.
#[derive(Clone, Debug)]
struct LaneGrid {
    origin: DVec2,
    cell: f64,
    nx: usize,
    ny: usize,
    // `nx` and `ny` as floats (the conversion of a `usize` costs a dozen instructions).
    nx_f: f64,
    ny_f: f64,
    reach: f64,
    starts: Vec<u32>,
    items: Vec<Candidate>,
    // Every lane in scan order (the full scan, when the grid cannot answer).
    all: Vec<Candidate>,
    // Per cell, the start of its `FINE × FINE` sub-cells in `owners`, or `u32::MAX` for a cell
    // whose list is empty (no sub-cells stored).
    fine_starts: Vec<u32>,
    owners: Vec<Owner>,
}

/// Sub-cells per cell side of the grid's second level ([`Owner`]s); a power of two, so the
/// sub-cell coordinates `FINE · q` of a cell coordinate `q` are exact and truncate to `FINE`
/// times its cell index.
const FINE: usize = 8;

/// The lane that owns a sub-cell: every other lane's closest-lane metric, at every point of
/// the sub-cell, exceeds `clear` (at most the grid's reach, and 0 when no lane owns it).
#[derive(Clone, Copy, Debug)]
struct Owner {
    clear: f32,
    lane: LaneIndex,
    scan: u16,
}

/// The largest `f32` at most `x` (`x` ≥ 0 and finite, or +∞).
fn round_down(x: f64) -> f32 {
    let c = x as f32;
    if f64::from(c) > x { c.next_down() } else { c }
}

/// `max(a, b, 0)` for the pruning test, with plain comparisons (a NaN gives 0, as
/// `a.max(b).max(0.0)` does, so the test then keeps the lane either way).
#[inline]
fn box_gap(a: f64, b: f64) -> f64 {
    let m = if a > b { a } else { b };
    if m > 0.0 { m } else { 0.0 }
}

/// One lane of a candidate list: its pruning box, scan position and index, side by side.
#[derive(Clone, Copy, Debug)]
struct Candidate {
    bbox: [f64; 5],
    scan: u16,
    lane: LaneIndex,
}

impl LaneGrid {
    fn build(lanes: &[Lane], boxes: &[[f64; 5]], scan: &[LaneIndex]) -> Self {
        let candidate = |k: usize| Candidate { bbox: boxes[k], scan: k as u16, lane: scan[k] };
        let reach = 3.0;
        let mut lo = DVec2::splat(f64::INFINITY);
        let mut hi = DVec2::splat(f64::NEG_INFINITY);
        for b in boxes {
            lo = lo.min(DVec2::new(b[0], b[1]));
            hi = hi.max(DVec2::new(b[2], b[3]));
        }
        let origin = lo - DVec2::splat(2.0 * reach);
        let extent = hi + DVec2::splat(2.0 * reach) - origin;
        let cell = (extent.max_element() / 256.0).max(8.0);
        let nx = ((extent.x / cell).ceil() as usize).max(1);
        let ny = ((extent.y / cell).ceil() as usize).max(1);
        let mut starts = Vec::with_capacity(nx * ny + 1);
        let mut items = Vec::new();
        for j in 0..ny {
            for i in 0..nx {
                starts.push(items.len() as u32);
                let c0 = origin + DVec2::new(i as f64, j as f64) * cell;
                let c1 = c0 + DVec2::splat(cell);
                for (k, b) in boxes.iter().enumerate() {
                    let dx = (b[0] - c1.x).max(c0.x - b[2]).max(0.0);
                    let dy = (b[1] - c1.y).max(c0.y - b[3]).max(0.0);
                    // Keep with a relative margin so that rounding never drops a needed lane.
                    if dx * dx + dy * dy <= (reach * reach * b[4]) * (1.0 + PRUNE_PAD) + PRUNE_PAD {
                        items.push(candidate(k));
                    }
                }
            }
        }
        starts.push(items.len() as u32);
        let all = (0..boxes.len()).map(candidate).collect();
        let mut grid = Self {
            origin,
            cell,
            nx,
            ny,
            nx_f: nx as f64,
            ny_f: ny as f64,
            reach,
            starts,
            items,
            all,
            fine_starts: Vec::new(),
            owners: Vec::new(),
        };
        grid.build_owners(lanes);
        grid
    }

    /// The second level: for each sub-cell of a cell with candidates, the lane of the cell's
    /// list with the smallest metric lower bound over the sub-cell, and the smallest bound of
    /// every other lane as its clearance (lanes off the list are beyond the reach there).
    fn build_owners(&mut self, lanes: &[Lane]) {
        let sub = self.cell / FINE as f64;
        // Points whose computed cell coordinates fall in a sub-cell lie within this of it.
        let slack = 1e-9
            * (1.0 + self.origin.abs().max_element() + self.cell * self.nx.max(self.ny) as f64);
        let mut fine_starts = Vec::with_capacity(self.nx * self.ny);
        let mut owners = Vec::new();
        for j in 0..self.ny {
            for i in 0..self.nx {
                let c = j * self.nx + i;
                let list = &self.items[self.starts[c] as usize..self.starts[c + 1] as usize];
                if list.is_empty() {
                    fine_starts.push(u32::MAX);
                    continue;
                }
                fine_starts.push(owners.len() as u32);
                for fj in 0..FINE {
                    for fi in 0..FINE {
                        let at = DVec2::new((i * FINE + fi) as f64, (j * FINE + fj) as f64);
                        let lo = self.origin + at * sub - DVec2::splat(slack);
                        let hi = self.origin + (at + DVec2::ONE) * sub + DVec2::splat(slack);
                        let mut best: (f64, Option<&Candidate>) = (f64::INFINITY, None);
                        let mut second = f64::INFINITY;
                        for cand in list {
                            let b = lanes[usize::from(cand.scan)].metric_lower_bound_over(lo, hi);
                            if b < best.0 {
                                second = best.0;
                                best = (b, Some(cand));
                            } else if b < second {
                                second = b;
                            }
                        }
                        owners.push(match best.1 {
                            Some(c) => Owner {
                                clear: round_down(second.min(self.reach)),
                                lane: c.lane,
                                scan: c.scan,
                            },
                            None => Owner { clear: 0.0, lane: LaneIndex::default(), scan: 0 },
                        });
                    }
                }
            }
        }
        self.fine_starts = fine_starts;
        self.owners = owners;
    }

    /// The owner of the sub-cell holding `p`, if `p` lies in a cell with candidates.
    #[inline]
    fn owner(&self, p: DVec2) -> Option<Owner> {
        let q = (p - self.origin) / self.cell;
        // NaN points fail every comparison.
        let inside = q.x >= 0.0 && q.y >= 0.0 && q.x < self.nx_f && q.y < self.ny_f;
        if !inside {
            return None;
        }
        // `FINE · q` is exact, and truncates to `FINE` times the cell index plus the sub-cell's.
        let (fx, fy) = ((q.x * FINE as f64) as u32 as usize, (q.y * FINE as f64) as u32 as usize);
        let c = (fy / FINE) * self.nx + fx / FINE;
        let start = *self.fine_starts.get(c)?;
        let k = (fy % FINE) * FINE + fx % FINE;
        self.owners.get((start as usize).checked_add(k)?).copied()
    }

    /// The candidate lanes (scan indices and their boxes) for a point: the cell's list when the
    /// query's cap allows it, else every lane.
    fn candidates(&self, p: DVec2, cap: f64) -> &[Candidate] {
        let q = (p - self.origin) / self.cell;
        // NaN caps or points fall through to the full scan (every comparison is false).
        let inside =
            cap <= self.reach && q.x >= 0.0 && q.y >= 0.0 && q.x < self.nx_f && q.y < self.ny_f;
        if !inside {
            return &self.all;
        }
        // In range and non-negative: the truncation is the cell index.
        let c = (q.y as u32 as usize) * self.nx + q.x as u32 as usize;
        &self.items[self.starts[c] as usize..self.starts[c + 1] as usize]
    }

    /// The candidate lanes for every point of the box `[lo, hi]`: the list of the one cell
    /// holding the whole box when the cap allows it, else every lane (a box straddling cells
    /// scans every lane).
    fn candidates_box(&self, lo: DVec2, hi: DVec2, cap: f64) -> &[Candidate] {
        let (a, b) = ((lo - self.origin) / self.cell, (hi - self.origin) / self.cell);
        // NaN bounds fall through to the full scan (every comparison is false).
        let inside =
            cap <= self.reach && a.x >= 0.0 && a.y >= 0.0 && b.x < self.nx_f && b.y < self.ny_f;
        // In range and non-negative: the truncations are the cell indices.
        let (i, j) = (a.x as usize, a.y as usize);
        if !inside || b.x as usize != i || b.y as usize != j {
            return &self.all;
        }
        let c = j * self.nx + i;
        &self.items[self.starts[c] as usize..self.starts[c + 1] as usize]
    }
}

impl RoadNetwork {
    /// An empty network.
    #[must_use]
    pub fn new() -> Self {
        Self::default()
    }

    /// The id of a node name, adding it if new.
    fn intern(&mut self, name: &str) -> NodeId {
        if let Some(i) = self.nodes.iter().position(|n| n == name) {
            return i as NodeId;
        }
        self.nodes.push(name.to_owned());
        self.out.push(Vec::new());
        (self.nodes.len() - 1) as NodeId
    }

    /// The id of a node by name.
    #[must_use]
    pub fn node(&self, name: &str) -> Option<NodeId> {
        self.nodes.iter().position(|n| n == name).map(|i| i as NodeId)
    }

    /// Name of a node.
    ///
    /// # Panics
    /// If `node` is not a node of this network (ids come from [`RoadNetwork::node`] and
    /// [`RoadNetwork::road_nodes`]).
    #[must_use]
    pub fn node_name(&self, node: NodeId) -> &str {
        &self.nodes[usize::from(node)]
    }

    /// Appends `lane` to road `from → to` (creating the road if needed) and returns its index.
    pub fn add_lane(&mut self, from: &str, to: &str, lane: Lane) -> LaneIndex {
        let f = self.intern(from);
        let t = self.intern(to);
        if !self.from_order.contains(&f) {
            self.from_order.push(f);
        }
        let road = match self.road_between(f, t) {
            Some(r) => r,
            None => {
                self.roads.push(Road { from: f, to: t, lanes: Vec::new() });
                let r = (self.roads.len() - 1) as u16;
                self.out[usize::from(f)].push(r);
                r
            }
        };
        let lanes = &mut self.roads[usize::from(road)].lanes;
        lanes.push(lane);
        let id = (lanes.len() - 1) as u16;
        self.lane_total += 1;
        self.rebuild_scan();
        LaneIndex { road, id }
    }

    fn rebuild_scan(&mut self) {
        self.scan.clear();
        for &f in &self.from_order {
            for &road in &self.out[usize::from(f)] {
                for id in 0..self.roads[usize::from(road)].lanes.len() {
                    self.scan.push(LaneIndex { road, id: id as u16 });
                }
            }
        }
        self.scan_lanes = self.scan.iter().map(|&i| *self.lane(i)).collect();
        self.scan_boxes = self.scan_lanes.iter().map(Lane::prune_box).collect();
        self.grid = std::sync::OnceLock::new();
    }

    /// The road from `f` to `t`, if any.
    #[must_use]
    pub fn road_between(&self, f: NodeId, t: NodeId) -> Option<u16> {
        self.out.get(usize::from(f))?.iter().copied().find(|&r| self.roads[usize::from(r)].to == t)
    }

    /// Looks a lane up by node names and id.
    ///
    /// # Errors
    /// [`TrafficError::UnknownLane`] if the road or the lane does not exist.
    pub fn lane_index(&self, from: &str, to: &str, id: usize) -> Result<LaneIndex, TrafficError> {
        let unknown = |reason: String| TrafficError::UnknownLane {
            from: from.to_owned(),
            to: to.to_owned(),
            id: id.to_string(),
            reason,
        };
        let f = self.node(from).ok_or_else(|| unknown(format!("no node `{from}`")))?;
        let t = self.node(to).ok_or_else(|| unknown(format!("no node `{to}`")))?;
        let road = self
            .road_between(f, t)
            .ok_or_else(|| unknown(format!("no road `{from}` -> `{to}`")))?;
        let count = self.lane_count(road);
        if id >= count {
            return Err(unknown(format!("the road has {count} lanes")));
        }
        Ok(LaneIndex { road, id: id as u16 })
    }

    /// Looks a road up by node names.
    ///
    /// # Errors
    /// [`TrafficError::UnknownLane`] if there is no such road.
    pub fn road_index(&self, from: &str, to: &str) -> Result<u16, TrafficError> {
        self.node(from).zip(self.node(to)).and_then(|(f, t)| self.road_between(f, t)).ok_or_else(
            || TrafficError::UnknownLane {
                from: from.to_owned(),
                to: to.to_owned(),
                id: "none".to_owned(),
                reason: format!("no road `{from}` -> `{to}`"),
            },
        )
    }

    /// The lane at an index.
    ///
    /// # Panics
    /// If `index` is not a lane of this network. Indices from this network's own queries
    /// (and a [`Scene`](crate::Scene)'s vehicles, which [`Scene::push`](crate::Scene::push)
    /// checks) always are; [`RoadNetwork::get_lane`] is the checked form.
    #[must_use]
    pub fn lane(&self, index: LaneIndex) -> &Lane {
        &self.roads[usize::from(index.road)].lanes[usize::from(index.id)]
    }

    /// The lane at an index, or `None` if the network has no such lane.
    #[must_use]
    pub fn get_lane(&self, index: LaneIndex) -> Option<&Lane> {
        self.roads.get(usize::from(index.road))?.lanes.get(usize::from(index.id))
    }

    /// Number of roads (road ids are `0..road_count()`).
    #[must_use]
    pub fn road_count(&self) -> usize {
        self.roads.len()
    }

    /// Number of lanes on a road.
    ///
    /// # Panics
    /// If `road` is not a road of this network (`road < road_count()`).
    #[must_use]
    pub fn lane_count(&self, road: u16) -> usize {
        self.roads[usize::from(road)].lanes.len()
    }

    /// From and to nodes of a road.
    ///
    /// # Panics
    /// If `road` is not a road of this network (`road < road_count()`).
    #[must_use]
    pub fn road_nodes(&self, road: u16) -> (NodeId, NodeId) {
        let r = &self.roads[usize::from(road)];
        (r.from, r.to)
    }

    /// The number of roads leaving the end node of `road`; `None` for a road not of this network.
    fn branches_after(&self, road: u16) -> Option<usize> {
        let r = self.roads.get(usize::from(road))?;
        Some(self.out.get(usize::from(r.to))?.len())
    }

    /// Outgoing roads of a node, in insertion order.
    ///
    /// # Panics
    /// If `node` is not a node of this network.
    #[must_use]
    pub fn outgoing(&self, node: NodeId) -> &[u16] {
        &self.out[usize::from(node)]
    }

    /// Every lane in graph iteration order (from-nodes in order of first use, then roads, then ids).
    #[must_use]
    pub fn lanes_in_order(&self) -> &[LaneIndex] {
        &self.scan
    }

    /// Number of lanes.
    #[must_use]
    pub fn len(&self) -> usize {
        self.lane_total
    }

    /// Whether the network has no lane.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.lane_total == 0
    }

    /// `(from, to, id)` names of a lane index (for a road not of this network,
    /// `("road N?", "?", id)`, so that error messages can always name an index).
    #[must_use]
    pub fn describe(&self, index: LaneIndex) -> (String, String, usize) {
        let id = usize::from(index.id);
        match self.roads.get(usize::from(index.road)) {
            Some(r) => (self.node_name(r.from).to_owned(), self.node_name(r.to).to_owned(), id),
            None => (format!("road {}?", index.road), "?".to_owned(), id),
        }
    }

    /// The closest lane to a point: the first minimum, in graph order, of the L1 lane distance
    /// plus (1.12.1 only, when `heading` is given) the heading mismatch. `hint` (typically the
    /// previous lane) only speeds the search up: lanes whose cheap lower bound exceeds the
    /// hint's distance cannot be the minimum and are skipped. Returns the first lane of an empty
    /// network's default index if the network is empty.
    #[must_use]
    pub fn closest_lane(
        &self,
        p: DVec2,
        heading: Option<f64>,
        hint: Option<LaneIndex>,
    ) -> LaneIndex {
        self.closest_lane_local(p, heading, hint).0
    }

    /// [`RoadNetwork::closest_lane`], also returning the hint lane's local coordinates of `p`
    /// (exactly [`Lane::local_coordinates`]'s values) when a hint was given: the search computes
    /// them anyway, and they are the vehicle's coordinates on its lane whenever the lane stays.
    pub(crate) fn closest_lane_local(
        &self,
        p: DVec2,
        heading: Option<f64>,
        hint: Option<LaneIndex>,
    ) -> (LaneIndex, Option<(f64, f64)>) {
        let hint_metric = hint.map(|h| self.hint_metric(p, heading, h));
        let lane = self.closest_lane_scan(p, heading, hint, hint_metric.map(|m| m.1));
        (lane, hint_metric.map(|m| m.0))
    }

    /// The first half of [`RoadNetwork::closest_lane_local`]: the hint lane's local
    /// coordinates of `p` and its closest-lane metric.
    pub(crate) fn hint_metric(
        &self,
        p: DVec2,
        heading: Option<f64>,
        hint: LaneIndex,
    ) -> ((f64, f64), f64) {
        let lane = self.lane(hint);
        let (s, r) = lane.local_coordinates(p);
        ((s, r), lane.metric_local(s, r, heading))
    }

    /// The second half of [`RoadNetwork::closest_lane_local`]: the search, given the hint's
    /// metric from [`RoadNetwork::hint_metric`] (`None` without a hint).
    #[inline]
    pub(crate) fn closest_lane_scan(
        &self,
        p: DVec2,
        heading: Option<f64>,
        hint: Option<LaneIndex>,
        hint_distance: Option<f64>,
    ) -> LaneIndex {
        let cap = hint_distance.map_or(f64::INFINITY, |d| d * (1.0 + ROUND_PAD) + PRUNE_PAD);
        let grid = self.grid();
        // The owner's shortcut: when the hint owns the sub-cell of `p` and the cap is below the
        // sub-cell's clearance (so below the reach: the scan would use the cell's list, which
        // holds the owner), every other lane of the list is either pruned or has a metric above
        // the cap, so the scan's first minimum is the hint, provided its own pruning test
        // (replicated here) keeps it.
        if let Some(h) = hint
            && let Some(owner) = grid.owner(p)
            && owner.lane == h
            && cap < f64::from(owner.clear)
        {
            let b = &self.scan_boxes[usize::from(owner.scan)];
            let (dx, dy) = (box_gap(b[0] - p.x, p.x - b[2]), box_gap(b[1] - p.y, p.y - b[3]));
            if dx * dx + dy * dy <= cap * cap * b[4] {
                return h;
            }
        }
        self.scan_candidates(grid, p, heading, hint, hint_distance, cap)
    }

    /// The spatial index, built on first use.
    fn grid(&self) -> &LaneGrid {
        self.grid.get_or_init(|| LaneGrid::build(&self.scan_lanes, &self.scan_boxes, &self.scan))
    }

    /// The search of [`RoadNetwork::closest_lane_scan`] without the owner's shortcut: the first
    /// minimum over the candidate lanes of `p`, given the cap derived from the hint's metric.
    #[inline(never)]
    fn scan_candidates(
        &self,
        grid: &LaneGrid,
        p: DVec2,
        heading: Option<f64>,
        hint: Option<LaneIndex>,
        hint_distance: Option<f64>,
        cap: f64,
    ) -> LaneIndex {
        let cap2 = cap * cap;
        let mut best = f64::INFINITY;
        let mut best_index = self.scan.first().copied().unwrap_or_default();
        for c in grid.candidates(p, cap) {
            let b = &c.bbox;
            let (dx, dy) = (box_gap(b[0] - p.x, p.x - b[2]), box_gap(b[1] - p.y, p.y - b[3]));
            // Skip when the lower bound |p − box| / factor exceeds the hint's distance.
            if dx * dx + dy * dy > cap2 * b[4] {
                continue;
            }
            let index = c.lane;
            let d = match hint_distance {
                Some(d) if Some(index) == hint => d,
                // A lane whose |r| alone exceeds the best so far cannot be a (first) minimum.
                _ => match self.scan_lanes[usize::from(c.scan)].metric_within(
                    p,
                    heading,
                    best.min(cap),
                ) {
                    Some(d) => d,
                    None => continue,
                },
            };
            if d < best {
                best = d;
                best_index = index;
            }
        }
        best_index
    }

    /// The lanes that may lie within `cap` (in the lanes' pruning metric) of some point of the
    /// box `[lo, hi]`, in scan order, with their pruning boxes (`Lane::prune_box`). When
    /// `cap` is at most the index's reach and the box lies in one cell, this is the cell's list:
    /// every lane whose pruning box is within `reach²·factor·(1 + 1e-9) + 1e-9` (squared) of
    /// the cell, so a superset of the lanes a pruning test with any threshold up to that keeps
    /// for the box; otherwise every lane.
    pub(crate) fn candidates_near_box(
        &self,
        lo: DVec2,
        hi: DVec2,
        cap: f64,
    ) -> impl Iterator<Item = (LaneIndex, &[f64; 5])> + '_ {
        self.grid().candidates_box(lo, hi, cap).iter().map(|c| (c.lane, &c.bbox))
    }

    /// `side_lanes`: the lower id first, then the higher id.
    #[must_use]
    pub fn side_lanes(&self, index: LaneIndex) -> ([LaneIndex; 2], usize) {
        let mut out = [index; 2];
        let mut n = 0;
        if index.id > 0 {
            out[n] = LaneIndex { road: index.road, id: index.id - 1 };
            n += 1;
        }
        if usize::from(index.id) + 1 < self.lane_count(index.road) {
            out[n] = LaneIndex { road: index.road, id: index.id + 1 };
            n += 1;
        }
        (out, n)
    }

    /// Breadth-first shortest path from `start` to `goal` as a node list (empty if none).
    /// Successors are visited in sorted order of node name (1.12.1; the 2018 set order is
    /// irrelevant where paths are unique), skipping nodes already on the path.
    #[must_use]
    pub fn shortest_path(&self, start: NodeId, goal: NodeId) -> Vec<NodeId> {
        let mut queue = std::collections::VecDeque::from([(start, vec![start])]);
        while let Some((node, path)) = queue.pop_front() {
            let mut next: Vec<NodeId> = self
                .outgoing(node)
                .iter()
                .map(|&r| self.roads[usize::from(r)].to)
                .filter(|n| !path.contains(n))
                .collect();
            next.sort_by(|a, b| self.node_name(*a).cmp(self.node_name(*b)));
            for n in next {
                let mut p = path.clone();
                p.push(n);
                if n == goal {
                    return p;
                }
                if !self.outgoing(n).is_empty() {
                    queue.push_back((n, p));
                }
            }
        }
        Vec::new()
    }

    /// The route `plan_route_to` builds: the current lane, then every road of the shortest path
    /// from its end node to `destination` (lane unspecified).
    #[must_use]
    pub fn plan_route(&self, current: LaneIndex, destination: NodeId) -> Vec<RouteStep> {
        let mut steps = vec![RouteStep { road: current.road, lane: Some(current.id) }];
        let path = self.shortest_path(self.road_nodes(current.road).1, destination);
        for w in path.windows(2) {
            if let Some(road) = self.road_between(w[0], w[1]) {
                steps.push(RouteStep { road, lane: None });
            }
        }
        steps
    }

    /// `next_lane`: the lane to follow once `current` is finished, per profile (highway-env
    /// `road/road.py`, `RoadNetwork.next_lane`). Pops
    /// the route's first step when it is the current road. In the 2018 profile an unknown next
    /// road is drawn uniformly with `draw(n)` (one draw even for a single successor).
    pub fn next_lane(
        &self,
        current: LaneIndex,
        route: &mut Route,
        position: DVec2,
        profile: Profile,
        draw: &mut dyn FnMut(usize) -> usize,
    ) -> LaneIndex {
        let next = self.route_step(current, route);
        let successors = self.outgoing(self.road_nodes(current.road).1);
        let current_count = self.lane_count(current.road);
        match profile {
            Profile::V2018 => {
                let road = match next {
                    Some((road, _)) => road,
                    None => {
                        if successors.is_empty() {
                            return current;
                        }
                        successors[draw(successors.len()).min(successors.len() - 1)]
                    }
                };
                // The route's lane id is ignored; the true position is used for distances.
                let id = if self.lane_count(road) == current_count {
                    current.id
                } else {
                    self.closest_id_on(road, position)
                };
                LaneIndex { road, id }
            }
            Profile::V1_12 => {
                let lane = self.lane(current);
                let (s, _) = lane.local_coordinates(position);
                let projected = lane.position(s, 0.0);
                let pick = |road: u16, given: Option<u16>| -> (u16, f64) {
                    let id = if self.lane_count(road) == current_count {
                        given.unwrap_or(current.id)
                    } else {
                        self.closest_id_on(road, projected)
                    };
                    let d = self.lane(LaneIndex { road, id }).distance(projected);
                    (id, d)
                };
                match next {
                    Some((road, given)) => LaneIndex { road, id: pick(road, given).0 },
                    None => {
                        let mut best: Option<(u16, u16, f64)> = None;
                        for &road in successors {
                            let (id, d) = pick(road, None);
                            if best.is_none_or(|b| d < b.2) {
                                best = Some((road, id, d));
                            }
                        }
                        best.map_or(current, |(road, id, _)| LaneIndex { road, id })
                    }
                }
            }
        }
    }

    /// The route part of `next_lane`: pops the route's first step when it is the current road,
    /// and returns the next step `(road, lane)` when it starts where `current` ends.
    pub(crate) fn route_step(
        &self,
        current: LaneIndex,
        route: &mut Route,
    ) -> Option<(u16, Option<u16>)> {
        if route.is_empty() {
            return None;
        }
        if route.first().map(|s| s.road) == Some(current.road) {
            route.pop_front();
        }
        let (_, to) = self.road_nodes(current.road);
        route.first().filter(|step| self.road_nodes(step.road).0 == to).map(|s| (s.road, s.lane))
    }

    /// How many roads the 2018 `next_lane` from `current` with `route` draws among (0 when a
    /// route step gives the next road, or when there is no successor: no draw then).
    pub(crate) fn random_branches(&self, current: LaneIndex, route: &Route) -> usize {
        let mut route = *route;
        if self.route_step(current, &mut route).is_some() {
            return 0;
        }
        self.outgoing(self.road_nodes(current.road).1).len()
    }

    fn closest_id_on(&self, road: u16, p: DVec2) -> u16 {
        let mut best = (0u16, f64::INFINITY);
        for id in 0..self.lane_count(road) {
            let d = self.lane(LaneIndex { road, id: id as u16 }).distance(p);
            if d < best.1 {
                best = (id as u16, d);
            }
        }
        best.0
    }

    /// `set_route_at_intersection(k)`: in the first three route steps find the first whose end
    /// node has at least two outgoing roads; keep the route up to that step and append that
    /// node's outgoing road number `k mod count` (insertion order: in the roundabout 0 = stay in
    /// the ring, 1 = take the exit), so every `k` is valid. Returns whether the route changed.
    /// Steps on roads that are not of this network count as ends of the road graph (no
    /// intersection).
    ///
    /// The appended step keeps the lane id of the step it follows when the new road has that
    /// lane, and is "any lane" (`None`) otherwise. (highway-env copies the id verbatim; an id the
    /// road lacks is ignored by `next_lane` when the lane counts differ and raises an
    /// `IndexError` there when they are equal, so the route stays one that [`crate::Scene::validate`]
    /// accepts without changing any trajectory highway-env can produce.)
    pub fn set_route_at_intersection(&self, route: &mut Route, branch: usize) -> bool {
        let steps = route.steps();
        let Some(index) =
            steps.iter().take(3).position(|s| self.branches_after(s.road).is_some_and(|n| n >= 2))
        else {
            return false;
        };
        let step = steps[index];
        let outgoing = self.outgoing(self.road_nodes(step.road).1);
        let road = outgoing[branch % outgoing.len()];
        let lane = step.lane.filter(|&id| usize::from(id) < self.lane_count(road));
        route.truncate_and_push(index + 1, RouteStep { road, lane });
        true
    }

    /// Number of outgoing roads at the first intersection of a route (0 if none within three steps).
    #[must_use]
    pub fn branches_at_next_intersection(&self, route: &Route) -> usize {
        route
            .steps()
            .iter()
            .take(3)
            .map(|s| self.branches_after(s.road).unwrap_or(0))
            .find(|&n| n >= 2)
            .unwrap_or(0)
    }

    /// `straight_road_network`: `lanes` parallel lanes along +x at y = 4k on nodes "0" → "1".
    #[must_use]
    pub fn straight_road(lanes: usize, length: f64, speed_limit: Option<f64>) -> Self {
        use crate::lane::{LineType, Shape};
        let mut net = Self::new();
        for k in 0..lanes {
            let y = 4.0 * k as f64;
            let left = if k == 0 { LineType::ContinuousLine } else { LineType::Striped };
            let right = if k + 1 == lanes { LineType::ContinuousLine } else { LineType::None };
            let shape = Shape::Straight { start: DVec2::new(0.0, y), end: DVec2::new(length, y) };
            net.add_lane("0", "1", Lane::new(shape, 4.0, speed_limit, false, [left, right]));
        }
        net
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn box_candidates_are_the_cell_list_for_small_boxes() {
        let net = crate::roundabout_network(crate::Profile::V2018);
        for (x, y) in [(2.0, 100.0), (0.0, 22.0), (60.0, -2.0)] {
            let (lo, hi) = (DVec2::new(x, y), DVec2::new(x + 1.0, y + 1.0));
            let near: Vec<u16> = net.candidates_near_box(lo, hi, 1.0).map(|c| c.0.road).collect();
            assert!(near.len() < net.len() / 2, "{x} {y}: {near:?}");
            // In scan order, each lane once.
            let order: Vec<usize> = net
                .candidates_near_box(lo, hi, 1.0)
                .map(|c| net.scan.iter().position(|&l| l == c.0).expect("listed"))
                .collect();
            assert!(order.windows(2).all(|w| w[0] < w[1]), "{order:?}");
        }
        let (lo, hi) = (DVec2::new(2.0, 100.0), DVec2::new(3.0, 101.0));
        // Beyond the index's reach, or over several cells: every lane.
        assert_eq!(net.candidates_near_box(lo, hi, 10.0).count(), net.len());
        assert_eq!(net.candidates_near_box(lo, lo + DVec2::splat(40.0), 1.0).count(), net.len());
    }

    /// Boxes with bounds within a few ulps of cell boundaries, caps up to the index's reach:
    /// the cell lists still keep every lane the pruning test keeps (the build's cell corners
    /// and the query's cell coordinates round differently).
    #[test]
    fn box_candidates_hold_at_cell_boundaries() {
        let net = crate::roundabout_network(crate::Profile::V1_12);
        let grid =
            net.grid.get_or_init(|| LaneGrid::build(&net.scan_lanes, &net.scan_boxes, &net.scan));
        let mut checked = 0;
        for i in 0..grid.nx.min(40) {
            for j in 0..grid.ny.min(40) {
                let corner = grid.origin + DVec2::new(i as f64, j as f64) * grid.cell;
                for d in [-3i64, -1, 0, 1, 3] {
                    let nudge = |x: f64| f64::from_bits((x.to_bits() as i64 + d) as u64);
                    let lo = DVec2::new(nudge(corner.x), nudge(corner.y));
                    let hi = lo + DVec2::splat(0.25);
                    for cap in [0.5, 2.9, grid.reach] {
                        let listed: Vec<LaneIndex> =
                            net.candidates_near_box(lo, hi, cap).map(|c| c.0).collect();
                        for (&l, b) in net.scan.iter().zip(&net.scan_boxes) {
                            let dx = (b[0] - hi.x).max(lo.x - b[2]).max(0.0);
                            let dy = (b[1] - hi.y).max(lo.y - b[3]).max(0.0);
                            if dx * dx + dy * dy <= cap * cap * b[4] * (1.0 + 1e-9) + 1e-9 {
                                assert!(listed.contains(&l), "{l:?} at {lo} {hi} {cap}");
                                checked += 1;
                            }
                        }
                    }
                }
            }
        }
        assert!(checked > 1000, "{checked}");
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(5_000))]
        /// The spatial index never drops a lane the pruning test keeps: every lane of the
        /// roundabout whose pruning box lies within `cap²·factor` of a position box is listed.
        #[test]
        fn box_candidates_keep_every_lane_within_the_cap(
            x in -120.0..120.0f64, y in -120.0..120.0f64, w in 0.0..12.0f64, h in 0.0..12.0f64,
            cap in 0.0..4.0f64, v1_12 in proptest::bool::ANY,
        ) {
            let profile = if v1_12 { crate::Profile::V1_12 } else { crate::Profile::V2018 };
            let net = crate::roundabout_network(profile);
            let (lo, hi) = (DVec2::new(x, y), DVec2::new(x + w, y + h));
            let listed: Vec<LaneIndex> =
                net.candidates_near_box(lo, hi, cap).map(|c| c.0).collect();
            for (&l, b) in net.scan.iter().zip(&net.scan_boxes) {
                let dx = (b[0] - hi.x).max(lo.x - b[2]).max(0.0);
                let dy = (b[1] - hi.y).max(lo.y - b[3]).max(0.0);
                if dx * dx + dy * dy <= cap * cap * b[4] {
                    proptest::prop_assert!(listed.contains(&l), "{l:?} missing at {lo} {hi} {cap}");
                }
            }
        }
    }

    /// The owner's shortcut never changes the closest lane: on points around the roundabout's
    /// lanes (built from lane coordinates, so near every lane, its ends and its neighbours),
    /// with headings and every lane near the point as the hint, the shortcut's answer is the
    /// full scan's.
    #[test]
    fn the_owner_shortcut_gives_the_scan_result() {
        let mut fired = 0;
        let mut checked = 0;
        for profile in crate::Profile::ALL {
            let net = crate::roundabout_network(profile);
            let grid = net.grid();
            for &ix in net.lanes_in_order() {
                let lane = net.lane(ix);
                for i in -4..=44 {
                    let s = lane.length() * f64::from(i) / 40.0;
                    for r in [-5.9, -3.1, -2.0, -1.3, -0.4, 0.0, 0.2, 0.9, 1.7, 2.0, 2.6, 4.4] {
                        let p = lane.position(s, r);
                        let heading = lane.heading_at(s);
                        for h in [None, Some(heading), Some(heading + 0.3), Some(heading - 1.1)] {
                            let h = h.filter(|_| profile == crate::Profile::V1_12);
                            for &hint in net.lanes_in_order() {
                                let (_, d) = net.hint_metric(p, h, hint);
                                if d > 4.0 {
                                    continue;
                                }
                                let got = net.closest_lane_scan(p, h, Some(hint), Some(d));
                                let cap = d * (1.0 + ROUND_PAD) + PRUNE_PAD;
                                let want =
                                    net.scan_candidates(grid, p, h, Some(hint), Some(d), cap);
                                assert_eq!(got, want, "{profile:?} {p} {h:?} hint {hint:?}");
                                checked += 1;
                                fired +=
                                    usize::from(grid.owner(p).is_some_and(|o| {
                                        o.lane == hint && cap < f64::from(o.clear)
                                    }));
                            }
                        }
                    }
                }
            }
        }
        assert!(fired * 5 > checked, "{fired} of {checked}");
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(3_000))]
        /// The owner's clearance bounds every other lane's computed metric over its sub-cell.
        #[test]
        fn owner_clearance_bounds_the_other_lanes(
            x in -80.0..80.0f64, y in -80.0..80.0f64, h in -4.0..4.0f64, v1_12 in proptest::bool::ANY,
        ) {
            let profile = if v1_12 { crate::Profile::V1_12 } else { crate::Profile::V2018 };
            let net = crate::roundabout_network(profile);
            let p = DVec2::new(x, y);
            if let Some(o) = net.grid().owner(p) {
                for &ix in net.lanes_in_order() {
                    if ix == o.lane {
                        continue;
                    }
                    let lane = net.lane(ix);
                    let (s, r) = lane.local_coordinates(p);
                    let heading = v1_12.then_some(h);
                    let m = lane.metric_local(s, r, heading);
                    proptest::prop_assert!(m > f64::from(o.clear), "{ix:?} {m} <= {} at {p}", o.clear);
                }
            }
        }
    }

    fn ring() -> RoadNetwork {
        let mut net = RoadNetwork::new();
        let l = |x: f64| Lane::straight(DVec2::new(x, 0.0), DVec2::new(x + 10.0, 0.0));
        net.add_lane("a", "b", l(0.0));
        net.add_lane("b", "c", l(10.0));
        net.add_lane("b", "x", l(10.0));
        net.add_lane("a", "b", l(0.0));
        net.add_lane("c", "a", l(20.0));
        net
    }

    #[test]
    fn insertion_order_and_lane_ids() {
        let net = ring();
        let order: Vec<_> = net.lanes_in_order().iter().map(|&i| net.describe(i)).collect();
        let names: Vec<_> = order.iter().map(|(f, t, i)| format!("{f}{t}{i}")).collect();
        assert_eq!(names, ["ab0", "ab1", "bc0", "bx0", "ca0"]);
        let ab1 = net.lane_index("a", "b", 1).unwrap();
        assert_eq!(net.side_lanes(ab1).1, 1);
        assert!(matches!(net.lane_index("a", "b", 2), Err(TrafficError::UnknownLane { .. })));
        assert!(matches!(net.lane_index("a", "q", 0), Err(TrafficError::UnknownLane { .. })));
    }

    #[test]
    fn shortest_path_and_intersection_routes() {
        let net = ring();
        let a = net.node("a").unwrap();
        let x = net.node("x").unwrap();
        let path: Vec<_> =
            net.shortest_path(a, x).iter().map(|&n| net.node_name(n).to_owned()).collect();
        assert_eq!(path, ["a", "b", "x"]);
        let ab0 = net.lane_index("a", "b", 0).unwrap();
        let mut route = Route::new(&net.plan_route(ab0, x)).unwrap();
        assert_eq!(route.len(), 2);
        assert_eq!(net.branches_at_next_intersection(&route), 2);
        assert!(net.set_route_at_intersection(&mut route, 0));
        let bc = net.road_index("b", "c").unwrap();
        assert_eq!(route.steps()[1].road, bc);
        assert!(net.set_route_at_intersection(&mut route, 3));
        assert_eq!(route.steps()[1].road, net.road_index("b", "x").unwrap());
    }
}
