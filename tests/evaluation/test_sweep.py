"""shadebench sweep on a 2-worker dask LocalCluster: records in the runner's cache and
format, each naming the host that timed it; speed-ups only within one host, run and task."""
import os

import pytest

pytest.importorskip("distributed")


def test_small_sweep_on_a_two_worker_local_cluster(monkeypatch):
    from shadebench.core.cache import cache_dir, read_json
    from shadebench.core.corpus import get_scene
    from shadebench.evaluation.sweep import grid, run_sweep, speedups
    # phong and gouraud: kernels of renderer/shading/classic_kernels.py, compiled once into Numba's cache
    tasks = grid(["phong", "gouraud"], [get_scene("sphere-low", quick=True)],
                 exponents=[5.0, 30.0], repeats=2)
    assert [t.label for t in tasks] == ["sphere-low@n=5", "sphere-low@n=30"]
    from shadebench.evaluation.timing import timed_seconds
    before = timed_seconds()
    # dask's nanny would set MALLOC_TRIM_THRESHOLD_=65536 (every large array a fresh mmap) in
    # its workers and in this process: neither may happen
    monkeypatch.delenv("MALLOC_TRIM_THRESHOLD_", raising=False)
    monkeypatch.setenv("SHADEBENCH_TEST_MARK", "kept")
    env_before = dict(os.environ)
    records = run_sweep(tasks, workers=2, log=lambda *_: None)
    assert dict(os.environ) == env_before
    for rec in records:  # the workers ran in this process's environment
        assert "MALLOC_TRIM_THRESHOLD_" not in rec["environment"]
        assert "OMP_NUM_THREADS" not in rec["environment"] or "OMP_NUM_THREADS" in env_before
    assert len(records) == 4
    # the workers' timing loops count as this process's (the report's stage table shows them):
    # at least the timed rounds of every record (2 rounds each)
    assert timed_seconds() - before >= sum(sum(map(sum, r["times_ms"])) for r in records) / 1e3 > 0
    assert not any("task_seconds" in r for r in records)
    for rec in records:
        assert rec["host"] and rec["run"] == tasks[0].run and not rec["cached"]
        assert rec["nmse"] >= 0 and rec["time_ms"] > 0 and rec["coverage_mismatch"] == 0
        stored = read_json(cache_dir("results") / f"{rec['record_key']}.json")
        assert stored["host"] == rec["host"] and stored["nmse"] == rec["nmse"] and "task_seconds" not in stored
        assert (cache_dir("results") / f"{rec['record_key']}.exr").exists()
    phong = {r["task"]: r for r in records if r["method"] == "phong"}
    assert phong["sphere-low@n=5"]["nmse"] < 1e-10 and phong["sphere-low@n=30"]["nmse"] < 1e-10
    gouraud = {r["task"]: r for r in records if r["method"] == "gouraud"}
    assert gouraud["sphere-low@n=30"]["nmse"] > 1e-4  # 80 triangles: Gouraud's error shows
    ups = speedups(records, "phong")
    assert len(ups) == 2 and all(u["speedup"] > 0 for u in ups)
    # a record from another host is never compared
    moved = [dict(r, host="elsewhere") if r["method"] == "gouraud" else r for r in records]
    assert speedups(moved, "phong") == []


def test_sweep_rejects_unknown_parameters_before_starting_a_cluster():
    from shadebench.core.corpus import get_scene
    from shadebench.evaluation.sweep import grid
    from shadebench.renderer.registry import RegistryError
    with pytest.raises(RegistryError):
        grid(["phong"], [get_scene("sphere-low", quick=True)], params={"nope": [1, 2]})


def test_a_worker_sharing_the_clients_cache_sends_no_frames_back(tmp_path):
    """The frames are in the shared cache already: a task's records carry none (a 2048² task
    held 0.4 GB of them to send back); with another cache the client gets every frame."""
    from shadebench.core.cache import cache_dir
    from shadebench.core.corpus import get_scene
    from shadebench.evaluation.sweep import grid, run_task
    task = grid(["gouraud"], [get_scene("sphere-low", quick=True)], exponents=[7.0], repeats=2)[0]
    sent = run_task(task)
    assert sent[0]["image"] is not None and sent[0]["image"].dtype.name == "float32"
    shared = run_task(task, client_cache=str(cache_dir()))
    assert shared[0]["image"] is None and shared[0]["nmse"] == sent[0]["nmse"]
    assert (cache_dir("results") / f"{shared[0]['record_key']}.exr").exists()
    assert run_task(task, client_cache=str(tmp_path))[0]["image"] is not None


def test_a_cluster_that_fails_to_start_leaves_the_environment_as_it_was(monkeypatch):
    """dask's nanny writes PYTHONHASHSEED (and, by default, malloc settings) into this
    process's environment before it spawns a worker; a start that fails must not keep them."""
    import distributed
    from shadebench.core.corpus import get_scene
    from shadebench.evaluation.sweep import grid, run_sweep

    def failing_cluster(*args, **kwargs):
        os.environ["PYTHONHASHSEED"] = "6640"  # what the nanny does before a spawn
        raise RuntimeError("Nanny failed to start.")
    monkeypatch.delenv("PYTHONHASHSEED", raising=False)
    monkeypatch.setattr(distributed, "LocalCluster", failing_cluster)
    before = dict(os.environ)
    tasks = grid(["phong"], [get_scene("sphere-low", quick=True)], repeats=1)
    with pytest.raises(RuntimeError, match="Nanny"):
        run_sweep(tasks, workers=1, log=lambda *_: None)
    assert dict(os.environ) == before
