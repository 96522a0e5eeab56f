"""The roundabout as a gymnasium env: highway-env's ``roundabout-v0``, simulated in Rust.

``gymnasium.make("robust_control/roundabout-v0", config={...})`` accepts the highway-env config
keys that apply to the roundabout, plus ``"profile"`` (``"v1.12"``, the default, is highway-env
1.12.1; ``"v2018"`` is the paper-era code). With the defaults, the action space, observation,
reward, ``terminated`` / ``truncated`` and ``info`` are those of highway-env 1.12.1.
"""

from __future__ import annotations

import copy
import math
import operator
import os
from typing import Any, Dict, Optional, Tuple

import gymnasium
import numpy as np
from gymnasium import spaces

from . import _core

IDM_VEHICLE = "highway_env.vehicle.behavior.IDMVehicle"
LINEAR_VEHICLE = "highway_env.vehicle.behavior.LinearVehicle"
_VEHICLE_TYPES = {IDM_VEHICLE: "idm", LINEAR_VEHICLE: "linear"}
_TARGET_SPEEDS = {"v1.12": [0.0, 8.0, 16.0], "v2018": [0.0, 5.0, 10.0, 15.0]}
_FEATURES = ("presence", "x", "y", "vx", "vy", "heading", "cos_h", "sin_h")

#: highway-env 1.12.1's ``KinematicObservation`` defaults (used when ``observation`` is given
#: without some of its keys: highway-env replaces the whole ``observation`` dict).
KINEMATICS_DEFAULTS: Dict[str, Any] = {
    "type": "Kinematics",
    "vehicles_count": 5,
    "features": ["presence", "x", "y", "vx", "vy"],
    "features_range": None,
    "absolute": False,
    "normalize": True,
    "clip": True,
    "see_behind": False,
    "observe_intentions": False,
    "include_obstacles": True,
    "order": "sorted",
}


def default_config() -> Dict[str, Any]:
    """The env's default config: highway-env 1.12.1's ``roundabout-v0``, plus ``profile``."""
    return {
        "profile": "v1.12",
        "observation": {
            "type": "Kinematics",
            "absolute": True,
            "features_range": {"x": [-100, 100], "y": [-100, 100], "vx": [-15, 15], "vy": [-15, 15]},
        },
        "action": {"type": "DiscreteMetaAction", "target_speeds": [0, 8, 16]},
        "simulation_frequency": 15,
        "policy_frequency": 1,
        "other_vehicles_type": IDM_VEHICLE,
        "screen_width": 600,
        "screen_height": 600,
        "centering_position": [0.5, 0.6],
        "scaling": 5.5,
        "show_trajectories": False,
        "render_agent": True,
        "offscreen_rendering": True,
        "manual_control": False,
        "real_time_rendering": False,
        "neighbour_vehicles_connected_lanes": False,
        "incoming_vehicle_destination": None,
        "collision_reward": -1,
        "high_speed_reward": 0.2,
        "right_lane_reward": 0,
        "lane_change_reward": -0.05,
        "duration": 11,
        "normalize_reward": True,
    }


def _bool(key: str, value: Any) -> bool:
    if not isinstance(value, (bool, np.bool_)):
        raise TypeError(f"{key} = {value!r}: expected a bool")
    return bool(value)


def _int(key: str, value: Any, low: int, high: int) -> int:
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)):
        raise TypeError(f"{key} = {value!r}: expected an integer")
    if not low <= int(value) <= high:
        raise ValueError(f"{key} = {value!r}: expected an integer in [{low}, {high}]")
    return int(value)


def _duration(value: Any) -> int:
    """highway-env truncates when its time (one per decision) reaches `duration`: a duration of
    5.5 ends after 6 decisions."""
    d = _float("duration", value)
    if not 1 <= d <= 100_000:
        raise ValueError(f"duration = {value!r}: expected a number of decisions in [1, 100000]")
    return int(math.ceil(d))


def _float(key: str, value: Any) -> float:
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise TypeError(f"{key} = {value!r}: expected a number")
    if not math.isfinite(float(value)):
        raise ValueError(f"{key} = {value!r}: expected a finite number")
    return float(value)


def _pair(key: str, value: Any) -> Tuple[float, float]:
    if not isinstance(value, (list, tuple, np.ndarray)) or len(value) != 2:
        raise TypeError(f"{key} = {value!r}: expected a pair of numbers")
    return _float(key, value[0]), _float(key, value[1])


def _fixed(key: str, value: Any, allowed: Any) -> None:
    if value != allowed:
        raise ValueError(f"{key} = {value!r}: unsupported value (only {allowed!r} is supported)")


def _observation(obs: Any) -> Dict[str, Any]:
    if not isinstance(obs, dict):
        raise TypeError(f"observation = {obs!r}: expected a dict")
    unknown = sorted(set(obs) - set(KINEMATICS_DEFAULTS))
    if unknown:
        raise ValueError(f"observation key {unknown[0]!r}: unknown (known: {sorted(KINEMATICS_DEFAULTS)})")
    o = dict(KINEMATICS_DEFAULTS, **obs)
    _fixed("observation.type", o["type"], "Kinematics")
    _fixed("observation.order", o["order"], "sorted")
    _fixed("observation.observe_intentions", o["observe_intentions"], False)
    _bool("observation.include_obstacles", o["include_obstacles"])
    features = o["features"]
    if not isinstance(features, (list, tuple)) or not all(isinstance(f, str) for f in features):
        raise TypeError(f"observation.features = {features!r}: expected a list of names")
    for f in features:
        if f not in _FEATURES:
            raise ValueError(f"observation.features: {f!r} is not supported (supported: {list(_FEATURES)})")
    ranges = o["features_range"]
    if not ranges:
        ranges = None  # highway-env: no ranges given, the defaults are taken at the first observation
    if ranges is not None:
        if not isinstance(ranges, dict):
            raise TypeError(f"observation.features_range = {ranges!r}: expected a dict")
        for name in ranges:
            if name not in ("x", "y", "vx", "vy"):
                raise ValueError(f"observation.features_range: {name!r} is not supported (x, y, vx, vy)")
        ranges = [(name,) + _pair(f"observation.features_range.{name}", r) for name, r in ranges.items()]
    return {
        "vehicles_count": _int("observation.vehicles_count", o["vehicles_count"], 1, 64),
        "features": list(features),
        "features_range": ranges,
        "absolute": _bool("observation.absolute", o["absolute"]),
        "normalize": _bool("observation.normalize", o["normalize"]),
        "clip": _bool("observation.clip", o["clip"]),
        "see_behind": _bool("observation.see_behind", o["see_behind"]),
    }


def parse_config(config: Optional[Dict[str, Any]]) -> Tuple[Dict[str, Any], Dict[str, Any]]:
    """Validates a highway-env style config (a shallow update of :func:`default_config`, as
    highway-env's ``configure``): returns (the full config, the native env's arguments).

    Raises ``ValueError`` naming an unknown key or an unsupported value, ``TypeError`` naming a
    value of the wrong type.
    """
    full = default_config()
    if config is not None:
        if not isinstance(config, dict):
            raise TypeError(f"config = {config!r}: expected a dict")
        for key in config:
            if key not in full:
                raise ValueError(f"config key {key!r}: unknown for robust_control/roundabout-v0 (known: {sorted(full)})")
        full.update(copy.deepcopy(config))
    profile = full["profile"]
    if profile not in _TARGET_SPEEDS:
        raise ValueError(f"profile = {profile!r}: expected 'v1.12' or 'v2018'")
    if "action" not in (config or {}) and profile == "v2018":
        full["action"] = {"type": "DiscreteMetaAction", "target_speeds": [0, 5, 10, 15]}
    action = full["action"]
    if not isinstance(action, dict):
        raise TypeError(f"action = {action!r}: expected a dict")
    for key in action:
        if key not in ("type", "target_speeds", "longitudinal", "lateral"):
            raise ValueError(f"action key {key!r}: unknown (known: type, target_speeds, longitudinal, lateral)")
    _fixed("action.type", action.get("type"), "DiscreteMetaAction")
    _fixed("action.longitudinal", action.get("longitudinal", True), True)
    _fixed("action.lateral", action.get("lateral", True), True)
    # highway-env replaces the whole `action` dict: without `target_speeds` its MDPVehicle uses
    # its class default [20, 25, 30], which is not the roundabout's grid.
    speeds = action.get("target_speeds", [20, 25, 30])
    if not isinstance(speeds, (list, tuple, np.ndarray)) or not all(
        isinstance(x, (int, float, np.integer, np.floating)) and not isinstance(x, bool) for x in speeds
    ):
        raise TypeError(f"action.target_speeds = {speeds!r}: expected a list of numbers")
    if [float(x) for x in speeds] != _TARGET_SPEEDS[profile]:
        raise ValueError(
            f"action.target_speeds = {list(speeds)!r}: unsupported value (the {profile} profile's grid is {_TARGET_SPEEDS[profile]})"
        )
    _fixed("simulation_frequency", full["simulation_frequency"], 15)
    _fixed("policy_frequency", full["policy_frequency"], 1)
    _fixed("manual_control", full["manual_control"], False)
    _fixed("neighbour_vehicles_connected_lanes", full["neighbour_vehicles_connected_lanes"], False)
    for key in ("show_trajectories", "render_agent", "offscreen_rendering", "real_time_rendering"):
        _bool(key, full[key])
    vehicles = full["other_vehicles_type"]
    if not isinstance(vehicles, str):
        raise TypeError(f"other_vehicles_type = {vehicles!r}: expected a class path")
    if vehicles not in _VEHICLE_TYPES:
        raise ValueError(f"other_vehicles_type = {vehicles!r}: unsupported (supported: {sorted(_VEHICLE_TYPES)})")
    destination = full["incoming_vehicle_destination"]
    if destination is not None:
        destination = _int("incoming_vehicle_destination", destination, 0, 2)
    _float("right_lane_reward", full["right_lane_reward"])  # no effect on the roundabout, as in highway-env
    centering = _pair("centering_position", full["centering_position"])
    args = dict(
        profile=profile,
        other_vehicles=_VEHICLE_TYPES[vehicles],
        incoming_destination=destination,
        duration=_duration(full["duration"]),
        **_observation(full["observation"]),
        collision_reward=_float("collision_reward", full["collision_reward"]),
        high_speed_reward=_float("high_speed_reward", full["high_speed_reward"]),
        lane_change_reward=_float("lane_change_reward", full["lane_change_reward"]),
        normalize_reward=_bool("normalize_reward", full["normalize_reward"]),
        screen_width=_int("screen_width", full["screen_width"], 1, 4096),
        screen_height=_int("screen_height", full["screen_height"], 1, 4096),
        centering_position=centering,
        scaling=_float("scaling", full["scaling"]),
    )
    return full, args


class RoundaboutEnv(gymnasium.Env):
    """highway-env's roundabout (``roundabout-v0``) simulated by the ``traffic`` crate.

    Args:
        config: highway-env config keys to change (see :func:`default_config`), and
            ``"profile"``: ``"v1.12"`` (default) or ``"v2018"``.
        render_mode: ``None`` or ``"rgb_array"`` (an H×W×3 ``uint8`` picture).

    ``reset(seed=...)`` is deterministic, but a seed does not give highway-env's episode for the
    same seed (the spawning draws come from another generator); ``reset(options={"recording":
    path})`` starts from the initial scene of a highway-env recording, which then replays as in
    highway-env. ``reset(options={"config": {...}})`` and :meth:`configure` change the config,
    as in highway-env; so does editing ``env.config`` before a reset. Actions are highway-env's ``DiscreteMetaAction``
    indices: 0 LANE_LEFT, 1 IDLE, 2 LANE_RIGHT, 3 FASTER, 4 SLOWER.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 2}  # highway-env 1.12.1's

    def __init__(self, config: Optional[Dict[str, Any]] = None, render_mode: Optional[str] = None):
        super().__init__()
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode = {render_mode!r}: expected None or 'rgb_array'")
        self.render_mode = render_mode
        self.config: Dict[str, Any] = {}
        self._build(config)
        self.action_space = spaces.Discrete(5)
        self._reset_once = False

    def _build(self, config: Optional[Dict[str, Any]]) -> None:
        """Parses `config` (a shallow update of the defaults) and builds the native env."""
        full, args = parse_config(config)
        core = _core.Env(**args)
        self.config, self._core, self._parsed = full, core, copy.deepcopy(full)
        self._shape = tuple(core.observation_shape)
        self.observation_space = spaces.Box(-np.inf, np.inf, shape=self._shape, dtype=np.float32)
        self._reset_once = False

    def configure(self, config: Dict[str, Any]) -> None:
        """Updates the config (a shallow update, as highway-env's ``configure``); it takes effect
        now, and the next ``reset`` starts an episode under it."""
        if not isinstance(config, dict):
            raise TypeError(f"config = {config!r}: expected a dict")
        merged = dict(self.config)
        merged.update(copy.deepcopy(config))
        self._build(merged)

    def __deepcopy__(self, memo):
        """A copy with its own native env in the same state (planners that copy the env)."""
        new = self.__class__.__new__(self.__class__)
        memo[id(self)] = new
        for key, value in self.__dict__.items():
            new.__dict__[key] = self._core.clone() if key == "_core" else copy.deepcopy(value, memo)
        return new

    def _obs(self, raw: bytes) -> np.ndarray:
        return np.frombuffer(raw, dtype="<f4").reshape(self._shape).astype(np.float32)

    @staticmethod
    def _info(speed, crashed, action, collision, high_speed, lane_change, on_road) -> Dict[str, Any]:
        return {
            "speed": speed,
            "crashed": crashed,
            "action": action,
            "rewards": {
                "collision_reward": collision,
                "high_speed_reward": high_speed,
                "lane_change_reward": lane_change,
                "on_road_reward": on_road,
            },
        }

    def reset(self, *, seed: Optional[int] = None, options: Optional[Dict[str, Any]] = None):
        if seed is not None:
            seed = _int("seed", seed, 0, 2**64 - 1)
        super().reset(seed=seed)
        options = options or {}
        if not isinstance(options, dict):
            raise TypeError(f"options = {options!r}: expected a dict")
        for key in options:
            if key not in ("recording", "config"):
                raise ValueError(f"reset option {key!r}: unknown (known: 'recording', 'config')")
        if "config" in options:
            self.configure(options["config"])
        elif self.config != self._parsed:
            # The config was edited in place (highway-env reads it again at every reset).
            self._build(self.config)
        if "recording" in options:
            path = options["recording"]
            if not isinstance(path, (str, os.PathLike)):
                raise TypeError(f"recording = {path!r}: expected a path")
            raw = self._core.reset_recording(os.fspath(path))
        else:
            if seed is not None:
                scene_seed = seed
            else:
                scene_seed = int(self.np_random.integers(0, 2**63))
            raw = self._core.reset(scene_seed)
        self._reset_once = True
        action = int(self.np_random.integers(0, 5))
        (speed, crashed, collision, high_speed, lane_change, on_road) = self._core.info(action)
        info = self._info(speed, crashed, action, collision, high_speed, lane_change, on_road)
        return self._obs(raw), info

    def step(self, action):
        try:
            index = operator.index(action)
        except TypeError:
            raise TypeError(f"action = {action!r}: expected an integer index in 0..5") from None
        if not 0 <= index < 5:
            raise ValueError(f"action {index}: expected an index in 0..5 (0 LANE_LEFT, 1 IDLE, 2 LANE_RIGHT, 3 FASTER, 4 SLOWER)")
        if not self._reset_once:
            raise ValueError("step called before reset: call reset first")
        (raw, reward, terminated, truncated, speed, crashed, played, collision, high_speed, lane_change, on_road) = (
            self._core.step(index)
        )
        info = self._info(speed, crashed, played, collision, high_speed, lane_change, on_road)
        return self._obs(raw), float(reward), bool(terminated), bool(truncated), info

    def render(self):
        if self.render_mode is None:
            gymnasium.logger.warn("render() without a render_mode: make the env with render_mode='rgb_array'")
            return None
        height, width = self._core.screen_shape
        return np.frombuffer(self._core.render(), dtype=np.uint8).reshape(height, width, 3).copy()

    def get_available_actions(self):
        """highway-env's available actions (IDLE, reachable lane changes, FASTER, SLOWER)."""
        return list(self._core.available_actions())

    def vehicles(self) -> np.ndarray:
        """Every vehicle's (x, y, heading, speed, crashed), ego first, as a (N, 5) float array."""
        return np.array(self._core.vehicles(), dtype=np.float64).reshape(-1, 5)
