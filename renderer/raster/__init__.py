"""The 3-D raster pass: camera, near-plane clipping, span walking (the NumPy oracle) and its compiled form."""
