"""usvuav-report on hand-made run folders: the numbers, the figures, the claims.

Each bag is written by hand with rosbags (MCAP, Jazzy typestore) with signals whose
eq (60) indexes are known in closed form: the ship sits d metres straight behind its
LVS with a constant heading offset, so z_se = d and psi_e = the offset; the delivered
commands are step sequences, so MCI, MVC and the transmissions are sums of a few terms.
"""

import json
import math
from pathlib import Path

import numpy as np
import pytest
import yaml

from usvuav_msgs_py.schemes import PAPER_SCHEMES
from usvuav_sim.analysis import claims as CL
from usvuav_sim.analysis import figures as F
from usvuav_sim.analysis import loading, paper
from usvuav_sim.analysis import metric_table as MT
from usvuav_sim.analysis import report as R

N = 101  # steps 0..100 at 0.1 s
DT_NS = 100_000_000


def steps(seq):
    """Per-step values of [(k_start, value), ...]."""
    out = np.zeros(N)
    for k0, v in seq:
        out[k0:] = v
    return out


class BagMaker:
    def __init__(self, path: Path):
        from rosbags.rosbag2 import StoragePlugin, Writer
        from rosbags.typesys import Stores, get_typestore

        self.store = get_typestore(Stores.ROS2_JAZZY)
        self.T = self.store.types
        self.w = Writer(path, version=9, storage_plugin=StoragePlugin.MCAP)
        self.w.open()
        self.conns = {}

    def header(self, t_ns, frame="map"):
        T = self.T
        return T["std_msgs/msg/Header"](
            stamp=T["builtin_interfaces/msg/Time"](sec=t_ns // 10**9, nanosec=t_ns % 10**9), frame_id=frame
        )

    def write(self, topic, msgtype, t_ns, msg):
        if topic not in self.conns:
            self.conns[topic] = self.w.add_connection(topic, msgtype, typestore=self.store)
        self.w.write(self.conns[topic], t_ns, self.store.serialize_cdr(msg, msgtype))

    def pose(self, topic, t_ns, x, y, z, phi, theta, psi):
        from usvuav_msgs_py.frames import euler_to_quaternion

        T = self.T
        qx, qy, qz, qw = euler_to_quaternion(phi, theta, psi)
        msg = T["geometry_msgs/msg/PoseStamped"](
            header=self.header(t_ns),
            pose=T["geometry_msgs/msg/Pose"](
                position=T["geometry_msgs/msg/Point"](x=float(x), y=float(y), z=float(z)),
                orientation=T["geometry_msgs/msg/Quaternion"](x=qx, y=qy, z=qz, w=qw),
            ),
        )
        self.write(topic, "geometry_msgs/msg/PoseStamped", t_ns, msg)

    def wrench(self, topic, t_ns, fx=0.0, fz=0.0, tx=0.0, ty=0.0, tz=0.0):
        T = self.T
        V = T["geometry_msgs/msg/Vector3"]
        msg = T["geometry_msgs/msg/WrenchStamped"](
            header=self.header(t_ns, "base_link"),
            wrench=T["geometry_msgs/msg/Wrench"](
                force=V(x=float(fx), y=0.0, z=float(fz)), torque=V(x=float(tx), y=float(ty), z=float(tz))
            ),
        )
        self.write(topic, "geometry_msgs/msg/WrenchStamped", t_ns, msg)

    def diag(self, topic, t_ns, name, values: dict):
        T = self.T
        st = T["diagnostic_msgs/msg/DiagnosticStatus"](
            level=0,
            name=name,
            message="",
            hardware_id="",
            values=[T["diagnostic_msgs/msg/KeyValue"](key=k, value=str(v)) for k, v in values.items()],
        )
        self.write(
            topic,
            "diagnostic_msgs/msg/DiagnosticArray",
            t_ns,
            T["diagnostic_msgs/msg/DiagnosticArray"](header=self.header(t_ns, ""), status=[st]),
        )

    def close(self):
        self.w.close()


def write_run(run_dir: Path, d, psi_e_rad, tau_u, tau_r, uav=False, params=None, metrics=None) -> Path:
    """A run folder: the ship d[k] m behind the LVS (straight line along +x at y = 2000 m),
    heading psi_e_rad, delivered commands tau_u, tau_r per step; with ``uav`` a UAV offset
    (1, -2, 0.5) m from its LVA with a yaw of 0.2 rad and known commands."""
    run_dir.mkdir(parents=True)
    b = BagMaker(run_dir / "bag")
    try:
        for k in range(N):
            t = k * DT_NS
            x_l = 10.0 + 0.6 * k
            b.pose("/usv/reference/pose", t, x_l, 2000.0, 0.0, 0.0, 0.0, 0.0)
            b.pose("/usv/pose", t, x_l - d[k], 2000.0, 0.0, 0.0, 0.0, psi_e_rad)
            b.wrench("/usv/cmd_raw", t, fx=tau_u[k] + 37.0 * math.sin(k), tz=tau_r[k] * 1.1)  # not in the metrics
            b.wrench("/usv/cmd", t, fx=tau_u[k], tz=tau_r[k])
            status = {"progress": k / (N - 1), "finished": k == N - 1}
            if uav:
                status["phase"] = "accompany" if k < 30 or k >= 70 else "separate"
                b.pose("/uav/reference/pose", t, x_l, 2000.0, 30.0, 0.0, 0.0, 0.0)
                b.pose("/uav/pose", t, x_l + 1.0, 1998.0, 30.5, 0.01, -0.02, 0.2)
                b.wrench("/uav/cmd_raw", t, fz=19.62 + 0.3 * math.sin(0.2 * k), tx=0.1 * (k >= 50) + 0.01)
                b.wrench("/uav/cmd", t, fz=19.62, tx=0.1 * (k >= 50))
            b.diag("/guidance/status", t, "guidance", status)
            if k % 50 == 0:
                b.diag("/diagnostics", t, "plant", {"lost_commands": 0})
    finally:
        b.close()
    if params is not None:
        (run_dir / "params.yaml").write_text(
            yaml.safe_dump({n: {"ros__parameters": p} for n, p in params.items()}, sort_keys=False)
        )
    if metrics is not None:
        (run_dir / "metrics.json").write_text(json.dumps(metrics, indent=2))
    return run_dir


PARAMS = {
    "plant": {"uav_enabled": True, "usv.completion_radius_m": 25.0},
    "guidance": {
        "usv.mode": "waypoints",
        "usv.waypoints_x": [10.0, 40.0, 70.0],
        "usv.waypoints_y": [2000.0, 2000.0, 2000.0],
    },
    "uav_controller": {"psi_los_distance_m": 50.0},
    "quantizer_channel": {"tau_u.mode": "hysteresis", "tau_r.mode": "hysteresis"},
}

# single run, by hand: z_se = 5 + 0.01 k -> mean 5.5 m; psi_e = 0.1 rad
SINGLE = dict(
    d=5.0 + 0.01 * np.arange(N),
    psi_e_rad=0.1,
    tau_u=steps([(0, 1000.0), (30, 2000.0), (60, 1500.0)]),
    tau_r=steps([(10, 1.0e5)]),
)
SINGLE_EXPECTED = {
    "mae_z_se_m": 5.5,
    "mae_psi_e_deg": math.degrees(0.1),
    "mci_tau_u": (30 * 1000 + 30 * 2000 + 41 * 1500) / 101,  # = 1500
    "mci_tau_r": 91 * 1.0e5 / 101,
    "mvc_tau_u": (1000 + 500) / 100,
    "mvc_tau_r": 1.0e5 / 100,
    "transmissions_tau_u": 3,  # the first non-zero value counts as one
    "transmissions_tau_r": 1,
}
UAV_EXPECTED = {
    "mae_x_ae_m": 1.0,
    "mae_y_ae_m": 2.0,
    "mae_z_ae_m": 0.5,
    "mae_psi_ae_deg": math.degrees(0.2),  # 2.2 m from the LVA < 50 m: psi_ref = psi_al = 0
    "mci_f_f": 19.62,
    "mvc_f_f": 0.0,
    "transmissions_f_f": 1,
    "mci_tau_phi": 51 * 0.1 / 101,
    "mvc_tau_phi": 0.1 / 100,
    "transmissions_tau_phi": 1,
    "transmissions_tau_theta": 0,
    "transmissions_tau_psi": 0,
}


def md_table_rows(text: str, first_cells: tuple) -> list:
    """Cells of the Markdown table rows starting with ``first_cells``."""
    out = []
    for line in text.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if tuple(cells[: len(first_cells)]) == first_cells:
            out.append(cells)
    return out


def value_of(text: str, quantity: str) -> float:
    rows = md_table_rows(text, (quantity,))
    assert rows, f"no row {quantity!r} in the report"
    return float(rows[0][1].split()[0])


def section(text: str, heading_start: str) -> str:
    start = text.index(heading_start)
    end = text.find("\n### ", start + 1)
    end2 = text.find("\n## ", start + 1)
    ends = [e for e in (end, end2) if e != -1]
    return text[start : min(ends) if ends else len(text)]


def test_single_run_numbers_and_figures(tmp_path):
    run = write_run(tmp_path / "run1", **SINGLE, uav=True, params=PARAMS)
    rep = R.write_report([run], tmp_path / "out")
    text = rep.read_text()

    loaded = loading.load_run(run)
    for k, v in SINGLE_EXPECTED.items():
        assert loaded.usv[k] == pytest.approx(v, rel=1e-9), k
    for k, v in UAV_EXPECTED.items():
        assert loaded.metrics["uav"][k] == pytest.approx(v, rel=1e-9, abs=1e-12), k
    assert loaded.metrics["uav"]["phase_times_s"] == pytest.approx(
        {"accompany": 0.0, "separate": 3.0, "accompany_again": 7.0}
    )
    assert loaded.scheme == "proposed"  # from the link mode in params.yaml

    # the same numbers as printed (5 significant digits)
    assert value_of(text, "MAE z_se (m)") == pytest.approx(5.5, rel=1e-4)
    assert value_of(text, "MAE psi_e vs psi_sd, eq 30 (deg)") == pytest.approx(math.degrees(0.1), rel=1e-4)
    assert value_of(text, "MCI tau_u (N)") == pytest.approx(1500.0, rel=1e-4)
    assert value_of(text, "MCI tau_r (N m)") == pytest.approx(91e5 / 101, rel=1e-4)
    assert value_of(text, "MVC tau_u (N)") == pytest.approx(15.0, rel=1e-4)
    assert value_of(text, "MVC tau_r (N m)") == pytest.approx(1000.0, rel=1e-4)
    assert value_of(text, "transmissions tau_u") == 3
    assert value_of(text, "transmissions tau_r") == 1
    assert value_of(text, "UAV MAE x_ae (m)") == pytest.approx(1.0, rel=1e-4)
    assert value_of(text, "UAV MAE psi_ae (deg)") == pytest.approx(math.degrees(0.2), rel=1e-4)
    assert md_table_rows(text, ("separate",))[0][1] == "3"
    for line in ("- scenario:", "- seed:", "- steps: 101", "- sim time: 10 s"):
        assert line in text

    # a waypoint path is not the Section 5.2 comparison: no Table 1, no claims
    assert "## Table 1" not in text and "### (a)" not in text and "Claims of Section 5.2" not in text

    names = ["fig5_trajectories", "fig5b_trajectories_3d", "fig6_errors", "fig7_usv_inputs", "fig8_uav_inputs"]
    for name in names:
        png = rep.parent / f"{name}.png"
        assert png.is_file() and png.stat().st_size > 5000, name
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        assert f"]({name}.png)" in text
    assert not list(rep.parent.glob("fig9*")) and not list(rep.parent.glob("fig12*"))


def test_bag_folder_alone(tmp_path):
    """A bare bag: what the bag gives (eq 60 on the aligned samples), no path completion."""
    run = write_run(tmp_path / "run1", **SINGLE, uav=True)
    rep = R.write_report([run / "bag"], tmp_path / "out")
    text = rep.read_text()
    loaded = loading.load_run(run / "bag")
    for k, v in SINGLE_EXPECTED.items():
        assert loaded.usv[k] == pytest.approx(v, rel=1e-9), k
    assert "path_completed" not in loaded.usv and "path completed" not in text
    assert loaded.metrics["uav"]["mae_psi_ae_deg"] == pytest.approx(math.degrees(0.2))  # against psi_al
    assert "no psi_los_distance_m" in text
    assert value_of(text, "MVC tau_u (N)") == pytest.approx(15.0, rel=1e-4)
    assert loaded.scheme is None and "## Table 1" not in text
    assert (rep.parent / "fig7_usv_inputs.png").stat().st_size > 5000


def test_not_a_run(tmp_path):
    with pytest.raises(FileNotFoundError):
        loading.load_run(tmp_path)


def test_change_intervals():
    t = np.arange(N) * 0.1
    tk, dt = F.change_intervals(t, SINGLE["tau_u"])
    assert tk == pytest.approx([3.0, 6.0]) and dt == pytest.approx([3.0, 3.0])


# the comparison set: (d [m], psi_e [deg], tau_u per step, tau_r per step, hand-computed usv block)
K = np.arange(N)
SET = {
    "proposed": (
        6.0,
        3.0,
        steps([(0, 1000.0), (50, 1150.0)]),
        steps([(0, 2.5e5)]),
        {
            "mci_tau_u": (50 * 1000 + 51 * 1150) / 101,
            "mvc_tau_u": 150 / 100,
            "transmissions_tau_u": 2,
            "mci_tau_r": 2.5e5,
            "mvc_tau_r": 0.0,
            "transmissions_tau_r": 1,
        },
    ),
    "static_trigger": (
        8.0,
        4.0,
        steps([(0, 1000.0), (20, 1500.0), (40, 1000.0), (60, 1500.0), (80, 1000.0)]),
        steps([(0, 1e5), (30, 2e5), (60, 1e5)]),
        {
            "mci_tau_u": (20 * 1000 + 20 * 1500 + 20 * 1000 + 20 * 1500 + 21 * 1000) / 101,
            "mvc_tau_u": 4 * 500 / 100,
            "transmissions_tau_u": 5,
            "mci_tau_r": (30 * 1e5 + 30 * 2e5 + 41 * 1e5) / 101,
            "mvc_tau_r": 2 * 1e5 / 100,
            "transmissions_tau_r": 3,
        },
    ),
    "adaptive_fuzzy": (
        2.0,
        2.0,
        1000.0 + 2.0 * K,
        1e5 + 1e3 * K,
        {
            "mci_tau_u": 1100.0,
            "mvc_tau_u": 2.0,
            "transmissions_tau_u": 101,
            "mci_tau_r": 1.5e5,
            "mvc_tau_r": 1e3,
            "transmissions_tau_r": 101,
        },
    ),
}


def write_set(root: Path) -> list:
    dirs = []
    for s, (d, psi_deg, tu, tr, usv) in SET.items():
        usv = dict(
            usv,
            mae_z_se_m=d,
            mae_psi_e_deg=psi_deg,
            transmission_fraction_tau_u=usv["transmissions_tau_u"] / N,
            transmission_fraction_tau_r=usv["transmissions_tau_r"] / N,
            lost_commands=0,
            end_distance_m=d,
            path_completed=True,
        )
        metrics = {
            "scenario": "synthetic",
            "scheme": s,
            "seed": 1,
            "steps": N,
            "sim_time_s": 10.0,
            "wall_time_s": 0.1,
            "aborted": False,
            "reason": "",
            "usv": usv,
        }
        dirs.append(
            write_run(
                root / f"run_{s}",
                np.full(N, d),
                math.radians(psi_deg),
                tu,
                tr,
                metrics=metrics,
                params={"guidance": {"usv.mode": "yaw_rate_profile"}},
            )
        )  # the comparison's reference
    return dirs


def test_comparison_set_table_claims_figures(tmp_path, capsys):
    dirs = write_set(tmp_path)
    out = tmp_path / "cmp"
    R.main([str(p) for p in dirs] + ["--out", str(out), "--no-run-figures"])
    assert str(out / "report.md") in capsys.readouterr().out
    text = (out / "report.md").read_text()
    assert "disagree" not in text  # metrics.json (by hand) = the bag through metrics.py

    # Table 1: ours beside the paper's for each scheme
    expect = {
        ("MAE", "z_se (m)"): (6.0, 8.0, 2.0),
        ("MAE", "psi_e vs psi_sd, eq 30 (deg)"): (3.0, 4.0, 2.0),
        ("MCI", "tau_u (N)"): (108650 / 101, 121000 / 101, 1100.0),
        ("MCI", "tau_r (N m)"): (2.5e5, 131e5 / 101, 1.5e5),
        ("MVC", "tau_u (N)"): (1.5, 20.0, 2.0),
        ("MVC", "tau_r (N m)"): (0.0, 2000.0, 1000.0),
    }
    for (idx, item), ours in expect.items():
        row = md_table_rows(text, (idx, item))
        assert len(row) == 3, (idx, item)  # Table 1 over the whole run, over the settled part, the ratios
        cells = row[0]
        key = next(k for i, it, k, _ in MT.TABLE1_ROWS if (i, it) == (idx, item))
        for j, s in enumerate(PAPER_SCHEMES):
            assert float(cells[2 + 2 * j]) == pytest.approx(ours[j], rel=1e-4, abs=1e-12), (item, s)
            assert float(cells[3 + 2 * j]) == pytest.approx(paper.PAPER_TABLE1[s][key]), (item, s)
    tx_u = md_table_rows(text, ("transmissions", "tau_u"))[0]
    assert [int(c.split()[0]) for c in tx_u[2::2]] == [2, 5, 101]
    tx_r = md_table_rows(text, ("transmissions", "tau_r"))[0]
    assert [int(c.split()[0]) for c in tx_r[2::2]] == [1, 3, 101]

    # the claims as constructed
    verdicts = {c.letter: c.verdict for c in CL.claims(R.table1([loading.load_run(p) for p in dirs]))}
    assert verdicts == {
        "a": "holds",
        "b": "does not hold",
        "c": "holds",
        "d": "holds",
        "e": "holds",
        "f": "does not hold",
    }
    f = section(text, "### (f)")
    assert "these runs: **does not hold**" in f and "proposed 3 deg > [42] 2 deg" in f
    assert "paper: **holds**" in f and "1.6166 deg < [42] 2.5223 deg" in f
    b = section(text, "### (b)")
    assert "these runs: **does not hold**" in b and "proposed 2.5e+05 N m > [41] 1.297e+05 N m" in b
    assert "these runs: **holds**" in section(text, "### (a)")
    assert "proposed 2 < [42] 101" in section(text, "### (d)")

    for name in (
        "fig9_comparison_trajectories",
        "fig10_comparison_errors",
        "fig11_comparison_inputs",
        "fig12_intervals",
    ):
        png = out / f"{name}.png"
        assert png.is_file() and png.stat().st_size > 5000, name
        assert f"]({name}.png)" in text
    assert not list(out.glob("fig5*"))  # --no-run-figures


def test_worse_proposed_and_missing_scheme():
    """Claims from values alone: ties and larger values do not hold; a missing scheme cannot be judged."""
    vals = {
        "proposed": {"mae_z_se_m": 3.0, "mae_psi_e_deg": 1.0},
        "static_trigger": {"mae_z_se_m": 3.0, "mae_psi_e_deg": 2.0},
    }
    cs = {c.letter: c for c in CL.claims(vals)}
    assert cs["a"].verdict == "does not hold" and "proposed 3 m = [41] 3 m" in cs["a"].ours
    assert cs["f"].verdict == "cannot be judged" and "no [42] number" in cs["f"].ours


def test_the_zoom_window_is_where_the_staircase_changes_most():
    from usvuav_sim.analysis.figures import _busiest_window, _phase_groups

    t = np.arange(0.0, 300.0, 0.1)
    cmd = np.zeros_like(t)
    cmd[(t > 100) & (t < 140)] = np.sign(np.sin(t[(t > 100) & (t < 140)] * 3.0))  # a burst of changes
    t0, t1 = _busiest_window(t, cmd, 40.0)
    assert t1 - t0 == pytest.approx(40.0) and 90.0 <= t0 <= 101.0
    assert _busiest_window(t, np.ones_like(t), 40.0) == (0.0, 40.0)  # never changes: the start
    assert _busiest_window(t[:200], cmd[:200], 40.0) == (0.0, pytest.approx(19.9))  # shorter: all of it
    t0, t1 = _busiest_window(t, np.r_[np.zeros(len(t) - 5), [1, 0, 1, 0, 1]], 40.0)
    assert t1 == pytest.approx(t[-1]) and t1 - t0 == pytest.approx(40.0)  # a burst at the end: inside the run
    # phases that begin close together share one label
    u = {
        "t": t,
        "uav": np.zeros((len(t), 6)),
        "phases": [(0.0, "accompany"), (50.0, "separate"), (200.0, "rendezvous"), (200.1, "accompany")],
    }
    assert [g[0] for g in _phase_groups(u, 2.0)] == [["separate"], ["rendezvous", "accompany"]]


def test_the_launchers_metrics_and_report_read_the_bag_once(tmp_path, monkeypatch):
    """read_run_data keeps the last bag read: compute_metrics and then the report (load_run) of the
    same run read its files once; a bag whose files changed is read again."""
    from usvuav_sim.analysis import runs as R

    reads = []
    monkeypatch.setattr(R.bagio, "read_bag", lambda bag, decoded=True: reads.append(bag) or {})
    monkeypatch.setattr(R, "_last_read", (None, None))
    bag = tmp_path / "bag"
    bag.mkdir()
    (bag / "run_0.mcap").write_bytes(b"x")
    assert R.read_run_data(bag) is None and R.read_run_data(bag) is None and len(reads) == 1
    (bag / "run_0.mcap").write_bytes(b"xy")
    R.read_run_data(bag)
    assert len(reads) == 2


def test_a_stamp_the_bag_holds_twice_counts_once():
    """The free run's start sends its t = 0 state and first references again until the first commands
    are in: a copy (same stamp, same values) is taken once, or the copies weigh t = 0 in the MAE. A
    message that differs is kept, in the bag's order, and so is the guidance status's first copy."""
    from usvuav_sim.analysis.runs import _series_without_copies, _without_copies

    stamps = np.array([0, 0, 0, 50, 100, 100, 20])
    values = np.array([[1.0], [1.0], [1.0], [2.0], [3.0], [9.0], [4.0]])
    t, v = _series_without_copies(stamps, values)
    assert t.tolist() == [0, 50, 100, 100, 20] and v.ravel().tolist() == [1.0, 2.0, 3.0, 9.0, 4.0]
    assert not t.flags.writeable and not v.flags.writeable
    status = [(0, {"step": "0"}), (100, {"step": "1"}), (0, {"step": "0"}), (100, {"step": "1"}), (200, {"step": "2"})]
    assert _without_copies(status) == [(0, {"step": "0"}), (100, {"step": "1"}), (200, {"step": "2"})]
