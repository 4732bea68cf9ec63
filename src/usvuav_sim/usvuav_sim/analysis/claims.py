"""The claims the report judges: the paper's (Section 5.2, ``paper.PAPER_CLAIMS``) and the baseline
question a control reviewer asks first (``paper.BASELINE_CLAIMS``: the adaptive fuzzy DSC against a
tuned LOS-PID). A comparison "a lower than b on an index" is judged on one run's numbers (a ranking),
or on a campaign's 95 % intervals (it counts only where the two intervals are apart); a claim holds
when every judged comparison goes its way."""

from __future__ import annotations

import math
from dataclasses import dataclass

from usvuav_sim.analysis import metric_table as MT
from usvuav_sim.analysis.paper import PAPER_CLAIMS, PAPER_TABLE1
from usvuav_sim.analysis.tables import fmt, fmt_ci, fmt_paper, num, short


@dataclass
class Claim:
    letter: str
    title: str
    verdict: str  # "holds" | "does not hold" | "cannot be judged"
    ours: str
    paper: str


def _label_unit(key: str) -> tuple[str, str]:
    m = MT.metric(key)
    return (m.label, m.unit) if m is not None else (key, "")


def compare(values: dict, key: str, a: str, b: str, judged: bool = True, fmt_=fmt, part: str = ""):
    """(text, ok) for a < b on ``part + key`` in ``values`` ({scheme: {key: value}}); ok None when a
    number is missing."""
    label, unit = _label_unit(key)
    x, y = num(values.get(a, {}).get(part + key)), num(values.get(b, {}).get(part + key))
    if x is None or y is None:
        return f"{label}: no {short(a) if x is None else short(b)} number", None
    ok = x < y
    rel = "<" if ok else (">" if x > y else "=")
    text = f"{label}: {short(a)} {fmt_(x, unit)} {rel} {short(b)} {fmt_(y, unit)}"
    return text + ("" if not judged else (" (lower)" if ok else " (not lower)")), ok


def compare_ci(intervals, key: str, a: str, b: str, part: str = "settled."):
    """(text, ok) for a < b on ``part + key`` by the 95 % intervals: ok True when a's interval lies
    wholly below b's, False when wholly above, None when they overlap (the seeds do not decide) or a
    number is missing."""
    label, unit = _label_unit(key)
    sa, sb = intervals.stats.get(a, {}).get(part + key), intervals.stats.get(b, {}).get(part + key)
    if not sa or not sb or not (math.isfinite(sa[0]) and math.isfinite(sb[0])):
        return f"{label}: no interval", None
    (ma, ha, _), (mb, hb, _) = sa, sb
    pair = f"{short(a)} {fmt_ci(sa, sa[2])} vs {short(b)} {fmt_ci(sb, sb[2])} {unit}".rstrip()
    if not (math.isfinite(ha) and math.isfinite(hb)):  # one seed: no interval, nothing decided
        return f"{label}: {pair} (no interval)", None
    ok = True if ma + ha < mb - hb else (False if ma - ha > mb + hb else None)
    word = {True: "lower, intervals apart", False: "higher, intervals apart", None: "intervals overlap"}[ok]
    return f"{label}: {pair} ({word})", ok


def verdict(oks: list) -> str:
    if any(ok is False for ok in oks):
        return "does not hold"
    if oks and all(ok is True for ok in oks):
        return "holds"
    return "cannot be judged"


def _judge(values, intervals, part, comparisons, judged=True) -> list:
    if intervals is not None:
        return [compare_ci(intervals, k, a, b, part) for k, a, b in comparisons]
    return [compare(values, k, a, b, judged, part=part) for k, a, b in comparisons]


def _paper_side(judged, shown, paper_word) -> str:
    """The same judgement on the paper's Table 1, or the paper's words where it has no numbers."""
    if paper_word is not None:
        return paper_word
    pres = [compare(PAPER_TABLE1, k, a, b, fmt_=fmt_paper) for k, a, b in judged]
    out = f"**{verdict([ok for _, ok in pres])}** in Table 1: " + "; ".join(t for t, _ in pres)
    if shown:
        out += " (" + "; ".join(compare(PAPER_TABLE1, k, a, b, False, fmt_paper)[0] for k, a, b in shown) + ")"
    return out


def claims(values: dict, intervals=None, part: str = "", table=PAPER_CLAIMS) -> list[Claim]:
    """Each claim of ``table`` (the paper's by default, ``paper.BASELINE_CLAIMS`` for the baseline
    question) judged on ``values`` ({scheme: {key: value}}, e.g. report.table1(runs)), or with
    ``intervals`` (a campaign's ``table1.CampaignIntervals``) on its 95 % intervals, on ``part`` (""
    the whole run, "settled." t >= t_settle); beside the paper's own judgement."""
    out = []
    for letter, title, judged, shown, paper_word in table:
        res = _judge(values, intervals, part, judged)
        ours = "; ".join(t for t, _ in res)
        if shown:
            ours += " (for reference: " + "; ".join(t for t, _ in _judge(values, intervals, part, shown, False)) + ")"
        out.append(Claim(letter, title, verdict([ok for _, ok in res]), ours, _paper_side(judged, shown, paper_word)))
    return out


def schemes_of(table) -> set:
    """The schemes a claims table compares."""
    return {s for _, _, judged, shown, _ in table for _, a, b in (*judged, *shown) for s in (a, b)}
