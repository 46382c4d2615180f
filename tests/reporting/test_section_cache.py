"""The section cache (reporting/section_cache.py): a section is built again exactly when an
input it depends on changed, and a hit gives back its text, its figures and the analyses it
had read from the analysis cache."""
import dataclasses

import pandas as pd

MODULE = "shadebench.reporting.section_cache"


@dataclasses.dataclass(frozen=True)
class FakeClaim:
    measured: float
    provenance: str = ""


def test_a_section_is_built_once_per_input(tmp_path, monkeypatch, capsys):
    from shadebench.evaluation import stored
    from shadebench.reporting.section_cache import cached_section
    monkeypatch.setenv("SHADEBENCH_CACHE", str(tmp_path / "cache"))
    img = tmp_path / "img"
    img.mkdir()
    (img / "other.png").write_bytes(b"not this section's")
    calls = []

    def build():
        calls.append(1)
        (img / "fig.png").write_bytes(b"figure %d" % len(calls))
        stored.HITS.append(("some-analysis", "2026-01-01 00:00 UTC"))
        return ["# md"], ["<p>html</p>"]

    df = pd.DataFrame({"method": ["phong"], "nmse": [1e-13], "cached": [False]})
    claims = {"C-X": FakeClaim(1.5, "measured in this run")}
    args = ("chapterX", MODULE, img, False)
    assert cached_section(*args, df, claims, build) == (["# md"], ["<p>html</p>"], False)
    assert len(calls) == 1
    (img / "fig.png").unlink()
    hits = len(stored.HITS)
    # the same inputs (a claim's provenance aside): read back, the figure written again
    # (and a record's provenance aside: a rerun reads its records from the results cache)
    again = cached_section(*args, df.assign(cached=True), {"C-X": FakeClaim(1.5, "from the cache")}, build)
    assert again == (["# md"], ["<p>html</p>"], True) and len(calls) == 1
    assert (img / "fig.png").read_bytes() == b"figure 1"
    assert (img / "other.png").read_bytes() == b"not this section's"  # not the section's file
    assert stored.HITS[hits:] == [("some-analysis", "2026-01-01 00:00 UTC")]
    # any input changed: built again
    changed = [(args, df.assign(nmse=[2e-13]), claims), (args, df, {"C-X": FakeClaim(1.6)}),
               (("chapterX", MODULE, img, True), df, claims)]
    for n, (a, d, c) in enumerate(changed, start=2):
        assert cached_section(*a, d, c, build)[2] is False and len(calls) == n
    # report --no-cache: built again
    stored.disable(True)
    try:
        assert cached_section(*args, df, claims, build)[2] is False
    finally:
        stored.disable(False)
    # an unreadable entry is built again, never trusted
    for entry in (tmp_path / "cache" / "sections").glob("*.pkl"):
        entry.write_bytes(b"garbage")
    assert cached_section(*args, df, claims, build)[2] is False
    assert "unreadable entry" in capsys.readouterr().err


def test_the_stored_figure_is_the_finished_one(tmp_path, monkeypatch):
    """finish_image (the report's palette compaction) runs before the figure is stored, so a
    hit writes back the file as the report leaves it."""
    from shadebench.reporting.section_cache import cached_section
    monkeypatch.setenv("SHADEBENCH_CACHE", str(tmp_path / "cache"))
    img = tmp_path / "img"
    img.mkdir()

    def build():
        (img / "fig.png").write_bytes(b"raw")
        return [], []

    def finish(path):
        path.write_bytes(path.read_bytes() + b" compacted")
    df = pd.DataFrame({"a": [1]})
    cached_section("s", MODULE, img, False, df, {}, build, finish_image=finish)
    (img / "fig.png").unlink()
    assert cached_section("s", MODULE, img, False, df, {}, build, finish_image=finish)[2]
    assert (img / "fig.png").read_bytes() == b"raw compacted"


def test_a_claim_read_back_from_the_claim_cache_keys_its_sections_as_measured():
    """A first rerun reads the sections of the run that measured the claims: a claim's part
    of the key is its canonical text, equal after the claim cache's pickle round trip (the
    pickles themselves differ), and different when a measured value differs."""
    import pickle

    import numpy as np
    from shadebench.reporting.section_cache import section_key
    shared = {"n": np.arange(3.0)}
    measured = {"C-X": FakeClaim((shared, shared, 0.1 + 0.2), "measured in this run")}
    back = {"C-X": pickle.loads(pickle.dumps(FakeClaim(measured["C-X"].measured, "")))}
    df = pd.DataFrame({"method": ["phong"], "nmse": [1e-13]})
    assert section_key(MODULE, False, df, measured) == section_key(MODULE, False, df, back)
    other = {"C-X": FakeClaim(({"n": np.arange(3.0) * (1 + 1e-15)}, shared, 0.1 + 0.2))}  # the last digit
    assert section_key(MODULE, False, df, measured) != section_key(MODULE, False, df, other)
