"""Shared fixtures: the shipped highway-env 1.12.1 recordings and a small experiment config."""

from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[3]
RECORDINGS = REPO / "crates" / "traffic" / "tests" / "data" / "reference" / "highway-env-1.12"

#: Two agents, three decisions, four episodes: seconds to run.
SMALL_CONFIG = """
[experiment]
name = "pytest-small"
episodes = 4
seed = 7
profile = "v1.12"
decisions = 3

[[agent]]
name = "Oracle"
planner = "opd"
models = "true"
budget = 20
gamma = 0.9

[[agent]]
name = "DROP"
planner = "drop"
models = "route-branches"
budget = 20
gamma = 0.9
"""


@pytest.fixture
def small_config() -> str:
    return SMALL_CONFIG


def roundabout_recordings():
    files = sorted(RECORDINGS.glob("c_roundabout_*.json"))
    assert len(files) == 4, f"the shipped 1.12.1 roundabout recordings are missing from {RECORDINGS}"
    return files


def without_times(records):
    """Records sorted by (agent, episode), without their planning times (the only field that
    depends on the machine)."""
    return sorted(({k: v for k, v in r.items() if k != "time_s"} for r in records),
                  key=lambda r: (r["agent"], r["episode"]))
