"""Reference kinds (references/kinds.py): the gi mapping reproduces local exactly, the
physically based lobes conserve energy and sample their own pdf (chi-square, white furnace),
the path tracer converges to Mitsuba's path integrator, surface/aa/gi behave as defined,
bad input is a clear error naming scene and kind."""
import dataclasses
import json
import subprocess
import sys

import numpy as np
import pytest

from shadebench.core.corpus import CORPUS, get_scene
from shadebench.core.scenes import Camera, Light, Material, SceneObject, SceneSpec
from shadebench.evaluation.metrics import nmse


@pytest.fixture(scope="module")
def mi():
    from shadebench.references.kinds import load
    return load()


def _tiny(spec, px=48):
    return spec.with_resolution(px)


@pytest.mark.parametrize("scene", ["sphere-low", "cylinder", "exponents-blinn"])
def test_gi_direct_term_without_visibility_equals_local(mi, scene):
    from shadebench.references.kinds import gi_direct_dict, render_kind
    spec = get_scene(scene, quick=True)
    local = render_kind(spec, "local")
    img = np.array(mi.render(mi.load_dict(gi_direct_dict(mi, spec)), spp=1), dtype=np.float64)
    covered = local.alpha > 0.5
    assert covered.sum() > 1000
    assert nmse(img[..., :3], local.rgb, covered) < 1e-12
    assert np.abs(img[..., :3] - local.rgb).max() < 1e-5 * local.rgb.max()


def _jit(mi):
    import drjit as dr
    return dr.is_jit_v(mi.Float)


@pytest.mark.parametrize("model,n,theta", [("phong", 5.0, 0.3), ("phong", 100.0, 1.2),
                                           ("blinn", 20.0, 0.7), ("blinn", 300.0, 1.4)])
def test_pb_bsdf_sampling_matches_its_pdf_chi_square(mi, model, n, theta):
    if not _jit(mi):
        pytest.skip("Mitsuba's chi-square test needs a JIT variant")
    from mitsuba.chi2 import BSDFAdapter, ChiSquareTest, SphericalDomain
    wi = [float(np.sin(theta)), 0.0, float(np.cos(theta))]
    bsdf = {"type": f"shadebench_{model}_pb", "ka": 0.1, "ks": 0.5, "n": n,
            "kd_r": 0.4, "kd_g": 0.3, "kd_b": 0.2}
    sample_func, pdf_func = BSDFAdapter(f"shadebench_{model}_pb", bsdf, wi=wi)
    test = ChiSquareTest(domain=SphericalDomain(), sample_func=sample_func, pdf_func=pdf_func,
                         sample_dim=3, sample_count=400_000, res=61, ires=8)
    assert test.run(), test.messages


def test_chi_square_catches_a_wrong_pdf(mi, tmp_path, monkeypatch):
    """The test can fail: a pdf that claims the wrong lobe exponent is rejected."""
    if not _jit(mi):
        pytest.skip("needs a JIT variant")
    monkeypatch.chdir(tmp_path)  # a failed ChiSquareTest writes chi2_data.py into the cwd
    from mitsuba.chi2 import BSDFAdapter, ChiSquareTest, SphericalDomain
    good = {"type": "shadebench_phong_pb", "ka": 0.1, "ks": 0.8, "n": 30.0,
            "kd_r": 0.1, "kd_g": 0.1, "kd_b": 0.1}
    sample_func, _ = BSDFAdapter("shadebench_phong_pb", good, wi=[0.5, 0.0, 0.866])
    _, wrong_pdf = BSDFAdapter("shadebench_phong_pb", dict(good, n=45.0), wi=[0.5, 0.0, 0.866])
    test = ChiSquareTest(domain=SphericalDomain(), sample_func=sample_func, pdf_func=wrong_pdf,
                         sample_dim=3, sample_count=400_000, res=61, ires=8)
    assert not test.run()


def _corpus_materials():
    seen = {}
    for spec in CORPUS.values():
        if "texture" in spec.provides:  # no gi reference for textured scenes
            continue
        for ob in spec.objects:
            m = ob.material
            seen[(m.model, m.ka, tuple(m.kd), m.ks, m.n)] = m
    return list(seen.values())


def test_white_furnace_and_energy_bound_of_corpus_materials(mi):
    """E[weight] of the sampler equals the quadrature of eval (white furnace) for every corpus
    material; Phong's albedo obeys its analytic bound kd + 2 ks / (n + 1) <= 1. Blinn's wide
    low-exponent lobes can exceed 1: ``evaluation/budget.energy_table`` reports them."""
    from shadebench.references.gi_plugins import directional_albedo
    worst = 0.0
    for m in _corpus_materials():
        for cos_v in (1.0, 0.5, 0.1):
            quad, mc, err = directional_albedo(mi, m.model, m.ka, m.kd, m.ks, m.n, cos_v, res=64)
            assert np.all(np.abs(mc - quad) <= 5 * err + 2e-3 * quad), (m, cos_v, quad, mc, err)
            worst = max(worst, float(quad.max()))
            if m.model == "phong":
                bound = np.array(m.kd) + 2 * m.ks / (m.n + 1)
                assert np.all(quad <= bound * (1 + 1e-3)) and bound.max() <= 1.0, (m, cos_v, quad)
    assert worst > 0.5  # the check saw real albedos


def test_energy_table_flags_exactly_the_materials_above_one(mi):
    from shadebench.evaluation.analysis.error_budget import energy_table
    table = energy_table(cos_views=(1.0, 0.3), res=48)
    assert set(table.columns) >= {"scene", "model", "n", "max_albedo", "conserves"}
    assert (table.conserves == (table.max_albedo <= 1.0)).all()
    assert table[table.model == "phong"].conserves.all()


def _two_spheres(px=40, ambient=(0.0, 0.0, 0.0)):
    """A small sphere casting a shadow on a large one, a point light: shadows and
    interreflection are both present."""
    return SceneSpec(
        name="two-spheres", description="shadow and interreflection test",
        objects=(SceneObject({"kind": "icosphere", "subdivisions": 3, "radius": 0.9},
                             Material("phong", ka=0.1, kd=(0.8, 0.8, 0.8), ks=0.3, n=20)),
                 SceneObject({"kind": "icosphere", "subdivisions": 3, "radius": 0.35},
                             Material("phong", ka=0.1, kd=(0.8, 0.6, 0.4), ks=0.3, n=20),
                             {"translate": (0.55, 0.55, 0.95)})),
        lights=(Light("point", (1.6, 1.6, 2.9), (14.0, 14.0, 14.0)),),
        camera=Camera((0.0, 0.0, 4.0), (0.0, 0.0, 0.0), (0.0, 1.0, 0.0), 45.0),
        ambient=ambient, resolution=(px, px))


def test_path_tracer_converges_to_mitsuba_path(mi):
    if not _jit(mi):
        pytest.skip("the pixel-centre render loop needs a JIT variant")
    from shadebench.references.kinds import _gi_dict, render_points
    spec = _two_spheres()
    ours_d = _gi_dict(mi, spec)
    theirs_d = dict(ours_d, integrator={"type": "path", "max_depth": 8, "rr_depth": 5,
                                        "hide_emitters": True})
    centre = np.full((128, 2), 0.5)
    ours = [render_points(mi, mi.load_dict(ours_d), spec, centre, s)[0] for s in (3, 4)]
    theirs = [render_points(mi, mi.load_dict(theirs_d), spec, centre, s)[0] for s in (5, 6)]
    a, b = (ours[0] + ours[1]) / 2, (theirs[0] + theirs[1]) / 2
    mask = a.sum(-1) > 0
    noise = ((ours[0] - ours[1]) ** 2)[mask].sum() / 4 + ((theirs[0] - theirs[1]) ** 2)[mask].sum() / 4
    diff = ((a - b) ** 2)[mask].sum()
    assert diff < 3 * noise + 1e-9 * (a[mask] ** 2).sum(), (diff, noise)


def test_gi_has_shadows_and_noise_in_its_record(mi):
    from shadebench.references.kinds import render_kind
    spec = _two_spheres(px=48, ambient=(1.0, 1.0, 1.0))
    local = render_kind(spec, "local")
    gi = render_kind(spec, "gi", 16)
    assert gi.meta["reference_kind"] == "gi" and gi.meta["spp"] == 16
    assert 0 < gi.meta["noise_nmse"] < 0.05
    covered = (local.alpha > 0.5) & (gi.alpha > 0.5)
    darker = (gi.rgb.sum(-1) < 0.5 * local.rgb.sum(-1)) & covered
    assert darker.sum() > 20  # the small sphere's shadow on the large one
    # the cached copy has the same record
    again = render_kind(spec, "gi", 16)
    assert again.cached and float(again.meta["noise_nmse"]) == gi.meta["noise_nmse"]


def test_aa_at_one_sample_is_local_and_converges_at_edges(mi):
    from shadebench.references.kinds import render_kind
    spec = _tiny(get_scene("sphere-low"))
    local = render_kind(spec, "local")
    one = render_kind(spec, "aa", 1)
    assert np.abs(one.rgb - local.rgb).max() < 1e-6
    aa = render_kind(spec, "aa", 16)
    partial = (aa.alpha > 0.01) & (aa.alpha < 0.99)
    assert partial.sum() > 20  # fractional coverage at the silhouette
    assert set(np.unique(local.alpha)) <= {0.0, 1.0}


def test_surface_error_of_phong_falls_with_density(mi):
    from shadebench.evaluation.runner.frames import prepare, render
    from shadebench.renderer.registry import get_method
    from shadebench.references.kinds import render_kind
    errs = []
    for name in ("sphere-low", "sphere-med", "sphere-high"):
        spec = get_scene(name, quick=True)
        ref = render_kind(spec, "surface")
        prep = prepare(spec)
        img = render(get_method("phong"), prep)
        both = (prep.raster.ids >= 0) & (ref.alpha > 0.5)
        errs.append(nmse(img, ref.rgb, both))
    assert errs[0] > 10 * errs[1] > 100 * errs[2] > 0, errs
    assert errs[2] > 1e-11  # not the ~1e-13 of the local reference: a real mesh error


def test_cylinder_surface_has_caps_and_torus_is_dense(mi):
    from shadebench.references.analytic import SERIES, dense_object, is_analytic, surface_description
    from shadebench.references.kinds import render_kind
    assert surface_description(CORPUS["cylinder"]) == ["analytic cylinder + 2 disks"]
    torus = CORPUS["torus"].objects[0]
    assert not is_analytic(torus)
    assert dense_object(torus).geometry["major_sections"] == 48 * SERIES["torus"][-1]
    spec = _tiny(get_scene("cylinder"))
    local, surf = render_kind(spec, "local"), render_kind(spec, "surface")
    # same object: coverage differs only along the silhouette
    assert ((local.alpha > 0.5) ^ (surf.alpha > 0.5)).sum() < 0.05 * (local.alpha > 0.5).sum()


def test_bad_kinds_are_clear_errors(tmp_path):
    from shadebench.references.kinds import ReferenceKindError, check_kind
    spec = CORPUS["sphere-low"]
    with pytest.raises(ReferenceKindError, match="sphere-low.*'bogus'.*unknown"):
        check_kind(spec, "bogus")
    with pytest.raises(ReferenceKindError, match="sphere-low.*'aa'.*square"):
        check_kind(spec, "aa", 12)
    from shadebench.core.geometry import export_ply, scene_meshes
    export_ply(scene_meshes(spec)[0], tmp_path / "m.ply")
    data = spec.to_dict()
    data["name"] = "from-file"
    data["objects"][0]["geometry"] = {"kind": "mesh", "path": "m.ply"}
    (tmp_path / "s.json").write_text(json.dumps(data))
    from shadebench.core.scenes import load_spec_file
    mesh_spec = load_spec_file(tmp_path / "s.json")
    with pytest.raises(ReferenceKindError, match="from-file.*'surface'.*no analytic"):
        check_kind(mesh_spec, "surface")
    check_kind(mesh_spec, "gi")  # a mesh file can have every other kind
    proc = subprocess.run([sys.executable, "-m", "shadebench", "score", "phong", "--scene",
                           str(tmp_path / "s.json"), "--reference", "surface", "--quick"],
                          capture_output=True, text=True)
    assert proc.returncode == 2
    assert "shadebench: error:" in proc.stderr and "from-file" in proc.stderr and "surface" in proc.stderr
    mixed = dataclasses.replace(CORPUS["colours"], objects=(
        CORPUS["colours"].objects[0],
        dataclasses.replace(CORPUS["colours"].objects[1],
                            material=dataclasses.replace(CORPUS["colours"].objects[1].material, ka=0.3))))
    with pytest.raises(ReferenceKindError, match="'gi'.*ka"):
        check_kind(mixed, "gi")


def test_exact_bumpy_normals_agree_with_the_mesh_estimate_and_converge():
    """The derived normal of the displaced sphere (analytic._bumpy_exact_normals) against
    trimesh's area-weighted vertex normals: small, and shrinking with density (a sign or
    factor error in the derivation would not shrink)."""
    from shadebench.core.geometry import build_mesh
    from shadebench.references.analytic import dense_mesh, dense_object
    ob = dataclasses.replace(CORPUS["bumpy"].objects[0], transform={"rotate_deg": (20, 40, 0),
                                                                    "translate": (0.3, 0, 0)})
    errs = []
    for lv in (0, 1):
        exact, est = dense_mesh(ob, lv), build_mesh(dense_object(ob, lv))
        errs.append(np.degrees(np.arccos(np.clip((exact.normals * est.normals).sum(1), -1, 1))).max())
    assert errs[0] < 0.5 and errs[1] < errs[0] / 2, errs


def test_cli_reference_gi_prints_its_noise_and_score_names_the_kind(tmp_path):
    out = tmp_path / "gi.exr"
    proc = subprocess.run([sys.executable, "-m", "shadebench", "reference", "exponents", "--quick",
                           "--reference", "gi", "--spp", "4", "-o", str(out), "--json"],
                          capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    rec = json.loads(proc.stdout)
    assert rec["reference_kind"] == "gi" and rec["noise_nmse"] > 0 and out.exists()
    proc = subprocess.run([sys.executable, "-m", "shadebench", "score", "phong", "--quick", "--scene",
                           "sphere-low", "--reference", "surface", "--json", "--repeats", "1"],
                          capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    rec = json.loads(proc.stdout)[0]
    assert rec["reference_kind"] == "surface" and rec["nmse"] > 1e-4 and rec["coverage_mismatch"] > 0


def test_frames_scored_against_other_kinds_once_equal_those_scored_again(mi, tmp_path, monkeypatch):
    """score(..., also=kinds) writes, for each frame it renders, the untimed records of the
    other kinds (without SSIM); score(..., reference=kind, repeats=0, with_ssim=False), as the
    error budget calls it, then reads them (no frame rendered again) and they equal the
    records it computes itself from scratch."""
    from shadebench.evaluation.runner import frames
    from shadebench.renderer.registry import get_method
    monkeypatch.setenv("SHADEBENCH_CACHE", str(tmp_path / "cache"))
    specs = [get_scene("sphere-low", quick=True), get_scene("colours", quick=True)]
    ms = [get_method("phong"), get_method("gouraud"), get_method("s2-surface")]
    frames.score(ms, specs, repeats=0, also=("surface", "aa"), log=lambda *_: None)
    rendered = []
    real = frames.render_checked
    monkeypatch.setattr(frames, "render_checked", lambda *a, **k: rendered.append(a) or real(*a, **k))
    drop = {"cached", "key"}
    for kind in ("surface", "aa"):
        read = frames.score(ms, specs, repeats=0, reference=kind, with_ssim=False, log=lambda *_: None)
        assert not rendered, f"{kind}: frames rendered again"
        assert all(r["cached"] for r in read) and len(read) == 6
        fresh = frames.score(ms, specs, repeats=0, reference=kind, use_cache=False, with_ssim=False,
                             log=lambda *_: None)
        assert len(rendered) == 6
        rendered.clear()
        for a, b in zip(read, fresh):
            a = {k: v for k, v in a.items() if k not in drop}
            b = {k: v for k, v in b.items() if k not in drop}
            assert a.keys() == b.keys(), (kind, set(a) ^ set(b))
            for k in a:
                same = a[k] == b[k] or (isinstance(a[k], float) and np.isnan(a[k]) and np.isnan(b[k]))
                assert same, (kind, a["method"], a["scene"], k, a[k], b[k])


def test_gi_stops_after_its_pilot_only_where_the_two_seeds_agree(mi, tmp_path, monkeypatch):
    """A single convex object: the two 4-sample renders are identical (no variance), the
    reference stops there and equals the full 64-sample one; a scene with shadows and
    interreflection (colours) draws all 64 and keeps a positive noise."""
    from shadebench.references import kinds
    monkeypatch.setenv("SHADEBENCH_CACHE", str(tmp_path / "cache"))
    convex = _tiny(get_scene("sphere-low", quick=True))
    ref = kinds.render_kind(convex, "gi")
    assert ref.meta["spp_used"] == kinds.GI_PILOT_SPP and "identical" in ref.meta["stopped"]
    assert ref.meta["noise_nmse"] == 0.0
    monkeypatch.setattr(kinds, "GI_PILOT_SPP", 64)  # one 64-sample draw: the old reference
    full = kinds.render_kind(convex, "gi", use_cache=False)
    assert full.meta["spp_used"] == 64
    assert np.abs(full.rgb - ref.rgb).max() <= 1e-6 * ref.rgb.max()
    monkeypatch.setattr(kinds, "GI_PILOT_SPP", 4)
    noisy = kinds.render_kind(_tiny(get_scene("colours", quick=True)), "gi", use_cache=False)
    assert noisy.meta["spp_used"] == 64 and noisy.meta["noise_nmse"] > 0


def test_records_for_other_kinds_carry_only_their_own_reference_fields(mi, tmp_path, monkeypatch):
    """Scored against gi with also=("aa",): the aa records have no gi noise field (found in
    review: the main kind's reference_* fields leaked into the other kinds' records)."""
    from shadebench.evaluation.runner import frames
    from shadebench.renderer.registry import get_method
    monkeypatch.setenv("SHADEBENCH_CACHE", str(tmp_path / "cache"))
    specs = [_tiny(get_scene("colours", quick=True))]
    ms = [get_method("phong")]
    main = frames.score(ms, specs, repeats=0, reference="gi", also=("aa",), log=lambda *_: None)
    assert "reference_noise_nmse" in main[0]
    aa = frames.score(ms, specs, repeats=0, reference="aa", with_ssim=False, log=lambda *_: None)
    assert aa[0]["cached"] and aa[0]["reference_kind"] == "aa"
    assert "reference_noise_nmse" not in aa[0]


def test_in_cache_says_whether_render_kind_would_read_its_cache(mi, tmp_path, monkeypatch):
    from shadebench.references import kinds
    monkeypatch.setenv("SHADEBENCH_CACHE", str(tmp_path / "cache"))
    spec = _tiny(get_scene("sphere-low"), 24)
    assert not kinds.in_cache(spec, "aa", 4)
    first = kinds.render_kind(spec, "aa", 4)
    assert not first.cached and kinds.in_cache(spec, "aa", 4)
    assert not kinds.in_cache(spec, "aa", 9)  # another sample count: another entry
    assert kinds.render_kind(spec, "aa", 4).cached
