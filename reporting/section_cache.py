"""A chapter section of the report built once per input: a warm report (nothing changed)
reads each section's text and figures instead of drawing them again.

A section is a function of its code (the module and everything it imports,
:func:`core.fingerprint.source_hash`, as the stored analyses are keyed), the libraries and
the machine (:mod:`evaluation.stored`), the mode (quick or full), the records table the
report passes it (its CSV text: every record's scores, times and scene hash, not whether it
came from the results cache) and the claims'
results (pickled, without their provenance: whether a claim was measured in this run or
read from the claim cache changes no section). The key hashes all of them; a hit returns the
section's markdown and HTML lines, writes back the figures it had written into ``img/``
(kept in the entry as bytes) and replays the stored analyses it had read from the analysis
cache (so the report's "analyses from the cache" line is the same). A changed input, an
unreadable entry or ``report --no-cache`` builds the section again. Entries are written
atomically (``$SHADEBENCH_CACHE/sections``).
"""
from __future__ import annotations

import hashlib
import os
import pickle
from pathlib import Path

SECTION_CACHE_VERSION = 1


def _digest(obj) -> str:
    try:
        raw = pickle.dumps(obj, protocol=4)
    except Exception:  # noqa: BLE001 - an unpicklable input is keyed by its text
        raw = repr(obj).encode()
    return hashlib.sha256(raw).hexdigest()


def _claim_text(result) -> str:
    """A claim's result as canonical text (JSON of its fields, arrays in full, floats exact),
    without its provenance: equal for a claim measured in this run and the same claim read
    back from the claim cache (their pickles differ)."""
    import dataclasses
    import json
    import sys

    import numpy as np
    res = _without_provenance(result)
    with np.printoptions(threshold=sys.maxsize, floatmode="unique"):  # every digit a float has
        data = dataclasses.asdict(res) if dataclasses.is_dataclass(res) else res
        return json.dumps(data, sort_keys=True, default=repr)


def _without_provenance(result):
    import dataclasses
    if dataclasses.is_dataclass(result) and hasattr(result, "provenance"):
        return dataclasses.replace(result, provenance="")
    return result


def section_key(module: str, quick: bool, records_df, claim_results) -> str:
    """The hash of everything a section's output depends on (see the module docstring)."""
    from shadebench.core.fingerprint import source_hash
    from shadebench.evaluation.stored import FOLLOW, machine_key, versions_key
    # without the records' provenance (``cached``: read from the results cache in this run or
    # not), as the claims': a rerun with nothing changed reads the sections of the first run
    table = records_df.drop(columns=["cached"], errors="ignore").to_csv(index=False) \
        if records_df is not None else ""
    raw = "|".join([module, str(bool(quick)), source_hash([module], FOLLOW), versions_key(), machine_key(),
                    hashlib.sha256(table.encode()).hexdigest(),
                    _digest([(k, _claim_text(v)) for k, v in sorted((claim_results or {}).items())]),
                    f"v{SECTION_CACHE_VERSION}"])
    return hashlib.sha256(raw.encode()).hexdigest()[:20]


def _snapshot(img_dir: Path) -> dict:
    return {p.name: (p.stat().st_mtime_ns, p.stat().st_size) for p in Path(img_dir).glob("*") if p.is_file()}


def cached_section(name: str, module: str, img_dir: Path, quick: bool, records_df, claim_results,
                   build, log=print, use_cache: bool = True, finish_image=None):
    """``build()`` (-> (markdown lines, HTML lines)) or its stored result for the same inputs;
    returns ``(md_lines, html_lines, from_cache)``. ``finish_image(path)`` is applied to each
    figure the build wrote before it is stored (the report's palette compaction), so that a
    hit writes back the file as the report leaves it."""
    from shadebench.core.cache import cache_dir, note_read, unreadable
    from shadebench.evaluation import stored
    path = cache_dir("sections") / f"{name}-{section_key(module, quick, records_df, claim_results)}.pkl"
    if use_cache and not stored.disabled() and path.exists():
        note_read(path)
        try:
            entry = pickle.loads(path.read_bytes())
            for fname, data in entry["images"].items():
                target = Path(img_dir) / fname
                if not target.exists() or target.read_bytes() != data:
                    tmp = target.with_name(f".{fname}.{os.getpid()}.tmp")
                    tmp.write_bytes(data)
                    os.replace(tmp, target)
            stored.HITS.extend(entry["hits"])
            return entry["md"], entry["html"], True
        except Exception as e:  # noqa: BLE001 - unreadable: built again, never trusted
            unreadable(path, e, f"building section {name} again")
    before = _snapshot(img_dir)
    hits_before = len(stored.HITS)
    md, html = build()
    written = [f for f, st in _snapshot(img_dir).items() if before.get(f) != st]
    if finish_image is not None:
        for f in written:
            finish_image(Path(img_dir) / f)
    images = {f: (Path(img_dir) / f).read_bytes() for f in written}
    entry = {"md": list(md), "html": list(html), "images": images, "hits": stored.HITS[hits_before:]}
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    tmp.write_bytes(pickle.dumps(entry))
    os.replace(tmp, path)
    return md, html, False
