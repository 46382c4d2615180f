"""Pieces every time-against-error figure shares: the Pareto front and the time axis' 95 %
interval bars.

A speed figure carries the interval of the timing estimator (:mod:`evaluation.timing`):
each point is the engine's time (the geometric mean over the timing processes of each
one's median), its horizontal bar the 95 % interval ``[time_ms_low, time_ms_high]`` over the
processes.
"""
from __future__ import annotations

import numpy as np
import pandas as pd

from shadebench.renderer.methods.accelerated import VISUAL_IDENTITY  # the thesis's visual-identity NMSE


def pareto_front(times, errors) -> np.ndarray:
    """True where no other point is at least as fast and as accurate and better in one
    (both axes smaller-is-better)."""
    t, e = np.asarray(times, float), np.asarray(errors, float)
    return np.array([not (((t <= a) & (e <= b) & ((t < a) | (e < b))).any()) for a, b in zip(t, e)],
                    dtype=bool)


def pareto(points: pd.DataFrame, x: str, y: str) -> pd.Series:
    """:func:`pareto_front` of two columns of ``points``, as a Series on its index."""
    return pd.Series(pareto_front(points[x], points[y]), index=points.index)


def interval_bars(ax, x, low, high, y, color="k", **kw) -> None:
    """Horizontal bars from ``low`` to ``high`` at height ``y`` (the 95 % interval of each
    median time ``x``); points without a finite interval get no bar, never a zero-width one."""
    x, low, high, y = (np.asarray(v, float) for v in (x, low, high, y))
    ok = np.isfinite(low) & np.isfinite(high) & np.isfinite(x) & np.isfinite(y)
    if not ok.any():
        return
    xerr = np.vstack([np.clip(x[ok] - low[ok], 0, None), np.clip(high[ok] - x[ok], 0, None)])
    ax.errorbar(x[ok], y[ok], xerr=xerr, fmt="none", ecolor=color, elinewidth=0.7, capsize=1.5,
                alpha=0.7, **kw)


def time_error_axes(ax, sel: pd.DataFrame, front: pd.Series, scene: str, xlabel: str,
                    fontsize: float, alpha: float) -> None:
    """A chapter's time-against-error axes after its points: the Pareto front as a dashed
    line, each method's name, the thesis's visual-identity NMSE as a dotted line, a log NMSE
    axis and the labels (``sel``: one row per method, ``time_ms`` and ``nmse_plot``)."""
    f = sel[front].sort_values("time_ms")
    ax.plot(f.time_ms, f.nmse_plot, "k--", lw=0.8, label="Pareto front")
    for name, row in sel.iterrows():
        ax.annotate(name, (row.time_ms, row.nmse_plot), fontsize=fontsize, alpha=alpha)
    ax.axhline(VISUAL_IDENTITY, color="grey", lw=0.6, ls=":")
    ax.set_yscale("log")
    ax.set_xlabel(xlabel)
    ax.set_ylabel("NMSE vs Mitsuba (floor 1e-12)")
    ax.set_title(f"time against error, {scene}")
