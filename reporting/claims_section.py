"""The claims in one line each, built from the claim records' headline fields
(:class:`shadebench.evaluation.claims.claim_registry.ClaimResult`: ``summary`` = measured figure with unit
and spread, the thesis's figure, the verdict in words); the thesis's statement, the
definition and the detailed figures are one click away (``<details>``).

:func:`claims_html` / :func:`claims_md` take any subset of claim IDs, so a chapter's section
can list its own claims the same way.
"""
from __future__ import annotations

import html

from shadebench.evaluation.claims.headline import sig3
from shadebench.evaluation.claims.verdicts import BY_CONSTRUCTION_WORDS, VERDICTS, WORDS, format_threshold

MARK = {"holds": "✅", "fails": "❌", "depends": "◐", "short": "▽", "undecided": "❔"}


def verdict_words(res) -> str:
    """The verdict in words: "holds (by construction)" for an arithmetic claim (R5)."""
    if getattr(res, "by_construction", False) and res.verdict == "holds":
        return BY_CONSTRUCTION_WORDS
    return WORDS.get(res.verdict, res.verdict)


def _figures_html(v, depth=0) -> str:
    """Nested measured figures as a nested list (never a Python repr)."""
    if isinstance(v, dict):
        items = "".join(f"<li><b>{html.escape(str(k))}</b>: {_figures_html(x, depth + 1)}</li>"
                        for k, x in v.items())
        return f"<ul>{items}</ul>"
    if isinstance(v, (list, tuple)):
        return html.escape(", ".join(sig3(x) if isinstance(x, (int, float)) and not isinstance(x, bool)
                                     else str(x) for x in v))
    if isinstance(v, bool) or v is None:
        return html.escape(str(v))
    if isinstance(v, (int, float)):
        return html.escape(sig3(v))
    return html.escape(str(v))


def _figures_md(v) -> str:
    if isinstance(v, dict):
        return "; ".join(f"{k}: {_figures_md(x)}" for k, x in v.items())
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_figures_md(x) for x in v) + "]"
    if isinstance(v, (int, float)) and not isinstance(v, bool):
        return sig3(v)
    return str(v)


def _line(claim_id: str, res) -> str:
    return res.summary or f"{res.verdict} (no headline figure recorded)"


def claims_html(claim_infos: dict, claim_results: dict, ids=None, anchors: bool = False) -> str:
    """``anchors``: give each line the id ``claim-ID`` (once per page: the claims section)."""
    ids = [i for i in (ids or claim_infos) if i in claim_results]
    items = []
    for cid in ids:
        info, res = claim_infos.get(cid), claim_results[cid]
        verdict = res.verdict if res.verdict in WORDS else "fails"  # an unknown word is no pass
        body = [f"<dt>thesis</dt><dd>{html.escape(info.thesis if info else '')}</dd>",
                f"<dt>definition</dt><dd>{html.escape(res.definition)}</dd>",
                f"<dt>measured ({html.escape(res.unit)})</dt><dd>{_figures_html(res.measured)}</dd>"]
        if res.spread is not None:
            body.append(f"<dt>spread</dt><dd>{_figures_html(res.spread)}</dd>")
        if res.detail:
            body.append(f"<dt>detail</dt><dd>{html.escape(res.detail)}</dd>")
        if getattr(res, "context", ()):
            body.append("<dt>context (never deciding)</dt><dd><ul>"
                        + "".join(f"<li>{html.escape(str(c))}</li>" for c in res.context) + "</ul></dd>")
        if res.provenance:
            body.append(f"<dt>measured</dt><dd>{html.escape(res.provenance)}</dd>")
        body.append(f"<dt>measure it</dt><dd><code>shadebench claim {cid} --json</code></dd>")
        anchor = f" id='claim-{cid}'" if anchors else ""
        items.append(f"<li{anchor}><details><summary><span class='v {verdict}'>"
                     f"{html.escape(res.verdict)}</span><span class='cid'>{cid}</span>"
                     f"{html.escape(_line(cid, res))}</summary><dl class='body'>{''.join(body)}"
                     f"</dl></details></li>")
    return f"<ul class='claims'>{''.join(items)}</ul>"


def claims_md(claim_infos: dict, claim_results: dict, ids=None, details: bool = True) -> list[str]:
    """The claims as Markdown lines: one line each, then (``details``) their definitions and figures."""
    ids = [i for i in (ids or claim_infos) if i in claim_results]
    out = []
    for cid in ids:
        res = claim_results[cid]
        out.append(f"- {MARK.get(res.verdict, '❌')} **{cid}** {_line(cid, res)}")
        out += [f"  - context: {c}" for c in getattr(res, "context", ())]
    if details:
        out += ["", "<details><summary>Definitions and detailed figures</summary>", ""]
        for cid in ids:
            res, info = claim_results[cid], claim_infos.get(cid)
            out += [f"**{cid}** — thesis: {info.thesis if info else ''}", "",
                    f"- definition: {res.definition}",
                    f"- measured ({res.unit}): {_figures_md(res.measured)}"]
            if res.spread is not None:
                out.append(f"- spread: {_figures_md(res.spread)}")
            if res.detail:
                out.append(f"- detail: {res.detail}")
            if res.provenance:
                out.append(f"- measured: {res.provenance}")
            out.append("")
        out += ["</details>", ""]
    return out


def provenance_note(claim_results: dict) -> str:
    """How many of the claims were measured in this run and how many came from the cache."""
    cached = sum(1 for r in claim_results.values() if r.provenance.startswith("from the cache"))
    return (f"{len(claim_results) - cached} measured in this run, {cached} from the claim cache"
            " (an earlier run of the same code, libraries and machine; each claim's details"
            " say when)")


def counts(claim_results: dict) -> str:
    """How many claims hold, hold under another reading, are undecided, fall short, fail."""
    n = {k: sum(1 for r in claim_results.values() if r.verdict == k) for k in VERDICTS}
    built = sum(1 for r in claim_results.values() if getattr(r, "by_construction", False) and r.verdict == "holds")
    return (f"{len(claim_results)} claims: {n['holds']} hold ({built} of them by construction),"
            f" {n['depends']} hold under another reading only (a secondary reading READINGS.md lists),"
            f" {n['undecided']} undecided (the 95 % interval contains the figure), {n['short']} fall short"
            f" of the figure (the effect is there, smaller), {n['fails']} fail")


def threshold_rows(claim_results: dict, ids=None) -> list[dict]:
    """One row per deciding part of each claim (its declared reading): the deciding venue, the
    unit, the baseline, the in-scope scenes and their aggregate, the thesis's words and T (the
    rule in words), the part's verdict; the claim's first row also the headline and verdict."""
    rows = []
    for cid in ids or claim_results:
        res = claim_results.get(cid)
        if res is None:
            continue
        parts = getattr(res, "parts", {}) or {}
        for k, rule in enumerate(getattr(res, "rules", ()) or ({},)):
            scenes = rule.get("scenes") or []
            rows.append({"claim": cid if k == 0 else "", "part": rule.get("part", ""),
                         "venue": rule.get("venue", ""), "unit": rule.get("unit", ""),
                         "baseline": rule.get("baseline", ""),
                         "in-scope scenes": (", ".join(scenes) + f" ({rule.get('aggregate', '')})") if scenes else "",
                         "thesis's words": rule.get("words", "(no numeric figure)"),
                         "T": (format_threshold(rule["threshold"])
                               if isinstance(rule.get("threshold"), (int, float)) else ""),
                         "rule": rule.get("rule", "no threshold rule: the claim's definition says how it is decided"),
                         "part verdict": WORDS.get(parts.get(rule.get("part")), parts.get(rule.get("part"), "")),
                         "measured": (f"{sig3(res.headline)} {res.headline_unit}".strip() if k == 0 else ""),
                         "verdict": verdict_words(res) if k == 0 else ""})
    return rows


COLUMNS = ("claim", "part", "venue", "unit", "baseline", "in-scope scenes", "thesis's words", "T", "rule",
           "part verdict", "measured", "verdict")


def thresholds_md(claim_results: dict, ids=None) -> list[str]:
    """The verdict rules table as Markdown lines."""
    rows = threshold_rows(claim_results, ids)
    out = ["| " + " | ".join(COLUMNS) + " |", "|" + "---|" * len(COLUMNS)]
    out += [("| " + " | ".join(str(r[c]).replace("|", "\\|") for c in COLUMNS) + " |")
            .replace("<=", "≤").replace(">=", "≥") for r in rows]
    return out
