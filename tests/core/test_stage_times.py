"""The run's own time table (core/stage_times.py): every stage timed, children counted."""
import subprocess
import sys
import time

from shadebench.core.stage_times import StageClock


def test_stages_are_timed_in_order_with_a_total():
    clock = StageClock()
    with clock.stage("sleep") as st:
        time.sleep(0.05)
        st["note"] = "slept"
    with clock.stage("child"):
        subprocess.run([sys.executable, "-c", "sum(i * i for i in range(2_000_000))"], check=True)
    rows = clock.rows()
    assert [r["stage"] for r in rows] == ["sleep", "child", "total"]
    assert rows[0]["wall_s"] >= 0.05 and rows[0]["cpu_s"] < rows[0]["wall_s"] and rows[0]["note"] == "slept"
    assert rows[1]["children_cpu_s"] > 0  # the child's CPU-seconds, counted when it ended
    assert abs(rows[2]["wall_s"] - rows[0]["wall_s"] - rows[1]["wall_s"]) < 1e-9
    assert 0 < rows[0]["peak_mb"] <= rows[1]["peak_mb"] == rows[2]["peak_mb"]  # a peak only grows
    assert rows[1]["children_peak_mb"] > 0  # the child's, once waited for


def test_the_stage_that_allocates_is_where_the_peak_grows():
    # in a fresh process: this one's peak may already exceed what the test allocates
    code = ("import json, numpy as np\n"
            "from shadebench.core.stage_times import StageClock\n"
            "clock = StageClock()\n"
            "with clock.stage('small'):\n    pass\n"
            "import resource\n"  # more than the peak so far (imports may have left a high one)
            "mib = int(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024) + 400\n"
            "with clock.stage('big'):\n    a = np.ones(mib * 2 ** 20 // 8); del a\n"
            "print(json.dumps(clock.rows()))")
    import json
    out = subprocess.run([sys.executable, "-c", code], check=True, capture_output=True, text=True).stdout
    small, big, _ = json.loads(out)
    assert big["peak_mb"] - small["peak_mb"] > 300  # 400 MiB above the peak before, touched in "big"


def test_a_stage_that_raises_is_still_timed():
    clock = StageClock()
    try:
        with clock.stage("fails"):
            raise RuntimeError
    except RuntimeError:
        pass
    assert clock.rows()[0]["stage"] == "fails" and clock.rows()[0]["wall_s"] >= 0


def test_a_stage_counts_its_seconds_in_timing_loops():
    from shadebench.evaluation.timing import timed_seconds, warmup_seconds
    from shadebench.evaluation.timing.engine import Comparison, Pair, run
    from shadebench.evaluation.timing.pool import LocalPool
    clock = StageClock({"timed_s": timed_seconds, "warmup_s": warmup_seconds})
    with clock.stage("untimed"):
        time.sleep(0.05)
    with clock.stage("timed"):
        comp = Comparison("stage", "tests.core.test_stage_times:sleepers", (), (Pair("a", "b", precision=1e-9),),
                          warmup=2, budget_s=60)
        run(comp, LocalPool(1), looks=(3,))
        time.sleep(0.05)  # after the loop: not timed work
    untimed, timed, total = clock.rows()
    assert untimed["timed_s"] == untimed["warmup_s"] == 0.0
    assert timed["timed_s"] >= 3 * 0.015  # 3 rounds of both jobs
    assert timed["warmup_s"] >= 2 * 0.015  # 2 warm-up calls of both, not counted as timed
    assert timed["timed_s"] + timed["warmup_s"] <= timed["wall_s"] - 0.05
    assert total["timed_s"] == timed["timed_s"] and total["warmup_s"] == timed["warmup_s"]


def sleepers():
    """Two jobs for the stage test (an engine builder)."""
    return {"a": lambda: time.sleep(0.01), "b": lambda: time.sleep(0.005)}


def _spin(seconds: float) -> float:
    """Busy for ``seconds`` of CPU in a pool worker."""
    t0 = time.process_time()
    while time.process_time() - t0 < seconds:
        pass
    return seconds


def test_a_running_pool_worker_counts_its_cpu_in_the_stage_it_spent_it_in():
    import multiprocessing as mp
    from concurrent.futures import ProcessPoolExecutor
    clock = StageClock()
    pool = ProcessPoolExecutor(1, mp_context=mp.get_context("spawn"))
    with clock.stage("before"):
        pool.submit(_spin, 0.6).result()
    with clock.stage("idle"):
        time.sleep(0.2)
    with clock.stage("again"):
        pool.submit(_spin, 0.3).result()
    with clock.stage("ends"):
        pool.shutdown(wait=True)  # the worker exits and is waited for in this stage
    with clock.stage("after"):
        pass
    before, idle, again, ends, after, _ = clock.rows()
    assert before["children_cpu_s"] >= 0.58  # its spin (and its start-up), to /proc's 10 ms ticks
    assert idle["children_cpu_s"] < 0.1  # the worker was alive but idle: not its earlier CPU again
    assert 0.28 <= again["children_cpu_s"] < 0.5
    assert ends["children_cpu_s"] < 0.1 and after["children_cpu_s"] < 0.2  # its exit not its whole life
    assert before["children_peak_mb"] > 10  # a running worker's peak counts before it is waited for


def test_parts_are_the_innermost_open_stages():
    from shadebench.core.stage_times import part, parts_note
    clock = StageClock()
    with part("outside"):  # no stage open: nothing recorded, no error
        pass
    with clock.stage("section") as st:
        with part("render"):
            time.sleep(0.05)
        with part("plots"):
            pass
    assert [p["stage"] for p in st["parts"]] == ["render", "plots"]
    assert st["parts"][0]["wall_s"] >= 0.05
    assert parts_note(st, top=1) == "render 0 s"


def test_the_children_are_read_again_when_one_ends_between_the_two_reads(monkeypatch):
    import shadebench.core.stage_times as st
    ended = iter([1.0, 2.0, 2.0, 2.0])  # the child with 1 s was waited for during the first reads
    lives = iter([{7: (0.0, 1.0)}, {}])
    monkeypatch.setattr(st, "_ended_children_cpu", lambda: next(ended))
    monkeypatch.setattr(st, "_live_children", lambda: next(lives))
    assert st._children_mark() == (2.0, {})  # not counted both running and ended
