"""The report's "Measurement engine" section: how speed figures are timed
(:mod:`evaluation.timing.engine`) and the simulated coverage of its stated 95 % with the
stopping rule on, on synthetic processes with the spread this run measured on this host
(:mod:`evaluation.timing.simulation`)."""
from __future__ import annotations

import html

from shadebench.evaluation.claims.headline import sig3

TRIALS = 300


def measured_spread(quick: bool) -> dict:
    """The host's spread of one pair's log ratio (V0 against V3 direct, float64, the first
    in-scope scene of the normals venue) in this run's timing processes."""
    from shadebench.evaluation.claims.shading_claims import normals_venue
    from shadebench.evaluation.timing.simulation import host_spread
    nb = normals_venue(quick)
    scene = nb.attrs["scenes"][0]
    sel = nb[(nb.dtype == "float64") & (nb.scene == scene)].set_index("method")
    return dict(host_spread(list(zip(sel.runs_s["V0"], sel.runs_s["V3 direct"]))), scene=scene,
                processes=int(nb.attrs["processes"]), rounds=int(nb.attrs["rounds"]))


def coverage_rows(spread: dict) -> list[dict]:
    """The simulated coverage at the measured spread and at twice it."""
    from shadebench.evaluation.timing.simulation import simulate_coverage
    rows = []
    for factor in (1.0, 2.0):
        r = simulate_coverage(trials=TRIALS, sigma_process=factor * spread["sigma_process"],
                              sigma_round=factor * spread["sigma_round"],
                              tail_p=max(spread["tail_share"], 0.01), seed=int(factor))
        lo, hi = r["coverage_interval_95"]
        rows.append({"spread": "measured" if factor == 1 else "twice the measured",
                     "sigma_process": sig3(r["sigma_process"]), "sigma_round": sig3(r["sigma_round"]),
                     "tail share": sig3(r["tail_p"]), "processes": r["processes"],
                     "looks (rounds per process)": ", ".join(map(str, r["looks"])),
                     "coverage": f"{100 * r['coverage']:.1f} % ({100 * lo:.1f}-{100 * hi:.1f})",
                     "stopped early": f"{100 * r['stopped'].get('decided', 0) / r['trials']:.0f} %"})
    return rows


def build(quick: bool, log=print) -> tuple[list[str], str]:
    """(Markdown lines, HTML fragment) of the section."""
    import pandas as pd
    from shadebench.evaluation.timing.engine import ALPHA, LOOKS, PROCESSES
    log("[report] measurement engine: simulated coverage")
    spread = measured_spread(quick)
    rows = coverage_rows(spread)
    text = (f"The kernel, normals, term, line and circle venues are timed by one engine (evaluation/timing/engine.py): the"
            f" report's {PROCESSES} timing processes (fresh interpreters, each loading the kernels once),"
            " every round a new random order of the jobs (seeded, recorded), looks after"
            f" {', '.join(map(str, LOOKS))} rounds per process with the {100 * ALPHA:g} % error spent equally"
            " over the looks, stopping when every pair is decided. The estimate is the mean over the"
            " processes of each process's median per-round log ratio, its interval a Student-t interval"
            " over the processes. Coverage of that interval with the stopping rule on, in"
            f" {TRIALS} simulated comparisons each, on synthetic processes with the spread measured in this"
            f" run ({spread['scene']}, V0 against V3 direct: {spread['processes']} processes x"
            f" {spread['rounds']} rounds):")
    md = ["### Measurement engine", "", text, "", pd.DataFrame(rows).to_markdown(index=False), ""]
    frag = (f"<h3>Measurement engine</h3><p>{html.escape(text)}</p>"
            + pd.DataFrame(rows).to_html(index=False, border=0, classes="t"))
    return md, frag
