"""The shared pieces of the time-against-error figures (reports/plots.py)."""
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from shadebench.reports.plots import interval_bars, pareto, pareto_front  # noqa: E402


def test_pareto_front_keeps_exactly_the_undominated_points():
    t = [1.0, 2.0, 3.0, 2.0, 4.0, 1.0]
    e = [5.0, 3.0, 1.0, 4.0, 1.0, 5.0]  # (2,4) dominated by (2,3); (4,1) by (3,1); ties both kept
    assert pareto_front(t, e).tolist() == [True, True, True, False, False, True]
    df = pd.DataFrame({"t": t, "e": e}, index=list("abcdef"))
    assert list(pareto(df, "t", "e")[lambda s: s].index) == ["a", "b", "c", "f"]


def test_interval_bars_span_the_interval_and_skip_points_without_one():
    fig, ax = plt.subplots()
    interval_bars(ax, [2.0, 3.0, 5.0], [1.5, np.nan, 4.0], [2.6, 3.2, 5.5], [1.0, 2.0, 3.0])
    (bars,) = ax.collections  # one LineCollection of the two finite intervals
    segs = [s.tolist() for s in bars.get_segments()]
    assert segs == [[[1.5, 1.0], [2.6, 1.0]], [[4.0, 3.0], [5.5, 3.0]]]
    interval_bars(ax, [1.0], [np.nan], [np.nan], [1.0])  # nothing to draw, no error
    assert len(ax.collections) == 1
    plt.close(fig)
