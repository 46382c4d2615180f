"""Tables for reading: methods as rows, scenes as columns, 3 significant digits, cells
coloured on a log scale (NMSE: green = small error, red = large; speed-up: blue = faster
than the baseline, red = slower), sortable in the page (``data-v`` holds the raw value the
page's script sorts by; see :mod:`shadebench.reporting.page`).

A missing cell (a pair the runner skipped) prints ``-``; a non-finite value (a crashed or
NaN result) prints ``n/a`` on grey, never as a good number.
"""
from __future__ import annotations

import html
import math

import numpy as np
import pandas as pd

from shadebench.evaluation.claims.headline import sig3

NMSE_SCALE = (2.5e-7, 0.25)  # log colour range of NMSE cells, centred on the thesis's 2.5e-4
SPEEDUP_SCALE = (1 / 4, 4)  # log2 colour range of speed-up cells, centred on 1


def _mix(rgb, amount=0.55):
    """Lighten a colour towards white so that black text stays readable."""
    r, g, b = (int(255 * (c + (1 - c) * amount)) for c in rgb[:3])
    return f"#{r:02x}{g:02x}{b:02x}"


def log_colour(v, lo: float, hi: float, cmap: str) -> str:
    """Background colour of ``v`` on a log scale between ``lo`` and ``hi`` ('' if not finite)."""
    from matplotlib import colormaps
    if v is None or not np.isfinite(v) or v <= 0:
        return ""
    t = (math.log(v) - math.log(lo)) / (math.log(hi) - math.log(lo))
    return _mix(colormaps[cmap](min(max(t, 0.0), 1.0)))


def nmse_colour(v) -> str:
    """Background colour of an NMSE cell (log scale over :data:`NMSE_SCALE`: green small, red large)."""
    return log_colour(v, *NMSE_SCALE, "RdYlGn_r")


def speedup_colour(v) -> str:
    """Background colour of a speed-up cell (log scale over :data:`SPEEDUP_SCALE`: blue faster, red
    slower)."""
    return log_colour(v, *SPEEDUP_SCALE, "RdBu")


GROUP_COLOURS = ("#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2",
                 "#7f7f7f", "#bcbd22", "#17becf")
_GROUPS: dict = {}


def group_colour(name: str) -> str:
    """A stable colour per group name (the families keep the plots' tab10 order when the
    report registers them first, see :func:`set_groups`)."""
    if name not in _GROUPS:
        _GROUPS[name] = GROUP_COLOURS[len(_GROUPS) % len(GROUP_COLOURS)]
    return _GROUPS[name]


def set_groups(names) -> None:
    """Forget the group colours and give ``names`` theirs, in that order."""
    _GROUPS.clear()
    for n in names:
        group_colour(n)


def group_legend() -> str:
    """HTML legend: every group with a colour, its name beside that colour."""
    return " ".join(f"<span style='border-left:5px solid {c};padding-left:4px;margin-right:10px'>"
                    f"{html.escape(n)}</span>" for n, c in _GROUPS.items())


def _cell(v, fmt, colour) -> str:
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return "<td class='na' data-v=''>-</td>"
    if isinstance(v, str):
        return f"<td data-v='{html.escape(v)}'>{html.escape(v)}</td>"
    x = float(v)
    if not math.isfinite(x):
        return "<td class='bad' data-v='' title='not a finite value'>n/a</td>"
    bg = colour(x) if colour else ""
    style = f" style='background:{bg}'" if bg else ""
    return f"<td data-v='{x!r}'{style}>{html.escape(fmt(x))}</td>"


def html_table(df: pd.DataFrame, *, fmt=sig3, colour=None, spread: pd.DataFrame | None = None,
               index_label: str = "method", caption: str = "", extra: pd.DataFrame | None = None,
               groups: pd.Series | None = None) -> str:
    """A sortable table of ``df`` (rows x columns); ``colour(v)`` gives a cell's background;
    ``spread`` (same shape) is printed small under each value (e.g. the IQR); ``extra`` adds
    leading text columns; ``groups`` (row -> name, e.g. the family) marks each row header with
    a coloured edge and a tooltip instead of spending a column."""
    cols = list(df.columns)
    lead = list(extra.columns) if extra is not None else []
    head = "".join(f"<th>{html.escape(str(c))}</th>" for c in [index_label, *lead, *cols])
    rows = []
    for idx in df.index:
        if groups is not None and idx in groups.index:
            g = str(groups[idx])
            cells = [f"<th data-v='{html.escape(str(idx))}' title='{html.escape(g)}' class='g-{html.escape(g)}'"
                     f" style='border-left:5px solid {group_colour(g)}'>{html.escape(str(idx))}</th>"]
        else:
            cells = [f"<th data-v='{html.escape(str(idx))}'>{html.escape(str(idx))}</th>"]
        cells += [f"<td class='txt' data-v='{html.escape(str(extra.loc[idx, c]))}'>"
                  f"{html.escape(str(extra.loc[idx, c]))}</td>" for c in lead]
        for c in cols:
            cell = _cell(df.loc[idx, c], fmt, colour)
            if spread is not None and idx in spread.index and c in spread.columns:
                s = spread.loc[idx, c]
                if s is not None and np.isfinite(s):
                    cell = cell.replace("</td>", f"<br><small>±{s:.2g}</small></td>")
            cells.append(cell)
        rows.append("<tr>" + "".join(cells) + "</tr>")
    cap = f"<caption>{caption}</caption>" if caption else ""
    return (f"<div class='tw'><table class='t sortable'>{cap}<thead><tr>{head}</tr></thead>"
            f"<tbody>{''.join(rows)}</tbody></table></div>")


def md_table(df: pd.DataFrame, *, fmt=sig3, spread: pd.DataFrame | None = None,
             index_label: str = "method", max_columns: int = 8) -> str:
    """Markdown of ``df`` with 3 significant digits; wider tables are split into blocks of
    ``max_columns`` columns (each repeating the row labels) so that they fit a code host."""
    blocks = []
    cols = list(df.columns)
    for i in range(0, max(len(cols), 1), max_columns):
        part = cols[i:i + max_columns]
        lines = ["| " + " | ".join([index_label, *map(str, part)]) + " |",
                 "|" + "---|" * (len(part) + 1)]
        for idx in df.index:
            vals = []
            for c in part:
                v = df.loc[idx, c]
                if v is None or (isinstance(v, float) and math.isnan(v)):
                    vals.append("-")
                elif isinstance(v, str):
                    vals.append(v)
                else:
                    t = fmt(v) if math.isfinite(float(v)) else "n/a"
                    if spread is not None and idx in spread.index and c in spread.columns \
                            and np.isfinite(spread.loc[idx, c]):
                        t += f" ± {sig3(spread.loc[idx, c])}"
                    vals.append(t)
            lines.append("| " + " | ".join([str(idx), *vals]) + " |")
        blocks.append("\n".join(lines))
    return "\n\n".join(blocks)
