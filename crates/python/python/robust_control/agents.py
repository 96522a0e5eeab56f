"""The paper's planners as agents of :class:`~robust_control.RoundaboutEnv`.

Each agent plans in the env's current scene and returns an action index; the env is left
unchanged. The settings are those of a Table 1 config row (``crates/harness/experiments``),
validated the same way: a bad value raises ``ValueError`` naming it.

The planners plan on the roundabout's own reward mapped to [0, 1] (the 2018 mapping, with which
the authors' planners ran on 1.12.1 too), not on the env's configured reward weights. An
agent's own generator (random routes or behaviours) runs on across the episodes it plays; build
a new agent (or give another ``seed``) for independent draws.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import List, Optional, Tuple

import gymnasium

from . import _core
from .env import RoundaboutEnv


def _core_env(env) -> "_core.Env":
    inner = env.unwrapped if isinstance(env, gymnasium.Env) else env
    if not isinstance(inner, RoundaboutEnv):
        raise TypeError(f"env = {env!r}: expected a robust_control RoundaboutEnv (or a wrapper of one)")
    return inner._core


@dataclass(frozen=True)
class Plan:
    """What an agent decided: the action to play (the first of ``sequence``), the planned
    action sequence, the value the planner guarantees for it (OPD/DROP: the root's robust
    u-value; IRC: the surrogate lower bound), and the tree expansions."""

    action: int
    sequence: List[int]
    value: float
    expansions: int


class Agent:
    """A planner of the harness.

    Args:
        planner: ``"opd"``, ``"drop"`` or ``"irc"``.
        models: what the planner is told about the other vehicles (a model set of the configs:
            ``"true"``, ``"random-routes"``, ``"random-behaviour"``, ``"route-branches"``,
            ``"interval-behaviour"``, ``"sound-interval-behaviour"``, ...).
        budget: planning budget per decision, in ``budget_unit``.
        gamma: discount factor in (0, 1).
        budget_unit: ``"authors"`` (rl-agents' budget: expansions × 5 actions) or ``"expansions"``.
        seed: seed of the agent's own draws (random routes or behaviours).
        refine: sound IRC only: ``(rounds, pieces)`` of lazy per-vehicle refinement of Θ.
        samples: ``models="sampled-behaviour"`` only: the behaviour models drawn in the box per
            decision (default 16).
    """

    def __init__(
        self,
        planner: str,
        models: str,
        budget: int = 75,
        gamma: float = 0.9,
        budget_unit: str = "authors",
        seed: int = 0,
        refine: Optional[Tuple[int, int]] = None,
        samples: Optional[int] = None,
    ):
        rounds, pieces = refine if refine is not None else (None, None)
        self._planner = _core.Planner(
            planner, models, budget, gamma, budget_unit, seed, rounds, pieces, samples
        )

    def plan(self, env) -> Plan:
        """Plans in ``env``'s current scene (the env is not changed)."""
        action, sequence, value, expansions = self._planner.plan(_core_env(env))
        return Plan(action, list(sequence), value, expansions)

    def act(self, env) -> int:
        """The action to play in ``env``'s current scene (the env is not changed)."""
        return self.plan(env).action

    def __repr__(self) -> str:
        return repr(self._planner)


class OPD(Agent):
    """Optimistic planning (OPD) on one model: ``models="true"`` (the oracle), ``"random-routes"``
    or ``"random-behaviour"`` (the nominal agents)."""

    def __init__(self, budget: int = 75, gamma: float = 0.9, models: str = "true", **kwargs):
        super().__init__("opd", models, budget, gamma, **kwargs)


class DROP(Agent):
    """Deterministic robust optimistic planning (Algorithm 1) over a finite set of models: the
    route branches (M = 2, the default), or ``models="sampled-behaviour"``: ``samples`` copies
    with the behaviour parameters drawn in their box at each decision (robust to those draws
    only, not a bound over the box), or ``"route-branches-sampled-behaviour"``: both route
    branches of each draw."""

    def __init__(self, budget: int = 50, gamma: float = 0.9, models: str = "route-branches", **kwargs):
        super().__init__("drop", models, budget, gamma, **kwargs)


class IRC(Agent):
    """Interval-based robust control (Algorithm 2) with the optimistic search.

    ``predictor="observer"`` is the authors' interval observer (the paper's row; not a
    guaranteed enclosure); ``"sound"`` is this project's sound predictor with the sound
    collision test. With ``LinearVehicle`` traffic whose θ lies in the parameter box (the
    paper's setting: ``other_vehicles_type=robust_control.LINEAR_VEHICLE``), the sound plan's
    value bounds its robust return from below; other traffic (the env's default, IDM) is
    predicted as linear vehicles, and the bound says nothing about it.
    """

    def __init__(self, budget: int = 75, gamma: float = 0.9, predictor: str = "observer", **kwargs):
        models = {"observer": "interval-behaviour", "sound": "sound-interval-behaviour"}.get(predictor)
        if models is None:
            raise ValueError(f"predictor = {predictor!r}: expected 'observer' or 'sound'")
        super().__init__("irc", models, budget, gamma, **kwargs)
