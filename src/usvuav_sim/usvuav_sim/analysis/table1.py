"""Table 1 over seeds: a campaign's results.csv, its per-scheme aggregate, the 95 % t intervals and the
paired differences between two schemes on the same seeds (the report and the campaign runner both read
them from here). The columns: ``metric_table``."""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass, field
from pathlib import Path

import yaml
from scipy.stats import t as student_t
from scipy.stats import ttest_rel

from usvuav_sim.analysis.metric_table import DERIVED, INDICES, TABLE1_KEYS, UAV_INDICES, UAV_KEYS  # noqa: F401

FIXED_COLUMNS = ("name", "scheme", "seed")


def t975(df: int) -> float:
    """The 0.975 quantile of Student's t with df degrees of freedom (nan for df < 1)."""
    return float(student_t.ppf(0.975, df)) if df >= 1 else math.nan


def mean_ci(values) -> tuple:
    """(mean, 95 % half-width t_{0.975,n-1} s/sqrt(n), n) of the finite values; the half-width is
    nan for n < 2, everything nan for n = 0."""
    xs = [float(v) for v in values if v is not None and v != "" and math.isfinite(float(v))]
    n = len(xs)
    if n == 0:
        return math.nan, math.nan, 0
    m = sum(xs) / n
    if n < 2:
        return m, math.nan, 1
    s = math.sqrt(sum((x - m) ** 2 for x in xs) / (n - 1))
    return m, t975(n - 1) * s / math.sqrt(n), n


def as_number(v) -> float:
    """A results.csv or metrics.json value as a float: bools and "True"/"False" as 1/0, nan when not a number."""
    if isinstance(v, bool):
        return float(v)
    if isinstance(v, str):
        if v in ("True", "False"):
            return float(v == "True")
        try:
            return float(v)
        except ValueError:
            return math.nan
    return math.nan if v is None else float(v)


def aggregate(rows, params=None) -> list:
    """Per scheme and grid point, across seeds: [{scheme, <grid values>, n, stats: {index: (mean, hw, n)}}].

    ``rows`` as in results.csv (dicts); ``params`` the grid columns (default: every column that
    is not a fixed column, an index or ``aborted``). Aborted runs are left out. Groups keep the
    order of their first row.
    """
    rows = list(rows)
    skip = set(FIXED_COLUMNS) | set(INDICES) | set(UAV_INDICES) | set(DERIVED) | {"aborted"}
    if params is None:
        params = [k for k in (rows[0] if rows else {}) if k not in skip]
    groups: dict = {}
    for r in rows:
        if str(r.get("aborted", False)) == "True":
            continue
        key = (r["scheme"],) + tuple(_hashable(r.get(p, "")) for p in params)  # (a list value, e.g. an outage
        groups.setdefault(key, []).append(r)  # window, as a tuple)
    out = []
    for key, rs in groups.items():
        stats = {
            i: mean_ci([as_number(r.get(i)) for r in rs]) for i in (*INDICES, *UAV_INDICES, *DERIVED) if i in rs[0]
        }
        out.append(
            {
                "scheme": key[0],
                **{p: rs[0].get(p, "") for p in params},
                "n": len(rs),
                "seeds": [r["seed"] for r in rs],
                "stats": stats,
            }
        )
    return out


def _hashable(v):
    return tuple(_hashable(x) for x in v) if isinstance(v, list) else v


def pareto_front(points) -> list:
    """Indices of the non-dominated points (x, y), both minimised: no other point is <= in both
    and < in one. Points with a nan coordinate are never on the front."""
    pts = [(float(x), float(y)) for x, y in points]
    front = []
    for i, (x, y) in enumerate(pts):
        if not (math.isfinite(x) and math.isfinite(y)):
            continue
        if not any(
            j != i and a <= x and b <= y and (a < x or b < y)
            for j, (a, b) in enumerate(pts)
            if math.isfinite(a) and math.isfinite(b)
        ):
            front.append(i)
    return front


def write_results_csv(rows: list, keys: list, path: Path) -> Path:
    """One row per run: the fixed columns, the grid's, the usv indexes, the uav ones if a run has
    them (a campaign without the drone keeps the columns it always had), the derived ones."""
    uav = [*UAV_INDICES] if any(i in r for r in rows for i in UAV_INDICES) else []
    cols = [*FIXED_COLUMNS, *keys, *INDICES, *uav, *DERIVED, "aborted"]
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=cols)
        w.writeheader()
        for r in rows:
            w.writerow({c: r.get(c, "") for c in cols})
    return path


def read_results_csv(path) -> list:
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


# ----------------------------------------------------------------------------- a campaign's intervals


@dataclass
class CampaignIntervals:
    """Table 1 statistics of a campaign of schemes x seeds (no grid)."""

    source: str  # the results.csv it came from
    name: str = ""
    scenario: str = ""  # the campaign's base scenario
    seeds: list = field(default_factory=list)
    n: dict = field(default_factory=dict)  # {scheme: runs in the statistics (aborted left out)}
    stats: dict = field(default_factory=dict)  # {scheme: {key: (mean, half-width, n)}}
    aborted: int = 0
    rows: list = field(default_factory=list)  # the completed results.csv rows (for paired differences)

    def text(self) -> str:
        """The sentence that says what the interval columns are."""
        seeds = sorted({int(s) for s in self.seeds})
        span = (
            f"{seeds[0]}..{seeds[-1]}"
            if seeds and seeds == list(range(seeds[0], seeds[-1] + 1))
            else ", ".join(map(str, seeds))
        )
        return (
            f"Mean ± hw: campaign `{self.name}` ({self.source}; base scenario `{self.scenario or 'n/a'}`, "
            f"seeds {span}), mean across its seeds ± half-width of the 95 % interval "
            f"t_{{0.975,n-1}} s/sqrt(n)" + (f"; {self.aborted} aborted run(s) left out" if self.aborted else "") + "."
        )

    def paired_difference(self, key: str, a: str, b: str):
        """(mean, 95 % half-width, n) of ``key`` of scheme a minus scheme b over the seeds both ran
        (scipy's paired t: the seeds give both schemes the same waves and wind), None without two seeds."""
        by = {s: {r["seed"]: as_number(r.get(key)) for r in self.rows if r["scheme"] == s} for s in (a, b)}
        pairs = [
            (by[a][k], by[b][k]) for k in by[a] if k in by[b] and math.isfinite(by[a][k]) and math.isfinite(by[b][k])
        ]
        if len(pairs) < 2:
            return None
        xa, xb = zip(*pairs)
        diff = [p - q for p, q in pairs]
        m = sum(diff) / len(diff)
        if all(d == diff[0] for d in diff):  # no spread: the interval is the point
            return m, 0.0, len(diff)
        lo, hi = ttest_rel(xa, xb).confidence_interval(0.95)
        return m, 0.5 * (hi - lo), len(diff)


def intervals_from_aggregate(
    agg: list, source: str, name: str = "", scenario: str = "", aborted: int = 0, rows=()
) -> CampaignIntervals:
    """CampaignIntervals from ``aggregate`` groups; ValueError unless each scheme has one group (a
    campaign whose grid is schemes x seeds)."""
    out = CampaignIntervals(
        source=source,
        name=name,
        scenario=scenario,
        aborted=aborted,
        rows=[r for r in rows if str(r.get("aborted", False)) != "True"],
    )
    for a in agg:
        s = a["scheme"]
        if s in out.stats:
            grid = {k: v for k, v in a.items() if k not in ("scheme", "n", "seeds", "stats")}
            raise ValueError(
                f"{source}: scheme {s} has several grid points ({', '.join(grid) or 'grid columns'}); "
                "Table 1 intervals need a campaign of schemes x seeds only "
                "(e.g. config/campaigns/table1_seeds.yaml)"
            )
        out.stats[s], out.n[s] = a["stats"], a["n"]
        out.seeds += [x for x in a["seeds"] if x not in out.seeds]
    return out


def load_campaign_intervals(campaign_dir, schemes=()) -> CampaignIntervals:
    """The Table 1 intervals of a campaign folder (its results.csv; its campaign.yaml for the name and
    base scenario). FileNotFoundError without results.csv; ValueError when a scheme of ``schemes`` has
    no completed row or the campaign sweeps a grid."""
    d = Path(campaign_dir)
    csv_path = d / "results.csv"
    if not csv_path.is_file():
        raise FileNotFoundError(
            f"--campaign {d}: no results.csv there (a campaign folder, e.g. "
            "runs/campaigns/table1_seeds after ./scripts/campaign.sh "
            "config/campaigns/table1_seeds.yaml)"
        )
    rows = read_results_csv(csv_path)
    meta = {}
    if (d / "campaign.yaml").is_file():
        meta = yaml.safe_load((d / "campaign.yaml").read_text()) or {}
    aborted = sum(str(r.get("aborted")) == "True" for r in rows)
    base = Path(str(meta["base"])).stem if meta.get("base") else ""  # as params.scenario_name
    ci = intervals_from_aggregate(aggregate(rows), str(csv_path), str(meta.get("name") or d.name), base, aborted, rows)
    for s in schemes:
        if s not in ci.stats:
            have = sorted(ci.stats)
            n_ab = sum(r.get("scheme") == s for r in rows)
            raise ValueError(
                f"{csv_path}: no "
                + (f"completed rows ({n_ab} aborted)" if n_ab else "rows")
                + f" for scheme {s}; it has rows for: {', '.join(have) or 'nothing'}"
            )
    return ci
