"""Metrics, runner, claims and their registry: reads the renderer's method registry and the
references, never imported by them."""
