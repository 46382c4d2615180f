"""The rasteriser, the shading kernels and the methods (DESIGN.md). Importing it guards
Numba's kernel cache against unreadable entries (:mod:`renderer.kernel_cache`)."""
from shadebench.renderer.kernel_cache import guard as _guard

_guard()
