//! The native core of the `robust_control` Python package (PyO3, stable ABI 3.9+).
//!
//! The Python package (`python/robust_control`) is the interface; this module is what it
//! calls: the roundabout env ([`harness::GymEnv`]), the agents of the paper ([`harness::Agent`]:
//! OPD, DROP and IRC), the interval prediction of a scene and the experiment runner. Values
//! cross the boundary as Python numbers, strings and `bytes` (arrays, which the package views
//! with `numpy.frombuffer`).
//!
//! Every error a caller can cause comes back as a Python `ValueError` (or `TypeError`, raised by
//! PyO3's argument conversion) whose message names the value; nothing here panics on input.
//!
//! ```text
//! >>> import gymnasium, robust_control
//! >>> env = gymnasium.make("robust_control/roundabout-v0")
//! >>> obs, info = env.reset(seed=0)
//! >>> agent = robust_control.DROP(budget=50)
//! >>> obs, reward, terminated, truncated, info = env.step(agent.act(env))
//! ```

use std::path::PathBuf;

use harness::{
    Agent, AgentSpec, Episode, ExperimentArgs, ExperimentConfig, GymConfig, GymEnv, GymError,
    MergeArgs, RenderSettings, RoundaboutRunner, Shard, parse_profile,
};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyBytes;
use traffic::{
    DT, FRAMES_PER_DECISION, Feature, IntervalRoundabout, KinematicsConfig, MetaAction,
    OtherVehicles, ParamBox, Profile, Recording, RewardScale, RewardWeights, Roundabout,
    RoundaboutConfig, StateBounds,
};

fn value_error(e: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// Little-endian bytes of a float array (the package views them with `numpy.frombuffer`).
fn le_bytes<'py, T: Copy, const K: usize>(
    py: Python<'py>,
    values: &[T],
    to_le: fn(T) -> [u8; K],
) -> Bound<'py, PyBytes> {
    let bytes: Vec<u8> = values.iter().flat_map(|&v| to_le(v)).collect();
    PyBytes::new(py, &bytes)
}

fn f32_bytes<'py>(py: Python<'py>, values: &[f32]) -> Bound<'py, PyBytes> {
    le_bytes(py, values, f32::to_le_bytes)
}

fn f64_bytes<'py>(py: Python<'py>, values: &[f64]) -> Bound<'py, PyBytes> {
    le_bytes(py, values, f64::to_le_bytes)
}

fn profile_of(name: &str) -> PyResult<Profile> {
    parse_profile(name).map_err(|_| {
        PyValueError::new_err(format!("profile {name:?}: expected \"v1.12\" or \"v2018\""))
    })
}

/// The roundabout env (the Python class `robust_control.RoundaboutEnv` wraps it).
#[pyclass(module = "robust_control._core")]
struct Env {
    inner: GymEnv,
}

#[pymethods]
impl Env {
    /// Builds the env from typed settings (the Python wrapper parses highway-env's config dict).
    #[new]
    #[pyo3(signature = (
        profile, other_vehicles, incoming_destination, duration, vehicles_count, features,
        features_range, absolute, normalize, clip, see_behind, collision_reward,
        high_speed_reward, lane_change_reward, normalize_reward, screen_width, screen_height,
        centering_position, scaling
    ))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        profile: &str,
        other_vehicles: &str,
        incoming_destination: Option<usize>,
        duration: u32,
        vehicles_count: usize,
        features: Vec<String>,
        features_range: Option<Vec<(String, f64, f64)>>,
        absolute: bool,
        normalize: bool,
        clip: bool,
        see_behind: bool,
        collision_reward: f64,
        high_speed_reward: f64,
        lane_change_reward: f64,
        normalize_reward: bool,
        screen_width: u32,
        screen_height: u32,
        centering_position: (f64, f64),
        scaling: f64,
    ) -> PyResult<Self> {
        let other_vehicles = match other_vehicles {
            "idm" => OtherVehicles::Idm,
            "linear" => OtherVehicles::Linear,
            other => {
                return Err(PyValueError::new_err(format!(
                    "other_vehicles {other:?}: expected \"idm\" or \"linear\""
                )));
            }
        };
        let features = features
            .iter()
            .map(|f| f.parse::<Feature>())
            .collect::<Result<Vec<_>, _>>()
            .map_err(value_error)?;
        let features_range = features_range
            .map(|ranges| {
                ranges
                    .into_iter()
                    .map(|(name, lo, hi)| Ok((name.parse::<Feature>()?, [lo, hi])))
                    .collect::<Result<Vec<_>, traffic::TrafficError>>()
            })
            .transpose()
            .map_err(value_error)?;
        let config = GymConfig {
            profile: profile_of(profile)?,
            other_vehicles,
            incoming_destination,
            duration,
            observation: KinematicsConfig {
                vehicles_count,
                features,
                features_range,
                absolute,
                normalize,
                clip,
                see_behind,
            },
            reward: RewardWeights {
                collision: collision_reward,
                high_speed: high_speed_reward,
                lane_change: lane_change_reward,
                normalize: normalize_reward,
            },
            render: RenderSettings {
                width: screen_width,
                height: screen_height,
                centering: [centering_position.0, centering_position.1],
                scaling,
            },
        };
        Ok(Self { inner: GymEnv::new(config).map_err(value_error)? })
    }

    /// A copy in the same state (an independent episode from here).
    fn clone(&self) -> Self {
        Self { inner: self.inner.clone() }
    }

    fn __copy__(&self) -> Self {
        self.clone()
    }

    fn __deepcopy__(&self, _memo: &Bound<'_, PyAny>) -> Self {
        self.clone()
    }

    /// The observation's (rows, columns).
    #[getter]
    fn observation_shape(&self) -> (usize, usize) {
        let o = &self.inner.config().observation;
        (o.vehicles_count, o.features.len())
    }

    /// The picture's (height, width).
    #[getter]
    fn screen_shape(&self) -> (u32, u32) {
        let r = &self.inner.config().render;
        (r.height, r.width)
    }

    /// Whether the episode has ended.
    #[getter]
    fn is_over(&self) -> bool {
        self.inner.is_over()
    }

    /// Starts an episode from `seed`; returns the observation (float32 bytes).
    fn reset<'py>(&mut self, py: Python<'py>, seed: u64) -> Bound<'py, PyBytes> {
        f32_bytes(py, self.inner.reset(seed))
    }

    /// Starts an episode from the initial scene of a highway-env recording.
    fn reset_recording<'py>(
        &mut self,
        py: Python<'py>,
        path: PathBuf,
    ) -> PyResult<Bound<'py, PyBytes>> {
        let text = std::fs::read_to_string(&path)
            .map_err(|e| PyValueError::new_err(format!("recording {}: {e}", path.display())))?;
        let file = path.display().to_string();
        let recording = Recording::parse(&file, &text, None).map_err(value_error)?;
        if recording.kind != traffic::RecordingKind::Roundabout {
            return Err(PyValueError::new_err(format!(
                "recording {file}: a {:?} recording, expected a roundabout episode",
                recording.kind
            )));
        }
        let obs = self.inner.reset_to(recording.scene).map_err(|e| match e {
            GymError::BadScene(m) => PyValueError::new_err(format!("recording {file}: {m}")),
            e => value_error(e),
        })?;
        Ok(f32_bytes(py, obs))
    }

    /// One decision: (observation bytes, reward, terminated, truncated, speed, crashed, action,
    /// collision, high_speed, lane_change, on_road).
    #[allow(clippy::type_complexity)]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        action: i64,
    ) -> PyResult<(Bound<'py, PyBytes>, f64, bool, bool, f64, bool, usize, bool, f64, bool, bool)>
    {
        let out = self.inner.step(action).map_err(value_error)?;
        let r = out.info.rewards;
        Ok((
            f32_bytes(py, self.inner.observation()),
            out.reward,
            out.terminated,
            out.truncated,
            out.info.speed,
            out.info.crashed,
            out.info.action,
            r.collision,
            r.high_speed,
            r.lane_change,
            r.on_road,
        ))
    }

    /// The reward components and state of the current scene for `action` (what highway-env's
    /// `info` holds after a reset): (speed, crashed, collision, high_speed, lane_change,
    /// on_road).
    fn info(&self, action: i64) -> PyResult<(f64, bool, bool, f64, bool, bool)> {
        let meta = u64::try_from(action)
            .ok()
            .and_then(MetaAction::from_index)
            .ok_or_else(|| value_error(GymError::BadAction(action)))?;
        let scene = self
            .inner
            .scene()
            .ok_or_else(|| PyValueError::new_err("info called before reset: call reset first"))?;
        let r = traffic::RewardComponents::of(scene, meta);
        let speed = scene.ego().map_or(0.0, |e| e.speed);
        Ok((speed, r.collision, r.collision, r.high_speed, r.lane_change, r.on_road))
    }

    /// The available action indices, in highway-env's order.
    fn available_actions(&self) -> Vec<usize> {
        self.inner.available_actions()
    }

    /// The scene as RGB bytes (height × width × 3).
    fn render<'py>(&self, py: Python<'py>) -> Bound<'py, PyBytes> {
        PyBytes::new(py, &self.inner.render())
    }

    /// The vehicles' states: one (x, y, heading, speed, crashed) per vehicle, ego first.
    fn vehicles(&self) -> Vec<(f64, f64, f64, f64, bool)> {
        self.inner.scene().map_or_else(Vec::new, |s| {
            s.vehicles()
                .iter()
                .map(|v| (v.position.x, v.position.y, v.heading, v.speed, v.crashed))
                .collect()
        })
    }

    /// The interval prediction of the current scene: (lo bytes, hi bytes, vehicles, frames),
    /// float64 arrays of shape (vehicles, frames, 4) for (x, y, heading, speed).
    #[pyo3(signature = (horizon, predictor, actions))]
    fn predict<'py>(
        &self,
        py: Python<'py>,
        horizon: f64,
        predictor: &str,
        actions: Vec<i64>,
    ) -> PyResult<(Bound<'py, PyBytes>, Bound<'py, PyBytes>, usize, usize)> {
        let scene = self.inner.scene().ok_or_else(|| {
            PyValueError::new_err("predict called before reset: call reset first")
        })?;
        if !(horizon.is_finite() && (0.0..=60.0).contains(&horizon)) {
            return Err(PyValueError::new_err(format!(
                "horizon {horizon}: expected seconds in [0, 60]"
            )));
        }
        let actions = actions
            .iter()
            .map(|&a| {
                u64::try_from(a).ok().and_then(MetaAction::from_index).ok_or_else(|| {
                    PyValueError::new_err(format!("action {a}: expected an index in 0..5"))
                })
            })
            .collect::<PyResult<Vec<_>>>()?;
        let config = self.inner.roundabout().config();
        let roundabout = self.inner.roundabout().clone();
        let theta = ParamBox::nominal(config.profile);
        let model = match predictor {
            "sound" => IntervalRoundabout::sound(roundabout, theta),
            "observer" => IntervalRoundabout::authors(roundabout, theta),
            "lpv" => IntervalRoundabout::authors_lpv(roundabout, theta),
            other => {
                return Err(PyValueError::new_err(format!(
                    "predictor {other:?}: expected \"sound\", \"observer\" or \"lpv\""
                )));
            }
        }
        .map_err(value_error)?;
        let mut state = model.interval_state(scene).map_err(value_error)?;
        #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)] // within [0, 900]
        let frames = (horizon / DT).round() as usize;
        let n = scene.vehicles().len();
        let mut per_frame: Vec<Vec<StateBounds>> = Vec::with_capacity(frames + 1);
        let snapshot = |s: &traffic::IntervalScene| -> Vec<StateBounds> {
            (0..n)
                .map(|i| {
                    s.bounds(i).unwrap_or_else(|| StateBounds::point(&s.nominal().vehicles()[i]))
                })
                .collect()
        };
        per_frame.push(snapshot(&state));
        let mut decision = 0;
        while per_frame.len() <= frames {
            let action = actions.get(decision).copied().unwrap_or(MetaAction::Idle);
            decision += 1;
            let before = per_frame.len();
            state.step_decision_with(action, FRAMES_PER_DECISION, DT, u32::MAX, |s| {
                if per_frame.len() <= frames {
                    per_frame.push(snapshot(s));
                }
            });
            if per_frame.len() == before {
                break;
            }
        }
        let count = per_frame.len();
        let (mut lo, mut hi) =
            (Vec::with_capacity(n * count * 4), Vec::with_capacity(n * count * 4));
        for i in 0..n {
            for frame in &per_frame {
                let b = &frame[i];
                for c in [b.x, b.y, b.heading, b.speed] {
                    lo.push(c[0]);
                    hi.push(c[1]);
                }
            }
        }
        Ok((f64_bytes(py, &lo), f64_bytes(py, &hi), n, count))
    }
}

/// One planning agent of the paper (OPD, DROP or IRC), built from its settings as a Table 1
/// config row would give them (and validated the same way).
#[pyclass(module = "robust_control._core")]
struct Planner {
    spec: AgentSpec,
    seed: u64,
    /// The agent, built for the env configuration it last planned in.
    agent: Option<(RoundaboutConfig, Agent)>,
    decisions: u64,
}

#[pymethods]
impl Planner {
    /// An agent: `planner` ("opd", "drop", "irc"), `models` (a model set name of the harness
    /// configs), `budget` in `budget_unit` ("authors": expansions × 5, or "expansions"),
    /// discount `gamma`, seed of the agent's own model draws, optional IRC refinement, and
    /// the models a "sampled-behaviour" agent draws per decision.
    #[new]
    #[pyo3(signature = (planner, models, budget, gamma, budget_unit, seed, refine_rounds=None, refine_pieces=None, samples=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        planner: &str,
        models: &str,
        budget: u64,
        gamma: f64,
        budget_unit: &str,
        seed: u64,
        refine_rounds: Option<u64>,
        refine_pieces: Option<u64>,
        samples: Option<u64>,
    ) -> PyResult<Self> {
        let mut agent = toml::Table::new();
        agent.insert("name".into(), "python".into());
        agent.insert("planner".into(), planner.into());
        agent.insert("models".into(), models.into());
        let budget = i64::try_from(budget).map_err(|_| {
            PyValueError::new_err(format!("budget {budget}: expected at most {}", i64::MAX))
        })?;
        agent.insert("budget".into(), budget.into());
        agent.insert("budget_unit".into(), budget_unit.into());
        agent.insert("gamma".into(), gamma.into());
        if refine_rounds.is_some() || refine_pieces.is_some() {
            let mut refine = toml::Table::new();
            for (key, v) in [("rounds", refine_rounds), ("pieces", refine_pieces)] {
                let v =
                    v.ok_or_else(|| PyValueError::new_err("refine: give both rounds and pieces"))?;
                let v = i64::try_from(v)
                    .map_err(|_| PyValueError::new_err(format!("refine {key} {v}: too large")))?;
                refine.insert(key.into(), v.into());
            }
            agent.insert("refine".into(), refine.into());
        }
        if let Some(m) = samples {
            let m = i64::try_from(m)
                .map_err(|_| PyValueError::new_err(format!("samples {m}: too large")))?;
            agent.insert("samples".into(), m.into());
        }
        let mut experiment = toml::Table::new();
        experiment.insert("name".into(), "python".into());
        experiment.insert("episodes".into(), 1.into());
        experiment.insert("seed".into(), 0.into());
        experiment.insert("profile".into(), "v1.12".into());
        experiment.insert("decisions".into(), 11.into());
        let mut root = toml::Table::new();
        root.insert("experiment".into(), experiment.into());
        root.insert("agent".into(), toml::Value::Array(vec![agent.into()]));
        let config = ExperimentConfig::from_toml_str(&root.to_string(), "agent settings")
            .map_err(value_error)?;
        let spec = config
            .agents
            .into_iter()
            .next()
            .ok_or_else(|| PyValueError::new_err("agent settings: no agent"))?;
        Ok(Self { spec, seed, agent: None, decisions: 0 })
    }

    /// Plans in the env's current scene: (action, planned sequence, value, expansions). The env
    /// is not changed.
    fn plan(&mut self, env: &Env) -> PyResult<(usize, Vec<usize>, f64, usize)> {
        let scene = env
            .inner
            .scene()
            .ok_or_else(|| PyValueError::new_err("the env has not been reset: call reset first"))?;
        let env_config = *env.inner.roundabout().config();
        // The authors' planners plan on the reward in [0, 1] (the 1.12.1 patch, see
        // traffic::RewardScale::Normalised), whatever the env reports.
        let planning = RoundaboutConfig { reward: RewardScale::Normalised, ..env_config };
        if self.agent.as_ref().is_none_or(|(c, _)| *c != planning) {
            let roundabout = Roundabout::new(planning).map_err(value_error)?;
            let ep = Episode {
                agent: &self.spec,
                profile: planning.profile,
                index: 0,
                seed: self.seed,
                decisions: usize::try_from(planning.duration).unwrap_or(usize::MAX),
            };
            let agent = Agent::new(&ep, &roundabout).map_err(value_error)?;
            self.agent = Some((planning, agent));
        }
        let Some((_, agent)) = self.agent.as_mut() else {
            return Err(PyValueError::new_err("agent could not be built"));
        };
        let plan = agent.decide(scene).map_err(value_error)?;
        self.decisions += 1;
        Ok((
            plan.action.index(),
            plan.sequence.iter().map(|a| a.index()).collect(),
            plan.value,
            plan.expansions,
        ))
    }

    /// The validated settings.
    fn __repr__(&self) -> String {
        format!(
            "Planner(planner={:?}, models={:?}, expansions={}, gamma={})",
            self.spec.planner.name(),
            self.spec.models.name(),
            self.spec.budget.expansions(),
            self.spec.gamma
        )
    }
}

/// Runs an experiment (`cargo xtask experiment`): returns (status, output folder).
#[pyfunction]
#[pyo3(signature = (config, out, episodes=None, seed=None, profile=None, threads=None, shard=None))]
#[allow(clippy::too_many_arguments)] // Python keyword arguments
fn run_experiment(
    py: Python<'_>,
    config: String,
    out: PathBuf,
    episodes: Option<u64>,
    seed: Option<u64>,
    profile: Option<String>,
    threads: Option<usize>,
    shard: Option<(u64, u64)>,
) -> PyResult<(String, PathBuf)> {
    let profile = profile.as_deref().map(profile_of).transpose()?;
    let shard = shard.map(|(k, n)| Shard::new(k, n)).transpose().map_err(value_error)?;
    let args = ExperimentArgs {
        config: Some(config),
        episodes,
        seed,
        threads,
        profile,
        out: Some(out),
        shard,
        quiet: true,
    };
    let report =
        py.detach(|| harness::experiment(&args, &RoundaboutRunner)).map_err(value_error)?;
    Ok((report.status(), report.out_dir))
}

/// Merges shard folders (`cargo xtask merge`): returns the status.
#[pyfunction]
fn merge(py: Python<'_>, inputs: Vec<PathBuf>, out: PathBuf) -> PyResult<String> {
    let args = MergeArgs { inputs, out };
    let report = py.detach(|| harness::merge_shards(&args)).map_err(value_error)?;
    Ok(report.status())
}

/// The names of the built-in experiment configs.
#[pyfunction]
fn builtin_configs() -> Vec<&'static str> {
    harness::BUILTIN_CONFIGS.iter().map(|(name, _)| *name).collect()
}

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Env>()?;
    m.add_class::<Planner>()?;
    m.add_function(wrap_pyfunction!(run_experiment, m)?)?;
    m.add_function(wrap_pyfunction!(merge, m)?)?;
    m.add_function(wrap_pyfunction!(builtin_configs, m)?)?;
    Ok(())
}
