"""Robust planning under model uncertainty (Leurent, Blanco, Efimov, Maillard 2018) in Rust:
highway-env's roundabout as a gymnasium env, the paper's planners (OPD, DROP, IRC), interval
predictions and the Table 1 experiment runner.

Importing the package registers ``robust_control/roundabout-v0``::

    import gymnasium, robust_control
    env = gymnasium.make("robust_control/roundabout-v0", config={"profile": "v1.12"})
    obs, info = env.reset(seed=0)
    agent = robust_control.DROP(budget=50)
    obs, reward, terminated, truncated, info = env.step(agent.act(env))
"""

from importlib.metadata import PackageNotFoundError, version

from gymnasium.envs.registration import register, registry

from .agents import DROP, IRC, OPD, Agent, Plan
from .env import IDM_VEHICLE, LINEAR_VEHICLE, RoundaboutEnv, default_config
from .experiment import builtin_configs, merge, read_records, read_summary, run_experiment
from .prediction import COMPONENTS, Prediction, predict

ENV_ID = "robust_control/roundabout-v0"

try:
    __version__ = version("robust-control")
except PackageNotFoundError:  # pragma: no cover - imported from a source tree
    __version__ = "unknown"

if ENV_ID not in registry:
    register(id=ENV_ID, entry_point="robust_control.env:RoundaboutEnv")


def sweep(*args, **kwargs):
    """Runs (config, profile, seed) experiments as Ray tasks and merges their shards (needs the
    ``ray`` extra; the arguments and the cluster set-up: ``robust_control._sweep.sweep``)."""
    from ._sweep import sweep as _run  # noqa: PLC0415 - Ray is imported only when used

    return _run(*args, **kwargs)


__all__ = [
    "COMPONENTS",
    "DROP",
    "ENV_ID",
    "IDM_VEHICLE",
    "IRC",
    "LINEAR_VEHICLE",
    "OPD",
    "Agent",
    "Plan",
    "Prediction",
    "RoundaboutEnv",
    "builtin_configs",
    "default_config",
    "merge",
    "predict",
    "read_records",
    "read_summary",
    "run_experiment",
    "sweep",
]
