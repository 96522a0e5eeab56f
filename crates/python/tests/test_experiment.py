"""The experiment runner from Python, and a sweep on a local Ray: the same records as one
single-process run."""

import pytest

import robust_control
from conftest import without_times


def test_run_returns_records_and_summary(small_config, tmp_path):
    records, summary = robust_control.run_experiment(small_config, threads=2, out=tmp_path / "run")
    assert len(records) == 8
    assert {r["agent"] for r in records} == {"Oracle", "DROP"}
    assert all(1 <= r["decisions"] <= 3 and len(r["rewards"]) == r["decisions"] for r in records)
    assert summary is not None and [a["agent"] for a in summary["agents"]] == ["Oracle", "DROP"]
    # The same folder resumes: nothing is run again, the records are the same.
    again, _ = robust_control.run_experiment(small_config, out=tmp_path / "run")
    assert without_times(again) == without_times(records)


def test_shards_merge_to_the_single_run(small_config, tmp_path):
    single, summary = robust_control.run_experiment(small_config, threads=1)
    parts = []
    for k in range(2):
        records, partial = robust_control.run_experiment(small_config, shard=(k, 2), out=tmp_path / f"s{k}")
        assert partial is None and records
        parts.append(tmp_path / f"s{k}")
    merged, merged_summary = robust_control.merge(parts, tmp_path / "merged")
    assert without_times(merged) == without_times(single)
    assert [a["mean"] for a in merged_summary["agents"]] == [a["mean"] for a in summary["agents"]]


def test_builtin_configs_and_bad_arguments(tmp_path):
    assert "table1" in robust_control.builtin_configs()
    with pytest.raises(ValueError, match="nope"):
        robust_control.run_experiment("nope", out=tmp_path / "x")
    with pytest.raises(ValueError, match="shard"):
        robust_control.run_experiment("table1", episodes=1, shard=(3, 2), out=tmp_path / "y")
    with pytest.raises(ValueError, match="threads"):
        robust_control.run_experiment("table1", episodes=1, threads=0, out=tmp_path / "z")
    with pytest.raises(ValueError, match="v3"):
        robust_control.run_experiment("table1", episodes=1, profile="v3", out=tmp_path / "w")


def test_sweep_on_local_ray_matches_single_runs(small_config, tmp_path):
    import ray  # a test extra: CI installs it, and a missing Ray must fail, not skip

    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    try:
        results = robust_control.sweep(small_config, profiles=["v1.12", "v2018"], seeds=[3, 4], shards=2,
                                       out=tmp_path / "sweep")
    finally:
        ray.shutdown()
    assert len(results) == 4
    for (config, profile, seed), (records, summary) in results.items():
        single, single_summary = robust_control.run_experiment(config, profile=profile, seed=seed, threads=1)
        assert without_times(records) == without_times(single), (profile, seed)
        assert summary is not None
        assert [a["mean"] for a in summary["agents"]] == [a["mean"] for a in single_summary["agents"]]


def test_sweep_keeps_configs_with_one_stem_apart_and_reruns(small_config, tmp_path):
    import ray

    other = small_config.replace('name = "pytest-small"', 'name = "pytest-other"').replace("episodes = 4", "episodes = 2")
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    try:
        for _ in range(2):  # the second sweep into the same folder replaces the first's
            results = robust_control.sweep([small_config, other], shards=2, out=tmp_path / "sweep")
            assert [len(r) for r, _ in results.values()] == [8, 4]
    finally:
        ray.shutdown()
