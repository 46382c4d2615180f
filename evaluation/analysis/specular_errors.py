"""Analytic error analysis of the specular approximations B1-B8 against ``cos^n gamma``.

The abstract does not define the highlight's "epicentre"; errors are reported under two
explicit definitions, and over the blooming zone and the whole range:

- ``half``: the epicentre is ``cos^n gamma >= 1/2`` (``gamma <= gamma_Q = acos 0.5^(1/n)``);
- ``inflection``: the epicentre reaches the inflection point of ``cos^n gamma``
  (``gamma <= gamma_i = atan(1/sqrt(n-1))``, where ``cos^n = ((n-1)/n)^(n/2) ~ 0.61``);
- ``blooming``: ``gamma_Q < gamma <= pi/2``;
- ``whole``: ``0 <= gamma <= pi/2``.

Measures per function and ``n``: max relative error ``|f - e| / e`` in each epicentre, max
absolute error in the epicentre, the blooming zone and the whole range, the whole-range RMS
(uniform in ``gamma``), and the *excess light* of the blooming zone,
``int_bloom max(f - e, 0) dgamma / int_0^{pi/2} e dgamma`` (Schlick's long tail, ``C-B7c``).
Functions are evaluated by the same compiled code the renderer uses
(:func:`renderer.shading.kernels.evaluate_specular`), in float64.
"""
from __future__ import annotations

import functools
import math

import numpy as np
import pandas as pd

from shadebench.renderer.shading.kernels import evaluate_specular
from shadebench.renderer.shading.specular import FUNCTIONS

N_GRID = np.unique(np.round(np.concatenate([np.geomspace(1, 1000, 120),
                                            [1, 2, 5, 10, 25, 30, 100, 300, 1000]]), 6))
ZONES = ("half", "inflection")


def zone_limits(n: float) -> dict:
    """The epicentre limits in ``gamma`` for exponent ``n``: ``half`` (where ``cos^n = 1/2``) and
    ``inflection`` (the inflection point of ``cos^n``; NaN for ``n <= 1``)."""
    g_q = math.acos(0.5 ** (1 / n))
    g_i = math.atan(1 / math.sqrt(n - 1)) if n > 1 else math.nan
    return {"half": g_q, "inflection": g_i}


def _grids(n: float):
    lim = zone_limits(n)
    g_q = lim["half"]
    half = np.linspace(0, g_q, 2001)
    infl = np.linspace(0, lim["inflection"], 2001) if n > 1 else np.array([])
    top = min(math.pi / 2, 12 * g_q)
    bloom = np.concatenate([np.linspace(g_q, top, 4001)[1:],
                            np.linspace(top, math.pi / 2, 1001)[1:] if top < math.pi / 2 else []])
    whole = np.linspace(0, math.pi / 2, 20001)
    return half, infl, bloom, whole


def _trapz(y, x):
    return float(np.sum((y[1:] + y[:-1]) * np.diff(x)) / 2) if len(x) > 1 else 0.0


def errors_for(key: str, n: float) -> dict:
    """One row of :func:`error_table`: the measures of the module docstring for function ``key`` at
    exponent ``n``, with the ``gamma`` where each epicentre's max relative error lies."""
    half, infl, bloom, whole = _grids(n)
    rec = {"function": key, "thesis_id": FUNCTIONS[key].thesis_id, "n": float(n)}
    for name, g in (("half", half), ("inflection", infl)):
        if len(g) == 0:
            rec[f"rel_{name}"] = math.nan
            continue
        e = np.cos(g) ** n
        f = evaluate_specular(key, np.cos(g), n)
        rel = np.abs(f - e) / e
        i = int(np.argmax(rel))
        rec[f"rel_{name}"] = float(rel[i])
        rec[f"rel_{name}_at_gamma"] = float(g[i])
        if name == "half":
            rec["abs_half"] = float(np.abs(f - e).max())
    e_b = np.cos(bloom) ** n
    f_b = evaluate_specular(key, np.cos(bloom), n)
    rec["abs_bloom"] = float(np.abs(f_b - e_b).max()) if len(bloom) else 0.0
    e_w = np.cos(whole) ** n
    f_w = evaluate_specular(key, np.cos(whole), n)
    rec["abs_whole"] = float(np.abs(f_w - e_w).max())
    rec["rms_whole"] = float(np.sqrt(np.mean((f_w - e_w) ** 2)))
    rec["excess_bloom"] = _trapz(np.maximum(f_b - e_b, 0), bloom) / _trapz(e_w, whole)
    return rec


@functools.lru_cache(maxsize=4)
def error_table(ns: tuple = tuple(N_GRID)) -> pd.DataFrame:
    """One row per (function, n) over ``n`` in [1, 1000]."""
    return pd.DataFrame([errors_for(k, n) for k in FUNCTIONS if k != "b0" for n in ns])


def worst(df: pd.DataFrame, key: str, column: str, n_min: float = 1, n_max: float = 1000) -> tuple:
    """(max of ``column`` for function ``key`` over n in [n_min, n_max], the n where it is)."""
    sel = df[(df.function == key) & (df.n >= n_min) & (df.n <= n_max)].dropna(subset=[column])
    i = sel[column].idxmax()
    return float(sel.loc[i, column]), float(sel.loc[i, "n"])


def summary(df: pd.DataFrame) -> pd.DataFrame:
    """Function x measure: the worst case over n in [1, 1000]."""
    rows = []
    for key in df.function.unique():
        row = {"function": key, "thesis ID": FUNCTIONS[key].thesis_id, "title": FUNCTIONS[key].title}
        for col in ("rel_half", "rel_inflection", "abs_half", "abs_bloom", "abs_whole",
                    "rms_whole", "excess_bloom"):
            row[col] = worst(df, key, col)[0]
        rows.append(row)
    return pd.DataFrame(rows).set_index("function")


def plot_curves(path, ns=(5, 30, 300)) -> None:
    """Plot of the exact ``cos^n`` and every approximation against ``gamma / gamma_Q``, one panel per
    ``n`` in ``ns``, saved to ``path``."""
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, len(ns), figsize=(4.2 * len(ns), 3.4))
    for ax, n in zip(axes, ns):
        g_q = zone_limits(n)["half"]
        g = np.linspace(0, min(math.pi / 2, 3.2 * g_q), 800)
        ax.plot(g / g_q, np.cos(g) ** n, "k", lw=2.2, label="exact cos^n")
        for key, fn in FUNCTIONS.items():
            if key != "b0":
                ax.plot(g / g_q, evaluate_specular(key, np.cos(g), n), lw=1, label=f"{fn.thesis_id} {key}")
        ax.set_title(f"n = {n}")
        ax.set_xlabel("gamma / gamma_Q (gamma_Q: cos^n = 1/2)")
        ax.set_ylim(-0.02, 1.02)
        ax.grid(lw=0.3)
    axes[0].set_ylabel("specular term")
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=len(labels), fontsize=8, frameon=False)
    fig.tight_layout(rect=(0, 0.08, 1, 1))  # the legend below the plots, not over the curves
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_max_error(df: pd.DataFrame, path, column: str = "rel_half") -> None:
    """Log-log plot of each function's max relative error (``column``: ``rel_half`` or
    ``rel_inflection``) against ``n``, saved to ``path``."""
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(7.4, 4))
    for key in df.function.unique():
        sel = df[df.function == key].sort_values("n")
        ax.loglog(sel.n, sel[column] * 100, lw=1.2, label=f"{FUNCTIONS[key].thesis_id} {key}")
    ax.set_xlabel("n")
    ax.set_ylabel("max relative error in the epicentre, %")
    ax.set_title("epicentre: cos^n >= 1/2" if column == "rel_half" else "epicentre: to the inflection point")
    ax.grid(which="both", lw=0.3)
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0), frameon=False)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
