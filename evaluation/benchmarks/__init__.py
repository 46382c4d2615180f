"""Timed benchmarks in their venues: kernels, frames, normals, lines and circles."""
