"""The checked render's pixel pass (evaluation/runner/frame_checks.py) counts what the
masked numpy expressions count, NaN included."""
import numpy as np
from hypothesis import given, settings, strategies as st

from shadebench.evaluation.runner.frame_checks import check_and_clear, fill_covered

SENTINEL = -1.0


@settings(max_examples=60, deadline=None)
@given(st.integers(1, 9), st.integers(1, 9), st.integers(0, 2**32 - 1))
def test_the_pass_counts_what_the_masks_count(h, w, seed):
    rng = np.random.default_rng(seed)
    ids = np.where(rng.random((h, w)) < 0.6, rng.integers(0, 5, (h, w)), -1)
    out = np.zeros((h, w, 3))
    fill_covered(out, ids, SENTINEL)
    covered = ids >= 0
    assert (out[covered] == SENTINEL).all() and (out[~covered] == 0).all()
    # a method writes some pixels, some background, some NaN, leaves some untouched
    pick = rng.random((h, w))
    vals = rng.choice([0.0, 0.5, np.nan, SENTINEL], size=(h, w, 3))
    out[pick < 0.5] = vals[pick < 0.5]
    expect_outside = int((out[~covered] != 0).any(axis=-1).sum())
    expect_unshaded = int((out[covered] == SENTINEL).all(axis=-1).sum())
    kept = out[covered].copy()
    assert check_and_clear(out, ids, SENTINEL) == (expect_outside, expect_unshaded)
    assert (out[~covered] == 0).all() and np.array_equal(out[covered], kept, equal_nan=True)
