"""`usvuav-report RUN_DIR [RUN_DIR ...] [--out DIR]`: a Markdown report with the
paper's figures (Figures 5-12) and Table 1 for one run or a set of comparison runs.

A RUN_DIR is a run folder (`bag/`, `metrics.json`, `params.yaml`) or a bare bag
folder. The numbers come from metrics.json when it is there; otherwise they are
computed from the bag with the launcher's own code (`usvuav_sim.analysis.runs.compute_metrics`,
when params.yaml is there) or, for a bare bag, with the eq (60) functions of
`metrics.py` on the same stamp alignment. The figures are drawn from the bag.

With runs that carry a scheme (metrics.json `scheme`, else the link mode in
params.yaml: hysteresis -> proposed, static_trigger -> [41], pass_through -> [42])
the report holds Table 1, ours beside the paper's, and a check of each claim of
Section 5.2 against our numbers. With ``--campaign CAMPAIGN_DIR`` (a campaign of schemes x
seeds, e.g. ``config/campaigns/table1_seeds.yaml``) Table 1 also gives, per scheme and index,
the campaign's mean +- half-width of the 95 % t interval across its seeds (its results.csv,
aggregated by ``table1.aggregate``).
"""
from __future__ import annotations

import argparse
import json
import math
import sys
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import yaml

from usvuav_control.heading import heading_references
from usvuav_msgs_py import params as P
from usvuav_sim.bag import reader as bagio
from usvuav_sim.analysis import table1 as C
from usvuav_msgs_py import schemes as SCH
from usvuav_sim.analysis.figures import (UAV_CHANNEL_LABEL, fig5_trajectories, fig6_errors, fig7_usv_inputs,
                                          fig8_uav_inputs, fig9_comparison_trajectories, fig10_comparison_errors,
                                          fig11_comparison_inputs, fig12_intervals, ordered, scheme_order)
from usvuav_sim.analysis.runs import Run, align, cfg_get
from usvuav_sim.analysis import metrics as M

SCHEMES = SCH.PAPER_SCHEMES


def _title(s) -> str:
    return SCH.display(s).title


def _short(s) -> str:
    return SCH.display(s).short

# The paper's Table 1 ("Quantitative results for the proposed scheme and [41,42]",
# Section 5.2 comparison run; reference sheet section 7): reference data, not ours.
PAPER_TABLE1 = {
    "proposed": {"mae_z_se_m": 4.6514, "mae_psi_e_deg": 1.6166, "mci_tau_u": 6.8081e5,
                 "mci_tau_r": 2.6401e7, "mvc_tau_u": 311.2944, "mvc_tau_r": 181.8856},
    "static_trigger": {"mae_z_se_m": 7.5154, "mae_psi_e_deg": 5.7898, "mci_tau_u": 7.5571e5,
                       "mci_tau_r": 5.5122e7, "mvc_tau_u": 5.5306e3, "mvc_tau_r": 2.4439e4},
    "adaptive_fuzzy": {"mae_z_se_m": 1.9344, "mae_psi_e_deg": 2.5223, "mci_tau_u": 7.3835e5,
                       "mci_tau_r": 6.0491e7, "mvc_tau_u": 2.6188e3, "mvc_tau_r": 7.9108e4},
}
for _v in PAPER_TABLE1.values():  # the paper's one psi_e, beside both of our readings of it
    _v["mae_psi_e_lvs_deg"] = _v["mae_psi_e_deg"]

# (index, item, metrics.json key, unit) in the order of Table 1; psi_e twice: against the LVS
# heading psi_sl (eq 17's psi_se) and against the line of sight psi_sd (eq 30, what the heading
# loop regulates): the paper's Table 1 gives one psi_e (docs/equations.md, "psi_e")
TABLE1_ROWS = (
    ("MAE", "z_se (m)", "mae_z_se_m", "m"),
    ("MAE", "psi_e vs psi_sl, eq 17 (deg)", "mae_psi_e_lvs_deg", "deg"),
    ("MAE", "psi_e vs psi_sd, eq 30 (deg)", "mae_psi_e_deg", "deg"),
    ("MCI", "tau_u (N)", "mci_tau_u", "N"),
    ("MCI", "tau_r (N m)", "mci_tau_r", "N m"),
    ("MVC", "tau_u (N)", "mvc_tau_u", "N"),
    ("MVC", "tau_r (N m)", "mvc_tau_r", "N m"),
)
KEY_LABEL = {"mae_z_se_m": ("MAE z_se", "m"), "mae_psi_e_deg": ("MAE psi_e vs psi_sd", "deg"),
             "mae_psi_e_lvs_deg": ("MAE psi_e vs psi_sl", "deg"),
             "mci_tau_u": ("MCI tau_u", "N"), "mci_tau_r": ("MCI tau_r", "N m"),
             "mvc_tau_u": ("MVC tau_u", "N"), "mvc_tau_r": ("MVC tau_r", "N m"),
             "transmissions_tau_u": ("transmissions tau_u", ""), "transmissions_tau_r": ("transmissions tau_r", ""),
             "transmission_fraction_tau_u": ("tau_u changes (fraction of steps)", ""),
             "transmission_fraction_tau_r": ("tau_r changes (fraction of steps)", ""),
             "flip_backs_tau_u": ("flip-backs tau_u", ""), "flip_backs_tau_r": ("flip-backs tau_r", ""),
             "path_completed": ("path completed", ""), "min_surge_mps": ("lowest surge speed", "m/s"),
             # the drone's, as "uav.<key>"
             **{f"uav.transmission_fraction_{c}": (f"UAV {c} changes (fraction of steps)", "")
                for c in M.UAV_CHANNELS},
             **{f"uav.flip_backs_{c}": (f"UAV flip-backs {c}", "") for c in M.UAV_CHANNELS},
             **{f"uav.saturated_steps.{c}": (f"UAV saturated steps {c}", "") for c in M.UAV_CHANNELS},
             "uav.mae_x_ae_m": ("UAV MAE x_ae", "m"), "uav.mae_y_ae_m": ("UAV MAE y_ae", "m"),
             "uav.mae_z_ae_m": ("UAV MAE z_ae", "m"), "uav.mae_psi_ae_deg": ("UAV MAE psi_ae", "deg"),
             "uav.max_tilt_deg": ("UAV largest tilt", "deg"),
             "uav.rendezvous_distance_m": ("UAV rendezvous distance", "m")}


def key_label(key: str) -> str:
    """'MAE z_se (m)', 'MAE z_se, settled (m)' for 'settled.mae_z_se_m', else the key spelt out."""
    settled = key.startswith("settled.")
    base = key.split(".", 1)[1] if settled else key
    if base not in KEY_LABEL:
        return key.replace("_", " ")
    name, unit = KEY_LABEL[base]
    return name + (", settled" if settled else "") + (f" ({unit})" if unit else "")



# ----------------------------------------------------------------------------- loading

def read_params(path: Path) -> dict | None:
    """{node: {param: value}} of a run's params.yaml (the merged config the nodes got)."""
    if not path.is_file():
        return None
    data = yaml.safe_load(path.read_text()) or {}
    return {n: P.flatten((b.get("ros__parameters") if isinstance(b, dict) else None) or {}) for n, b in data.items()}


def _is_bag(path: Path) -> bool:
    return (path / "metadata.yaml").is_file() or any(path.glob("*.mcap"))


def scheme_of(metrics: dict, cfg: dict | None) -> str | None:
    """The run's scheme: metrics.json's, else the known scheme its params.yaml is (schemes.scheme_of);
    None for a bare bag."""
    s = metrics.get("scheme")
    if s:
        return str(s)
    if not cfg:
        return None
    try:
        return SCH.scheme_of(cfg)
    except (KeyError, TypeError):  # a params.yaml of another version
        return None


def load_run(path) -> Run:
    """Read a run folder (or a bag folder) into a Run."""
    from usvuav_msgs_py import topics as T

    path = Path(path)
    if (path / "bag").is_dir():
        run_dir, bag = path, path / "bag"
    elif _is_bag(path):
        run_dir, bag = None, path
    else:
        raise FileNotFoundError(f"{path}: neither a run folder (with bag/) nor a rosbag2 folder")
    run = Run(path=path)
    if run_dir is not None:
        mfile = run_dir / "metrics.json"
        if mfile.is_file():
            run.metrics = json.loads(mfile.read_text())
            run.metrics_source = "metrics.json"
        run.cfg = read_params(run_dir / "params.yaml")
    data = bagio.read_bag(bag, decoded=True)

    # the ship: stamps aligned as in analysis.runs.compute_metrics
    if T.resolve(T.USV_POSE) in data:
        t_pose, ship = bagio.poses(data[T.resolve(T.USV_POSE)])
        t_ref, lvs = bagio.poses(data.get(T.resolve(T.USV_REF_POSE), []))
        t_cmd, cmd = bagio.wrenches(data.get(T.resolve(T.USV_CMD), []))
        steps, (i_ref, i_cmd) = align(t_pose, t_ref, t_cmd)
        run.t = t_pose[steps] / 1e9
        run.ship, run.lvs, run.cmd = ship[steps], lvs[i_ref], cmd[i_cmd]
        run.lvs_all = lvs
        run.z_se, run.psi_e = M.usv_errors(run.ship, run.lvs) if len(steps) else (np.zeros(0), np.zeros(0))
        t_raw, raw = bagio.wrenches(data.get(T.resolve(T.USV_CMD_RAW), []))
        run.t_raw, run.cmd_raw = t_raw / 1e9, raw
    status = bagio.diagnostics(data.get(T.resolve(T.GUIDANCE_STATUS), []), "guidance")
    plant = bagio.diagnostics(data.get(T.resolve(T.DIAGNOSTICS), []), "plant")
    if T.resolve(T.UAV_POSE) in data:
        run.uav = _load_uav(data, run, status)

    if not run.metrics.get("usv") and run_dir is not None and run.cfg is not None:
        try:  # the launcher's own computation
            from usvuav_sim.analysis.runs import compute_metrics

            computed = compute_metrics(run_dir, run.cfg)
            run.metrics = {**computed, **{k: v for k, v in run.metrics.items() if k not in computed}}
            run.metrics_source = "computed from the bag (analysis.runs.compute_metrics)"
        except Exception as e:  # params.yaml from another version: fall back to what the bag gives
            run.notes.append(f"compute_metrics failed ({type(e).__name__}: {e}); partial metrics")
    if not run.metrics.get("usv"):
        run.metrics = {**_partial_metrics(run, plant, status), **run.metrics}
        run.metrics_source = run.metrics_source or "computed from the bag (partial: no params.yaml)"
    run.metrics.setdefault("steps", len(run.t))
    run.metrics.setdefault("sim_time_s", float(run.t[-1]) if len(run.t) else 0.0)
    run.scheme = scheme_of(run.metrics, run.cfg)
    _check_consistency(run)
    return run


def _load_uav(data: dict, run: Run, status) -> dict:
    from usvuav_msgs_py import topics as T

    t_a, uav = bagio.poses3d(data[T.resolve(T.UAV_POSE)])
    t_l, lva = bagio.poses3d(data.get(T.resolve(T.UAV_REF_POSE), []))
    t_c, cmd = bagio.uav_wrenches(data.get(T.resolve(T.UAV_CMD), []))
    idx, (i_l, i_c) = align(t_a, t_l, t_c)
    lva_k = lva[i_l][:, [0, 1, 2, 5]] if len(i_l) else np.zeros((0, 4))
    los = cfg_get(run.cfg, "uav_controller", "psi_los_distance_m")
    if los is None:
        run.notes.append("psi_ae taken against the LVA heading psi_al (no psi_los_distance_m in params.yaml)")
    t_r, raw = bagio.uav_wrenches(data.get(T.resolve(T.UAV_CMD_RAW), []))
    uav_k = uav[idx]
    return {"t": t_a[idx] / 1e9, "uav": uav_k, "lva": lva_k, "lva_all": lva,
            "psi_ref": heading_references(lva_k, uav_k[:, :2], los) if len(idx) else np.zeros(0),
            "cmd": cmd[i_c], "t_raw": t_r / 1e9, "cmd_raw": raw,
            "phases": [(t / 1e9, v["phase"]) for t, v in status if "phase" in v]}


def _partial_metrics(run: Run, plant, status) -> dict:
    """What a bare bag gives: eq (60) on the aligned samples (metrics.py), no path completion."""
    out: dict = {"steps": len(run.t), "sim_time_s": float(run.t[-1]) if len(run.t) else 0.0}
    if len(run.t):
        n = len(run.cmd)
        tx_u, tx_r = M.transmissions(run.cmd[:, 0]), M.transmissions(run.cmd[:, 1])
        out["usv"] = {
            "mae_z_se_m": M.mae(run.z_se), "mae_psi_e_deg": math.degrees(M.mae(run.psi_e)),
            "mci_tau_u": M.mci(run.cmd[:, 0]), "mci_tau_r": M.mci(run.cmd[:, 1]),
            "mvc_tau_u": M.mvc(run.cmd[:, 0]), "mvc_tau_r": M.mvc(run.cmd[:, 1]),
            "transmissions_tau_u": tx_u, "transmissions_tau_r": tx_r,
            "transmission_fraction_tau_u": tx_u / n, "transmission_fraction_tau_r": tx_r / n,
            "lost_commands": int(plant[-1][1].get("lost_commands", 0)) if plant else 0,
        }
    u = run.uav
    if u is not None and len(u["t"]):
        end = run.ship[-1, :2] if len(run.ship) else (math.nan, math.nan)
        out["uav"] = M.uav_metrics(u["uav"], u["lva"], u["psi_ref"], u["cmd"], end,
                                   M.phase_start_times(u["phases"]))
    return out


def _check_consistency(run: Run) -> None:
    """metrics.json against the bag: a note when they disagree (another version wrote it, or a bug)."""
    if run.metrics_source != "metrics.json" or not run.usv or not len(run.t):
        return
    again = {"mae_z_se_m": M.mae(run.z_se), "mae_psi_e_deg": math.degrees(M.mae(run.psi_e)),
             "mci_tau_u": M.mci(run.cmd[:, 0]), "mci_tau_r": M.mci(run.cmd[:, 1]),
             "mvc_tau_u": M.mvc(run.cmd[:, 0]), "mvc_tau_r": M.mvc(run.cmd[:, 1]),
             "transmissions_tau_u": M.transmissions(run.cmd[:, 0]),
             "transmissions_tau_r": M.transmissions(run.cmd[:, 1])}
    bad = [k for k, v in again.items() if k in run.usv and _num(run.usv[k]) is not None
           and not math.isclose(_num(run.usv[k]), v, rel_tol=1e-6, abs_tol=1e-9)]
    if bad:
        run.notes.append("metrics.json and the bag disagree on " + ", ".join(
            f"{k} ({_fmt(run.usv[k])} vs {_fmt(again[k])} from the bag)" for k in bad))


# ----------------------------------------------------------------------------- numbers

def _num(v):
    """A value as a float (table1.as_number), None when it is not a finite number."""
    x = C.as_number(v)
    return x if math.isfinite(x) else None


def _fmt(v, unit: str = "") -> str:
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, (int, np.integer)):
        s = str(int(v))
    else:
        x = _num(v)
        if x is None:
            return "n/a"
        s = "inf" if math.isinf(x) else f"{x:.5g}"
    return f"{s} {unit}".rstrip()


def _fmt_paper(v, unit: str = "") -> str:
    """A Table 1 number with the digits the paper prints (4.6514, 311.2944, 6.8081e+05)."""
    s = f"{v:.4e}" if abs(v) >= 1e4 else repr(float(v))
    return f"{s} {unit}".rstrip()


def by_scheme(runs: list[Run]) -> tuple[dict, list[str]]:
    """{scheme: Run} (the first run of each scheme) and notes on runs left out."""
    out, notes = {}, []
    for r in runs:
        if r.scheme is None:
            continue
        if r.scheme in out:
            notes.append(f"{r.path}: a second {_title(r.scheme)} run, left out of Table 1 "
                         f"(the table uses {out[r.scheme].path})")
        else:
            out[r.scheme] = r
    return out, notes


TX_KEYS = ("transmissions_tau_u", "transmissions_tau_r", "transmission_fraction_tau_u", "transmission_fraction_tau_r",
           "flip_backs_tau_u", "flip_backs_tau_r")


def table1(runs: list[Run]) -> dict:
    """{scheme: {key: value}} of our runs for the rows of Table 1 and the traffic, over the whole
    run (``key``) and over the settled part (``settled.key``, metrics.json's settled block)."""
    sel, _ = by_scheme(runs)
    keys = [k for _, _, k, _ in TABLE1_ROWS] + list(TX_KEYS)
    return {s: {**{k: r.usv.get(k) for k in keys}, **{f"settled.{k}": (r.usv.get("settled") or {}).get(k)
                                                      for k in keys}} for s, r in sel.items()}


@dataclass
class Claim:
    letter: str
    title: str
    verdict: str  # "holds" | "does not hold" | "cannot be judged"
    ours: str
    paper: str


# (letter, title, judged comparisons (key, other scheme), shown for reference, paper's word when
# Table 1 has no numbers for it)
CLAIMS = (
    ("a", "Higher tracking accuracy than [41]: MAE z_se and MAE psi_e of the proposed scheme are lower "
          "(Section 5.2, Figure 10)",
     (("mae_z_se_m", "static_trigger"), ("mae_psi_e_deg", "static_trigger")), (), None),
    ("b", "Lower energy consumption: MCI tau_u and MCI tau_r of the proposed scheme are lower than both "
          "[41] and [42] (Section 5.2, Table 1)",
     (("mci_tau_u", "static_trigger"), ("mci_tau_u", "adaptive_fuzzy"),
      ("mci_tau_r", "static_trigger"), ("mci_tau_r", "adaptive_fuzzy")), (), None),
    ("c", "Far fewer command changes: MVC tau_u and MVC tau_r of the proposed scheme are lower than both "
          "[41] and [42] (Table 1)",
     (("mvc_tau_u", "static_trigger"), ("mvc_tau_u", "adaptive_fuzzy"),
      ("mvc_tau_r", "static_trigger"), ("mvc_tau_r", "adaptive_fuzzy")), (), None),
    ("d", "Reduced communication against [42]: fewer transmissions on tau_u and tau_r (Section 5.2)",
     (("transmissions_tau_u", "adaptive_fuzzy"), ("transmissions_tau_r", "adaptive_fuzzy")), (),
     "stated in the text (\"effectively reduces the communication frequency with minimal loss of error "
     "accuracy\"); Table 1 gives no counts ([42] sends every sample)"),
    ("e", "Fewer transmissions than [41] on tau_u and tau_r (Figure 12)",
     (("transmissions_tau_u", "static_trigger"), ("transmissions_tau_r", "static_trigger")), (),
     "Figure 12 shows the quantization intervals beside the triggering intervals of [41]; the paper "
     "gives no counts and states no ranking"),
    ("f", "Attitude loop better than [42]: MAE psi_e of the proposed scheme is lower; the paper concedes "
          "a larger position error z_se than [42] (Section 5.2)",
     (("mae_psi_e_deg", "adaptive_fuzzy"),), (("mae_z_se_m", "adaptive_fuzzy"),), None),
)


def _compare(values: dict, key: str, other: str, judged: bool = True, fmt=_fmt, part: str = ""):
    """(text, ok) for proposed < other on ``part + key``; ok None when a number is missing."""
    label, unit = KEY_LABEL[key]
    a = _num(values.get("proposed", {}).get(part + key))
    b = _num(values.get(other, {}).get(part + key))
    if a is None or b is None:
        missing = _short("proposed") if a is None else _short(other)
        return f"{label}: no {missing} number", None
    ok = a < b
    rel = "<" if ok else (">" if a > b else "=")
    text = f"{label}: proposed {fmt(a, unit)} {rel} {_short(other)} {fmt(b, unit)}"
    return text + ("" if not judged else (" (lower)" if ok else " (not lower)")), ok


def _compare_ci(intervals, key: str, other: str, part: str = "settled."):
    """(text, ok) for proposed < other on ``part + key`` by the 95 % intervals: ok True when the
    proposed interval lies wholly below the other's, False when wholly above, None when they overlap
    (the seeds do not decide) or a number is missing."""
    label, unit = KEY_LABEL[key]
    a = intervals.stats.get("proposed", {}).get(part + key)
    b = intervals.stats.get(other, {}).get(part + key)
    if not a or not b or not (math.isfinite(a[0]) and math.isfinite(b[0])):
        return f"{label}: no interval", None
    (ma, ha, _), (mb, hb, _) = a, b
    if not (math.isfinite(ha) and math.isfinite(hb)):  # one seed: no interval, nothing decided
        return f"{label}: proposed {_fmt_ci(a, a[2])} vs {_short(other)} {_fmt_ci(b, b[2])} {unit} (no interval)", None
    ok = True if ma + ha < mb - hb else (False if ma - ha > mb + hb else None)
    word = {True: "lower, intervals apart", False: "higher, intervals apart", None: "intervals overlap"}[ok]
    return (f"{label}: proposed {_fmt_ci(a, a[2])} vs {_short(other)} {_fmt_ci(b, b[2])} {unit} ({word})",
            ok)


def _verdict(oks: list) -> str:
    if any(ok is False for ok in oks):
        return "does not hold"
    if oks and all(ok is True for ok in oks):
        return "holds"
    return "cannot be judged"


def claims(values: dict, intervals=None, part: str = "") -> list[Claim]:
    """Each claim of Section 5.2 judged on ``values`` ({scheme: {key: value}}, e.g. table1(runs)),
    or with ``intervals`` (a campaign's, :class:`CampaignIntervals`) on the 95 % intervals across its
    seeds (a comparison counts only where the intervals are apart), on ``part`` ("" the whole run,
    "settled." t >= t_settle); beside the same judgement on the paper's Table 1 (or the paper's words
    where it has no numbers)."""
    out = []
    for letter, title, judged, shown, paper_word in CLAIMS:
        if intervals is not None:
            res = [_compare_ci(intervals, k, o, part) for k, o in judged]
        else:
            res = [_compare(values, k, o, part=part) for k, o in judged]
        ours = "; ".join(t for t, _ in res)
        if shown:
            ref = [(_compare_ci(intervals, k, o, part) if intervals is not None else
                    _compare(values, k, o, False, part=part))[0] for k, o in shown]
            ours += " (for reference: " + "; ".join(ref) + ")"
        if paper_word is None:
            pres = [_compare(PAPER_TABLE1, k, o, fmt=_fmt_paper) for k, o in judged]
            paper = f"**{_verdict([ok for _, ok in pres])}** in Table 1: " + "; ".join(t for t, _ in pres)
            if shown:
                paper += " (" + "; ".join(_compare(PAPER_TABLE1, k, o, False, _fmt_paper)[0] for k, o in shown) + ")"
        else:
            paper = paper_word
        out.append(Claim(letter, title, _verdict([ok for _, ok in res]), ours, paper))
    return out


# ----------------------------------------------------------------------------- figures

def _md_table(header: list, rows: list) -> list[str]:
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return lines


def _runs_table(runs: list[Run]) -> list[str]:
    rows = []
    for r in runs:
        m = r.metrics
        status = ("ABORTED: " + m.get("reason", "")) if m.get("aborted") else "ok"
        rows.append([r.label, (_title(r.scheme) if r.scheme else "-"), m.get("scenario", "-"), m.get("seed", "-"),
                     cfg_get(r.cfg, "guidance", "usv.mode", "-"), m.get("steps", "-"),
                     _fmt(m.get("sim_time_s")), _fmt(m.get("wall_time_s")), status, r.metrics_source,
                     f"`{r.path}`"])
    return _md_table(["run", "scheme", "scenario", "seed", "guidance", "steps", "sim time (s)", "wall time (s)",
                      "status", "numbers from", "folder"], rows)


def _tx(values: dict, s: str, ch: str, part: str = "") -> str:
    """'count (fraction %)' of channel ch's transmissions for scheme s (``part``: "" or "settled.")."""
    n = values.get(s, {}).get(f"{part}transmissions_{ch}")
    if n is None:
        return "-"
    f = _num(values[s].get(f"{part}transmission_fraction_{ch}"))
    return f"{int(n)}" + (f" ({100 * f:.1f} %)" if f is not None else "")


def _fmt_ci(st: tuple, n_all: int) -> str:
    """A campaign cell: mean (5 significant digits) ± 95 % half-width rounded to 2 significant
    digits (6353 -> 6400), with n when fewer runs than the scheme's have a finite value."""
    m, hw, n = st
    if n == 0:
        return "n/a"
    if math.isfinite(hw) and hw != 0:
        hw = round(hw, 1 - math.floor(math.log10(abs(hw))))
    s = f"{m:.5g}" + (f" ± {hw:.5g}" if math.isfinite(hw) else "")
    return s + (f" (n = {n})" if n != n_all else "")


def _paper_of(s):
    """The column of the paper's Table 1 that scheme ``s`` is (its file's ``paper``), or None."""
    return SCH.display(s).paper


def table1_lines(values: dict, intervals: CampaignIntervals | None = None, part: str = "") -> list[str]:
    """Table 1 as Markdown: per scheme (those of ``values`` and ``intervals``, the paper's three first),
    our single run's value (``values``: {scheme: {key: value}}, e.g. table1(runs); left out when
    empty), the campaign's mean ± half-width (``intervals``; left out when None) and, for the paper's
    schemes, the paper's value; ``part``: "" the whole run, "settled." t >= t_settle."""
    schemes = scheme_order([*values, *(intervals.stats if intervals else [])])
    header = ["Index", "Item"]
    for s in schemes:
        if values:
            header.append(f"{_title(s)}: ours" + (" (run)" if intervals else ""))
        if intervals:
            n = intervals.n.get(s, 0)
            header.append(f"{_title(s)}: ours, mean ± hw (95 % t, {n} seeds)")
        if _paper_of(s):
            header.append(f"{_short(s)}: paper")

    def ci(s, key):
        st = intervals.stats.get(s, {}).get(part + key)
        return _fmt_ci(st, intervals.n[s]) if st else "-"

    rows = []
    for idx, item, key, _ in TABLE1_ROWS:
        row = [idx, item]
        for s in schemes:
            if values:
                row.append(_fmt(values[s].get(part + key)) if s in values else "-")
            if intervals:
                row.append(ci(s, key))
            if _paper_of(s):
                row.append(_fmt_paper(PAPER_TABLE1[_paper_of(s)][key]))
        rows.append(row)
    for ch in ("tau_u", "tau_r"):
        for kind, name in (("transmissions", "transmissions"), ("flip_backs", "flip-backs (undone within 10 steps)")):
            row = [name, ch]
            for s in schemes:
                if values:
                    row.append(_tx(values, s, ch, part) if kind == "transmissions"
                               else _fmt(values.get(s, {}).get(f"{part}{kind}_{ch}")))
                if intervals:
                    row.append(ci(s, f"{kind}_{ch}"))
                if _paper_of(s):
                    row.append("not reported")
            rows.append(row)
    return _md_table(header, rows)


def ratio_lines(values: dict, intervals: CampaignIntervals | None = None, part: str = "settled.") -> list[str]:
    """[41]/proposed and [42]/proposed for each Table 1 index, ours (the campaign's means when
    ``intervals``, else the runs' ``values``) beside the paper's: the paper's absolute MVC and MCI
    are not comparable with ours (docs/equations.md, "Table 1's MVC"), their ratios are."""
    def ours(s, key):
        if intervals is not None:
            st = intervals.stats.get(s, {}).get(part + key)
            return st[0] if st else None
        return _num(values.get(s, {}).get(part + key))

    def ratio(a, b):
        return "n/a" if a is None or b is None or b == 0 else f"{a / b:.3g}"

    rows = []
    for idx, item, key, _ in TABLE1_ROWS:
        p = ours("proposed", key)
        rows.append([idx, item] + [x for o in ("static_trigger", "adaptive_fuzzy") for x in
                                   (ratio(ours(o, key), p), ratio(PAPER_TABLE1[o][key], PAPER_TABLE1["proposed"][key]))])
    return _md_table(["Index", "Item", "[41] / proposed: ours", "[41] / proposed: paper", "[42] / proposed: ours",
                      "[42] / proposed: paper"], rows)


# ----------------------------------------------------------------------------- campaign intervals

@dataclass
class CampaignIntervals:
    """Table 1 statistics of a campaign of schemes x seeds (no grid)."""
    source: str                  # the results.csv it came from
    name: str = ""
    scenario: str = ""           # the campaign's base scenario
    seeds: list = field(default_factory=list)
    n: dict = field(default_factory=dict)       # {scheme: runs in the statistics (aborted left out)}
    stats: dict = field(default_factory=dict)   # {scheme: {key: (mean, half-width, n)}}
    aborted: int = 0

    def text(self) -> str:
        """The sentence that says what the interval columns are."""
        seeds = sorted({int(s) for s in self.seeds})
        span = f"{seeds[0]}..{seeds[-1]}" if seeds and seeds == list(range(seeds[0], seeds[-1] + 1)) \
            else ", ".join(map(str, seeds))
        return (f"Mean ± hw: campaign `{self.name}` ({self.source}; base scenario `{self.scenario or 'n/a'}`, "
                f"seeds {span}), mean across its seeds ± half-width of the 95 % interval "
                f"t_{{0.975,n-1}} s/sqrt(n)" + (f"; {self.aborted} aborted run(s) left out" if self.aborted else "")
                + ".")


def intervals_from_aggregate(agg: list, source: str, name: str = "", scenario: str = "", aborted: int = 0,
                             ) -> CampaignIntervals:
    """CampaignIntervals from ``table1.aggregate`` groups; ValueError unless each scheme has
    one group (a campaign whose grid is schemes x seeds)."""
    out = CampaignIntervals(source=source, name=name, scenario=scenario, aborted=aborted)
    for a in agg:
        s = a["scheme"]
        if s in out.stats:
            grid = {k: v for k, v in a.items() if k not in ("scheme", "n", "seeds", "stats")}
            raise ValueError(f"{source}: scheme {s} has several grid points ({', '.join(grid) or 'grid columns'}); "
                             "Table 1 intervals need a campaign of schemes x seeds only "
                             "(e.g. config/campaigns/table1_seeds.yaml)")
        out.stats[s], out.n[s] = a["stats"], a["n"]
        out.seeds += [x for x in a["seeds"] if x not in out.seeds]
    return out


def load_campaign_intervals(campaign_dir, schemes=()) -> CampaignIntervals:
    """The Table 1 intervals of a campaign folder (its results.csv; its campaign.yaml for the
    name and base scenario). FileNotFoundError without results.csv; ValueError when a scheme of
    ``schemes`` has no completed row or the campaign sweeps a grid."""
    d = Path(campaign_dir)
    csv_path = d / "results.csv"
    if not csv_path.is_file():
        raise FileNotFoundError(f"--campaign {d}: no results.csv there (a campaign folder, e.g. "
                                "runs/campaigns/table1_seeds after ./scripts/campaign.sh "
                                "config/campaigns/table1_seeds.yaml)")
    rows = C.read_results_csv(csv_path)
    meta = {}
    if (d / "campaign.yaml").is_file():
        meta = yaml.safe_load((d / "campaign.yaml").read_text()) or {}
    aborted = sum(str(r.get("aborted")) == "True" for r in rows)
    base = Path(str(meta["base"])).stem if meta.get("base") else ""  # as params.scenario_name
    ci = intervals_from_aggregate(C.aggregate(rows), str(csv_path), str(meta.get("name") or d.name), base, aborted)
    for s in schemes:
        if s not in ci.stats:
            have = sorted(ci.stats)
            n_ab = sum(r.get("scheme") == s for r in rows)
            raise ValueError(f"{csv_path}: no " + (f"completed rows ({n_ab} aborted)" if n_ab else "rows")
                             + f" for scheme {s}; it has rows for: {', '.join(have) or 'nothing'}")
    return ci


USV_ROWS = (("mae_z_se_m", "MAE z_se", "m"), ("mae_psi_e_lvs_deg", "MAE psi_e vs psi_sl (eq 17)", "deg"),
            ("mae_psi_e_deg", "MAE psi_e vs psi_sd (eq 30)", "deg"),
            ("mci_tau_u", "MCI tau_u", "N"), ("mci_tau_r", "MCI tau_r", "N m"),
            ("mvc_tau_u", "MVC tau_u", "N"), ("mvc_tau_r", "MVC tau_r", "N m"),
            ("transmissions_tau_u", "transmissions tau_u", ""), ("transmissions_tau_r", "transmissions tau_r", ""),
            ("transmission_fraction_tau_u", "transmission fraction tau_u", ""),
            ("transmission_fraction_tau_r", "transmission fraction tau_r", ""),
            ("flip_backs_tau_u", "flip-backs tau_u (undone within 10 steps)", ""),
            ("flip_backs_tau_r", "flip-backs tau_r (undone within 10 steps)", ""),
            ("min_surge_mps", "lowest surge speed (below 0: a reversal)", "m/s"),
            ("lost_commands", "lost commands", ""), ("end_distance_m", "distance to the end point", "m"),
            ("path_completed", "path completed", ""))
UAV_ROWS = (("mae_x_ae_m", "MAE x_ae", "m"), ("mae_y_ae_m", "MAE y_ae", "m"), ("mae_z_ae_m", "MAE z_ae", "m"),
            ("mae_psi_ae_deg", "MAE psi_ae", "deg"), ("max_tilt_deg", "max tilt", "deg"),
            ("rendezvous_distance_m", "rendezvous distance (UAV to ship at the end)", "m"))


def _adaptation_lines(block, vehicle: str) -> list[str]:
    """The adaptation block as a table: per channel and estimate, first, last, range, time at a bound."""
    if not block:
        return []
    rows = [[ch, name, _fmt(e["initial"]), _fmt(e["final"]), f"{_fmt(e['min'])} .. {_fmt(e['max'])}",
             f"{100 * e['at_bound_fraction']:.1f} %"] for ch, ests in block.items() for name, e in ests.items()]
    return ["", f"{vehicle} adaptive estimates (lambda: hat-lambda, gamma: hat-Gamma, fls: W^T phi of eq 22):", ""] + \
        _md_table(["channel", "estimate", "first", "last", "range", "at a projection bound"], rows)


def _metrics_lines(run: Run) -> list[str]:
    u = run.usv
    lines = []
    if u:
        rows = [[lab, _fmt(u[k], unit) if not k.startswith("transmission_fraction") or _num(u[k]) is None
                 else f"{100 * _num(u[k]):.2f} %"] for k, lab, unit in USV_ROWS if k in u]
        st = u.get("settled") or {}
        if st:
            for row in rows:
                k = next((k for k, lab, _ in USV_ROWS if lab == row[0]), None)
                unit = next((un for kk, _, un in USV_ROWS if kk == k), "")
                if k in st:
                    row.append(_fmt(st[k], unit) if not k.startswith("transmission_fraction") or _num(st[k]) is None
                               else f"{100 * _num(st[k]):.2f} %")
                else:
                    row.append("")
        head = ["quantity", "whole run"] + ([f"settled (t >= {_fmt(st.get('t_settle_s'), 's')})"] if st else [])
        lines += ["USV (eq 60 on the delivered command, 0.1 s samples):", ""] + _md_table(head, rows)
        sat = u.get("saturated_steps")
        if sat is not None:
            mx = u.get("max_abs_raw", {})
            lines += ["", "Actuator limits: samples at the limit " + ", ".join(f"{k} {v}" for k, v in sat.items())
                      + "; largest raw command " + ", ".join(f"{k} {_fmt(v)}" for k, v in mx.items()) + "."]
        lines += _adaptation_lines(u.get("adaptation"), "USV")
    a = run.metrics.get("uav", {})
    if a:
        rows = [[lab, _fmt(a[k], unit)] for k, lab, unit in UAV_ROWS if k in a]
        for ch in M.UAV_CHANNELS:
            name, unit = UAV_CHANNEL_LABEL[ch]
            rows += [[f"MCI {name}", _fmt(a.get(f"mci_{ch}"), unit)], [f"MVC {name}", _fmt(a.get(f"mvc_{ch}"), unit)],
                     [f"transmissions {name}", _tx({"x": a}, "x", ch)]]
        lines += ["", "UAV:", ""] + _md_table(["quantity", "value"], rows)
        if a.get("saturated_steps") is not None:
            lines += ["", "UAV samples at the actuator limit: " + ", ".join(f"{k} {v}" for k, v in a["saturated_steps"].items())
                      + "; flip-backs " + ", ".join(f"{k} {a.get(f'flip_backs_{k}', 'n/a')}" for k in M.UAV_CHANNELS) + "."]
        lines += _adaptation_lines(a.get("adaptation"), "UAV")
        pt = a.get("phase_times_s") or {}
        if pt:
            lines += ["", "UAV phases (start time):", ""] + _md_table(
                ["phase", "starts at (s)"], [[k, _fmt(v)] for k, v in pt.items()])
    return lines or ["No metrics: the bag holds no ship pose."]


RUN_CAPTIONS = {
    "fig5b_": "Figure 5 (b): trajectories of the USV and the UAV in 3D",
    "fig5_": "Figure 5 (a): trajectories, top view (LVS reference dashed, waypoints marked)",
    "fig6_": "Figure 6: position and heading errors",
    "fig7_": "Figure 7: USV inputs before (blue, /usv/cmd_raw) and after (red, /usv/cmd) quantization",
    "fig8_": "Figure 8: UAV inputs before (blue, /uav/cmd_raw) and after (red, /uav/cmd) quantization",
}


def _label_runs(runs: list[Run]) -> None:
    schemes = [r.scheme for r in runs]
    for r in runs:
        base = r.path.name if r.path.name != "bag" else r.path.parent.name + "_bag"
        r.label = r.scheme if len(runs) > 1 and r.scheme and schemes.count(r.scheme) == 1 else base


def write_report(run_dirs, out_dir=None, per_run_figures: bool = True, campaign=None) -> Path:
    """Write ``out_dir``/report.md and its PNG figures for the runs; returns the report's path.

    Parameters
    ----------
    run_dirs : list of path-like
        Run folders (bag/, metrics.json, params.yaml) or bag folders.
    out_dir : path-like, optional
        Default: RUN_DIR/report for one run, <parent of the first>/comparison_report for several.
    per_run_figures : bool
        Figures 5-8 for every run (for a comparison set, False skips them: Figures 9-12 only).
    campaign : path-like, optional
        A campaign folder of schemes x seeds (results.csv): Table 1 gains its mean ± 95 % t
        half-width per scheme and index. FileNotFoundError without results.csv, ValueError when
        it has no completed row for a scheme of the runs (or the runs carry no scheme).
    """
    run_dirs = [Path(p) for p in run_dirs]
    if not run_dirs:
        raise ValueError("no run folder given")
    if out_dir is None:
        out_dir = run_dirs[0] / "report" if len(run_dirs) == 1 else run_dirs[0].parent / "comparison_report"
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    runs = [load_run(p) for p in run_dirs]
    _label_runs(runs)
    sel, sel_notes = by_scheme(runs)
    intervals = None
    if campaign is not None:
        if not sel:
            raise ValueError(f"--campaign {campaign}: the runs carry no scheme, so the report has no Table 1")
        intervals = load_campaign_intervals(campaign, scheme_order(sel))

    lines = ["# usvuav report", ""]
    if len(runs) == 1:
        m = runs[0].metrics
        lines += [f"- scenario: {m.get('scenario', 'n/a')}", f"- seed: {m.get('seed', 'n/a')}",
                  f"- steps: {m.get('steps', 'n/a')}", f"- sim time: {_fmt(m.get('sim_time_s'), 's')}",
                  f"- scheme: {_title(runs[0].scheme) if runs[0].scheme else 'n/a'}",
                  f"- guidance: {cfg_get(runs[0].cfg, 'guidance', 'usv.mode', 'n/a')}",
                  f"- numbers from: {runs[0].metrics_source}", f"- folder: `{runs[0].path}`", ""]
    else:
        lines += ["## Runs", ""] + _runs_table(runs) + [""]

    if sel:
        values = table1(runs)
        lines += ["## Table 1: ours beside the paper's", "",
                  "The paper's numbers are its Table 1 (Section 5.2 comparison: yaw-rate profile eq (59), "
                  "u_d = 6 m/s, wind and JONSWAP waves). Ours are for the runs above; compare the rankings, and "
                  "the magnitudes only where the runs reproduce that setting.", ""]
        modes = {cfg_get(r.cfg, "guidance", "usv.mode") for r in sel.values()}
        if modes != {"yaw_rate_profile"}:
            lines += [f"Note: guidance mode of these runs: {', '.join(sorted(map(str, modes)))}, "
                      "not the Section 5.2 yaw-rate profile.", ""]
        if intervals is not None:
            lines += [intervals.text()]
            seeds = {r.metrics.get("seed") for r in sel.values()}
            if len(seeds) == 1 and next(iter(seeds)) is not None:
                seed = next(iter(seeds))
                lines[-1] += (f" Our runs (seed {seed}) " + ("repeat one of these seeds." if str(seed) in
                              map(str, intervals.seeds) else "are not one of these seeds."))
            scen = {r.metrics.get("scenario") for r in sel.values()}
            if intervals.scenario and scen != {intervals.scenario}:
                lines[-1] += (f" Note: the campaign's base scenario is `{intervals.scenario}`, the runs' "
                              f"{', '.join(f'`{x}`' for x in sorted(map(str, scen)))}.")
            lines += [""]
        lines += ["### Over the whole run", ""] + table1_lines(values, intervals) + [""]
        t_set = next((r.usv.get("settled", {}).get("t_settle_s") for r in sel.values() if r.usv.get("settled")), None)
        lines += [f"### Over the settled part (t >= {_fmt(t_set, 's')}, after the start-up)", ""] \
            + table1_lines(values, intervals, "settled.") + [""]
        lines += ["### Ratios to the proposed scheme, settled part" +
                  (" (campaign means)" if intervals is not None else ""), "",
                  "Ours beside the paper's: the ratios compare, the absolute MCI and MVC do not "
                  "(docs/equations.md, \"Table 1's MVC\").", ""] + ratio_lines(values, intervals) + [""]
        lines += [f"- {n}" for n in sel_notes] + ([""] if sel_notes else [])
        lines += ["## Claims of Section 5.2, checked on our runs", ""]
        if len(values) < 2 or "proposed" not in values:
            lines += [f"Not judged: the claims compare the proposed scheme with [41] and [42]; these runs have "
                      f"{', '.join(_title(s) for s in values)} only.", ""]
        elif intervals is not None:
            lines += [f"Judged on the settled part by the 95 % intervals of campaign `{intervals.name}`: a "
                      "comparison counts only where the two intervals are apart; a claim holds when every "
                      "listed comparison goes its way, and cannot be judged where an interval overlap leaves "
                      "one open.", ""]
            for c in claims(values, intervals, "settled."):
                lines += [f"### ({c.letter}) {c.title}", "", f"- ours: **{c.verdict}**: {c.ours}",
                          f"- paper: {c.paper}", ""]
        else:
            lines += ["One run per scheme, over the whole run: a ranking, not a claim. A claim holds only where "
                      "the 10-seed intervals hold it: `--campaign runs/campaigns/table1_seeds` (after "
                      "`./scripts/campaign.sh config/campaigns/table1_seeds.yaml`) judges each by them, on the "
                      "settled part.", ""]
            for c in claims(values):
                lines += [f"### ({c.letter}) {c.title}", "", f"- these runs: **{c.verdict}**: {c.ours}",
                          f"- paper: {c.paper}", ""]

    if len(ordered(sel)) >= 2:
        lines += ["## Comparison figures", ""]
        for fn, cap in ((fig9_comparison_trajectories, "Figure 9: USV trajectories under the schemes"),
                        (fig10_comparison_errors, "Figure 10: position and heading errors"),
                        (fig11_comparison_inputs, "Figure 11: delivered control inputs"),
                        (fig12_intervals, "Figure 12: intervals between transmissions, proposed and [41]")):
            if fn is fig12_intervals and not ({"proposed", "static_trigger"} & set(sel)):
                continue
            for p in fn(sel, out_dir):
                lines += [f"![{cap}]({p.name})", "", f"*{cap}* ([{p.name}]({p.name}))", ""]

    for r in runs:
        lines += [f"## Run {r.label}" if len(runs) > 1 else "## Metrics", ""]
        if len(runs) > 1:
            lines += [f"Folder `{r.path}`, numbers from {r.metrics_source}.", ""]
        lines += _metrics_lines(r) + [""]
        lines += [f"- note: {n}" for n in r.notes] + ([""] if r.notes else [])
        if not len(r.t) or not (per_run_figures or len(runs) == 1):
            continue
        suffix = f"_{r.label}" if len(runs) > 1 else ""
        made = fig5_trajectories(r, out_dir, suffix) + fig6_errors(r, out_dir, suffix) + \
            fig7_usv_inputs(r, out_dir, suffix)
        if r.uav is not None and len(r.uav["t"]):
            made += fig8_uav_inputs(r, out_dir, suffix)
        for p in made:
            cap = next(c for k, c in RUN_CAPTIONS.items() if p.stem.startswith(k))
            lines += [f"![{cap}]({p.name})", "", f"*{cap}* ([{p.name}]({p.name}))", ""]

    report = out_dir / "report.md"
    report.write_text("\n".join(lines).rstrip() + "\n")
    return report


def parse_args(argv=None):
    ap = argparse.ArgumentParser(prog="usvuav-report",
                                 description="Markdown report with the paper's figures and Table 1 for runs.")
    ap.add_argument("runs", nargs="+", type=Path, metavar="RUN_DIR", help="run folder(s) or bag folder(s)")
    ap.add_argument("--out", type=Path, help="output folder (default RUN_DIR/report, or "
                                             "<parent>/comparison_report for several runs)")
    ap.add_argument("--no-run-figures", action="store_true", help="with several runs: Figures 9-12 only")
    ap.add_argument("--campaign", type=Path, metavar="CAMPAIGN_DIR",
                    help="a campaign folder of schemes x seeds (its results.csv, e.g. runs/campaigns/table1_seeds): "
                         "Table 1 gains its mean ± 95 %% t half-width per scheme and index")
    return ap.parse_args(argv)


def main(argv=None) -> None:
    args = parse_args(argv)
    try:
        path = write_report(args.runs, args.out, per_run_figures=not args.no_run_figures, campaign=args.campaign)
    except (FileNotFoundError, ValueError) as e:
        print(f"usvuav-report: {e}", file=sys.stderr)
        sys.exit(2)
    print(f"usvuav-report: report at {path}")


if __name__ == "__main__":
    main()
