"""The env against highway-env 1.12.1: every shipped roundabout recording's action sequence,
replayed from its initial scene, gives the recorded observations, rewards and flags."""

import json

import gymnasium
import numpy as np
import pytest

import robust_control
from conftest import roundabout_recordings

TOLERANCE = 1e-6


@pytest.mark.parametrize("path", roundabout_recordings(), ids=lambda p: p.stem)
def test_recorded_episode(path):
    data = json.loads(path.read_text())
    recorded = data["config"]
    config = {"other_vehicles_type": recorded["other_vehicles_type"], "duration": recorded["duration"]}
    env = gymnasium.make(robust_control.ENV_ID, config=config)
    obs, info = env.reset(options={"recording": str(path)})
    assert obs.dtype == np.float32 and obs.shape == (5, 5)
    np.testing.assert_allclose(obs, np.array(data["initial_observation"]), rtol=0, atol=TOLERANCE)
    assert set(info) == {"speed", "crashed", "action", "rewards"}
    for step in data["steps"]:
        obs, reward, terminated, truncated, info = env.step(step["action"])
        where = f"{path.stem} step {step['policy_step']}"
        np.testing.assert_allclose(obs, np.array(step["observation"]), rtol=0, atol=TOLERANCE, err_msg=where)
        assert abs(reward - step["reward"]) <= TOLERANCE, where
        assert terminated == step["terminated"], where
        assert truncated == step["truncated"], where
        assert info["speed"] == pytest.approx(step["ego_speed"], abs=TOLERANCE), where
        assert info["crashed"] == step["ego_crashed"], where
        assert info["action"] == step["action"], where
        expected = step["info_rewards"]
        assert set(info["rewards"]) == set(expected), where
        for key, value in expected.items():
            assert info["rewards"][key] == pytest.approx(value, abs=TOLERANCE), f"{where}: {key}"
    assert terminated or truncated, f"{path.stem}: the recording ends with the episode"
