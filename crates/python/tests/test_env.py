"""The gymnasium env: registration, spaces, determinism, rendering, the env checker, both
profiles, and bad input (every case a Python exception that names the value)."""

import json
import math

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import robust_control
from robust_control import RoundaboutEnv
from conftest import roundabout_recordings


def test_registered_with_highway_env_spaces():
    env = gymnasium.make("robust_control/roundabout-v0")
    assert env.action_space == gymnasium.spaces.Discrete(5)
    assert env.observation_space.shape == (5, 5) and env.observation_space.dtype == np.float32
    assert env.unwrapped.config["duration"] == 11 and env.unwrapped.config["profile"] == "v1.12"


@pytest.mark.parametrize("profile", ["v1.12", "v2018"])
def test_env_checker(profile):
    check_env(RoundaboutEnv(config={"profile": profile}, render_mode="rgb_array"), skip_render_check=False)


@pytest.mark.parametrize("profile", ["v1.12", "v2018"])
def test_reset_is_deterministic_and_seeds_differ(profile):
    env = RoundaboutEnv(config={"profile": profile})
    a, _ = env.reset(seed=3)
    trajectory = [env.step(3)[0] for _ in range(3)]
    b, _ = env.reset(seed=3)
    np.testing.assert_array_equal(a, b)
    for expected in trajectory:
        np.testing.assert_array_equal(env.step(3)[0], expected)
    c, _ = env.reset(seed=4)
    assert not np.array_equal(a, c)
    # Without a seed, the env's own generator continues deterministically.
    env1, env2 = RoundaboutEnv(), RoundaboutEnv()
    env1.reset(seed=9), env2.reset(seed=9)
    np.testing.assert_array_equal(env1.reset()[0], env2.reset()[0])


def test_an_episode_runs_to_truncation_with_the_env_reward():
    env = RoundaboutEnv(config={"profile": "v2018", "duration": 4})
    env.reset(seed=1)
    rewards, steps, done = [], 0, False
    while not done:
        _, r, terminated, truncated, info = env.step(1)
        rewards.append(r)
        steps += 1
        done = terminated or truncated
    assert steps <= 4 and all(0.0 <= r <= 1.0 for r in rewards)
    assert truncated or info["crashed"]


def test_render_rgb_array_is_the_screen():
    env = RoundaboutEnv(config={"screen_width": 320, "screen_height": 200}, render_mode="rgb_array")
    env.reset(seed=0)
    img = env.render()
    assert img.shape == (200, 320, 3) and img.dtype == np.uint8
    assert len(np.unique(img.reshape(-1, 3), axis=0)) > 3


def test_observation_settings():
    env = RoundaboutEnv(config={"observation": {"type": "Kinematics", "vehicles_count": 8,
                                                "features": ["presence", "x", "y", "cos_h", "sin_h"]}})
    obs, _ = env.reset(seed=0)
    assert obs.shape == (8, 5) and env.observation_space.shape == (8, 5)
    assert (obs[5:] == 0).all(), "five vehicles in the scene: padding rows are zeros"
    assert np.allclose(obs[:5, 3] ** 2 + obs[:5, 4] ** 2, 1.0, atol=1e-6)
    # Relative coordinates (highway-env's default when the observation dict omits `absolute`):
    # the others' x are relative to the ego, and normalised with highway-env's default ranges.
    env = RoundaboutEnv(config={"observation": {"type": "Kinematics", "normalize": False}})
    obs, _ = env.reset(seed=0)
    v = env.vehicles()
    rows = [i for i in range(1, 5) if obs[i, 0] == 1.0]
    assert rows, "someone is observed"
    relative = v[1:, :2] - v[0, :2]
    for i in rows:
        gaps = np.abs(relative - obs[i, 1:3]).max(axis=1)
        assert gaps.min() < 1e-4, f"row {i} {obs[i]} is no vehicle's offset from the ego: {relative}"
    np.testing.assert_allclose(obs[0, 1:3], v[0, :2], atol=1e-4)  # the ego's own row stays absolute


def test_linear_vehicles_and_reward_settings():
    env = RoundaboutEnv(config={"other_vehicles_type": robust_control.LINEAR_VEHICLE,
                                "normalize_reward": False, "collision_reward": -2.0})
    env.reset(seed=0)
    _, r, *_ = env.step(1)
    assert r == pytest.approx(0.2 * 0.5)


@pytest.mark.parametrize("config, error, word", [
    ({"durration": 11}, ValueError, "durration"),
    ({"duration": 0}, ValueError, "duration"),
    ({"duration": "11"}, TypeError, "duration"),
    ({"profile": "v3"}, ValueError, "v3"),
    ({"other_vehicles_type": "highway_env.vehicle.behavior.AggressiveVehicle"}, ValueError, "AggressiveVehicle"),
    ({"collision_reward": float("nan")}, ValueError, "collision_reward"),
    ({"high_speed_reward": "fast"}, TypeError, "high_speed_reward"),
    ({"action": {"type": "ContinuousAction"}}, ValueError, "ContinuousAction"),
    ({"action": {"type": "DiscreteMetaAction", "target_speeds": [0, 10, 20]}}, ValueError, "target_speeds"),
    ({"observation": {"type": "OccupancyGrid"}}, ValueError, "OccupancyGrid"),
    ({"observation": {"type": "Kinematics", "features": ["presence", "long_off"]}}, ValueError, "long_off"),
    ({"observation": {"type": "Kinematics", "vehicles_count": 0}}, ValueError, "vehicles_count"),
    ({"observation": {"type": "Kinematics", "features_range": {"x": [1, float("inf")]}}}, ValueError, "features_range"),
    ({"observation": {"type": "Kinematics", "order": "shuffled"}}, ValueError, "shuffled"),
    ({"simulation_frequency": 10}, ValueError, "simulation_frequency"),
    ({"incoming_vehicle_destination": 5}, ValueError, "incoming_vehicle_destination"),
    ({"screen_width": 0}, ValueError, "screen_width"),
    ({"scaling": -1.0}, ValueError, "scaling"),
    ("duration=11", TypeError, "config"),
])
def test_bad_config_names_the_value(config, error, word):
    with pytest.raises(error, match=word):
        RoundaboutEnv(config=config)


def test_bad_calls_raise_python_errors():
    env = RoundaboutEnv()
    with pytest.raises(ValueError, match="before reset"):
        env.step(1)
    with pytest.raises(ValueError, match="render_mode"):
        RoundaboutEnv(render_mode="human")
    env.reset(seed=0)
    for action, error in [(5, ValueError), (-1, ValueError), (2**70, ValueError),
                          (1.5, TypeError), ("1", TypeError), (None, TypeError)]:
        with pytest.raises(error):
            env.step(action)
    with pytest.raises(ValueError, match="seed"):
        env.reset(seed=-1)
    with pytest.raises(ValueError, match="unknown"):
        env.reset(options={"scene": 1})
    # After termination: a crash sequence (the shipped crash recording) then one more step.
    crash = next(p for p in roundabout_recordings() if "crash" in p.name)
    env.reset(options={"recording": crash})
    done = False
    while not done:
        _, _, terminated, truncated, _ = env.step(3)
        done = terminated or truncated
    with pytest.raises(ValueError, match="ended"):
        env.step(1)


def test_bad_recordings_raise_value_errors(tmp_path):
    env = RoundaboutEnv()
    with pytest.raises(ValueError, match="no_such_file"):
        env.reset(options={"recording": str(tmp_path / "no_such_file.json")})
    bad = tmp_path / "bad.json"
    bad.write_text("{not json")
    with pytest.raises(ValueError, match="bad.json"):
        env.reset(options={"recording": bad})
    truncated = tmp_path / "truncated.json"
    data = json.loads(roundabout_recordings()[0].read_text())
    del data["initial"]
    truncated.write_text(json.dumps(data))
    with pytest.raises(ValueError, match="initial"):
        env.reset(options={"recording": truncated})
    with pytest.raises(TypeError, match="recording"):
        env.reset(options={"recording": 42})
    nan = tmp_path / "nan.json"
    data = json.loads(roundabout_recordings()[0].read_text())
    data["initial"][1]["x"] = math.nan
    nan.write_text(json.dumps(data))
    with pytest.raises(ValueError):
        env.reset(options={"recording": nan})


def test_highway_env_config_semantics():
    # An empty features_range means "none given": highway-env's default ranges, normalised.
    a = RoundaboutEnv(config={"observation": {"type": "Kinematics", "features_range": {}}})
    b = RoundaboutEnv(config={"observation": {"type": "Kinematics"}})
    np.testing.assert_array_equal(a.reset(seed=1)[0], b.reset(seed=1)[0])
    assert np.abs(a.reset(seed=1)[0]).max() <= 1.0
    # The action dict is replaced whole: without target_speeds highway-env's grid is [20, 25, 30].
    with pytest.raises(ValueError, match="target_speeds"):
        RoundaboutEnv(config={"action": {"type": "DiscreteMetaAction"}})
    with pytest.raises(TypeError, match="target_speeds"):
        RoundaboutEnv(config={"action": {"type": "DiscreteMetaAction", "target_speeds": ["a"]}})
    # 1.12.1 normalises over [collision, high_speed]: a positive lane-change weight is valid.
    env = RoundaboutEnv(config={"lane_change_reward": 1.5})
    env.reset(seed=0)
    assert env.step(0)[1] > 1.0
    with pytest.raises(ValueError, match="collision_reward"):
        RoundaboutEnv(config={"profile": "v2018", "lane_change_reward": 1.5})
    # A fractional duration truncates when the time (one per decision) reaches it.
    env = RoundaboutEnv(config={"duration": 2.5, "other_vehicles_type": robust_control.LINEAR_VEHICLE})
    env.reset(seed=0)
    flags = [env.step(1)[3] for _ in range(3)]
    assert flags == [False, False, True]


def test_configure_reset_config_and_in_place_edits():
    env = RoundaboutEnv()
    env.configure({"duration": 2})
    env.reset(seed=0)
    assert [env.step(1)[3] for _ in range(2)] == [False, True]
    env.reset(seed=0, options={"config": {"observation": {"type": "Kinematics", "vehicles_count": 3}}})
    assert env.observation_space.shape == (3, 5) and env.reset(seed=0)[0].shape == (3, 5)
    env.config["duration"] = 1  # highway-env reads the config again at every reset
    env.reset(seed=0)
    assert env.step(1)[3] is True
    with pytest.raises(ValueError, match="durration"):
        env.configure({"durration": 3})
    with pytest.raises(TypeError, match="config"):
        env.reset(options={"config": "duration=3"})


def test_deepcopy_is_an_independent_env_in_the_same_state():
    import copy

    env = gymnasium.make(robust_control.ENV_ID)
    env.reset(seed=3)
    env.step(3)
    twin = copy.deepcopy(env)
    a = [env.step(1)[0] for _ in range(3)]
    b = [twin.step(1)[0] for _ in range(3)]
    for x, y in zip(a, b):
        np.testing.assert_array_equal(x, y)
    before = env.unwrapped.vehicles()
    twin.step(3)
    np.testing.assert_array_equal(env.unwrapped.vehicles(), before)
