"""Render or draw methods on scenes and primitive sets, score them against the references, time them."""
