"""What makes a warm report cheap and a report's memory flat, checked for correctness: source
fingerprints that follow imports, the claim cache, the gallery writer that skips unchanged
files, untimed scoring, the cropped SSIM and the vectorised metric record, and the parallel
precompile."""
import math
import pickle

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from shadebench.core import fingerprint as fp


# ---------------------------------------------------------------- source fingerprints

def test_closure_follows_imports_also_inside_functions():
    mods = fp.closure(["shadebench.renderer.methods.classic"], dynamic=False)
    assert "shadebench.renderer.methods.classic" in mods
    assert "shadebench.renderer.shading.kernels" in mods  # imported by the methods module
    assert "shadebench.renderer.methods.texture" not in mods  # another method family
    assert "shadebench.reporting.build" not in mods  # layers point down
    # a registry followed dynamically counts the modules it registers at run time
    everything = fp.closure(["shadebench.renderer.registry"], dynamic=True)
    assert "shadebench.renderer.methods.texture" in everything
    assert "shadebench.renderer.methods.texture" not in fp.closure(
        ["shadebench.renderer.registry"], dynamic=False)


def test_a_parent_package_counts_only_what_it_runs_at_import():
    """Importing shadebench.core runs shadebench/__init__.py, whose lazy API (imports inside
    ``__getattr__``) is not run: the compiled kernels' closure is the shading modules, so a
    change to the timing estimator does not recompile every kernel (it once did, and every
    cache key moved with every change anywhere in the package)."""
    kernels = fp.closure(["shadebench.renderer.shading.classic_kernels"], dynamic=False)
    assert {"shadebench.renderer.shading.exact_pow", "shadebench.renderer.shading.specular",
            "shadebench", "shadebench.renderer.shading"} <= kernels
    assert not {"shadebench.api", "shadebench.evaluation.timing"} & kernels
    # a package whose function is used counts with its function's imports
    runner = fp.closure(["shadebench.evaluation.claims.specular_claims"], dynamic=False)
    assert "shadebench.evaluation.runner.frames" in runner
    # ... and a record's key follows the timing estimator (the runner imports it)
    timed = fp.closure(["shadebench.evaluation.runner.frames"], dynamic=False)
    assert "shadebench.evaluation.timing" in timed and "shadebench.evaluation.metrics" in timed


def test_the_glsl_method_files_count_in_the_venues_source_hash(tmp_path, monkeypatch):
    """The GLSL venue draws the suite's functions from their files: editing one moves the hash
    of every module that imports renderer.glsl, and of no other."""
    import shutil
    names = ["shadebench.evaluation.benchmarks.frame"]
    before, other = fp.source_hash(names), fp.source_hash(["shadebench.core.cache"])
    folder, pattern = fp.READS["shadebench.renderer.glsl"]
    copy = tmp_path / "glsl_methods"
    shutil.copytree(folder, copy)
    monkeypatch.setitem(fp.READS, "shadebench.renderer.glsl", (copy, pattern))
    assert fp.source_hash(names) == before  # same files, same hash
    (copy / "b7.glsl").write_text("float specular(float x, float n) { return x; }\n")
    assert fp.source_hash(names) != before
    assert fp.source_hash(["shadebench.core.cache"]) == other


def test_method_fingerprint_changes_only_with_its_own_code(monkeypatch):
    from shadebench.renderer.registry import get_method
    phong, tex = get_method("phong"), get_method("tex-perspective")
    before = {m.name: m.fingerprint() for m in (phong, tex)}
    assert get_method("phong").fingerprint() == before["phong"]  # deterministic
    assert phong.with_params().fingerprint() == before["phong"]
    # pretend the texture-shading module changed: only the texture method's fingerprint moves
    target = fp.module_path("shadebench.renderer.methods.texture")
    real = fp._file_hash.__wrapped__

    def fake(path):
        return "changed" if path == target else real(path)
    monkeypatch.setattr(fp, "_file_hash", fake)
    assert tex.fingerprint() != before["tex-perspective"]
    assert phong.fingerprint() == before["phong"]
    # a change to the raster pass moves every frame's fingerprint
    raster = fp.module_path("shadebench.renderer.raster.spans")
    monkeypatch.setattr(fp, "_file_hash", lambda p: "changed" if p == raster else real(p))
    assert phong.fingerprint() != before["phong"] and tex.fingerprint() != before["tex-perspective"]


# ---------------------------------------------------------------- claim cache

def _fake_claim(calls, claim_id="C-TEST-CACHE"):
    from shadebench.evaluation.claims.claim_registry import ClaimInfo, ClaimResult

    def measure(quick=False, log=print):
        calls.append(quick)
        return ClaimResult(measured={"x": np.float64(len(calls))}, spread=None, unit="u",
                           definition="d", verdict="holds", headline=float(len(calls)))
    measure.__module__ = "shadebench.evaluation.claims.specular_claims"  # a real module: its closure
    return ClaimInfo(claim_id, "thesis", "a test claim", measure)


def test_claim_cache_measures_once_then_serves_with_provenance():
    from shadebench.evaluation import stored as claim_cache
    calls = []
    claim = _fake_claim(calls)
    first = claim_cache.measure(claim, quick=True, log=lambda *_: None)
    assert calls == [True] and first.provenance.startswith("measured in this run")
    again = claim_cache.measure(claim, quick=True, log=lambda *_: None)
    assert calls == [True], "an unchanged claim is not measured again"
    assert again.provenance.startswith("from the cache") and again.headline == first.headline
    assert again.measured == first.measured
    fresh = claim_cache.measure(claim, quick=True, log=lambda *_: None, use_cache=False)
    assert calls == [True, True] and fresh.headline == 2.0
    claim_cache.measure(claim, quick=False, log=lambda *_: None)  # another key: measured
    assert calls == [True, True, False]


def test_claim_cache_remeasures_an_unreadable_entry(capsys):
    from shadebench.evaluation import stored as claim_cache
    calls, lines = [], []
    claim = _fake_claim(calls, "C-TEST-BROKEN")
    claim_cache.measure(claim, quick=True, log=lines.append)
    claim_cache._path(claim, True).write_bytes(b"not a pickle")
    res = claim_cache.measure(claim, quick=True, log=lines.append)
    assert calls == [True, True] and res.provenance.startswith("measured in this run")
    assert capsys.readouterr().err.count(f"{claim_cache._path(claim, True)}: unreadable entry") == 1
    with open(claim_cache._path(claim, True), "rb") as f:  # and it was rewritten whole
        assert pickle.load(f)["result"].headline == 2.0


def test_claim_key_follows_the_claims_code(monkeypatch):
    from shadebench.evaluation import stored as claim_cache
    claim = _fake_claim([])
    key = claim_cache.claim_key(claim, True)
    target = fp.module_path("shadebench.renderer.methods.classic")  # the claim may run phong
    real = fp._file_hash.__wrapped__
    monkeypatch.setattr(fp, "_file_hash", lambda p: "changed" if p == target else real(p))
    assert claim_cache.claim_key(claim, True) != key


# ---------------------------------------------------------------- gallery writer

def test_gallery_writer_skips_unchanged_files(tmp_path, quick_specs):
    from shadebench.references.render import render_reference
    from shadebench.reporting.gallery import GalleryWriter
    spec = quick_specs["sphere-low"]
    ref = render_reference(spec, log=lambda *_: None)
    img = np.full(ref.rgb.shape, 0.25)
    w = GalleryWriter(tmp_path, {spec.name: ref})
    assert w.wants(spec, "m", "k1")
    w(spec, "m", img, "k1")
    w.reference(spec, "r1")
    w.close()
    files = {p.name for p in tmp_path.iterdir()}
    assert {"sphere-low-m.png", "sphere-low-m-error.png", "sphere-low-reference.png"} <= files
    stamp = (tmp_path / "sphere-low-m.png").stat().st_mtime_ns
    w = GalleryWriter(tmp_path, {spec.name: ref})
    assert not w.wants(spec, "m", "k1"), "the same record is not written again"
    assert w.wants(spec, "m", "k2"), "another record is"
    w(spec, "m", img, "k1")
    assert w.written == 0 and w.kept == 1
    w.close()
    assert (tmp_path / "sphere-low-m.png").stat().st_mtime_ns == stamp
    (tmp_path / "sphere-low-m-error.png").unlink()  # a file gone is written again
    w = GalleryWriter(tmp_path, {spec.name: ref})
    assert w.wants(spec, "m", "k1")
    w.close()


# ---------------------------------------------------------------- untimed scoring

def test_untimed_scoring_gives_the_same_scores(quick_specs):
    from shadebench.evaluation.runner.frames import score
    from shadebench.renderer.registry import get_method
    m, spec = [get_method("gouraud")], [quick_specs["torus"]]
    timed = score(m, spec, repeats=3, log=lambda *_: None)[0]
    untimed = score(m, spec, repeats=0, log=lambda *_: None)[0]
    assert untimed["nmse"] == timed["nmse"] and untimed["ssim"] == timed["ssim"]
    assert math.isfinite(timed["time_ms"]) and math.isnan(untimed["time_ms"])
    assert untimed["status"] == "ok"


# ---------------------------------------------------------------- metrics

def _ssim_whole_image(img, ref, mask):
    from skimage.metrics import structural_similarity
    peak = float(ref[mask].max()) or 1.0
    _, smap = structural_similarity(ref, img, channel_axis=-1, data_range=peak, full=True)
    inner = np.zeros_like(mask)
    inner[3:-3, 3:-3] = True
    sel = mask & inner
    return float(smap.mean(axis=-1)[sel].mean()) if sel.any() else math.nan


@settings(max_examples=40, deadline=None)
@given(st.integers(7, 70), st.integers(7, 70), st.integers(0, 2**31 - 1))
def test_cropped_ssim_equals_whole_image_ssim(h, w, seed):
    from shadebench.evaluation.metrics import ssim
    rng = np.random.default_rng(seed)
    ref = rng.random((h, w, 3))
    img = ref + 0.2 * rng.random((h, w, 3))
    mask = np.zeros((h, w), bool)
    r0, r1 = sorted(rng.integers(0, h, 2))
    c0, c1 = sorted(rng.integers(0, w, 2))
    mask[r0:r1 + 1, c0:c1 + 1] = rng.random((r1 + 1 - r0, c1 + 1 - c0)) > 0.3
    if not mask.any():
        return
    want, got = _ssim_whole_image(img, ref, mask), ssim(img, ref, mask)
    assert (math.isnan(want) and math.isnan(got)) or abs(want - got) < 1e-12


@settings(max_examples=60, deadline=None)
@given(st.integers(1, 40), st.integers(1, 40), st.integers(0, 2**31 - 1),
       st.sampled_from(["plain", "nan", "inf", "equal", "black"]))
def test_score_image_matches_the_single_metrics(h, w, seed, case):
    from shadebench.evaluation import metrics as M
    rng = np.random.default_rng(seed)
    img, ref = rng.random((h, w, 3)), rng.random((h, w, 3))
    if case == "nan":
        img[rng.integers(h), rng.integers(w), rng.integers(3)] = np.nan
    elif case == "inf":
        img[rng.integers(h), rng.integers(w), rng.integers(3)] = np.inf
    elif case == "equal":
        img = ref.copy()
    elif case == "black":
        ref[:] = 0.0
    ids = np.where(rng.random((h, w)) > 0.3, 0, -1)
    alpha = (rng.random((h, w)) > 0.2).astype(float)
    rec = M.score_image(img, ref, alpha, ids)
    m = M.masks(ids, alpha)
    want = {"nmse": M.nmse(img, ref, m["both"]), "nmse_interior": M.nmse(img, ref, m["interior"]),
            "nmse_silhouette": M.nmse(img, ref, m["silhouette"]),
            "max_abs": M.max_abs(img, ref, m["both"]), "psnr": M.psnr(img, ref, m["both"])}
    for k, v in want.items():
        if math.isnan(v):
            assert math.isnan(rec[k]), k
        elif math.isinf(v):
            assert rec[k] == v, k
        else:
            assert rec[k] == pytest.approx(v, rel=1e-12, abs=0), k
    assert rec["finite"] == bool(np.isfinite(img).all())


# ---------------------------------------------------------------- precompile

def test_precompile_jobs_and_workers(quick_specs):
    from shadebench.evaluation.precompile import jobs_for, precompile
    from shadebench.renderer.registry import get_method
    specs = [quick_specs["sphere-low"], quick_specs["torus"], quick_specs["checker-plane"]]
    ms = [get_method("gouraud"), get_method("tex-perspective"), get_method("phong+tex")]
    jobs = jobs_for(ms, specs)
    # one untextured scene for gouraud; one textured scene for each texture method
    gouraud = [j for j in jobs if j[0] == "gouraud"]
    assert len(gouraud) == 1 and gouraud[0][2] == "sphere-low" and dict(gouraud[0][1]) == ms[0].params
    assert any(j[0] == "tex-perspective" and j[2] == "checker-plane" for j in jobs)
    assert not any(j[0] == "tex-perspective" and j[2] == "sphere-low" for j in jobs)
    lines = []
    took = precompile(ms[:2], specs, workers=2, log=lines.append)
    assert not any("precompile]" in line for line in lines), lines
    assert sorted((n, s) for n, _, s, _ in took) == [("gouraud", "sphere-low"),
                                                      ("tex-perspective", "checker-plane")]
    assert all(sec > 0 for *_, sec in took)
    from shadebench.evaluation.precompile import compile_note
    assert "2 first calls" in compile_note(took) and "gouraud" in compile_note(took)


def test_the_work_alongside_the_compile_runs_once_and_its_error_stops_the_workers(quick_specs):
    import psutil
    import pytest
    from shadebench.evaluation.precompile import precompile
    from shadebench.renderer.registry import get_method
    specs, ms = [quick_specs["sphere-low"]], [get_method("gouraud"), get_method("flat")]
    calls, seen = [], []
    earlier = {c.pid for c in psutil.Process().children()}  # an earlier pool's workers may still be exiting

    def workers():
        out = []
        for c in psutil.Process().children():
            try:
                if c.pid not in earlier and "spawn_main" in " ".join(c.cmdline()):
                    out.append(c)
            except psutil.Error:  # ended (a zombie until reaped): not running
                pass
        return out
    new_children = lambda: [c for c in psutil.Process().children() if c.pid not in earlier]  # noqa: E731
    took = precompile(ms, specs, workers=2, log=print, alongside=lambda: calls.append(len(new_children()) > 0))
    assert calls == [True] and len(took) == 2  # it ran once, while the pool's workers had started
    assert precompile([], specs, workers=2, alongside=lambda: seen.append(1)) == [] and seen == [1]

    def fails():
        raise RuntimeError("a reference render failed")
    earlier = {c.pid for c in psutil.Process().children()}
    from shadebench.renderer.registry import methods
    with pytest.raises(RuntimeError, match="reference render failed"):  # every method: seconds of loading
        precompile(list(methods().values()), specs, workers=2, log=print, alongside=fails)
    gone, alive = psutil.wait_procs(workers(), timeout=1)  # killed: left alone, they take > 1 s to end
    assert not alive


def test_precompile_keeps_a_dtype_on_one_worker_and_balances_the_chunks():
    from shadebench.evaluation.precompile import deal_out
    f64 = [(f"m{i}", (("dtype", "float64"),) if i % 2 else (), "s") for i in range(9)]
    f32 = [(f"b{i}", (("dtype", "float32"),), "s") for i in range(4)]
    chunks = deal_out(f64 + f32, 2)
    assert sorted(j for c in chunks for j in c) == sorted(f64 + f32)  # every job once
    assert sum(any(dict(j[1]).get("dtype") == "float32" for j in c) for c in chunks) == 1
    assert abs(len(chunks[0]) - len(chunks[1])) <= 1
    assert deal_out(f64[:1], 2) == [f64[:1]]  # no empty chunk


def test_only_scenes_with_a_missing_record_need_their_kernels(quick_specs):
    """A warm report compiles and loads nothing for a scene whose records are all cached; a
    scene with a record missing needs that method, and phong, which it is timed against."""
    from shadebench.evaluation.runner.frames import needs_rendering, score
    from shadebench.references.render import render_reference
    from shadebench.renderer.registry import get_method
    spec = quick_specs["sphere-low"]
    phong = get_method("phong")
    ms = [get_method("flat"), get_method("gouraud"), phong]
    refs = {spec.name: render_reference(spec, log=lambda *_: None)}
    score(ms, [spec], repeats=2, log=lambda *_: None)
    assert needs_rendering(ms, [spec], refs, 2) == []
    assert needs_rendering(ms, [spec], refs, 2, use_cache=False) == ms
    third = get_method("phong-b1")
    assert needs_rendering(ms + [third], [spec], refs, 2) == [third, phong]
    assert needs_rendering(ms, [spec], refs, 17) == ms  # other repeats (none scored): other records
    assert needs_rendering(ms, [spec], refs, 0) == ms  # untimed: no baseline needed beyond them
    tex = get_method("tex-perspective")  # applies to no untextured scene
    assert needs_rendering([tex], [spec], refs, 2) == []


def test_memo_recomputes_only_when_its_key_changes():
    from shadebench.evaluation.stored import memo
    calls = []

    def make():
        calls.append(1)
        return {"n": len(calls)}
    mod = "shadebench.evaluation.analysis.mach_table"
    assert memo("test-memo", mod, (1, "a"), make) == {"n": 1}
    assert memo("test-memo", mod, (1, "a"), make) == {"n": 1} and len(calls) == 1
    assert memo("test-memo", mod, (2, "a"), make) == {"n": 2}  # other parameters
    assert memo("test-memo", mod, (1, "a"), make, use_cache=False) == {"n": 3}


def test_bounded_memo_drops_the_oldest_by_count_and_bytes():
    from shadebench.core.lru import BoundedMemo, nbytes
    m = BoundedMemo(max_items=3, max_bytes=10_000)
    for i in range(5):
        m.put(i, np.zeros(100))  # 800 bytes each
    assert len(m) == 3 and 0 not in m and 4 in m
    m.get(2)  # used: kept over 3
    m.put(5, np.zeros(100))
    assert 2 in m and 3 not in m
    m.put("big", {"a": np.zeros(2000)})  # 16 000 bytes: alone over the budget, kept alone
    assert list(m._data) == ["big"] and nbytes({"a": np.zeros(2000)}) == 16_000
    assert m.pop("big") is not None and len(m) == 0


def test_a_cached_record_keeps_its_run_when_a_new_pair_is_timed(quick_specs):
    from shadebench.evaluation.runner.frames import score
    from shadebench.renderer.registry import get_method
    spec = [quick_specs["cylinder"]]
    flat = get_method("flat")
    first = score([flat], spec, repeats=3, log=lambda *_: None)[0]
    lines = []
    both = {r["method"]: r for r in score([flat, get_method("gouraud")], spec, repeats=3, log=lines.append)}
    again = both["flat"]
    assert again["cached"] and again["nmse"] == first["nmse"] and again["timing_run"] == first["timing_run"]
    assert again["time_ms"] == first["time_ms"]
    assert any("gouraud against phong" in line for line in lines), lines  # the plan, per scene
    g = both["gouraud"]
    assert g["timing_run"] != first["timing_run"] and math.isfinite(g["speedup"])


def test_gallery_does_not_stamp_a_file_whose_write_failed(tmp_path, quick_specs, monkeypatch):
    from shadebench.references.render import render_reference
    from shadebench.reporting import gallery, viewer
    spec = quick_specs["sphere-low"]
    ref = render_reference(spec, log=lambda *_: None)
    img = np.full(ref.rgb.shape, 0.5)

    def broken(*a, **k):
        raise OSError("disk full")
    monkeypatch.setattr(viewer, "save_error", broken)
    w = gallery.GalleryWriter(tmp_path, {spec.name: ref})
    w(spec, "m", img, "k1")
    with pytest.raises(OSError):
        w.close()
    monkeypatch.undo()
    assert gallery.GalleryWriter(tmp_path, {spec.name: ref}).wants(spec, "m", "k1")


def test_repeats_option_rejects_non_positive_values():
    import argparse
    from shadebench.cli import _repeats
    assert _repeats("3") == 3
    for bad in ("0", "-1", "x"):
        with pytest.raises(argparse.ArgumentTypeError):
            _repeats(bad)


def test_memo_hits_carry_when_they_were_measured():
    from shadebench.evaluation import stored as claim_cache
    claim_cache.memo("test-when", "shadebench.evaluation.benchmarks.specular_speed", (7,), lambda: 1)
    claim_cache.HITS.clear()
    assert claim_cache.memo("test-when", "shadebench.evaluation.benchmarks.specular_speed", (7,), lambda: 2) == 1
    name, when = claim_cache.HITS[-1]
    assert name == "test-when" and when.endswith("UTC")


def test_a_claim_measured_now_names_the_cached_analyses_it_read():
    from shadebench.evaluation import stored as claim_cache
    from shadebench.evaluation.claims.claim_registry import ClaimInfo, ClaimResult
    claim_cache.memo("test-prov", "shadebench.evaluation.benchmarks.specular_speed", (1,), lambda: 5)

    def measure(quick=False, log=print):
        v = claim_cache.memo("test-prov", "shadebench.evaluation.benchmarks.specular_speed", (1,), lambda: 6)
        return ClaimResult(measured=v, spread=None, unit="u", definition="d", verdict="holds")
    measure.__module__ = "shadebench.evaluation.claims.specular_claims"
    res = claim_cache.measure(ClaimInfo("C-TEST-PROV", "t", "d", measure), quick=True,
                              log=lambda *_: None, use_cache=False)
    assert res.measured == 5
    assert "analysis cache: test-prov (measured" in res.provenance


def test_machine_facts():
    from shadebench.core.machine import cpu_model, package_versions
    assert cpu_model()
    v = package_versions(("numpy", "surely-not-a-package-xyz"))
    assert v["numpy"][0].isdigit() and v["surely-not-a-package-xyz"] == "not installed"


# ---------------------------------------------------------------- SSIM where a table reads it

def test_another_kind_s_record_has_no_ssim_until_asked_for_and_the_size_curve_none():
    """A frame's untimed records against the other reference kinds (the report's ``also``)
    leave SSIM out, which no table reads there; ``score`` against that kind then computes
    the record again with it. The size curve's sweep tasks score without SSIM."""
    import json

    from shadebench.core.cache import cache_dir
    from shadebench.core.corpus import get_scene
    from shadebench.evaluation.analysis.size_curve import tasks
    from shadebench.evaluation.runner.frames import score
    from shadebench.renderer.registry import get_method
    spec, m = get_scene("sphere-low", True), get_method("gouraud")
    main, = score([m], [spec], repeats=0, also=("surface",), log=lambda *_: None)
    assert math.isfinite(main["ssim"])
    surf = [json.loads(p.read_text()) for p in cache_dir("results").glob("*.json")]
    surf = [r for r in surf if r.get("method") == "gouraud" and r.get("reference_kind") == "surface"
            and r.get("scene") == "sphere-low"]
    assert surf and all("ssim" not in r for r in surf)
    again, = score([m], [spec], repeats=0, reference="surface", log=lambda *_: None)
    assert not again["cached"] and math.isfinite(again["ssim"])
    assert all(not t.with_ssim for t in tasks(True))
