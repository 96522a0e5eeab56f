//! Differential replay of highway-env recordings (the reference schema of
//! `tests/data/reference/README.md`): parse a file, rebuild its road and vehicles from
//! `initial`, replay the recorded actions in the recording's profile and compare every frame.

// Why the parser walks `serde_json::Value` by hand instead of `#[derive(Deserialize)]` records
// read through `serde_path_to_error` (issue 15, item 13; tried with serde 1.0.230, serde_json
// 1.0.157, serde_path_to_error 0.1.20): the derive does not make it shorter or clearer, because
// what the tests in `tests/it/errors.rs` and `tests/it/reference.rs` require is mostly what serde
// leaves out.
// - Missing fields. serde reports one at the path of the enclosing record (`.` for `{}`) with the
//   name only inside the message ("missing field `versions`"), and before any typed pass runs:
//   `bad_recordings_name_the_file_and_the_field` expects `versions` / `initial` as the field, and
//   an unknown lane (`initial[0].lane_index`) or class reported for a file that has no `dt` or
//   `frames` yet. Every required field would be an `Option` checked by hand in the walk's order.
// - Messages. `long_non_ascii_values_are_cut_on_a_character_boundary` wants "..., found <JSON
//   text cut after 40 characters>"; serde gives `invalid type: string "<whole string>", expected
//   f64`. Every leaf (number, flag, node name, `[x, y]`, lane index) would need a hand-written
//   `Deserialize` reproducing `Ctx`'s messages.
// - Shapes serde expresses only by buffering, which loses the path: `road` is a lane list or
//   `{lanes_detail}`, `steps` a count (a/b/d files) or a list (c files), `crashed` a boolean or
//   0/1, a node name a string or a number. `#[serde(untagged)]` errors are "data did not match
//   any variant" at `road`; `#[serde(tag = "kind")]` lanes and `#[serde(flatten)]` report a bad
//   `road[0].end[1]` at `road[0]` (the test wants `road[0].end[1]`, and `road[0].kind` for an
//   unknown kind). Each would be a hand-written visitor.
// - Lenient fields (`name`, `forbidden`, `enable_lane_change`, `config.duration`) fall back to a
//   default on a wrong type; derived fields would turn them into errors.
// What is left for the derive is the plain per-frame state, which would then mix two error styles
// in one file. So the walk stays: `Ctx` builds every path as it goes, in one message style.

use std::sync::Arc;

use glam::DVec2;
use serde_json::Value;

use crate::TrafficError;
use crate::lane::{Lane, LineType, Shape};
use crate::network::{LaneIndex, RoadNetwork, Route, RouteStep};
use crate::profile::{DriverParams, LinearParams, Profile};
use crate::roundabout::{RewardModel, run_decision};
use crate::scene::Scene;
use crate::vehicle::{Behavior, MetaAction, SpeedGrid, Vehicle};

/// What kind of recording a file holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub enum RecordingKind {
    /// `a_*` / `b_*`: straight road, `Road.act(); Road.step(dt)` per frame.
    Straight,
    /// `c_*` and `d_interval_roundabout_*`: roundabout episodes driven by ego actions.
    Roundabout,
    /// `d_interval_{follow,free}_*`: straight road, compared on the interval vehicle's nominal
    /// trajectory and the other vehicles.
    IntervalStraight,
}

/// One recorded vehicle state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RecordedState {
    /// Position.
    pub position: DVec2,
    /// Heading.
    pub heading: f64,
    /// Speed.
    pub speed: f64,
    /// Crash flag.
    pub crashed: bool,
    /// Closest lane.
    pub lane: LaneIndex,
    /// The pending collision displacement (1.12.1's `Vehicle.impact`, applied at the next step):
    /// `None` when the record has no `impact` key (not compared), `Some(None)` when no impact is
    /// pending, `Some(Some(d))` for a pending displacement `d`.
    pub impact: Option<Option<DVec2>>,
}

/// A parsed recording.
#[derive(Clone, Debug)]
pub struct Recording {
    /// File name given to the parser.
    pub file: String,
    /// The recording's `name`.
    pub name: String,
    /// Profile from `versions` (or overridden).
    pub profile: Profile,
    /// Kind.
    pub kind: RecordingKind,
    /// The initial scene.
    pub scene: Scene,
    /// Simulation step.
    pub dt: f64,
    /// Expected states per frame (frame 0 = initial), in scene vehicle order.
    pub frames: Vec<Vec<RecordedState>>,
    /// Ego actions per decision (roundabout files).
    pub actions: Vec<MetaAction>,
    /// Recorded reward per decision (roundabout files).
    pub rewards: Vec<f64>,
    /// Simulation frames per decision.
    pub frames_per_decision: u32,
    /// Episode length in decisions (2018 termination).
    pub duration: u32,
}

/// Maximum absolute errors of the state components.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct StateErrors {
    /// x, m.
    pub x: f64,
    /// y, m.
    pub y: f64,
    /// Heading, rad.
    pub heading: f64,
    /// Speed, m/s.
    pub speed: f64,
    /// Pending impact displacement, m (either component; only where the recording and the replay
    /// both have an impact pending).
    pub impact: f64,
}

impl StateErrors {
    /// The largest of the five (NaN if any is NaN).
    #[must_use]
    pub fn max(&self) -> f64 {
        worse(worse(worse(self.x, self.y), worse(self.heading, self.speed)), self.impact)
    }
}

/// The larger of two errors, NaN winning: unlike `f64::max`, a NaN error is never dropped.
fn worse(a: f64, b: f64) -> f64 {
    if a.is_nan() || b.is_nan() { f64::NAN } else { a.max(b) }
}

/// Result of replaying one recording.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct ReplayReport {
    /// File.
    pub file: String,
    /// Recording name.
    pub name: String,
    /// Profile used.
    pub profile: Profile,
    /// Kind.
    pub kind: RecordingKind,
    /// Frames compared (including frame 0).
    pub frames: usize,
    /// Frames in the recording: a replay that compares fewer (because the recording's actions
    /// stop early, say) does not pass.
    pub recorded_frames: usize,
    /// Frames whose number of vehicles differs from the recording's.
    pub vehicle_count_mismatches: usize,
    /// Vehicles per frame.
    pub vehicles: usize,
    /// Maximum absolute errors over every vehicle of every frame.
    pub max_error: StateErrors,
    /// Vehicle-frames whose closest lane differs.
    pub lane_mismatches: usize,
    /// Vehicle-frames whose crash flag differs.
    pub crash_mismatches: usize,
    /// Vehicle-frames whose recorded `impact` is pending where the replay's is not, or the
    /// other way round (records without the key are not compared).
    pub impact_mismatches: usize,
    /// Rewards compared.
    pub rewards: usize,
    /// Rewards in the recording.
    pub recorded_rewards: usize,
    /// Maximum absolute reward error (0 when there are no rewards).
    pub max_reward_error: f64,
    /// First frame whose state error exceeds 1e-6, if any (for diagnosis).
    pub first_divergent_frame: Option<usize>,
}

impl ReplayReport {
    /// Whether every recorded frame and reward was compared, every error is within
    /// `tolerance` (a NaN error never is), and every flag, lane and vehicle count matches.
    #[must_use]
    pub fn passes(&self, tolerance: f64) -> bool {
        self.frames == self.recorded_frames
            && self.rewards == self.recorded_rewards
            && self.max_error.max() <= tolerance
            && self.max_reward_error <= tolerance
            && self.lane_mismatches == 0
            && self.crash_mismatches == 0
            && self.impact_mismatches == 0
            && self.vehicle_count_mismatches == 0
    }
}

struct Ctx<'a> {
    file: &'a str,
}

impl Ctx<'_> {
    fn bad(&self, field: &str, reason: impl Into<String>) -> TrafficError {
        TrafficError::BadRecording {
            file: self.file.to_owned(),
            field: field.to_owned(),
            reason: reason.into(),
        }
    }

    fn get<'v>(&self, v: &'v Value, path: &str, key: &str) -> Result<&'v Value, TrafficError> {
        v.get(key).ok_or_else(|| self.bad(&join(path, key), "missing"))
    }

    fn f64(&self, v: &Value, path: &str) -> Result<f64, TrafficError> {
        v.as_f64().ok_or_else(|| self.bad(path, format!("expected a number, found {}", short(v))))
    }

    fn num(&self, v: &Value, path: &str, key: &str) -> Result<f64, TrafficError> {
        self.f64(self.get(v, path, key)?, &join(path, key))
    }

    fn opt_num(&self, v: &Value, path: &str, key: &str) -> Result<Option<f64>, TrafficError> {
        match v.get(key) {
            None | Some(Value::Null) => Ok(None),
            Some(x) => self.f64(x, &join(path, key)).map(Some),
        }
    }

    fn boolean(&self, v: &Value, path: &str, key: &str) -> Result<bool, TrafficError> {
        let x = self.get(v, path, key)?;
        x.as_bool().or_else(|| x.as_u64().map(|n| n != 0)).ok_or_else(|| {
            self.bad(&join(path, key), format!("expected a boolean, found {}", short(x)))
        })
    }

    fn array<'v>(&self, v: &'v Value, path: &str) -> Result<&'v Vec<Value>, TrafficError> {
        v.as_array().ok_or_else(|| self.bad(path, format!("expected an array, found {}", short(v))))
    }

    fn vec2(&self, v: &Value, path: &str, key: &str) -> Result<DVec2, TrafficError> {
        let p = join(path, key);
        let a = self.array(self.get(v, path, key)?, &p)?;
        if a.len() != 2 {
            return Err(self.bad(&p, format!("expected 2 numbers, found {}", a.len())));
        }
        Ok(DVec2::new(self.f64(&a[0], &format!("{p}[0]"))?, self.f64(&a[1], &format!("{p}[1]"))?))
    }

    /// An optional `[dx, dy]`: `None` when `key` is absent, `Some(None)` when it is null.
    fn opt_vec2(
        &self,
        v: &Value,
        path: &str,
        key: &str,
    ) -> Result<Option<Option<DVec2>>, TrafficError> {
        match v.get(key) {
            None => Ok(None),
            Some(Value::Null) => Ok(Some(None)),
            Some(_) => self.vec2(v, path, key).map(|d| Some(Some(d))),
        }
    }

    fn floats<const N: usize>(&self, v: &Value, path: &str) -> Result<[f64; N], TrafficError> {
        let a = self.array(v, path)?;
        if a.len() != N {
            return Err(self.bad(path, format!("expected {N} numbers, found {}", a.len())));
        }
        let mut out = [0.0; N];
        for (k, x) in a.iter().enumerate() {
            out[k] = self.f64(x, &format!("{path}[{k}]"))?;
        }
        Ok(out)
    }

    fn node(&self, v: &Value, path: &str) -> Result<String, TrafficError> {
        match v {
            Value::String(s) => Ok(s.clone()),
            Value::Number(n) => Ok(n.to_string()),
            other => Err(self.bad(path, format!("expected a node name, found {}", short(other)))),
        }
    }

    /// `[from, to, id]` with `id` possibly null.
    fn raw_index(
        &self,
        v: &Value,
        path: &str,
    ) -> Result<(String, String, Option<usize>), TrafficError> {
        let a = self.array(v, path)?;
        if a.len() != 3 {
            return Err(self.bad(path, format!("expected [from, to, id], found {}", short(v))));
        }
        let id = match &a[2] {
            Value::Null => None,
            x => Some(x.as_u64().and_then(|n| usize::try_from(n).ok()).ok_or_else(|| {
                self.bad(&format!("{path}[2]"), format!("expected a lane id, found {}", short(x)))
            })?),
        };
        Ok((self.node(&a[0], &format!("{path}[0]"))?, self.node(&a[1], &format!("{path}[1]"))?, id))
    }

    fn lane_index(
        &self,
        net: &RoadNetwork,
        v: &Value,
        path: &str,
    ) -> Result<LaneIndex, TrafficError> {
        let (f, t, id) = self.raw_index(v, path)?;
        let id = id.ok_or_else(|| self.bad(path, "lane id is null"))?;
        net.lane_index(&f, &t, id).map_err(|e| self.bad(path, e.to_string()))
    }
}

fn join(path: &str, key: &str) -> String {
    if path.is_empty() { key.to_owned() } else { format!("{path}.{key}") }
}

/// The JSON text of `v`, cut after its first 40 characters (not bytes: a cut never splits a
/// multi-byte character) with `...` appended when longer.
fn short(v: &Value) -> String {
    const KEEP: usize = 40;
    let s = v.to_string();
    match s.char_indices().nth(KEEP) {
        Some((cut, _)) => format!("{}...", &s[..cut]),
        None => s,
    }
}

fn profile_of(ctx: &Ctx<'_>, root: &Value) -> Result<Profile, TrafficError> {
    let versions = ctx.get(root, "", "versions")?;
    let he = ctx.get(versions, "versions", "highway-env")?;
    let s = he.as_str().ok_or_else(|| ctx.bad("versions.highway-env", "expected a string"))?;
    if s.starts_with("1.12") {
        Ok(Profile::V1_12)
    } else if s.starts_with("git") || s.contains("2018") {
        Ok(Profile::V2018)
    } else {
        Err(ctx.bad(
            "versions.highway-env",
            format!("unknown version `{s}`: expected 1.12.x or the 2018 git tree"),
        ))
    }
}

fn parse_lane(
    ctx: &Ctx<'_>,
    v: &Value,
    path: &str,
) -> Result<(String, String, usize, Lane), TrafficError> {
    let (f, t, id) = ctx.raw_index(ctx.get(v, path, "index")?, &join(path, "index"))?;
    let id = id.ok_or_else(|| ctx.bad(&join(path, "index"), "lane id is null"))?;
    let width = ctx.num(v, path, "width")?;
    let speed_limit = ctx.opt_num(v, path, "speed_limit")?;
    let forbidden = v.get("forbidden").and_then(Value::as_bool).unwrap_or(false);
    let mut line_types = [LineType::None; 2];
    if let Some(lt) = v.get("line_types") {
        let p = join(path, "line_types");
        let a = ctx.array(lt, &p)?;
        for (k, x) in a.iter().take(2).enumerate() {
            line_types[k] = x
                .as_u64()
                .and_then(LineType::from_code)
                .ok_or_else(|| ctx.bad(&format!("{p}[{k}]"), "expected a line type code 0..=3"))?;
        }
    }
    let kind_path = join(path, "kind");
    let kind = ctx
        .get(v, path, "kind")?
        .as_str()
        .ok_or_else(|| ctx.bad(&kind_path, "expected a string"))?;
    let shape = match kind {
        "straight" => {
            Shape::Straight { start: ctx.vec2(v, path, "start")?, end: ctx.vec2(v, path, "end")? }
        }
        "sine" => Shape::Sine {
            start: ctx.vec2(v, path, "start")?,
            end: ctx.vec2(v, path, "end")?,
            amplitude: ctx.num(v, path, "amplitude")?,
            pulsation: ctx.num(v, path, "pulsation")?,
            phase: ctx.num(v, path, "phase")?,
        },
        "circular" => Shape::Circular {
            center: ctx.vec2(v, path, "center")?,
            radius: ctx.num(v, path, "radius")?,
            start_phase: ctx.num(v, path, "start_phase")?,
            end_phase: ctx.num(v, path, "end_phase")?,
            direction: ctx.num(v, path, "direction")?,
        },
        other => {
            return Err(ctx.bad(
                &kind_path,
                format!("unknown lane kind `{other}`: expected straight, sine or circular"),
            ));
        }
    };
    if !(width.is_finite() && width > 0.0) {
        return Err(
            ctx.bad(&join(path, "width"), format!("expected a positive width, found {width}"))
        );
    }
    let lane = Lane::new(shape, width, speed_limit, forbidden, line_types);
    if let Some(len) = ctx.opt_num(v, path, "length")?
        && (len - lane.length()).abs() > 1e-6 * (1.0 + len.abs())
    {
        return Err(ctx.bad(
            &join(path, "length"),
            format!("recorded length {len} but the geometry gives {}", lane.length()),
        ));
    }
    Ok((f, t, id, lane))
}

fn parse_network(ctx: &Ctx<'_>, root: &Value) -> Result<RoadNetwork, TrafficError> {
    let road = ctx.get(root, "", "road")?;
    let (lanes, path) = match road.get("lanes_detail") {
        Some(l) => (l, "road.lanes_detail".to_owned()),
        None => (road, "road".to_owned()),
    };
    let lanes = ctx.array(lanes, &path)?;
    let mut net = RoadNetwork::new();
    for (k, l) in lanes.iter().enumerate() {
        let p = format!("{path}[{k}]");
        let (f, t, id, lane) = parse_lane(ctx, l, &p)?;
        let got = net.add_lane(&f, &t, lane);
        if usize::from(got.id) != id {
            return Err(ctx.bad(
                &join(&p, "index"),
                format!("lane id {id} but it is lane {} of its road in list order", got.id),
            ));
        }
    }
    if net.is_empty() {
        return Err(ctx.bad(&path, "no lanes"));
    }
    Ok(net)
}

fn parse_route(
    ctx: &Ctx<'_>,
    net: &RoadNetwork,
    v: &Value,
    path: &str,
) -> Result<Route, TrafficError> {
    let a = ctx.array(v, path)?;
    let mut steps = Vec::with_capacity(a.len());
    for (k, s) in a.iter().enumerate() {
        let p = format!("{path}[{k}]");
        let (f, t, id) = ctx.raw_index(s, &p)?;
        let road = net.road_index(&f, &t).map_err(|e| ctx.bad(&p, e.to_string()))?;
        if let Some(id) = id
            && id >= net.lane_count(road)
        {
            return Err(ctx
                .bad(&p, format!("lane id {id} but the road has {} lanes", net.lane_count(road))));
        }
        steps.push(RouteStep { road, lane: id.map(|i| i as u16) });
    }
    Route::new(&steps).map_err(|e| ctx.bad(path, e.to_string()))
}

fn parse_params(
    ctx: &Ctx<'_>,
    v: &Value,
    path: &str,
    defaults: DriverParams,
) -> Result<DriverParams, TrafficError> {
    let mut p = defaults;
    let fields: [(&str, &mut f64); 10] = [
        ("DELTA", &mut p.delta),
        ("COMFORT_ACC_MAX", &mut p.comfort_acc_max),
        ("COMFORT_ACC_MIN", &mut p.comfort_acc_min),
        ("ACC_MAX", &mut p.acc_max),
        ("DISTANCE_WANTED", &mut p.distance_wanted),
        ("TIME_WANTED", &mut p.time_wanted),
        ("POLITENESS", &mut p.politeness),
        ("LANE_CHANGE_MIN_ACC_GAIN", &mut p.lane_change_min_acc_gain),
        ("LANE_CHANGE_MAX_BRAKING_IMPOSED", &mut p.lane_change_max_braking_imposed),
        ("LANE_CHANGE_DELAY", &mut p.lane_change_delay),
    ];
    for (key, slot) in fields {
        if let Some(x) = ctx.opt_num(v, path, key)? {
            *slot = x;
        }
    }
    Ok(p)
}

struct Initial {
    vehicles: Vec<Vehicle>,
    grid: Option<SpeedGrid>,
    interval_index: Option<usize>,
}

fn parse_initial(
    ctx: &Ctx<'_>,
    root: &Value,
    net: &RoadNetwork,
    profile: Profile,
) -> Result<Initial, TrafficError> {
    let list = ctx.array(ctx.get(root, "", "initial")?, "initial")?;
    let mut vehicles = Vec::with_capacity(list.len());
    let mut grid = None;
    let mut interval_index = None;
    for (k, v) in list.iter().enumerate() {
        let path = format!("initial[{k}]");
        let params = ctx.get(v, &path, "params")?;
        let ppath = join(&path, "params");
        let class = ctx
            .get(params, &ppath, "class")?
            .as_str()
            .ok_or_else(|| ctx.bad(&join(&ppath, "class"), "expected a string"))?;
        let behavior = match class {
            "MDPVehicle" => {
                let idx = ctx.num(v, &path, "speed_index")?;
                if !((0.0..8.0).contains(&idx) && idx.fract().abs() < f64::EPSILON) {
                    return Err(ctx.bad(
                        &join(&path, "speed_index"),
                        format!("expected an index 0..8, found {idx}"),
                    ));
                }
                let g = if let Some(speeds) = params.get("target_speeds") {
                    let p = join(&ppath, "target_speeds");
                    let a = ctx.array(speeds, &p)?;
                    let s: Vec<f64> = a
                        .iter()
                        .enumerate()
                        .map(|(i, x)| ctx.f64(x, &format!("{p}[{i}]")))
                        .collect::<Result<_, _>>()?;
                    SpeedGrid::new(&s)
                        .ok_or_else(|| ctx.bad(&p, "expected 2 to 8 increasing speeds"))?
                } else {
                    let min = ctx.num(params, &ppath, "SPEED_MIN")?;
                    let max = ctx.num(params, &ppath, "SPEED_MAX")?;
                    let count = ctx.num(params, &ppath, "SPEED_COUNT")?;
                    if !(min.is_finite() && max.is_finite() && min < max) {
                        return Err(ctx.bad(
                            &join(&ppath, "SPEED_MAX"),
                            format!("{max}: expected a finite speed above SPEED_MIN = {min}"),
                        ));
                    }
                    SpeedGrid::uniform(min, max, count as usize).ok_or_else(|| {
                        ctx.bad(
                            &join(&ppath, "SPEED_COUNT"),
                            format!("{count}: expected 2 to 8 speeds"),
                        )
                    })?
                };
                if idx as usize >= g.len() {
                    return Err(ctx.bad(
                        &join(&path, "speed_index"),
                        format!("index {idx} beyond the {}-speed grid", g.len()),
                    ));
                }
                grid = Some(g);
                Behavior::Ego { speed_index: idx as u8 }
            }
            "IDMVehicle" => Behavior::Idm,
            "LinearVehicle" | "IntervalVehicle" => {
                if class == "IntervalVehicle" {
                    interval_index = Some(k);
                }
                let nominal = LinearParams::nominal(profile);
                let theta_a = match params.get("ACCELERATION_PARAMETERS") {
                    Some(a) => ctx.floats::<3>(a, &join(&ppath, "ACCELERATION_PARAMETERS"))?,
                    None => nominal.theta_a,
                };
                let theta_b = match params.get("STEERING_PARAMETERS") {
                    Some(a) => ctx.floats::<2>(a, &join(&ppath, "STEERING_PARAMETERS"))?,
                    None => nominal.theta_b,
                };
                Behavior::Linear(LinearParams { theta_a, theta_b })
            }
            other => {
                return Err(ctx.bad(
                    &join(&ppath, "class"),
                    format!("unknown vehicle class `{other}`: expected MDPVehicle, IDMVehicle, LinearVehicle or IntervalVehicle"),
                ));
            }
        };
        let defaults = match behavior {
            Behavior::Linear(_) => DriverParams::linear(profile),
            _ => DriverParams::idm(profile),
        };
        let lane =
            ctx.lane_index(net, ctx.get(v, &path, "lane_index")?, &join(&path, "lane_index"))?;
        let target_lane = ctx.lane_index(
            net,
            ctx.get(v, &path, "target_lane_index")?,
            &join(&path, "target_lane_index"),
        )?;
        let route = match v.get("route") {
            None | Some(Value::Null) => Route::default(),
            Some(r) => parse_route(ctx, net, r, &join(&path, "route"))?,
        };
        let vehicle = Vehicle {
            position: DVec2::new(ctx.num(v, &path, "x")?, ctx.num(v, &path, "y")?),
            heading: ctx.num(v, &path, "heading")?,
            speed: ctx.num(v, &path, "speed")?,
            steering: ctx.opt_num(v, &path, "steering")?.unwrap_or(0.0),
            acceleration: ctx.opt_num(v, &path, "acceleration")?.unwrap_or(0.0),
            crashed: ctx.boolean(v, &path, "crashed")?,
            impact: ctx.opt_vec2(v, &path, "impact")?.flatten(),
            lane,
            target_lane,
            target_speed: ctx.num(v, &path, "target_speed")?,
            route,
            timer: ctx.opt_num(v, &path, "timer")?.unwrap_or(0.0),
            behavior,
            params: parse_params(ctx, params, &ppath, defaults)?,
            enable_lane_change: params
                .get("enable_lane_change")
                .and_then(Value::as_bool)
                .unwrap_or(true),
        };
        vehicles.push(vehicle);
    }
    if vehicles.is_empty() {
        return Err(ctx.bad("initial", "no vehicles"));
    }
    Ok(Initial { vehicles, grid, interval_index })
}

fn parse_state(
    ctx: &Ctx<'_>,
    net: &RoadNetwork,
    v: &Value,
    path: &str,
) -> Result<RecordedState, TrafficError> {
    Ok(RecordedState {
        position: DVec2::new(ctx.num(v, path, "x")?, ctx.num(v, path, "y")?),
        heading: ctx.num(v, path, "heading")?,
        speed: ctx.num(v, path, "speed")?,
        crashed: ctx.boolean(v, path, "crashed")?,
        lane: ctx.lane_index(net, ctx.get(v, path, "lane_index")?, &join(path, "lane_index"))?,
        impact: ctx.opt_vec2(v, path, "impact")?,
    })
}

impl Recording {
    /// Parses a recording. `profile` overrides the one read from `versions`.
    ///
    /// # Errors
    /// [`TrafficError::BadRecording`] naming `file` and the offending field.
    pub fn parse(file: &str, text: &str, profile: Option<Profile>) -> Result<Self, TrafficError> {
        let ctx = Ctx { file };
        let root: Value = serde_json::from_str(text)
            .map_err(|e| ctx.bad("<root>", format!("invalid JSON: {e}")))?;
        let profile = match profile {
            Some(p) => p,
            None => profile_of(&ctx, &root)?,
        };
        let name = root.get("name").and_then(Value::as_str).unwrap_or(file).to_owned();
        let net = Arc::new(parse_network(&ctx, &root)?);
        let initial = parse_initial(&ctx, &root, &net, profile)?;
        let dt = ctx.num(&root, "", "dt")?;
        if !(dt.is_finite() && dt > 0.0) {
            return Err(ctx.bad("dt", format!("expected a positive time step, found {dt}")));
        }
        let frames_v = ctx.array(ctx.get(&root, "", "frames")?, "frames")?;
        if frames_v.is_empty() {
            return Err(ctx.bad("frames", "expected at least one frame to compare, found none"));
        }
        let is_roundabout = root.get("steps").is_some_and(Value::is_array);
        let kind = if is_roundabout {
            RecordingKind::Roundabout
        } else if frames_v.first().is_some_and(|f| f.get("nominal").is_some()) {
            RecordingKind::IntervalStraight
        } else {
            RecordingKind::Straight
        };
        let n = initial.vehicles.len();
        let mut frames = Vec::with_capacity(frames_v.len());
        for (k, f) in frames_v.iter().enumerate() {
            let path = format!("frames[{k}]");
            let mut states = Vec::with_capacity(n);
            match kind {
                RecordingKind::IntervalStraight => {
                    let nominal_at = initial.interval_index.ok_or_else(|| {
                        ctx.bad("initial", "no IntervalVehicle for the nominal trajectory")
                    })?;
                    // The 2018 follow file's frame 0 has no `others`: the initial states stand in.
                    let initial_list = ctx.array(ctx.get(&root, "", "initial")?, "initial")?;
                    let others_initial: Vec<Value> = initial_list
                        .iter()
                        .enumerate()
                        .filter(|(i, _)| *i != nominal_at)
                        .map(|(_, v)| v.clone())
                        .collect();
                    let others = match f.get("others") {
                        None if k == 0 => &others_initial,
                        _ => ctx.array(ctx.get(f, &path, "others")?, &join(&path, "others"))?,
                    };
                    let mut others = others.iter().enumerate();
                    for i in 0..n {
                        if i == nominal_at {
                            states.push(parse_state(
                                &ctx,
                                &net,
                                ctx.get(f, &path, "nominal")?,
                                &join(&path, "nominal"),
                            )?);
                        } else {
                            let (j, o) = others.next().ok_or_else(|| {
                                ctx.bad(
                                    &join(&path, "others"),
                                    format!("expected {} vehicles", n - 1),
                                )
                            })?;
                            states.push(parse_state(
                                &ctx,
                                &net,
                                o,
                                &format!("{path}.others[{j}]"),
                            )?);
                        }
                    }
                }
                _ => {
                    let list =
                        ctx.array(ctx.get(f, &path, "vehicles")?, &join(&path, "vehicles"))?;
                    if list.len() != n {
                        return Err(ctx.bad(
                            &join(&path, "vehicles"),
                            format!("expected {n} vehicles as in `initial`, found {}", list.len()),
                        ));
                    }
                    for (i, v) in list.iter().enumerate() {
                        states.push(parse_state(&ctx, &net, v, &format!("{path}.vehicles[{i}]"))?);
                    }
                }
            }
            frames.push(states);
        }
        let (mut actions, mut rewards) = (Vec::new(), Vec::new());
        let mut frames_per_decision = 1;
        let mut duration = u32::MAX;
        if is_roundabout {
            let steps = ctx.array(ctx.get(&root, "", "steps")?, "steps")?;
            for (k, s) in steps.iter().enumerate() {
                let path = format!("steps[{k}]");
                let a = ctx.get(s, &path, "action")?;
                let action = a.as_u64().and_then(MetaAction::from_index).ok_or_else(|| {
                    ctx.bad(
                        &join(&path, "action"),
                        format!("expected an action index 0..=4, found {}", short(a)),
                    )
                })?;
                actions.push(action);
                rewards.push(ctx.num(s, &path, "reward")?);
            }
            let frames = match root.get("frames_per_policy_step") {
                Some(x) => ctx.f64(x, "frames_per_policy_step")?,
                None => {
                    let config = ctx.get(&root, "", "config")?;
                    let sim = ctx.num(config, "config", "simulation_frequency")?;
                    let pol = ctx.num(config, "config", "policy_frequency")?;
                    (sim / pol).floor()
                }
            };
            frames_per_decision = whole(frames, 1, 1000).ok_or_else(|| {
                ctx.bad(
                    "frames_per_policy_step",
                    format!(
                        "expected a whole number of frames per decision in 1..=1000, found {frames}"
                    ),
                )
            })?;
            duration = match root.get("DURATION") {
                Some(x) => {
                    let d = ctx.f64(x, "DURATION")?;
                    whole(d, 0, 1_000_000).ok_or_else(|| {
                        ctx.bad(
                            "DURATION",
                            format!("expected a whole number of decisions, found {d}"),
                        )
                    })?
                }
                None => root
                    .get("config")
                    .and_then(|c| c.get("duration"))
                    .and_then(Value::as_f64)
                    .and_then(|d| whole(d, 0, 1_000_000))
                    .unwrap_or(u32::MAX),
            };
        }
        let grid = initial.grid.unwrap_or_default();
        let mut scene = Scene::new(net, profile, grid, 0);
        for (i, v) in initial.vehicles.into_iter().enumerate() {
            scene.push(v).map_err(|e| TrafficError::BadRecording {
                file: file.to_owned(),
                field: format!("initial[{i}]"),
                reason: e.to_string(),
            })?;
        }
        Ok(Self {
            file: file.to_owned(),
            name,
            profile,
            kind,
            scene,
            dt,
            frames,
            actions,
            rewards,
            frames_per_decision,
            duration,
        })
    }

    /// Replays the recording and compares every frame and reward.
    #[must_use]
    pub fn replay(&self) -> ReplayReport {
        let mut scene = self.scene.clone();
        let mut report = ReplayReport {
            file: self.file.clone(),
            name: self.name.clone(),
            profile: self.profile,
            kind: self.kind,
            frames: 0,
            recorded_frames: self.frames.len(),
            vehicle_count_mismatches: 0,
            vehicles: scene.vehicles().len(),
            max_error: StateErrors::default(),
            lane_mismatches: 0,
            crash_mismatches: 0,
            impact_mismatches: 0,
            rewards: 0,
            recorded_rewards: self.rewards.len(),
            max_reward_error: 0.0,
            first_divergent_frame: None,
        };
        compare(&mut report, &scene, self.frames.first());
        match self.kind {
            RecordingKind::Straight | RecordingKind::IntervalStraight => {
                for k in 1..self.frames.len() {
                    scene.act();
                    // `dt` was checked when the recording was parsed.
                    scene.step_unchecked(self.dt);
                    compare(&mut report, &scene, self.frames.get(k));
                }
            }
            RecordingKind::Roundabout => {
                let model = RewardModel::of(self.profile);
                let mut frame = 1;
                for (k, &action) in self.actions.iter().enumerate() {
                    let outcome = run_decision(
                        &mut scene,
                        action,
                        self.frames_per_decision,
                        self.dt,
                        self.duration,
                        |s| {
                            compare(&mut report, s, self.frames.get(frame));
                            frame += 1;
                        },
                    );
                    let reward = model.reward(&scene, action);
                    let _ = outcome;
                    report.rewards += 1;
                    report.max_reward_error =
                        worse(report.max_reward_error, (reward - self.rewards[k]).abs());
                }
            }
        }
        report
    }
}

/// `x` as a `u32` if it is a whole number in `lo..=hi`.
fn whole(x: f64, lo: u32, hi: u32) -> Option<u32> {
    (x.fract() == 0.0 && x >= f64::from(lo) && x <= f64::from(hi)).then_some(x as u32)
}

fn compare(report: &mut ReplayReport, scene: &Scene, expected: Option<&Vec<RecordedState>>) {
    let Some(expected) = expected else { return };
    let frame = report.frames;
    report.frames += 1;
    let mut worst = 0.0f64;
    if scene.vehicles().len() != expected.len() {
        report.vehicle_count_mismatches += 1;
    }
    for (v, e) in scene.vehicles().iter().zip(expected) {
        let err = &mut report.max_error;
        let dx = (v.position.x - e.position.x).abs();
        let dy = (v.position.y - e.position.y).abs();
        let dh = (v.heading - e.heading).abs();
        let ds = (v.speed - e.speed).abs();
        err.x = worse(err.x, dx);
        err.y = worse(err.y, dy);
        err.heading = worse(err.heading, dh);
        err.speed = worse(err.speed, ds);
        worst = worse(worse(worst, dx), worse(worse(dy, dh), ds));
        if v.lane != e.lane {
            report.lane_mismatches += 1;
        }
        if v.crashed != e.crashed {
            report.crash_mismatches += 1;
        }
        match (v.impact, e.impact) {
            (_, None) | (None, Some(None)) => {}
            (Some(a), Some(Some(b))) => {
                let d = worse((a.x - b.x).abs(), (a.y - b.y).abs());
                err.impact = worse(err.impact, d);
                worst = worse(worst, d);
            }
            (Some(_), Some(None)) | (None, Some(Some(_))) => report.impact_mismatches += 1,
        }
    }
    if (worst > 1e-6 || worst.is_nan()) && report.first_divergent_frame.is_none() {
        report.first_divergent_frame = Some(frame);
    }
}

/// Parses and replays a file's text.
///
/// # Errors
/// [`TrafficError::BadRecording`] naming the file and field.
pub fn replay_text(
    file: &str,
    text: &str,
    profile: Option<Profile>,
) -> Result<ReplayReport, TrafficError> {
    Ok(Recording::parse(file, text, profile)?.replay())
}
