"""The shared pieces of the time-against-error figures (reporting/plots.py)."""
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from shadebench.reporting.plots import interval_bars, pareto, pareto_front  # noqa: E402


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


def test_a_gl_timed_method_is_marked_and_not_on_the_numba_front(tmp_path, monkeypatch):
    import pandas as pd
    from shadebench.reporting import build
    rows = [dict(scene="s", method=m, family="specular", nmse=e, time_ms=t, time_ms_low=t * 0.9,
                 time_ms_high=t * 1.1, baseline=b)
            for m, e, t, b in (("phong", 1e-12, 2.0, "phong"), ("phong-b7", 1e-4, 1.5, "phong"),
                               ("/x/fast.glsl", 1e-5, 0.1, "glsl-phong"))]
    seen = []
    real = build.pareto_front
    monkeypatch.setattr(build, "pareto_front", lambda x, y: (seen.append(list(x)), real(x, y))[1])
    build.time_error_plot(pd.DataFrame(rows), ["s"], tmp_path / "p.png")
    assert seen == [[2.0, 1.5]] and (tmp_path / "p.png").stat().st_size > 0
