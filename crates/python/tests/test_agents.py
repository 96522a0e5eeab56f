"""The planners from Python: each returns an available action, leaves the env unchanged, and
refuses bad settings with a ValueError naming them."""

import gymnasium
import numpy as np
import pytest

import robust_control
from robust_control import DROP, IRC, OPD, Agent, RoundaboutEnv

AGENTS = {
    "opd-oracle": lambda: OPD(budget=50),
    "opd-nominal": lambda: OPD(budget=50, gamma=0.8, models="random-routes", seed=3),
    "drop": lambda: DROP(budget=50),
    "drop-sampled": lambda: DROP(budget=50, models="sampled-behaviour", samples=4, seed=3),
    "drop-sampled-routes": lambda: DROP(budget=50, models="route-branches-sampled-behaviour",
                                        samples=2, seed=3),
    "irc-observer": lambda: IRC(budget=25, predictor="observer"),
    "irc-sound": lambda: IRC(budget=25, predictor="sound"),
}


@pytest.mark.parametrize("name", sorted(AGENTS))
@pytest.mark.parametrize("profile", ["v1.12", "v2018"])
def test_agent_acts_without_changing_the_env(name, profile):
    env = gymnasium.make(robust_control.ENV_ID,
                         config={"profile": profile, "other_vehicles_type": robust_control.LINEAR_VEHICLE})
    obs, _ = env.reset(seed=5)
    agent = AGENTS[name]()
    before = env.unwrapped.vehicles()
    plan = agent.plan(env)
    np.testing.assert_array_equal(env.unwrapped.vehicles(), before)
    assert plan.action in env.unwrapped.get_available_actions()
    assert plan.sequence and plan.sequence[0] == plan.action and plan.expansions > 0
    assert np.isfinite(plan.value)
    # The same agent plays a short episode.
    for _ in range(3):
        obs, reward, terminated, truncated, _ = env.step(agent.act(env))
        if terminated or truncated:
            break


def test_agents_are_deterministic():
    env = RoundaboutEnv()
    env.reset(seed=11)
    a, b = DROP(budget=50).plan(env), DROP(budget=50).plan(env)
    assert a == b


def test_drop_over_sampled_behaviours_is_deterministic():
    env = gymnasium.make(robust_control.ENV_ID,
                         config={"other_vehicles_type": robust_control.LINEAR_VEHICLE})
    env.reset(seed=11)
    a = DROP(budget=50, models="sampled-behaviour", samples=4, seed=3).plan(env)
    b = DROP(budget=50, models="sampled-behaviour", samples=4, seed=3).plan(env)
    assert a == b
    assert 0 <= a.action < 5 and 0.0 <= a.value <= 1.0 / (1.0 - 0.9)


@pytest.mark.parametrize("make, word", [
    (lambda: OPD(budget=0), "budget"),
    (lambda: OPD(gamma=1.5), "gamma"),
    (lambda: OPD(gamma=float("nan")), "gamma"),
    (lambda: Agent("mcts", "true"), "mcts"),
    (lambda: OPD(models="route-branches"), "route-branches"),
    (lambda: DROP(budget_unit="seconds"), "seconds"),
    (lambda: IRC(predictor="oracle"), "oracle"),
    (lambda: IRC(predictor="sound", refine=(0, 8)), "rounds"),
    (lambda: DROP(models="sampled-behaviour", samples=0), "samples"),
    (lambda: DROP(samples=4), "samples"),
])
def test_bad_agent_settings(make, word):
    with pytest.raises(ValueError, match=word):
        make()


def test_bad_agent_calls():
    with pytest.raises(TypeError):
        OPD(budget="many")
    with pytest.raises((ValueError, OverflowError)):
        OPD(budget=-5)
    agent = OPD(budget=10)
    with pytest.raises(ValueError, match="reset"):
        agent.act(RoundaboutEnv())
    with pytest.raises(TypeError, match="RoundaboutEnv"):
        agent.act(object())


@pytest.mark.parametrize("name", sorted(AGENTS))
def test_agents_plan_on_a_recorded_scene(name):
    """A scene read from a highway-env recording (its roads numbered in file order) is planned
    on with its own network's action set."""
    from conftest import roundabout_recordings

    path = next(p for p in roundabout_recordings() if "linear" in p.name)
    env = RoundaboutEnv(config={"other_vehicles_type": robust_control.LINEAR_VEHICLE, "duration": 35})
    env.reset(options={"recording": path})
    plan = AGENTS[name]().plan(env)
    assert plan.action in env.get_available_actions()


def test_the_readme_example_runs():
    """The five-line example of README.md, verbatim."""
    from conftest import REPO

    text = (REPO / "README.md").read_text()
    start = text.index("```python\n") + len("```python\n")
    example = text[start : text.index("```", start)]
    assert "DROP" in example and len(example.strip().splitlines()) == 5
    scope = {}
    exec(compile(example, "README.md", "exec"), scope)  # noqa: S102 - the repository's own README
    assert scope["reward"] >= 0.0 and not scope["terminated"]
