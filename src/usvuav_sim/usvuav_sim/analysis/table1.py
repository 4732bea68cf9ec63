"""Table 1 over seeds: a campaign's results.csv, its per-scheme aggregate and the 95 % t intervals
(the report and the campaign runner both read them from here)."""
from __future__ import annotations

import csv
import math
from pathlib import Path

from scipy.stats import t as student_t

from usvuav_sim.analysis.metrics import UAV_CHANNELS

TABLE1_KEYS = ("mae_z_se_m", "mae_psi_e_deg", "mae_psi_e_lvs_deg", "mci_tau_u", "mci_tau_r", "mvc_tau_u", "mvc_tau_r",
               "transmissions_tau_u", "transmissions_tau_r", "transmission_fraction_tau_u",
               "transmission_fraction_tau_r", "flip_backs_tau_u", "flip_backs_tau_r")
# the usv block's indexes, then its settled block's (t >= t_settle_s) as "settled.<key>"
INDICES = (*TABLE1_KEYS, "path_completed", "min_surge_mps", "saturated_steps.tau_u", "saturated_steps.tau_r",
           *(f"settled.{k}" for k in TABLE1_KEYS))
# the uav block's indexes as "uav.<key>", in results.csv where the drone flies (a campaign on the mission)
UAV_KEYS = ("mae_x_ae_m", "mae_y_ae_m", "mae_z_ae_m", "mae_psi_ae_deg", "max_tilt_deg", "rendezvous_distance_m",
            *(f"transmission_fraction_{c}" for c in UAV_CHANNELS), *(f"flip_backs_{c}" for c in UAV_CHANNELS),
            *(f"saturated_steps.{c}" for c in UAV_CHANNELS))
UAV_INDICES = tuple(f"uav.{k}" for k in UAV_KEYS)
DERIVED = ("transmissions_total",)  # tau_u + tau_r, the x axis of the trade-off plot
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
        key = (r["scheme"],) + tuple(r.get(p, "") for p in params)
        groups.setdefault(key, []).append(r)
    out = []
    for key, rs in groups.items():
        stats = {i: mean_ci([as_number(r.get(i)) for r in rs]) for i in (*INDICES, *UAV_INDICES, *DERIVED)
                 if i in rs[0]}
        out.append({"scheme": key[0], **dict(zip(params, key[1:])), "n": len(rs), "seeds": [r["seed"] for r in rs],
                    "stats": stats})
    return out


def pareto_front(points) -> list:
    """Indices of the non-dominated points (x, y), both minimised: no other point is <= in both
    and < in one. Points with a nan coordinate are never on the front."""
    pts = [(float(x), float(y)) for x, y in points]
    front = []
    for i, (x, y) in enumerate(pts):
        if not (math.isfinite(x) and math.isfinite(y)):
            continue
        if not any(j != i and a <= x and b <= y and (a < x or b < y) for j, (a, b) in enumerate(pts)
                   if math.isfinite(a) and math.isfinite(b)):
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
