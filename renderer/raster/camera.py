"""Pinhole projection matching Mitsuba 3's ``perspective`` sensor (``fov_axis='x'``).

Camera frame: forward ``f = normalise(target - origin)``, right ``r = normalise(f x up)``,
true up ``u = r x f``. A point with camera coordinates ``(x_c, y_c, w)`` (``w``: depth along
``f``) lands at pixel coordinates

    sx = W/2 (1 + x_c / (w tan(fov_x/2))),   sy = H/2 (1 - y_c / (w tan(fov_x/2) H/W)),

``y`` pointing down, so the image's right is world ``r`` and its top is world ``u``.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from shadebench.core.scenes import NEAR_CLIP



@dataclass(frozen=True)
class View:
    """The pinhole view of a camera at ``width`` x ``height``: origin, unit ``forward``,
    ``right`` and ``up``, the half-angle tangents ``tan_x``, ``tan_y`` and the near clip;
    :meth:`from_camera` builds it, :meth:`to_camera` and :meth:`to_screen` project."""
    origin: np.ndarray
    forward: np.ndarray
    right: np.ndarray
    up: np.ndarray
    tan_x: float
    tan_y: float
    width: int
    height: int
    near: float = NEAR_CLIP

    @classmethod
    def from_camera(cls, camera, width: int, height: int) -> "View":
        o = np.asarray(camera.origin, float)
        f = np.asarray(camera.target, float) - o
        f /= np.linalg.norm(f)
        r = np.cross(f, np.asarray(camera.up, float))
        if np.linalg.norm(r) < 1e-12:
            raise ValueError("camera.up is parallel to the viewing direction")
        r /= np.linalg.norm(r)
        u = np.cross(r, f)
        tan_x = float(np.tan(np.radians(camera.fov_x) / 2))
        return cls(o, f, r, u, tan_x, tan_x * height / width, width, height)

    def to_camera(self, p: np.ndarray) -> np.ndarray:
        """World points ``(..., 3)`` to camera coordinates ``(x_c, y_c, w)``; each dot
        product summed left to right, ``d_0 r_0 + d_1 r_1 + d_2 r_2`` (not ``d @ r``, which
        BLAS may evaluate with fused multiply-adds, differently on different CPUs), as the
        compiled raster pass (:mod:`renderer.raster.compiled`) does."""
        d = p - self.origin
        return np.stack([d[..., 0] * a[0] + d[..., 1] * a[1] + d[..., 2] * a[2]
                         for a in (self.right, self.up, self.forward)], axis=-1)

    def to_screen(self, pc: np.ndarray):
        """Camera coordinates to ``(sx, sy, 1/w)``; needs ``w > 0``."""
        inv_w = 1.0 / pc[..., 2]
        sx = 0.5 * self.width * (1.0 + pc[..., 0] * inv_w / self.tan_x)
        sy = 0.5 * self.height * (1.0 - pc[..., 1] * inv_w / self.tan_y)
        return sx, sy, inv_w
