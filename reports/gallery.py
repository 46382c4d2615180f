"""The image viewer's gallery: per scene the reference, and each method's frame and error map
as PNG files in ``gallery/`` (generated locally, not committed).

The report's scoring pass hands each frame to :class:`GalleryWriter` as it is produced (or
asks whether it needs one from the results cache), so no frame is kept in memory after it
is written: the report's peak memory does not grow with methods × scenes. The PNGs are
encoded on two threads (zlib and NumPy release the GIL); the runner calls :meth:`drain`
before it times a scene, so the timed work runs alone. A file whose record (method
fingerprint, scene, reference) is unchanged since it was written is not written again:
``gallery/.written.json`` maps each file stem to the record key it shows.
"""
from __future__ import annotations

import json
import os
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np

from shadebench.reports import viewer

STAMPS = ".written.json"


class GalleryWriter:
    """``writer(spec, label, image, key)`` writes ``<scene>-<label>.png`` and its error map;
    ``writer.wants(spec, label, key)`` is False when those files already show record ``key``."""

    def __init__(self, gallery_dir: Path, refs: dict, threads: int = 2):
        self.dir = Path(gallery_dir)
        self.dir.mkdir(parents=True, exist_ok=True)
        self.refs = refs  # scene name -> Reference
        self._masks: dict = {}
        try:
            self._old = json.loads((self.dir / STAMPS).read_text())
        except (OSError, ValueError):
            self._old = {}
        self._new: dict = {}
        self._pool = ThreadPoolExecutor(max_workers=max(1, threads), thread_name_prefix="gallery")
        self._pending: list = []
        self.written = self.kept = 0

    def _mask(self, spec) -> np.ndarray:
        if spec.name not in self._masks:
            from shadebench.evaluation.metrics import masks
            from shadebench.evaluation.runner import prepare
            self._masks[spec.name] = masks(prepare(spec).raster.ids, self.refs[spec.name].alpha)["both"]
        return self._masks[spec.name]

    def _current(self, stem: str, key: str) -> bool:
        return (self._old.get(stem) == key and (self.dir / f"{stem}.png").exists()
                and (self.dir / f"{stem}-error.png").exists())

    def wants(self, spec, label: str, key: str) -> bool:
        stem = f"{spec.name}-{label}"
        if self._current(stem, key):
            self._new[stem] = key
            return False
        return True

    def reference(self, spec, key: str) -> None:
        stem = f"{spec.name}-reference"
        if self._old.get(stem) == key and (self.dir / f"{stem}.png").exists():
            self._new[stem] = key
            return
        rgb = self.refs[spec.name].rgb
        self._pending.append(self._pool.submit(viewer.save_image, self.dir / f"{stem}.png", rgb))
        self._new[stem] = key

    def __call__(self, spec, label: str, image, key: str) -> None:
        stem = f"{spec.name}-{label}"
        if image is None or self._current(stem, key):
            if image is not None:
                self._new[stem] = key
                self.kept += 1
            return
        ref, mask = self.refs[spec.name].rgb, self._mask(spec)

        def write():
            viewer.save_image(self.dir / f"{stem}.png", image)
            viewer.save_error(self.dir / f"{stem}-error.png", image, ref, mask)
        self._pending.append(self._pool.submit(write))
        self._new[stem] = key
        self.written += 1

    def drain(self) -> None:
        """Wait for every submitted file (re-raising the first error)."""
        pending, self._pending = self._pending, []
        for f in pending:
            f.result()

    def close(self) -> None:
        self.drain()
        self._pool.shutdown()
        tmp = self.dir / f".{STAMPS}.{os.getpid()}.tmp"
        tmp.write_text(json.dumps({**self._old, **self._new}, indent=0, sort_keys=True))
        os.replace(tmp, self.dir / STAMPS)
