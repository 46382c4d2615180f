"""Slow spells of the host: alternate short blocks of shadebench's ``phong`` frame and
llvmpipe's specialised shader for a while and show how each venue's block times are
distributed and how they move together.

On the shared development host both venues' frames have had two modes, a fast and a slow
one, that hit the venues at different moments; this is why ``shadebench bench frame`` pools
fresh processes, and why one process's ratio can differ from most others' (the figures of
the runs that showed it: docs/measurements.md, "Slow spells of the host").

Usage: ``LP_NUM_THREADS=1 python scripts/frame_spells.py [SCENE] [SECONDS]``
(defaults sphere-med, 40). A diagnostic, not a benchmark: no ratio it prints is a result.
"""
from __future__ import annotations

import os
import sys
import time

import numpy as np


def block_ms(frame, n: int = 6, discard: int = 2) -> float:
    """Median ms of ``n`` calls of ``frame``, the first ``discard`` dropped."""
    ts = []
    for _ in range(n):
        t0 = time.perf_counter()
        frame()
        ts.append(time.perf_counter() - t0)
    return 1e3 * float(np.median(ts[discard:]))


def main(scene_name: str = "sphere-med", seconds: float = 40.0) -> None:
    os.environ.setdefault("LP_NUM_THREADS", "1")
    from shadebench.core.corpus import get_scene
    from shadebench.core.geometry import scene_meshes
    from shadebench.evaluation.benchmarks.frame import shadebench_frame
    from shadebench.renderer.glsl import GLRenderer
    from shadebench.renderer.raster.frame_buffer import FrameBuffer
    from shadebench.renderer.registry import get_method
    from shadebench.renderer.scene_arrays import SceneArrays
    spec = get_scene(scene_name, False)
    scene = SceneArrays.from_spec(spec, scene_meshes(spec))
    gl, buffer, phong = GLRenderer(scene, threads=1), FrameBuffer(), get_method("phong")
    venues = {"phong": lambda: shadebench_frame(scene, phong, 1, buffer),
              "specialised": lambda: gl.draw("b0", specialised=True)}
    for f in venues.values():
        f()
    times = {k: [] for k in venues}
    end = time.time() + seconds
    while time.time() < end:
        for k, f in venues.items():
            times[k].append(block_ms(f))
    p, s = (np.array(times[k]) for k in venues)
    for k, v in zip(venues, (p, s)):
        counts, edges = np.histogram(v, bins=12)
        print(f"{k}: {len(v)} blocks, median {np.median(v):.2f} ms, 10-90 % "
              f"{np.percentile(v, 10):.2f}-{np.percentile(v, 90):.2f}; histogram (ms: blocks) "
              + ", ".join(f"{e:.2f}: {c}" for e, c in zip(edges, counts)))
    print(f"correlation of the block times {np.corrcoef(p, s)[0, 1]:.2f}; ratio of medians"
          f" {np.median(p) / np.median(s):.3f}")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "sphere-med",
         float(sys.argv[2]) if len(sys.argv) > 2 else 40.0)
