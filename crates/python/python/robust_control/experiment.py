"""The experiment runner of ``cargo xtask experiment``, from Python."""

from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path
from typing import Any, Dict, List, Optional, Tuple, Union

from . import _core

#: Records file, manifest and summary of an output folder.
RECORDS_FILE = "records.jsonl"
MANIFEST_FILE = "run.json"
SUMMARY_FILE = "summary.json"


def builtin_configs() -> List[str]:
    """The built-in experiment configs (``table1``, ``table1-fair``, ...)."""
    return list(_core.builtin_configs())


def read_records(out: Union[str, os.PathLike]) -> List[Dict[str, Any]]:
    """The records of an output folder, one dict per (agent, episode), in file order."""
    path = Path(out) / RECORDS_FILE
    if not path.exists():
        return []
    with open(path, encoding="utf-8") as f:
        return [json.loads(line) for line in f if line.strip()]


def read_summary(out: Union[str, os.PathLike]) -> Optional[Dict[str, Any]]:
    """The summary of a complete output folder, else ``None``."""
    path = Path(out) / SUMMARY_FILE
    if not path.exists():
        return None
    with open(path, encoding="utf-8") as f:
        return json.load(f)


def _config_argument(config: str, scratch: Path) -> str:
    """A built-in name or a path as given; TOML text is written to a file first."""
    if "\n" in config or config.lstrip().startswith("["):
        path = scratch / "config.toml"
        path.write_text(config, encoding="utf-8")
        return str(path)
    return config


def run_experiment(
    config: str = "table1",
    *,
    episodes: Optional[int] = None,
    seed: Optional[int] = None,
    profile: Optional[str] = None,
    threads: Optional[int] = None,
    shard: Optional[Tuple[int, int]] = None,
    out: Optional[Union[str, os.PathLike]] = None,
) -> Tuple[List[Dict[str, Any]], Optional[Dict[str, Any]]]:
    """Runs an experiment as ``cargo xtask experiment`` does; returns (records, summary).

    Args:
        config: a built-in name (:func:`builtin_configs`), a config file, or TOML text.
        episodes, seed, profile: override the config's ``[experiment]`` values.
        threads: worker threads (default: every core).
        shard: ``(k, n)``: run only shard k of n (then the summary is ``None``).
        out: output folder (resumable: the same folder resumes); default a temporary one.

    The records are the lines of ``records.jsonl`` (dicts with agent, episode, seed,
    fingerprint, return, crashed, decisions, time_s, rewards); the summary is
    ``summary.json``'s content, or ``None`` for an incomplete run.
    """
    with tempfile.TemporaryDirectory(prefix="robust-control-") as scratch:
        scratch = Path(scratch)
        folder = Path(out) if out is not None else scratch / "out"
        _core.run_experiment(
            _config_argument(config, scratch), str(folder), episodes, seed, profile, threads, shard
        )
        return read_records(folder), read_summary(folder)


def merge(inputs: List[Union[str, os.PathLike]], out: Union[str, os.PathLike]) -> Tuple[List[Dict[str, Any]], Optional[Dict[str, Any]]]:
    """Merges shard folders into ``out`` as ``cargo xtask merge`` does; returns (records, summary)."""
    _core.merge([os.fspath(p) for p in inputs], os.fspath(out))
    return read_records(out), read_summary(out)
