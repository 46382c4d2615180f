"""The image viewer's gallery: per scene the reference, and each method's frame and error map
as PNG files in ``gallery/`` (generated locally, not committed).

The report's scoring pass hands each frame to :class:`GalleryWriter` as it is produced (or
asks whether it needs one from the results cache), so no frame is kept in memory after it
is written: the report's peak memory does not grow with methods × scenes. The PNGs are
encoded on two threads (zlib and NumPy release the GIL); the runner calls :meth:`drain`
before it times a scene, so the timed work runs alone. A file whose record (method
fingerprint, scene, reference) is unchanged since it was written is not written again:
``gallery/.written.json`` maps each file stem to the record key it shows (with the source
hash of :mod:`shadebench.reporting.viewer`, which draws them), entered only once the file is
written. At most :data:`MAX_PENDING` frames wait for the encoder, so memory stays bounded.
"""
from __future__ import annotations

import json
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np

from shadebench.reporting import viewer

STAMPS = ".written.json"
MAX_PENDING = 16  # frames queued for encoding before the scorer waits


def image_stem(scene: str, label: str) -> str:
    """The file stem of a method's frame in the gallery: ``<scene>-<label>``, with any
    character a file name should not hold (a method given by a path: ``/``) replaced by ``_``
    and a short hash of the label added, so that two labels never share a file."""
    import hashlib
    import re
    safe = re.sub(r"[^A-Za-z0-9._+=,\[\]-]", "_", label)
    if safe != label:
        safe += "-" + hashlib.sha256(label.encode()).hexdigest()[:6]
    return f"{scene}-{safe}"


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
        from shadebench.core.fingerprint import source_hash
        self._code = source_hash(["shadebench.reporting.viewer"], dynamic=False)

    def _mask(self, spec) -> np.ndarray:
        if spec.name not in self._masks:
            self.drain()  # prepare() may time a raster pass: the encoder threads wait
            from shadebench.evaluation.metrics import masks
            from shadebench.evaluation.runner.frames import prepare
            self._masks[spec.name] = masks(prepare(spec).raster.ids, self.refs[spec.name].alpha)["both"]
        return self._masks[spec.name]

    def _current(self, stem: str, key: str) -> bool:
        key = f"{key}|{self._code}"
        return (self._old.get(stem) == key and (self.dir / f"{stem}.png").exists()
                and (self.dir / f"{stem}-error.png").exists())

    def wants(self, spec, label: str, key: str) -> bool:
        stem = image_stem(spec.name, label)
        if self._current(stem, key):
            self._new[stem] = f"{key}|{self._code}"
            return False
        return True

    def _submit(self, stem: str, key: str, fn) -> None:
        """Run ``fn`` on the encoder threads; ``stem`` is stamped with ``key`` once it ran."""
        def job():
            fn()
            self._new[stem] = key
        self._pending.append(self._pool.submit(job))
        if len(self._pending) > MAX_PENDING:
            self.drain()

    def reference(self, spec, key: str) -> None:
        stem = f"{spec.name}-reference"
        key = f"{key}|{self._code}"
        if self._old.get(stem) == key and (self.dir / f"{stem}.png").exists():
            self._new[stem] = key
            return
        self._old.pop(stem, None)  # being rewritten: not current until written
        rgb = self.refs[spec.name].rgb
        self._submit(stem, key, lambda: viewer.save_image(self.dir / f"{stem}.png", rgb))

    def __call__(self, spec, label: str, image, key: str) -> None:
        stem = image_stem(spec.name, label)
        if image is None or self._current(stem, key):
            if image is not None:
                self._new[stem] = f"{key}|{self._code}"
                self.kept += 1
            return
        ref, mask = self.refs[spec.name].rgb, self._mask(spec)
        self._old.pop(stem, None)  # being rewritten: not current until written

        def write():
            viewer.save_image(self.dir / f"{stem}.png", image)
            viewer.save_error(self.dir / f"{stem}-error.png", image, ref, mask)
        self._submit(stem, f"{key}|{self._code}", write)
        self.written += 1

    def drain(self) -> None:
        """Wait for every submitted file (re-raising the first error)."""
        pending, self._pending = self._pending, []
        for f in pending:
            f.result()

    def close(self) -> None:
        """Wait for the encoder, then save the stamps of the files written (also when a write
        failed: the failed file is not stamped, so the next run writes it again)."""
        try:
            self.drain()
        finally:
            self._pool.shutdown()
            self._save()

    def _save(self) -> None:
        from shadebench.core.cache import write_json  # atomic
        write_json(self.dir / STAMPS, {**self._old, **self._new})
