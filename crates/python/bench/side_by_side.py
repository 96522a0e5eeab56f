#!/usr/bin/env python3
"""Side by side: this project (Rust, called from Python) against the authors' Python stack
(highway-env 1.12.1 and rl-agents), measured in one run on one machine.

Purpose
    The speed-ups quoted in README.md and docs/benchmarks.md are ratios of CPU times taken in
    the same run: every repeat measures the Python figure and its Rust counterpart back to back
    (Python first in even repeats, ours first in odd ones), the ratio is taken within that
    repeat, and the script reports the median and the range (min-max) of those ratios, plus the
    median absolute times, as a Markdown table with the date, the command, the machine's load
    (``os.getloadavg()`` before and after, nproc) and the versions. Nothing is compared across
    runs. This is a benchmark, not a test: CI does not run it.

Usage (from anywhere in the repository; about five minutes on 2 loaded cores)
    git clone https://github.com/eleurent/rl-agents /tmp/rl-agents   # optional; commit 84df15e tested
    python3 crates/python/bench/side_by_side.py --rl-agents /tmp/rl-agents

    The script creates a virtualenv (default: ``robust-control-side-by-side`` under the system
    temp dir; or ``--venv PATH``, created if missing), installs highway-env==1.12.1 from PyPI
    and this package (``pip install ./crates/python``: a maturin release build, redone on every
    run so that a stale build is never measured; ``--no-install`` skips it) into it, and
    re-executes itself there with OMP_NUM_THREADS=1 and OPENBLAS_NUM_THREADS=1
    (OPENBLAS_CORETYPE, where the machine sets it, is left alone). rl-agents is not on PyPI:
    ``--rl-agents PATH`` puts a checkout on sys.path (numba, which its tree-search modules
    import, is then installed too; torch is not needed). Without it the planner rows are
    skipped, and the script says so.

Rows (all times are ``time.process_time`` CPU seconds of this one process; the fast side is
repeated until it has run ``--min-time`` CPU seconds; every measurement runs once, untimed,
before the first repeat)
    env step, gymnasium, v1.12 / v2018
        One decision step (15 frames of 1/15 s, ego + 4 LinearVehicles, Kinematics
        observation, reward, info) through ``env.step`` of ``gymnasium.make(...)``, the Python
        call overhead included. highway-env: ``roundabout-v0`` with the config of the shipped
        recording ``c_roundabout_linear_seed2_long.json`` and ``reset(seed=2)`` (its initial
        positions and speeds are checked against the recording), then the recording's actions.
        Ours: ``robust_control/roundabout-v0`` with the same config; v1.12 is reset from the
        recording (the same scene), v2018 (another map) from the first seed at which the same
        actions do not end the episode. After each reset the first action is played untimed
        (our env builds a recording's lane grid lazily, on that step: a reset cost), then
        ``--steps`` actions are timed. highway-env plays one such episode per repeat.
    env step, native, v1.12 / v2018
        The same steps through the extension's own call, ``env.unwrapped._core.step``: no
        gymnasium wrappers, no numpy observation. Divided into the same repeat's highway-env
        figure of the gymnasium row.
    OPD, budget 50 / 75 (gamma 0.9)
        One planning decision in the recording's initial scene. rl-agents:
        ``DeterministicPlannerAgent`` on ``env.unwrapped``, ``agent.plan(obs)`` (budget // 5
        expansions; a deep copy and an env step per child). Ours: ``robust_control.OPD``,
        ``agent.plan(env)``. Budget 75 is Table 1's Oracle.
    DROP, M = 2, budget 50 (gamma 0.9)
        rl-agents: ``rl_agents.agents.robust.robust.DiscreteRobustPlannerAgent`` with the two
        route models of ``configs/RoundaboutEnv/agents/DiscreteRobustPlannerAgent/routes.json``
        (``set_route_at_intersection`` 0 and 1). Ours: ``robust_control.DROP``.
    IRC, observer, budget 75 (gamma 0.9)
        rl-agents: ``IntervalRobustPlannerAgent``: every other vehicle changed to
        ``highway_env.vehicle.uncertainty.prediction.IntervalVehicle``, then the Oracle's OPD
        (``DeterministicPlannerAgent/baseline.json``: budget 75, gamma 0.9) on that copy. Ours:
        ``robust_control.IRC(predictor="observer")``.

    The planner rows also count the repeats in which both planners returned the same action
    sequence (rl-agents breaks ties between equal lower bounds at random, ours does not).

Patches (specs/rl-agents.md, section 7: rl-agents at HEAD on highway-env 1.12.1 needs them),
monkeypatched only while an rl-agents row runs, no file changed; the env rows run on unpatched
highway-env
    P1  ``JointEnv.step`` returns gymnasium's 5-tuple (DROP fails on its first expansion
        without it).
    P2  the roundabout reward is mapped to [0, 1] the 2018 way, from [collision + lane change,
        high speed] (the planners raise on a reward outside [0, 1] otherwise); our planners use
        the same mapping in the v1.12 profile.
    P3  ego-vs-IntervalVehicle collisions go through the IntervalVehicle's worst-case check, as
        in 2018 (current highway-env never calls it); our IRC uses that check too.
    P4  ``Vehicle.destination`` clamps a lane id that the route's last road does not have
        (``set_route_at_intersection`` copies one; observations then raise IndexError).

Options: ``--repeats R`` (default 7), ``--planner-repeats`` (OPD, DROP; default R),
``--irc-repeats`` (default: the planner repeats), ``--steps`` (default 11), ``--min-time``
(default 0.25 s), ``--rows env,opd,drop,irc``, ``--json PATH`` (every repeat's figures).
"""

from __future__ import annotations

import argparse
import contextlib
import datetime
import json
import os
import platform
import shlex
import statistics
import subprocess
import sys
import tempfile
import time
import warnings
from pathlib import Path

REPO = Path(__file__).resolve().parents[3]
PACKAGE = REPO / "crates" / "python"
RECORDING = REPO / "crates/traffic/tests/data/reference/highway-env-1.12/c_roundabout_linear_seed2_long.json"
HIGHWAY_ENV = "1.12.1"
IN_VENV = "ROBUST_CONTROL_SIDE_BY_SIDE_IN_VENV"
DEFAULT_VENV = Path(tempfile.gettempdir()) / "robust-control-side-by-side"
INTERVAL_VEHICLE = "highway_env.vehicle.uncertainty.prediction.IntervalVehicle"
ROW_GROUPS = ("env", "opd", "drop", "irc")


# --------------------------------------------------------------------------------------------
# Setup: the virtualenv, then re-execution inside it.
# --------------------------------------------------------------------------------------------


def parse_args(argv=None) -> argparse.Namespace:
    p = argparse.ArgumentParser(description="Side-by-side CPU times: robust_control (Rust) against highway-env 1.12.1 and rl-agents.",
                                epilog="See the module docstring for what each row measures.")
    p.add_argument("--venv", type=Path, default=None,
                   help=f"virtualenv to use (created if missing; default {DEFAULT_VENV})")
    p.add_argument("--rl-agents", type=Path, default=None,
                   help="a checkout of github.com/eleurent/rl-agents (commit 84df15e tested); without it the planner rows are skipped")
    p.add_argument("--no-install", action="store_true",
                   help="use the venv as it is (skip the pip installs)")
    p.add_argument("--setup-only", action="store_true", help="create and fill the venv, then stop")
    p.add_argument("--repeats", type=int, default=7, help="interleaved repeats of each row (default 7)")
    p.add_argument("--planner-repeats", type=int, default=None, help="repeats of the OPD and DROP rows (default: --repeats)")
    p.add_argument("--irc-repeats", type=int, default=None,
                   help="repeats of the IRC row (default: --planner-repeats; one rl-agents IRC decision takes about 10 CPU s)")
    p.add_argument("--steps", type=int, default=11, help="timed env decision steps per episode (default 11, at most 34)")
    p.add_argument("--min-time", type=float, default=0.25,
                   help="CPU seconds per measurement of the fast (Rust) side (default 0.25)")
    p.add_argument("--rows", default=",".join(ROW_GROUPS),
                   help=f"comma-separated row groups to run, of {','.join(ROW_GROUPS)} (default all)")
    p.add_argument("--json", type=Path, default=None, help="also write every repeat's figures to this JSON file")
    args = p.parse_args(argv)
    if args.repeats < 1 or any(n is not None and n < 1 for n in (args.planner_repeats, args.irc_repeats)):
        p.error("repeats must be positive")
    if not 1 <= args.steps <= 34:
        p.error("--steps must be in 1..34 (the recording's action sequence, less the untimed first step)")
    args.rows = [r.strip() for r in args.rows.split(",") if r.strip()]
    for r in args.rows:
        if r not in ROW_GROUPS:
            p.error(f"--rows: unknown group {r!r} (known: {', '.join(ROW_GROUPS)})")
    if args.planner_repeats is None:
        args.planner_repeats = args.repeats
    if args.irc_repeats is None:
        args.irc_repeats = args.planner_repeats
    return args


def _venv_python(venv: Path) -> Path:
    return venv / ("Scripts/python.exe" if os.name == "nt" else "bin/python")


def _installed_version(python: Path, dist: str) -> str:
    return subprocess.run([str(python), "-c", f"import importlib.metadata as m; print(m.version({dist!r}))"],
                          capture_output=True, text=True).stdout.strip()


def bootstrap(args: argparse.Namespace) -> None:
    """Creates or fills the virtualenv, then re-executes this script inside it (never returns)."""
    venv = (args.venv or DEFAULT_VENV).resolve()
    python = _venv_python(venv)
    pip = [str(python), "-m", "pip", "install", "--quiet"]
    if not python.exists():
        print(f"[setup] creating the virtualenv {venv}", flush=True)
        subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True)
        subprocess.run(pip + ["--upgrade", "pip"], check=True)
    if not args.no_install:
        if _installed_version(python, "highway-env") != HIGHWAY_ENV:
            print(f"[setup] pip install highway-env=={HIGHWAY_ENV}", flush=True)
            subprocess.run(pip + [f"highway-env=={HIGHWAY_ENV}"], check=True)
        if args.rl_agents is not None and not _installed_version(python, "numba"):
            print("[setup] pip install numba (imported by rl-agents' tree-search modules)", flush=True)
            subprocess.run(pip + ["numba"], check=True)
        # Always reinstall the package: cargo rebuilds only what changed, so a stale build is
        # never measured.
        print(f"[setup] pip install ./{PACKAGE.relative_to(REPO)} (maturin, release build)", flush=True)
        subprocess.run(pip + [str(PACKAGE)], check=True)
    if args.setup_only:
        print(f"[setup] done: {venv}")
        sys.exit(0)
    env = dict(os.environ, OMP_NUM_THREADS="1", OPENBLAS_NUM_THREADS="1", MKL_NUM_THREADS="1", **{IN_VENV: "1"})
    script = str(Path(__file__).resolve())
    os.execve(str(python), [str(python), script, *sys.argv[1:]], env)


# --------------------------------------------------------------------------------------------
# Timing.
# --------------------------------------------------------------------------------------------

cpu = time.process_time


def cpu_per_call(fn, min_time: float) -> float:
    """CPU seconds per call of ``fn()``, calling it in batches until a batch takes ``min_time``."""
    n = 1
    while True:
        t0 = cpu()
        for _ in range(n):
            fn()
        elapsed = cpu() - t0
        if elapsed >= min_time:
            return elapsed / n
        n = max(2 * n, int(n * 1.2 * min_time / max(elapsed, 1e-6)))


def cpu_per_step(reset, step, actions, min_time: float) -> float:
    """CPU seconds per ``step(a)`` for ``a`` in ``actions[1:]``, episodes repeated until the
    timed steps add up to ``min_time``. Each episode's reset and first step are not timed (our
    env builds a recording's lane grid lazily, on the first step: a reset cost)."""
    total, steps = 0.0, 0
    first, timed = actions[0], actions[1:]
    while True:
        reset()
        step(first)
        t0 = cpu()
        for a in timed:
            step(a)
        total += cpu() - t0
        steps += len(timed)
        if total >= min_time:
            return total / steps


# --------------------------------------------------------------------------------------------
# The two stacks.
# --------------------------------------------------------------------------------------------


def load_recording(tmpdir: Path):
    """The recording, and a copy without its frames and steps (ours resets from the copy: parsing
    the 0.8 MB original on every reset would dominate the fast side's untimed work)."""
    data = json.loads(RECORDING.read_text())
    light = dict(data, frames=data["frames"][:1], steps=[])
    path = tmpdir / RECORDING.name
    path.write_text(json.dumps(light))
    return data, path


def highway_env_make(recording):
    import gymnasium
    import highway_env  # noqa: F401  (registers roundabout-v0)

    env = gymnasium.make(recording["env_id"], config=dict(recording["config_overrides"]))
    obs, _ = env.reset(seed=recording["seed"])
    check_scene(env.unwrapped, recording)
    return env, obs


def check_scene(env, recording) -> None:
    """highway-env's reset(seed) against the recording's initial state (positions, speeds)."""
    vehicles = env.road.vehicles
    if len(vehicles) != len(recording["initial"]):
        raise SystemExit(f"highway-env scene has {len(vehicles)} vehicles, the recording {len(recording['initial'])}")
    for v, r in zip(vehicles, recording["initial"]):
        if (float(v.position[0]), float(v.position[1]), float(v.speed)) != (r["x"], r["y"], r["speed"]):
            raise SystemExit(f"highway-env reset(seed={recording['seed']}) differs from the recording: "
                             f"{v.position}, {v.speed} against {r['x']}, {r['y']}, {r['speed']}")


def ours_make(recording, recording_path, profile, actions=None):
    """Our gymnasium env and its reset: v1.12 from the recording's initial scene; v2018 (whose
    map differs) from the first seed at which ``actions`` play without ending the episode."""
    import gymnasium
    import robust_control

    config = dict(recording["config_overrides"], profile=profile)
    env = gymnasium.make(robust_control.ENV_ID, config=config)
    if profile == "v1.12":
        def reset():
            return env.reset(options={"recording": str(recording_path)})
        reset()
        return env, reset, "the recording's scene"
    for seed in range(1000):
        env.reset(seed=seed)
        if survives(env, actions or []):
            break
    else:
        raise SystemExit("no v2018 seed below 1000 plays the actions without ending the episode")

    def reset(seed=seed):
        return env.reset(seed=seed)
    reset()
    return env, reset, f"reset(seed={seed})"


def survives(env, actions) -> bool:
    for a in actions:
        _, _, terminated, truncated, _ = env.step(a)
        if terminated or truncated:
            return False
    return True


@contextlib.contextmanager
def rl_agents_patches():
    """P1-P4 of the spec, set on the classes for the duration of the block and then undone."""
    import numpy as np
    from highway_env import utils
    from highway_env.envs.roundabout_env import RoundaboutEnv
    from highway_env.vehicle.controller import MDPVehicle
    from highway_env.vehicle.kinematics import Vehicle
    from highway_env.vehicle.uncertainty.prediction import IntervalVehicle
    from rl_agents.agents.robust.robust import JointEnv

    def joint_step(self, action):  # P1
        transitions = [state.step(action) for state in self.joint_state]
        observations, rewards, terminated, truncated, infos = zip(*transitions)
        return observations, np.array(rewards), np.array(terminated), np.array(truncated), infos

    def reward_2018(self, action):  # P2
        rewards = self._rewards(action)
        reward = sum(self.config.get(name, 0) * r for name, r in rewards.items())
        if self.config["normalize_reward"]:
            low = self.config["collision_reward"] + self.config["lane_change_reward"]
            reward = utils.lmap(reward, [low, self.config["high_speed_reward"]], [0, 1])
        return reward * rewards["on_road_reward"]

    ego_collisions = MDPVehicle.handle_collisions

    def worst_case_collisions(self, other, dt=0):  # P3
        if isinstance(other, IntervalVehicle):
            return other.handle_collisions(self, dt)
        return ego_collisions(self, other, dt)

    def destination(self):  # P4
        if getattr(self, "route", None):
            origin, target, lane_id = self.route[-1]
            lanes = self.road.network.graph[origin][target]
            lane = lanes[min(lane_id or 0, len(lanes) - 1)]
            return lane.position(lane.length, 0)
        return self.position

    patches = [(JointEnv, "step", joint_step), (RoundaboutEnv, "_reward", reward_2018),
               (MDPVehicle, "handle_collisions", worst_case_collisions), (Vehicle, "destination", property(destination))]
    saved = [(cls, name, cls.__dict__.get(name)) for cls, name, _ in patches]
    try:
        for cls, name, value in patches:
            setattr(cls, name, value)
        yield
    finally:
        for cls, name, value in saved:
            if value is None:
                delattr(cls, name)
            else:
                setattr(cls, name, value)


def import_rl_agents(path: Path):
    sys.path.insert(0, str(path.resolve()))
    from rl_agents.agents.robust.robust import DiscreteRobustPlannerAgent, IntervalRobustPlannerAgent
    from rl_agents.agents.tree_search.deterministic import DeterministicPlannerAgent

    return DeterministicPlannerAgent, DiscreteRobustPlannerAgent, IntervalRobustPlannerAgent


def rl_agents_commit(path: Path) -> str:
    out = subprocess.run(["git", "-C", str(path), "rev-parse", "--short", "HEAD"], capture_output=True, text=True)
    return out.stdout.strip() if out.returncode == 0 and out.stdout.strip() else "unknown (not a git checkout)"


# --------------------------------------------------------------------------------------------
# Rows.
# --------------------------------------------------------------------------------------------


class Row:
    """One line of the table: a Python measurement and its Rust counterpart, each returning CPU
    seconds per unit, run ``repeats`` times interleaved."""

    def __init__(self, name, unit, python_fn, ours_fn, repeats, target=None, agree=None, group=None):
        self.name, self.unit, self.python_fn, self.ours_fn = name, unit, python_fn, ours_fn
        self.repeats, self.target, self.agree, self.group = repeats, target, agree, group
        self.python, self.ours, self.ratios = [], [], []
        self.python_from = None  # a row whose Python figure of the same repeat this row shares


def env_rows(args, recording, recording_path):
    actions = recording["action_sequence"][: args.steps + 1]  # the first one is not timed
    hw, _ = highway_env_make(recording)
    seed = recording["seed"]

    def highway_env_steps():
        return cpu_per_step(lambda: hw.reset(seed=seed), hw.step, actions, 0.0)

    rows, native = {}, []
    for profile in ("v1.12", "v2018"):
        env, reset, scene = ours_make(recording, recording_path, profile, actions)
        rows[profile] = Row(f"env step, gymnasium, {profile} ({scene})", "step", highway_env_steps,
                            lambda env=env, reset=reset: cpu_per_step(reset, env.step, actions, args.min_time),
                            args.repeats, "≥ 4,000× (16); ≥ 1,000× (14)", group="env")
        core = env.unwrapped._core
        row = Row(f"env step, native `_core.step`, {profile}", "step", None,
                  lambda core=core, reset=reset: cpu_per_step(reset, core.step, actions, args.min_time),
                  args.repeats, "≥ 4,000× (16)", group="env")
        row.python_from = rows[profile]  # the same repeat's highway-env figure
        native.append(row)
    return list(rows.values()) + native


def planner_rows(args, recording, recording_path, rl_agents):
    import robust_control

    DeterministicPlannerAgent, DiscreteRobustPlannerAgent, IntervalRobustPlannerAgent = rl_agents
    hw, obs = highway_env_make(recording)
    base = hw.unwrapped
    ours_env, _, _ = ours_make(recording, recording_path, "v1.12")
    baseline = Path(args.rl_agents).resolve() / "scripts/configs/RoundaboutEnv/agents/DeterministicPlannerAgent/baseline.json"

    def opd(budget):
        return DeterministicPlannerAgent(base, {"budget": budget, "gamma": 0.9})

    def drop():
        models = [[{"method": "set_route_at_intersection", "args": k}] for k in (0, 1)]
        return DiscreteRobustPlannerAgent(base, {"budget": 50, "gamma": 0.9, "models": models})

    def irc():
        return IntervalRobustPlannerAgent(base, {
            "env_preprocessors": [{"method": "change_vehicles", "args": INTERVAL_VEHICLE}],
            "sub_agent_path": str(baseline),  # budget 75, gamma 0.9: the Oracle's OPD
        })

    specs = [
        ("opd", "OPD, budget 50 (10 expansions)", lambda: opd(50), robust_control.OPD(budget=50, gamma=0.9),
         args.planner_repeats, "≥ 2,000× (14)"),
        ("opd", "OPD, budget 75 (15 expansions), the Oracle", lambda: opd(75), robust_control.OPD(budget=75, gamma=0.9),
         args.planner_repeats, "≥ 5,000× (16)"),
        ("drop", "DROP, M = 2, budget 50", drop, robust_control.DROP(budget=50, gamma=0.9),
         args.planner_repeats, "≥ 5,000× (16)"),
        ("irc", "IRC, observer, budget 75", irc, robust_control.IRC(budget=75, gamma=0.9, predictor="observer"),
         args.irc_repeats, "≥ 5,000× (16)"),
    ]
    rows = []
    for group, name, make_theirs, ours, repeats, target in specs:
        if group not in args.rows:
            continue
        with rl_agents_patches():
            theirs = make_theirs()
            theirs.seed(0)
        row = Row(name, "decision", None, None, repeats, target, group=group)
        row.agree = []

        def python_fn(theirs=theirs, ours=ours, row=row):
            with rl_agents_patches():
                theirs.reset()
                planner = getattr(theirs, "sub_agent", theirs).planner
                planner.observations.clear()  # grows with every step rl-agents ever simulated
                t0 = cpu()
                plan = theirs.plan(obs)
                elapsed = cpu() - t0
            row.agree.append(list(plan) == ours.plan(ours_env).sequence)
            return elapsed

        row.python_fn = python_fn
        row.ours_fn = lambda ours=ours: cpu_per_call(lambda: ours.plan(ours_env), args.min_time)
        rows.append(row)
    return rows


def run(rows, args):
    """Runs the rows' repeats interleaved: repeat r measures every row once, Python first on
    even repeats and ours first on odd ones. A native env row divides the highway-env figure
    measured in the same repeat for the gymnasium row of its profile."""
    for row in rows:  # warm-up, untimed: lazy imports, first-call caches
        row.ours_fn()
        if row.python_fn is not None:
            row.python_fn()
        if row.agree:
            row.agree.clear()
    most = max((row.repeats for row in rows), default=0)
    for r in range(most):
        for row in rows:
            if r >= row.repeats:
                continue
            sides = ["python", "ours"] if r % 2 == 0 else ["ours", "python"]
            for side in sides:
                if side == "ours":
                    row.ours.append(row.ours_fn())
                elif row.python_from is not None:
                    row.python.append(row.python_from.python[-1])
                else:
                    row.python.append(row.python_fn())
            row.ratios.append(row.python[-1] / row.ours[-1])
            print(f"  repeat {r + 1}/{row.repeats} {row.name}: {fmt_time(row.python[-1])} / {fmt_time(row.ours[-1])}"
                  f" = {row.ratios[-1]:,.0f}×", flush=True)


# --------------------------------------------------------------------------------------------
# Report.
# --------------------------------------------------------------------------------------------


def fmt_time(seconds: float) -> str:
    if seconds >= 1:
        return f"{seconds:.2f} s"
    if seconds >= 1e-3:
        return f"{seconds * 1e3:.3g} ms"
    return f"{seconds * 1e6:.3g} µs"


def fmt_ratio(x: float) -> str:
    return f"{x:,.0f}×"


def versions(rl_agents_path) -> dict:
    import importlib.metadata as m

    out = {"python": platform.python_version()}
    for dist in ("highway-env", "gymnasium", "numpy", "pandas", "robust-control", "numba"):
        try:
            out[dist] = m.version(dist)
        except m.PackageNotFoundError:
            pass
    if rl_agents_path is not None:
        out["rl-agents"] = rl_agents_commit(rl_agents_path)
    return out


def report(rows, args, started, load_before, load_after, wall):
    nproc = os.cpu_count()
    affinity = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else nproc
    vs = versions(args.rl_agents)
    lines = [
        f"Date: {started:%Y-%m-%d %H:%M %Z}, wall time {wall:.0f} s.",
        f"Command: `{command_line()}`",
        f"Machine: {cpu_model()}, nproc {nproc} (usable {affinity}); load average (1, 5, 15 min) "
        f"before {fmt_load(load_before)}, after {fmt_load(load_after)}.",
        "Threads: OMP_NUM_THREADS=1, OPENBLAS_NUM_THREADS=1"
        + (f", OPENBLAS_CORETYPE={os.environ['OPENBLAS_CORETYPE']}" if "OPENBLAS_CORETYPE" in os.environ else "")
        + ".",
        "Versions: " + ", ".join(f"{k} {v}" for k, v in vs.items()) + ".",
        "",
        "| row | Python (median) | ours (median) | ratio, median | ratio, min–max | repeats | target (issue) |",
        "|---|---:|---:|---:|---:|---:|---|",
    ]
    for row in rows:
        if not row.ratios:
            continue
        med = statistics.median(row.ratios)
        name = row.name
        if row.agree is not None:
            name += f" (same plan: {sum(row.agree)}/{len(row.agree)})"
        lines.append(
            f"| {name} | {fmt_time(statistics.median(row.python))} | {fmt_time(statistics.median(row.ours))} "
            f"| {fmt_ratio(med)} | {fmt_ratio(min(row.ratios))}–{fmt_ratio(max(row.ratios))} | {len(row.ratios)} "
            f"| {row.target or ''}{met(med, row.target)} |")
    return "\n".join(lines)


def cpu_model() -> str:
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def met(ratio, target) -> str:
    if not target:
        return ""
    goals = [float(part.split("×")[0].replace("≥", "").replace(",", "").strip()) for part in target.split(";")]
    return ": " + ", ".join("met" if ratio >= g else "missed" for g in goals)


def fmt_load(load) -> str:
    return ", ".join(f"{x:.2f}" for x in load)


def command_line() -> str:
    script = Path(sys.argv[0]).resolve()
    try:
        shown = script.relative_to(REPO)
    except ValueError:
        shown = script
    return " ".join(["python3", str(shown), *map(shlex.quote, sys.argv[1:])])


def main_in_venv(args) -> None:
    import highway_env  # noqa: F401  (imported first: the filter below must come after gymnasium's)

    warnings.filterwarnings("ignore", message=".*roundabout-v0 is out of date")
    started = datetime.datetime.now().astimezone()
    load_before = os.getloadavg()
    w0 = time.time()
    with tempfile.TemporaryDirectory() as tmp:
        recording, recording_path = load_recording(Path(tmp))
        rows = []
        if "env" in args.rows:
            rows += env_rows(args, recording, recording_path)
        planners = [g for g in args.rows if g != "env"]
        if planners and args.rl_agents is None:
            print("[note] no --rl-agents checkout given: the planner rows (OPD, DROP, IRC against rl-agents) are skipped.")
        elif planners:
            rows += planner_rows(args, recording, recording_path, import_rl_agents(args.rl_agents))
        print(f"[run] {len(rows)} rows, repeats {args.repeats} (planners {args.planner_repeats}, IRC {args.irc_repeats})", flush=True)
        run(rows, args)
    load_after = os.getloadavg()
    text = report(rows, args, started, load_before, load_after, time.time() - w0)
    print()
    print(text)
    if args.json:
        args.json.write_text(json.dumps({
            "date": started.isoformat(), "command": command_line(), "load_before": load_before, "load_after": load_after,
            "nproc": os.cpu_count(), "versions": versions(args.rl_agents),
            "rows": [{"name": r.name, "unit": r.unit, "python_s": r.python, "ours_s": r.ours, "ratios": r.ratios,
                      "same_first_action": r.agree} for r in rows],
        }, indent=1))


def main() -> None:
    args = parse_args()
    if os.environ.get(IN_VENV) != "1":
        bootstrap(args)
    main_in_venv(args)


if __name__ == "__main__":
    main()
