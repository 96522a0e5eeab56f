"""Sweeps on Ray: (config, profile, seed) experiments cut into shards, one Ray task per shard,
merged as ``cargo xtask merge`` merges shard folders.

Ray is an optional extra (``pip install "./crates/python[ray]"``). On one machine,
``ray.init(num_cpus=2)``; on a cluster, ``ray.init(address="auto")`` (or the head's
``"ray://host:10001"``) before calling :func:`sweep`, or pass ``address=``. Each task runs its
shard in-process in the native core and returns the shard's records and manifest as text, so
workers need no shared file system.
"""

from __future__ import annotations

import itertools
import os
import shutil
import tempfile
from pathlib import Path
from typing import Any, Dict, Iterable, List, Optional, Tuple, Union

from . import experiment

Key = Tuple[str, Optional[str], Optional[int]]


def _ray():
    try:
        import ray  # noqa: PLC0415
    except ImportError as e:  # pragma: no cover - exercised only without the extra
        raise ImportError('robust_control.sweep needs Ray: pip install "robust-control[ray]"') from e
    return ray


def _run_shard(config: str, episodes: Optional[int], seed: Optional[int], profile: Optional[str],
               shard: Tuple[int, int], threads: int) -> Tuple[str, str]:
    """Runs one shard into a scratch folder; returns (records.jsonl, run.json) as text."""
    with tempfile.TemporaryDirectory(prefix="robust-control-shard-") as scratch:
        folder = Path(scratch) / "out"
        experiment.run_experiment(config, episodes=episodes, seed=seed, profile=profile,
                                  threads=threads, shard=shard, out=folder)
        records = (folder / experiment.RECORDS_FILE).read_text(encoding="utf-8")
        manifest = (folder / experiment.MANIFEST_FILE).read_text(encoding="utf-8")
        return records, manifest


def _config_text(config: str) -> str:
    """A built-in name as is; a file's content (workers may not see the file)."""
    if config in experiment.builtin_configs() or "\n" in config:
        return config
    return Path(config).read_text(encoding="utf-8")


def _folder_name(index: int, key: Key) -> str:
    """`NNN-stem-profile-seed`: the index keeps two configs with one stem (or two TOML texts)
    apart."""
    config, profile, seed = key
    stem = Path(config).stem if "\n" not in config else "config"
    parts = (f"{index:03}", stem, profile or "default", seed if seed is not None else "default")
    return "-".join(str(p) for p in parts)


def sweep(
    configs: Union[str, Iterable[str]],
    profiles: Iterable[Optional[str]] = (None,),
    seeds: Iterable[Optional[int]] = (None,),
    *,
    episodes: Optional[int] = None,
    shards: int = 2,
    threads_per_shard: int = 1,
    out: Optional[Union[str, os.PathLike]] = None,
    address: Optional[str] = None,
) -> Dict[Key, Tuple[List[Dict[str, Any]], Optional[Dict[str, Any]]]]:
    """Runs every (config, profile, seed) experiment, each cut into ``shards`` Ray tasks.

    Args:
        configs: built-in names, config files or TOML texts.
        profiles: ``"v1.12"``, ``"v2018"`` or ``None`` (the config's own).
        seeds: master seeds (``None``: the config's own), e.g. ``range(2018, 2023)``.
        episodes: overrides the configs' episode counts.
        shards: Ray tasks per experiment (shard k runs episodes i with i mod shards = k).
        threads_per_shard: worker threads inside each task.
        out: where the shard and merged folders go, one folder per experiment
            (``NNN-config-profile-seed``; an earlier sweep's folders there are replaced);
            default: a temporary folder.
        address: passed to ``ray.init`` if Ray is not initialised yet (ignored otherwise).

    Returns a dict from (config, profile, seed) to (records, summary) of the merged run,
    the same records as one single-process run (but for their planning times).
    """
    ray = _ray()
    if not ray.is_initialized():
        ray.init(address=address)
    if isinstance(configs, str):
        configs = [configs]
    if isinstance(shards, bool) or not isinstance(shards, int) or shards < 1:
        raise ValueError(f"shards = {shards!r}: expected a positive integer")
    keys: List[Key] = list(itertools.product(list(configs), list(profiles), list(seeds)))
    remote = ray.remote(num_cpus=threads_per_shard)(_run_shard)
    futures = {
        (key, k): remote.remote(_config_text(key[0]), episodes, key[2], key[1], (k, shards), threads_per_shard)
        for key in keys
        for k in range(shards)
    }
    results: Dict[Key, Tuple[List[Dict[str, Any]], Optional[Dict[str, Any]]]] = {}
    with tempfile.TemporaryDirectory(prefix="robust-control-sweep-") as scratch:
        root = Path(out) if out is not None else Path(scratch)
        for index, key in enumerate(keys):
            base = root / _folder_name(index, key)
            # A sweep recomputes its shards: what an earlier sweep left in `out` is replaced.
            if base.exists():
                shutil.rmtree(base)
            inputs = []
            for k in range(shards):
                records, manifest = ray.get(futures[(key, k)])
                folder = base / f"shard-{k}-of-{shards}"
                folder.mkdir(parents=True, exist_ok=True)
                (folder / experiment.RECORDS_FILE).write_text(records, encoding="utf-8")
                (folder / experiment.MANIFEST_FILE).write_text(manifest, encoding="utf-8")
                inputs.append(folder)
            results[key] = experiment.merge(inputs, base / "merged")
    return results
