"""The paper's figures (Fig 5 to 12) of one run or of the comparison, in its style (PNG): plotting
only; the runs (``analysis.runs.Run``) come from ``usvuav_sim.analysis.report.load_run``."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from usvuav_msgs_py.schemes import display, in_order
from usvuav_sim.analysis import metrics as M
from usvuav_sim.analysis.runs import Run, cfg_get

UAV_CHANNEL_LABEL = {
    "f_f": ("F_f", "N"),
    "tau_phi": ("tau_phi", "N m"),
    "tau_theta": ("tau_theta", "N m"),
    "tau_psi": ("tau_psi", "N m"),
}
DPI = 120


TEX = {
    "z_se": r"$z_{se}$",
    "psi_e": r"$\psi_e$ (eq 30)",  # against the line of sight psi_sd; eq 17 is against the LVS heading
    "x_ae": r"$x_{ae}$",
    "y_ae": r"$y_{ae}$",
    "z_ae": r"$z_{ae}$",
    "psi_ae": r"$\psi_{ae}$",
    "tau_u": r"$\tau_u$",
    "tau_r": r"$\tau_r$",
    "F_f": r"$F_f$",
    "tau_phi": r"$\tau_\phi$",
    "tau_theta": r"$\tau_\theta$",
    "tau_psi": r"$\tau_\psi$",
}


def _lab(name: str, unit: str = "") -> str:
    """Axis label in the paper's notation, e.g. $z_{se}$ [m]."""
    return TEX.get(name, name) + (f" [{unit}]" if unit else "")


def _figure(nrows=1, ncols=1, size=(7.0, 4.0), **kw):
    from matplotlib.figure import Figure

    fig = Figure(figsize=size, dpi=DPI, layout="constrained")
    axes = fig.subplots(nrows, ncols, squeeze=False, **kw)
    return fig, axes


def _style(ax, xlabel, ylabel, legend=True):
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    lo, hi = ax.get_ylim()
    mid, scale = 0.5 * (lo + hi), max(1.0, abs(lo), abs(hi))
    if hi - lo < 1e-9 * scale:  # a constant with rounding noise: no "1e-12 + 1" offset axis
        ax.set_ylim(mid - 0.05 * scale, mid + 0.05 * scale)
    ax.ticklabel_format(axis="y", useOffset=False)
    ax.grid(True, alpha=0.35)
    if legend and ax.get_legend_handles_labels()[0]:
        ax.legend(fontsize=8, loc="best")


def _clip_transient(ax, *ys) -> None:
    """Zoom the y axis on the bulk of the signal when a short start-up peak (a few samples)
    would squash the rest into a line; the peak's range is written in the corner."""
    v = np.concatenate([np.ravel(np.asarray(y, float)) for y in ys if len(y)] or [np.zeros(0)])
    v = v[np.isfinite(v)]
    if v.size < 20:
        return
    lo, hi = np.percentile(v, [1.0, 99.0])
    span = hi - lo
    if span > 0 and v.max() - v.min() > 6.0 * span:
        ax.set_ylim(lo - 0.6 * span, hi + 0.6 * span)
        ax.text(
            0.01,
            0.97,
            f"axis zoomed: start-up peak {v.min():.3g} .. {v.max():.3g}",
            transform=ax.transAxes,
            fontsize=7,
            va="top",
            color="0.3",
        )


def _save(fig, out_dir: Path, name: str) -> Path:
    p = out_dir / f"{name}.png"
    fig.savefig(p, dpi=DPI)
    return p


def _waypoints(run: Run):
    if cfg_get(run.cfg, "guidance", "usv.mode") != "waypoints":
        return None
    xs, ys = cfg_get(run.cfg, "guidance", "usv.waypoints_x"), cfg_get(run.cfg, "guidance", "usv.waypoints_y")
    return (xs, ys) if xs and ys else None


def _phase_marks(u: dict):
    """(phase, x, y, z, t) where each UAV phase begins."""
    marks, prev = [], None
    t_u = u["t"]
    for t, ph in u["phases"]:
        if ph != prev and len(t_u):
            i = min(int(np.searchsorted(t_u, t)), len(t_u) - 1)
            marks.append((ph, *u["uav"][i, :3], t))
            prev = ph
    return marks[1:]  # the first is the start


def _phase_groups(u: dict, within_s: float):
    """[(names, x, y, t)]: the phase marks, those that begin within ``within_s`` of the group's first
    sharing one label ("rendezvous, accompany"), so no two labels are printed over each other."""
    groups = []
    for ph, x, y, _, t in _phase_marks(u):
        if groups and t - groups[-1][3] < within_s:
            groups[-1][0].append(ph)
        else:
            groups.append([[ph], x, y, t])
    return groups


def fig5_trajectories(run: Run, out_dir: Path, suffix: str = "") -> list[Path]:
    """Figure 5: (a) 2D top view of the ship, the LVS and the UAV, waypoints marked; (b) 3D with the UAV."""
    out = []
    fig, ax = _figure(size=(7.0, 6.0))
    ax = ax[0, 0]
    if len(run.lvs_all):
        ax.plot(run.lvs_all[:, 0], run.lvs_all[:, 1], "k--", lw=1.0, label="LVS reference", zorder=3)
    ax.plot(run.ship[:, 0], run.ship[:, 1], color="tab:red", lw=1.8, label="USV")
    ax.plot(run.ship[:1, 0], run.ship[:1, 1], "o", color="tab:red", ms=5, label="USV start")
    u = run.uav
    if u is not None and len(u["t"]):
        ax.plot(u["uav"][:, 0], u["uav"][:, 1], color="tab:blue", lw=1.2, label="UAV")
        for names, x, y, t in _phase_groups(u, 2.0):
            ax.plot(x, y, "^", color="tab:blue", ms=5)
            ax.annotate(
                f"{', '.join(names)} ({t:.0f} s)",
                (x, y),
                textcoords="offset points",
                xytext=(5, -10),
                fontsize=7,
                color="tab:blue",
            )
    wp = _waypoints(run)
    if wp:
        ax.plot(wp[0], wp[1], "ks", ms=6, mfc="none", label="waypoints")
        for i, (x, y) in enumerate(zip(*wp)):
            ax.annotate(f"W{i + 1}", (x, y), textcoords="offset points", xytext=(6, 6), fontsize=9)
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_title("Trajectories, top view" + (f" ({run.label})" if run.label else ""))
    _style(ax, "x [m]", "y [m]")
    out.append(_save(fig, out_dir, f"fig5_trajectories{suffix}"))
    if u is not None and len(u["t"]):
        from matplotlib.figure import Figure

        fig = Figure(figsize=(7.0, 6.0), dpi=DPI, layout="constrained")
        ax = fig.add_subplot(projection="3d")
        ax.plot(run.ship[:, 0], run.ship[:, 1], np.zeros(len(run.ship)), color="tab:red", lw=1.4, label="USV")
        if len(u["lva_all"]):
            la = u["lva_all"]
            ax.plot(la[:, 0], la[:, 1], la[:, 2], "k--", lw=0.8, label="LVA reference")
        ax.plot(u["uav"][:, 0], u["uav"][:, 1], u["uav"][:, 2], color="tab:blue", lw=1.2, label="UAV")
        if wp:
            ax.scatter(wp[0], wp[1], np.zeros(len(wp[0])), marker="s", color="k", label="waypoints")
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        ax.set_zlabel("z [m]")
        ax.set_title("Trajectories, 3D" + (f" ({run.label})" if run.label else ""))
        ax.legend(fontsize=8)
        out.append(_save(fig, out_dir, f"fig5b_trajectories_3d{suffix}"))
    return out


def fig6_errors(run: Run, out_dir: Path, suffix: str = "") -> list[Path]:
    """Figure 6: z_se, psi_e of the ship; x_ae, y_ae, z_ae, psi_ae of the UAV if present."""
    u = run.uav if run.uav is not None and len(run.uav["t"]) else None
    panels = [
        (run.t, run.z_se, _lab("z_se", "m"), "tab:red"),
        (run.t, np.degrees(run.psi_e), _lab("psi_e", "deg"), "tab:red"),
    ]
    if u is not None:
        e = u["uav"][:, :3] - u["lva"][:, :3]
        psi_ae = np.degrees(M.wrap(u["uav"][:, 5] - u["psi_ref"]))
        panels += [
            (u["t"], e[:, 0], _lab("x_ae", "m"), "tab:blue"),
            (u["t"], e[:, 1], _lab("y_ae", "m"), "tab:blue"),
            (u["t"], e[:, 2], _lab("z_ae", "m"), "tab:blue"),
            (u["t"], psi_ae, _lab("psi_ae", "deg"), "tab:blue"),
        ]
    nrows = len(panels) // 2
    fig, axes = _figure(nrows, 2, size=(9.0, 2.3 * nrows + 0.6), sharex=True)
    for i, (ax, (t, y, lab, c)) in enumerate(zip(axes.flat, panels)):
        ax.plot(t, y, color=c, lw=1.1, label=lab.split(" [")[0])
        if i >= 2:  # UAV panels: where each phase begins
            for _ph, *_, tp in _phase_marks(u):
                ax.axvline(tp, color="0.5", ls=":", lw=0.8)
        _style(ax, "t [s]" if i >= len(panels) - 2 else "", lab)
    if u is not None:
        # labels closer than 4 % of the time axis would touch (rotated, 7 pt): they share one
        span = float(u["t"][-1] - u["t"][0]) if len(u["t"]) > 1 else 1.0
        for names, *_, tp in _phase_groups(u, 0.04 * span):
            axes[1, 0].annotate(
                ", ".join(names),
                (tp, 1.0),
                xycoords=("data", "axes fraction"),
                fontsize=7,
                rotation=90,
                va="top",
                ha="right",
                color="0.35",
            )
    fig.suptitle("Tracking errors" + (f" ({run.label})" if run.label else ""))
    return [_save(fig, out_dir, f"fig6_errors{suffix}")]


def _pre_post(ax, t_raw, raw, t, cmd, ylabel, raw_label, post_label):
    if len(t_raw):
        ax.plot(t_raw, raw, color="tab:blue", lw=1.0, label=raw_label)
    if len(t):
        ax.plot(t, cmd, color="tab:red", lw=1.0, drawstyle="steps-post", label=post_label)
    _clip_transient(ax, raw, cmd)
    _style(ax, "t [s]", ylabel)


ZOOM_S = 40.0  # the zoomed panels' window [s]: a few tens of the quantizer's steps


def _busiest_window(t, cmd, width: float) -> tuple[float, float]:
    """[t0, t0 + width] holding the most changes of the delivered command ``cmd`` (where its
    staircase is densest), the run's start when it never changes."""
    t = np.asarray(t, float)
    if len(t) < 2:
        return (0.0, width)
    if t[-1] - t[0] <= width:  # a run shorter than the window: all of it
        return float(t[0]), float(t[-1])
    changes = np.concatenate([[0], np.cumsum(np.diff(np.asarray(cmd, float)) != 0)])
    ends = np.searchsorted(t, t + width, side="right") - 1
    i = int(np.argmax(changes[ends] - changes))
    t0 = min(float(t[i]), float(t[-1]) - width)  # (the window inside the run)
    return t0, t0 + width


def _input_rows(axes, t_raw, cmd_raw, t, cmd, labels, topic: str) -> None:
    """One row per input: the whole run before (blue) and after (red) the link, and beside it the
    40 s where its delivered staircase changes most (shaded on the left), where the levels can be read."""
    t_raw, t = np.asarray(t_raw, float), np.asarray(t, float)
    for i, lab in enumerate(labels):
        raw = cmd_raw[:, i] if len(t_raw) else []
        sent = cmd[:, i] if len(t) else []
        _pre_post(
            axes[i, 0], t_raw, raw, t, sent, lab, f"pre-quantization ({topic}_raw)", f"post-quantization ({topic})"
        )
        if i and axes[i, 0].get_legend():  # one legend, on the first row
            axes[i, 0].get_legend().remove()
        t0, t1 = _busiest_window(t, sent, ZOOM_S)
        z = axes[i, 1]
        if len(t_raw):
            sel = (t_raw >= t0) & (t_raw <= t1)
            z.plot(t_raw[sel], np.asarray(raw)[sel], color="tab:blue", lw=1.0)
        if len(t):
            sel = (t >= t0) & (t <= t1)
            z.plot(t[sel], np.asarray(sent)[sel], color="tab:red", lw=1.2, drawstyle="steps-post")
        z.set_xlim(t0, t1)
        z.set_title(f"{t0:.0f} to {t1:.0f} s", fontsize=8)
        _style(z, "t [s]" if i == len(labels) - 1 else "", "", legend=False)
        axes[i, 0].axvspan(t0, t1, color="0.85", zorder=0)
        if i < len(labels) - 1:
            axes[i, 0].set_xlabel("")


def fig7_usv_inputs(run: Run, out_dir: Path, suffix: str = "") -> list[Path]:
    """Figure 7: tau_u, tau_r before (blue, /usv/cmd_raw) and after (red, /usv/cmd) the link, each
    beside its 40 s of most changes."""
    fig, axes = _figure(2, 2, size=(10.0, 5.5), gridspec_kw={"width_ratios": [2.2, 1.0]})
    _input_rows(axes, run.t_raw, run.cmd_raw, run.t, run.cmd, (_lab("tau_u", "N"), _lab("tau_r", "N m")), "/usv/cmd")
    fig.suptitle("USV control inputs" + (f" ({run.label})" if run.label else ""))
    return [_save(fig, out_dir, f"fig7_usv_inputs{suffix}")]


def fig8_uav_inputs(run: Run, out_dir: Path, suffix: str = "") -> list[Path]:
    """Figure 8: the UAV's F_f, tau_phi, tau_theta, tau_psi before and after the link, each beside its
    40 s of most changes."""
    u = run.uav
    fig, axes = _figure(4, 2, size=(10.0, 9.0), gridspec_kw={"width_ratios": [2.2, 1.0]})
    labels = [_lab(*UAV_CHANNEL_LABEL[ch]) for ch in M.UAV_CHANNELS]
    _input_rows(axes, u["t_raw"], u["cmd_raw"], u["t"], u["cmd"], labels, "/uav/cmd")
    fig.suptitle("UAV control inputs" + (f" ({run.label})" if run.label else ""))
    return [_save(fig, out_dir, f"fig8_uav_inputs{suffix}")]


def ordered(sel: dict) -> list:
    """(scheme, run) of the schemes in ``sel`` that have samples, in ``schemes.in_order``."""
    return [(s, sel[s]) for s in in_order(sel) if len(sel[s].t)]


def color_of(s: str, i: int = 0) -> str:
    """Scheme ``s``'s colour: its file's, or the i-th of the figure's cycle where it has none."""
    return display(s).color or f"C{i % 10}"


def check_scheme_colors(names) -> None:
    """ValueError naming the scheme and its file when a colour is not one matplotlib knows (before a run
    starts, not at its report)."""
    from matplotlib.colors import is_color_like

    for s in names:
        d = display(s)
        if d.color is not None and not is_color_like(d.color):
            raise ValueError(
                f"{d.path}: scheme.color = {d.color!r} is not a matplotlib colour (e.g. tab:red, #1f77b4, C3)"
            )


def _scheme_style(s: str, i: int) -> dict:
    """matplotlib keywords of scheme ``s`` (its file's colour and line; the i-th colour of the cycle
    where it has none)."""
    d = display(s)
    return {"color": color_of(s, i), "ls": d.line[0], "lw": d.line[1], "label": d.title}


def fig9_comparison_trajectories(sel: dict, out_dir: Path) -> list[Path]:
    fig, ax = _figure(size=(7.0, 6.0))
    ax = ax[0, 0]
    runs = ordered(sel)
    ref = runs[0][1]
    if len(ref.lvs_all):
        ax.plot(ref.lvs_all[:, 0], ref.lvs_all[:, 1], "k--", lw=0.9, label="reference (LVS)", zorder=3)
    for i, (s, r) in enumerate(runs):
        ax.plot(r.ship[:, 0], r.ship[:, 1], **_scheme_style(s, i))
    ax.plot(ref.ship[:1, 0], ref.ship[:1, 1], "ko", ms=4, label="start")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_title(f"USV trajectories under the {len(runs)} schemes")
    _style(ax, "x [m]", "y [m]")
    return [_save(fig, out_dir, "fig9_comparison_trajectories")]


def fig10_comparison_errors(sel: dict, out_dir: Path) -> list[Path]:
    fig, axes = _figure(2, 1, size=(8.0, 5.5), sharex=True)
    runs = ordered(sel)
    for i, (s, r) in enumerate(runs):
        st = _scheme_style(s, i)
        st["lw"] *= 0.6
        axes[0, 0].plot(r.t, r.z_se, **st)
        axes[1, 0].plot(r.t, np.degrees(r.psi_e), **st)
    _style(axes[0, 0], "", _lab("z_se", "m"))
    _style(axes[1, 0], "t [s]", _lab("psi_e", "deg"))
    fig.suptitle(f"Position and heading errors under the {len(runs)} schemes")
    return [_save(fig, out_dir, "fig10_comparison_errors")]


def fig11_comparison_inputs(sel: dict, out_dir: Path) -> list[Path]:
    fig, axes = _figure(2, 1, size=(8.0, 5.5), sharex=True)
    runs = ordered(sel)
    for j, (s, r) in enumerate(runs):
        st = _scheme_style(s, j)
        st["lw"] *= 0.6
        for i in range(2):
            axes[i, 0].plot(r.t, r.cmd[:, i], drawstyle="steps-post", alpha=0.9, **st)
    for i in range(2):
        _clip_transient(axes[i, 0], *[r.cmd[:, i] for _, r in runs])
    _style(axes[0, 0], "", _lab("tau_u", "N"))
    _style(axes[1, 0], "t [s]", _lab("tau_r", "N m"))
    fig.suptitle(f"Delivered control inputs (/usv/cmd) under the {len(runs)} schemes")
    return [_save(fig, out_dir, "fig11_comparison_inputs")]


def change_intervals(t: np.ndarray, tau: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(t_k, t_k - t_prev) for each change of the delivered value after the first, with the
    convention of metrics.transmissions (a first non-zero value is a change)."""
    tau = np.asarray(tau, float)
    if tau.size == 0:
        return np.zeros(0), np.zeros(0)
    tc = np.asarray(t)[np.flatnonzero(np.diff(np.concatenate([[0.0], tau])))]
    return tc[1:], np.diff(tc)


def fig12_intervals(sel: dict, out_dir: Path) -> list[Path]:
    """Figure 12: time since the previous transmission at each transmission, proposed vs [41]."""
    fig, axes = _figure(2, 1, size=(8.0, 5.5), sharex=True)
    for i, lab in enumerate(("tau_u", "tau_r")):
        ax = axes[i, 0]
        for s, mk in (("static_trigger", "s"), ("proposed", "o")):
            r = sel.get(s)
            if r is None or not len(r.t):
                continue
            tk, dt = change_intervals(r.t, r.cmd[:, i])
            n = M.transmissions(r.cmd[:, i])
            color = display(s).color or ("C0" if s == "static_trigger" else "C1")
            ax.vlines(tk, 0.0, dt, color=color, lw=0.8, alpha=0.6)
            ax.plot(tk, dt, mk, color=color, ms=3.5, mfc="none", label=f"{display(s).title} ({n} transmissions)")
        ax.set_ylim(bottom=0.0)
        ax.set_title(f"{_lab(lab)}: intervals between transmissions", fontsize=10)
        _style(ax, "t [s]" if i == 1 else "", "interval [s]")
    fig.suptitle("Quantization intervals (proposed) and triggering intervals ([41])")
    return [_save(fig, out_dir, "fig12_intervals")]


# ----------------------------------------------------------------------------- report
