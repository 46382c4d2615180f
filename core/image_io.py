"""Linear float32 EXR images through OpenImageIO, written atomically (temp file + rename)."""
from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import OpenImageIO as oiio


def write_exr(path: str | Path, rgb: np.ndarray, alpha: np.ndarray | None = None,
              metadata: dict | None = None) -> None:
    """Write ``rgb`` (H, W, 3), and ``alpha`` (H, W) as a fourth channel if given, to a
    float32 zip-compressed EXR at ``path``, atomically; ``metadata`` items become
    ``shadebench:KEY`` string attributes. Raises OSError when the file cannot be written."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    img = rgb if alpha is None else np.concatenate([rgb, alpha[..., None]], axis=-1)
    img = np.ascontiguousarray(img, dtype=np.float32)
    spec = oiio.ImageSpec(img.shape[1], img.shape[0], img.shape[2], "float")
    spec.channelnames = ("R", "G", "B", "A")[: img.shape[2]]
    if alpha is not None:
        spec.alpha_channel = 3
    spec.attribute("compression", "zip")
    for k, v in (metadata or {}).items():
        spec.attribute(f"shadebench:{k}", str(v))
    tmp = path.with_name(f".{path.stem}.{os.getpid()}.tmp.exr")
    out = oiio.ImageOutput.create(str(tmp))
    if out is None:
        raise OSError(f"{path}: cannot create EXR writer ({oiio.geterror()})")
    try:
        if not out.open(str(tmp), spec) or not out.write_image(img):
            raise OSError(f"{path}: cannot write EXR ({out.geterror()})")
    finally:
        out.close()
    os.replace(tmp, path)


def read_exr(path: str | Path):
    """(rgb (H, W, 3) float64, alpha (H, W) or None, metadata dict)."""
    path = Path(path)
    inp = oiio.ImageInput.open(str(path))
    if inp is None:
        raise OSError(f"{path}: cannot read image ({oiio.geterror()})")
    try:
        spec = inp.spec()
        data = inp.read_image(0, 0, 0, spec.nchannels, "float")
    finally:
        inp.close()
    if data is None or data.ndim != 3 or data.shape[2] < 3:
        raise OSError(f"{path}: expected an RGB(A) image")
    meta = {a.name.split(":", 1)[1]: a.value for a in spec.extra_attribs
            if a.name.startswith("shadebench:")}
    alpha = data[..., 3].astype(np.float64) if data.shape[2] >= 4 else None
    return data[..., :3].astype(np.float64), alpha, meta
