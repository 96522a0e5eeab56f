"""Interval predictions from Python: shapes, ordering, and the sound predictor's enclosure of
the true trajectory of linear vehicles (whose θ lies in the box), up to a crash."""

import numpy as np
import pytest

import robust_control
from robust_control import RoundaboutEnv, predict


@pytest.mark.parametrize("predictor", ["sound", "observer", "lpv"])
def test_shapes_and_times(predictor):
    env = RoundaboutEnv()
    env.reset(seed=0)
    p = predict(env, horizon=2.0, predictor=predictor)
    assert p.lo.shape == p.hi.shape == (5, 31, 4)
    np.testing.assert_allclose(p.times[[0, 15, 30]], [0.0, 1.0, 2.0])
    assert np.isfinite(p.lo).all() and np.isfinite(p.hi).all()
    np.testing.assert_array_equal(p.lo[0], p.hi[0])  # the ego is a point


@pytest.mark.parametrize("profile", ["v1.12", "v2018"])
@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_sound_bounds_hold_the_true_trajectory(profile, seed):
    env = RoundaboutEnv(config={"profile": profile, "other_vehicles_type": robust_control.LINEAR_VEHICLE})
    env.reset(seed=seed)
    actions = [1, 3, 1]
    p = predict(env, horizon=3.0, predictor="sound", actions=actions)
    assert (p.lo <= p.hi).all()
    for k, action in enumerate(actions, start=1):
        _, _, terminated, truncated, _ = env.step(action)
        v = env.vehicles()
        if v[:, 4].any():
            break  # after a crash the true states leave the model (the bounds hold until then)
        frame = 15 * k
        truth = v[:, :4]
        inside = (p.lo[:, frame] - 1e-9 <= truth) & (truth <= p.hi[:, frame] + 1e-9)
        assert inside[1:].all(), f"t = {k} s: {np.argwhere(~inside)} outside"
        if terminated or truncated:
            break


def test_bad_prediction_arguments():
    env = RoundaboutEnv()
    with pytest.raises(ValueError, match="reset"):
        predict(env)
    env.reset(seed=0)
    with pytest.raises(ValueError, match="horizon"):
        predict(env, horizon=float("nan"))
    with pytest.raises(ValueError, match="horizon"):
        predict(env, horizon=-1.0)
    with pytest.raises(TypeError, match="horizon"):
        predict(env, horizon="2 s")
    with pytest.raises(ValueError, match="zonotope"):
        predict(env, predictor="zonotope")
    with pytest.raises(ValueError, match="action 9"):
        predict(env, actions=[9])


def test_numpy_arguments_are_accepted():
    env = RoundaboutEnv()
    env.reset(seed=0)
    a = predict(env, horizon=np.float32(1.0), actions=np.array([3, 1]))
    b = predict(env, horizon=1.0, actions=[3, 1])
    np.testing.assert_array_equal(a.lo, b.lo)
    with pytest.raises(TypeError, match="1.9"):
        predict(env, actions=[1.9])
