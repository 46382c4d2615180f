"""Every claim's declared reading pinned to ../shared/READINGS.md, table-driven: its parts, and
for each part the deciding venue (a phrase of it), the baseline, T, the aggregate over the
in-scope scenes and the scenes; the secondary reading and R5's by-construction flag. Every
part of every registered claim must be in the table, so no threshold can change unpinned.
Nothing is measured here: the readings are declared at registration."""
import pytest

from shadebench.core.corpus import CORPUS, tagged
from shadebench.evaluation.claims.claim_registry import claims
from shadebench.evaluation.claims.verdicts import BEST, EVERY, MEDIAN, ONE, SUM

MEDIUM = ("sphere-med", "bumpy", "torus")
N30 = ("sphere-low", "sphere-med", "sphere-high", "bumpy", "torus")

# claim: (secondary?, by construction?, {part: (venue phrase, baseline phrase, T, aggregate, scenes)})
PAGE = {
    "C-B7a": (True, False, {
        "error n >= 25": ("inflection point", "", 2.0, ONE, ()),
        "error n < 25": ("inflection point", "", 3.0, ONE, ()),
        "ratio to Schlick's": ("25 <= n <= 1000", "Schlick", 4.5, ONE, ())}),
    "C-B7d": (False, False, {"speed": ("kernel throughput", "Schlick", 1.65, ONE, ())}),
    "C-V1c": (False, False, {"speed": ("time per computed vector", "normalised classically", 1.825, SUM, MEDIUM)}),
    "C-V2b": (False, False, {"speed": ("loosest tolerance", "V0", 1.195, MEDIAN, MEDIUM)}),
    "C-V3a": (False, False, {"speed": ("forward differences, normals of the average triangle", "V0", 2.555, SUM, MEDIUM)}),
    "C-V3c": (False, False, {"speed": ("forward differences, normals of the average triangle", "V0", 2.555, SUM, MEDIUM)}),
    "C-V3b": (False, False, {"speed": ("V3 evaluated directly, normals of the average triangle", "V0", 1.65, SUM, MEDIUM)}),
    "C-V4b": (True, False, {"speed": ("dropping the angle determination", "with the angle", 1 / (1 - 0.145), SUM, MEDIUM)}),
    "C-V4c": (False, False, {"speed": ("shading pass", "classic Phong", 1.45, SUM, MEDIUM)}),
    "C-S1": (False, False, {"speed": ("whole shading of the average triangle", "classic Phong", 5.5, SUM, MEDIUM)}),
    "C-S2": (False, False, {"speed": ("medium-detail scenes", "classic Phong", 11.5, BEST, MEDIUM),
                            "NMSE": ("Mitsuba", "", 0.00025, EVERY, MEDIUM)}),
    "C-S3b": (False, False, {"diffuse": ("the term alone", "square root and division", 1.825, SUM, MEDIUM),
                             "specular": ("the term alone", "square root and division", 1.705, SUM, MEDIUM)}),
    "C-SA2": (False, False, {"speed": ("including its analysis", "classic Phong", 1.45, MEDIAN, N30),
                             "speed (up to)": ("sa-adaptive", "classic Phong", 1.8, BEST, N30),
                             "NMSE": ("Mitsuba", "", 0.00025, EVERY, N30)}),
    "C-SA3": (False, False, {"no gain below n = 30": ("n replaced", "classic Phong", 1.45, EVERY, ("sphere-med",)),
                             "gain at n >= 30": ("undecided", "classic Phong", 1.45, BEST, ("sphere-med",))}),
    "C-COMB": (False, False, {"speed": ("B7 + V4 + SA", "classic Phong", 2.7, MEDIAN, N30),
                              "NMSE": ("Mitsuba", "", 0.00025, EVERY, N30)}),
    "C-P4": (False, False, {"divisions": ("per-pixel divisions", "Heckbert", 0.5, SUM, ("checker-plane", "textured-cube", "textured-sphere")),
                            "speed": ("texturing pass", "Heckbert", 1.195, SUM, ("checker-plane", "textured-cube", "textured-sphere"))}),
    "C-P5": (False, True, {"per-pixel divisions": ("pixel loop", "exact per-pixel division", 0.0, SUM,
                                                   ("checker-plane", "textured-cube", "textured-sphere")),
                           "per-line divisions": ("lines of constant depth", "", 0.0, SUM,
                                                  ("checker-plane", "textured-cube", "textured-sphere"))}),
    "C-L2": (False, False, {"speed": ("line-length classes", "Bresenham", 1.8, BEST, ("lines-random",)),
                            "accuracy": ("ideal line", "", 0.5, ONE, ())}),
    "C-L5a": (True, False, {"accuracy": ("max absolute error", "square pixel model", 1.265, ONE, ())}),
    "C-L5b": (False, False, {"speed": ("the same loop", "without the mirror", 1.8, ONE, ("lines-random",))}),
    "C-L-AA": (False, False, {"speed": ("L3, L4 and L5 with its symmetry", "Gupta-Sproull", 2.15, MEDIAN, ("lines-random",))}),
    "C-B8b": (False, True, {"table size": ("4096-entry", "a table per n", 2.5, ONE, ())}),
    "C-SA1": (False, False, {"area": ("mean over the corpus", "", 10.0, "mean over the corpus", ())}),
    # accuracy claims the page does not list keep their code's rule ("<= X", "about X")
    "C-B2": (True, False, {"error": ("inflection point", "", 3.14, ONE, ())}),
    "C-B3": (True, False, {"error": ("inflection point", "", 0.67, ONE, ()),
                           "ratio to Schlick's": ("Schlick", "Schlick", 16.5, ONE, ())}),
    "C-B4": (True, False, {"error": ("inflection point", "", 3.0, ONE, ()),
                           "monotone": ("not strictly decreasing", "", 0.0, ONE, ())}),
    "C-B5": (True, False, {"error": ("inflection point", "", 4.0, ONE, ())}),
    "C-B6": (False, False, {"error": ("cos^n >= 1/2", "", 0.29, ONE, ()),
                            "location": ("Lambert-W", "", 1.0, ONE, ())}),
    "C-B7b": (False, False, {"root": ("bisection", "", 1e-9, ONE, ()), "radius": ("1/y''", "", 1.0, ONE, ())}),
    "C-B7c": (False, False, {"B7": ("blooming zone", "", 1.0, ONE, ()), "Schlick": ("Schlick", "", 5.0, ONE, ())}),
    "C-B8a": (True, False, {"error": ("inflection point", "", 1.1, ONE, ()),
                            "error k = 3": ("inflection point", "", 0.7, ONE, ())}),
    "C-B9": (False, False, {"visual identity": ("Mitsuba", "classic Phong", 0.00025, EVERY,
                                                ("exponents", "exponents-blinn", "sphere-low", "sphere-med", "sphere-high")),
                            "B2 band": ("phong-b2", "", 0.001, EVERY,
                                        ("exponents", "exponents-blinn", "sphere-low", "sphere-med", "sphere-high"))}),
    "C-G1": (False, False, {"constant": ("every span of the corpus", "", 1e-9, ONE, ())}),
    "C-V1a": (False, False, {"error": ("[sqrt 2, 2]", "", 0.12, ONE, ())}),
    "C-V1b": (False, False, {"error": ("[sqrt 2, 2]", "", 0.004, ONE, ())}),
    "C-V2a": (False, False, {"shrink": ("10, 45 and 90 deg", "", 4.0, EVERY, ())}),
    "C-V4a": (False, False, {"error": ("0 <= psi <= pi/2", "", 1.0, EVERY, ())}),
    "C-S3a": (False, False, {"error": ("M in [-0.5, 0]", "", 0.51, ONE, ())}),
    "C-P1": (False, False, {"closed form": ("dense numerical max", "", 1e-8, ONE, ())}),
    "C-L6a": (False, False, {"error": ("V_fit(h)", "", 0.0025, ONE, ())}),
    "C-L6b": (False, False, {"error": ("h(1 - h/2)", "", 0.015, ONE, ())}),
    "C-L10": (False, False, {"condition": (">= 2-step condition", "", 0.0, ONE, ("mesh-edges",)),
                             "fix": ("left with L10", "", 0.0, ONE, ("mesh-edges",))}),
    "C-MACH": (False, False, {"top three": ("surface reference, ppd 60", "surface reference", 0.0, ONE, ("colours",))}),
}


def test_the_table_covers_every_registered_claim():
    assert set(PAGE) == set(claims())


@pytest.mark.parametrize("claim_id", sorted(PAGE))
def test_a_claim_s_reading_is_the_page_s(claim_id):
    reading = claims()[claim_id].reading
    secondary, built, parts = PAGE[claim_id]
    assert [p.name for p in reading.parts] == list(parts)
    assert bool(reading.secondary) == secondary
    assert reading.by_construction == built
    for p in reading.parts:
        venue, baseline, t, aggregate, scenes = parts[p.name]
        assert venue in p.venue, (p.name, p.venue)
        assert baseline in p.baseline, (p.name, p.baseline)
        assert p.rule.threshold == pytest.approx(t, rel=1e-12, abs=1e-15), p.name
        assert p.aggregate == aggregate, p.name
        assert tuple(p.scenes) == scenes, p.name


def test_the_speed_thresholds_the_issue_names():
    t = {c: claims()[c].reading.part("speed").rule.threshold for c in ("C-S1", "C-S2", "C-COMB", "C-L2", "C-P4", "C-V4b")}
    assert {k: round(v, 3) for k, v in t.items()} == {"C-S1": 5.5, "C-S2": 11.5, "C-COMB": 2.7, "C-L2": 1.8,
                                                      "C-P4": 1.195, "C-V4b": 1.170}


def test_a_changed_threshold_fails_the_pin():
    """Perturbing any single part's T is caught: the pin compares it exactly."""
    import dataclasses
    for cid, (_, _, parts) in PAGE.items():
        for p in claims()[cid].reading.parts:
            bumped = dataclasses.replace(p.rule, threshold=p.rule.threshold * 1.001 + 1e-6)
            assert bumped.threshold != pytest.approx(parts[p.name][2], rel=1e-12, abs=1e-15), (cid, p.name)


def test_the_scene_tags_are_what_the_readings_say():
    assert tagged("medium-detail") == MEDIUM
    assert set(tagged("n>=30")) == set(N30)
    for name in tagged("n>=30"):
        assert all(o.material.n >= 30 for o in CORPUS[name].objects), name


def test_a_claim_s_definition_prints_its_scope():
    """The registry puts the reading at the head of every result's definition."""
    from shadebench.evaluation.claims.claim_registry import ClaimResult, with_reading
    info = claims()["C-S1"]
    res = with_reading(ClaimResult(measured=1, spread=None, unit="x", definition="d", verdict="holds"), info.reading)
    assert res.definition.startswith("Reading (fixed before measuring)")
    for phrase in ("shading pass", "classic Phong", "sphere-med, bumpy, torus", "T = 5.500"):
        assert phrase in res.definition
    assert [r["part"] for r in res.rules] == ["speed"]
