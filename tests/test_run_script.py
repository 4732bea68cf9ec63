"""End to end: scripts/run.sh starts five processes, records a bag, writes metrics.json."""

import json
import os
import subprocess

import numpy as np
import pytest
from conftest import ROOT, free_domain_id

pytestmark = pytest.mark.slow

RUN = str(ROOT / "scripts" / "run.sh")
LOOP_TOPICS = [
    "/clock",
    "/usv/pose",
    "/usv/twist",
    "/usv/reference/pose",
    "/usv/reference/twist",
    "/usv/cmd_raw",
    "/usv/cmd",
    "/guidance/status",
]


def run_sh(*args, domain_offset=0, timeout=300):
    env = dict(os.environ, ROS_DOMAIN_ID=str(free_domain_id(domain_offset)), ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")
    return subprocess.run([RUN, *args], env=env, capture_output=True, text=True, timeout=timeout)


@pytest.fixture(scope="module")
def short_runs(tmp_path_factory):
    base = tmp_path_factory.mktemp("runs")
    out = []
    for i in range(2):
        d = base / f"run{i}"
        report = () if i == 0 else ("--no-report",)  # (the second: the same metrics without the report)
        p = run_sh("--scenario", "ship_short", "--out", str(d), "--seed", "7", "--quiet", *report, domain_offset=i)
        assert p.returncode == 0, p.stderr[-3000:]
        out.append(d)
    return out


def load_metrics(d):
    return json.loads((d / "metrics.json").read_text())


def test_short_run_completes_and_reports(short_runs):
    m = load_metrics(short_runs[0])
    assert m["scenario"] == "ship_short" and m["seed"] == 7 and not m["aborted"]
    u = m["usv"]
    assert u["path_completed"] and u["lost_commands"] == 0
    for key in (
        "mae_z_se_m",
        "mae_psi_e_deg",
        "mci_tau_u",
        "mci_tau_r",
        "mvc_tau_u",
        "mvc_tau_r",
        "transmissions_tau_u",
        "transmissions_tau_r",
    ):
        assert np.isfinite(u[key])
    assert m["steps"] == round(m["sim_time_s"] / 0.1) + 1
    report = short_runs[0] / "report"
    from usvuav_sim.analysis.tables import fmt

    assert f"| {fmt(u['mae_z_se_m'])} |" in (report / "report.md").read_text()
    assert all((report / f).stat().st_size > 1000 for f in ("fig5_trajectories.png", "fig6_errors.png"))
    assert not (short_runs[1] / "report").exists()  # --no-report


def test_same_seed_same_metrics(short_runs):
    a, b = (load_metrics(d) for d in short_runs)
    a.pop("wall_time_s"), b.pop("wall_time_s")
    assert a == b


def test_bag_has_every_loop_topic_once_per_step_in_order(short_runs):
    from usvuav_sim.bag import reader as bagio

    d = short_runs[0]
    steps = load_metrics(d)["steps"]
    data = bagio.read_bag(d / "bag")
    for topic in LOOP_TOPICS:
        msgs = data[topic]
        if topic == "/clock":
            stamps = [m.clock.sec * 10**9 + m.clock.nanosec for _, m in msgs]
        else:
            stamps = [bagio.stamp_ns(m) for _, m in msgs]
        # the guidance publishes one step ahead: it may hold one reference more
        extra = 1 if topic.startswith(("/usv/reference", "/guidance")) else 0
        assert steps <= len(msgs) <= steps + extra, topic
        assert stamps[:steps] == [k * 100_000_000 for k in range(steps)], topic
        log_times = [t for t, _ in msgs]
        assert log_times == stamps, f"{topic}: log time must be the sim-time stamp"


def test_bag_is_rosbag2_mcap_with_definitions(short_runs):
    import yaml
    from mcap.reader import make_reader

    bag = short_runs[0] / "bag"
    meta = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert meta["storage_identifier"] == "mcap"
    mcap_files = list(bag.glob("*.mcap"))
    assert len(mcap_files) == 1
    with open(mcap_files[0], "rb") as f:
        summary = make_reader(f).get_summary()
    schemas = {s.name: s for s in summary.schemas.values()}
    assert "geometry_msgs/msg/WrenchStamped" in schemas
    assert all(s.encoding == "ros2msg" and len(s.data) > 0 for s in schemas.values())


@pytest.mark.parametrize(
    "args, needle",
    [
        (["--scenario", "no_such_scenario"], "not found"),
        (
            ["--no-report", "--campaign", str(ROOT / "config")],
            "--campaign puts its intervals in the report: not with --no-report",
        ),
    ],
)
def test_bad_scenario_stops_before_start(args, needle, tmp_path):
    p = run_sh(*args, "--out", str(tmp_path / "x"), domain_offset=5, timeout=60)
    assert p.returncode == 2
    assert needle in p.stderr
    assert not (tmp_path / "x" / "bag").exists()


@pytest.mark.parametrize(
    "body, needle",
    [
        ("usv_controller:\n  ros__parameters:\n    k_u: -1.0\n", "usv_controller.k_u"),
        ("quantizer_channel:\n  ros__parameters:\n    tau_u:\n      rho: 1.0\n", "tau_u.rho"),
        (
            "guidance:\n  ros__parameters:\n    usv:\n      waypoints_x: [0.0]\n      waypoints_y: [0.0]\n",
            "usv.waypoints_x",
        ),
        ("usv_controller:\n  ros__parameters:\n    k_ue: .nan\n", "not finite"),
        # bad paths (issue: guidance for any path)
        (
            "guidance:\n  ros__parameters:\n    usv:\n      waypoints_x: [0.0, 1.0, 2.0]\n      waypoints_y: [0.0, 1.0]\n",
            "usv.waypoints_y has 2 values and usv.waypoints_x 3",
        ),
        (
            "guidance:\n  ros__parameters:\n    usv:\n      waypoints_x: [0.0, 5.0, 5.0]\n      waypoints_y: [0.0, 0.0, 0.0]\n",
            "W_2 and W_3 are both (5, 0)",
        ),
        (
            "guidance:\n  ros__parameters:\n    usv:\n      waypoints_x: [0.0, .nan]\n      waypoints_y: [0.0, 0.0]\n",
            "usv.waypoints_x = [0.0, nan]",
        ),
        (
            "/**:\n  ros__parameters:\n    uav_enabled: true\nguidance:\n  ros__parameters:\n    usv:\n"
            "      waypoints_x: [0.0, 1000.0, 100.0]\n      waypoints_y: [0.0, 0.0, 300.0]\n    uav:\n"
            "      w_start_s_m: 800.0\n      w_end_s_m: 1400.0\n      w_set_m: 100.0\n",
            "too sharp for it",
        ),
        (
            "/**:\n  ros__parameters:\n    uav_enabled: true\nguidance:\n  ros__parameters:\n    uav:\n"
            "      w_start_s_m: 1300.0\n      w_end_s_m: 3300.0\n",
            "uav: w_end_s_m = 3300 m is off the path (the LVS's arc length s runs from 0 at W_1 to 3283.33 m",
        ),
    ],
)
def test_bad_parameter_stops_with_named_message(body, needle, tmp_path):
    f = tmp_path / "bad.yaml"
    f.write_text(body)
    p = run_sh("--scenario", str(f), "--out", str(tmp_path / "x"), domain_offset=6, timeout=60)
    assert p.returncode == 2, p.stderr
    assert needle in p.stderr and "must" in p.stderr
    assert not (tmp_path / "x").exists()


@pytest.mark.parametrize(
    "body, needle",
    [
        (
            "guidance:\n  ros__parameters:\n    usv:\n      waypoints_x: [0.0, 100.0\n      waypoints_y: [0.0, 0.0]\n",
            "not valid YAML at line 5, column 18",
        ),
        ("- guidance\n- plant\n", "top level must be a mapping"),
        ("scenario: [1, 2]\n", "scenario must be a mapping"),
    ],
)
def test_bad_scenario_file_stops_with_one_line(body, needle, tmp_path):
    f = tmp_path / "bad.yaml"
    f.write_text(body)
    p = run_sh("--scenario", str(f), "--out", str(tmp_path / "x"), domain_offset=6, timeout=60)
    assert p.returncode == 2, p.stderr
    lines = [line for line in p.stderr.splitlines() if not line.startswith("setup:")]
    assert len(lines) == 1 and needle in lines[0] and str(f) in lines[0], p.stderr
    assert not (tmp_path / "x").exists()


def test_a_reference_the_ship_cannot_follow_stops_with_its_reason(tmp_path):
    # u_d = 10 m/s is beyond the ship's top speed (tau_u_max = f_u(8 m/s)): it falls behind the LVS
    f = tmp_path / "too_fast.yaml"
    f.write_text("guidance:\n  ros__parameters:\n    usv:\n      u_d: 10.0\n")
    p = run_sh(
        "--scenario",
        str(f),
        "--out",
        str(tmp_path / "x"),
        "--quiet",
        "--no-report",
        domain_offset=7,
        timeout=300,
    )
    assert p.returncode == 1, p.stderr[-3000:]
    assert "ABORTED: stalled: the ship fell behind" in p.stderr
    m = load_metrics(tmp_path / "x")
    assert m["aborted"] and m["reason"].startswith("stalled: the ship fell behind")
    # within the watchdog's time of the ship passing 50 m behind (about 30 s at a 2 m/s deficit)
    assert m["sim_time_s"] <= 60.0 + 60.0


@pytest.fixture(scope="module")
def mission_run(tmp_path_factory):
    d = tmp_path_factory.mktemp("mission") / "run"
    p = run_sh("--out", str(d), "--quiet", domain_offset=9, timeout=600)
    assert p.returncode == 0, p.stderr[-3000:]
    return d


def test_default_run_bag_holds_the_planned_path_and_markers(mission_run):
    """/usv/path (nav_msgs/Path) and /guidance/markers (MarkerArray) once each, decodable by
    rosbags: the waypoints, the separation window, the detour at the flight altitude."""
    from rosbags.highlevel import AnyReader

    from usvuav_msgs_py.params import load_config

    with AnyReader([mission_run / "bag"]) as r:
        got = {}
        for c, t, raw in r.messages(
            connections=[c for c in r.connections if c.topic in ("/usv/path", "/guidance/markers")]
        ):
            got.setdefault(c.topic, []).append((t, r.deserialize(raw, c.msgtype)))
    assert {k: len(v) for k, v in got.items()} == {"/usv/path": 1, "/guidance/markers": 1}
    g = load_config("mission")["guidance"]
    wps = list(zip(g["usv.waypoints_x"], g["usv.waypoints_y"]))
    ((_, path),) = got["/usv/path"]
    assert path.header.frame_id == "map"
    assert [(p.pose.position.x, p.pose.position.y) for p in path.poses] == wps
    ((t, markers),) = got["/guidance/markers"]
    assert t == 0
    by_ns = {m.ns: m for m in markers.markers}
    assert {"waypoints", "waypoint_labels", "separation_window", "detour", "target_area"} <= set(by_ns)
    assert [(q.x, q.y) for q in by_ns["waypoints"].points] == wps
    assert {q.z for q in by_ns["detour"].points} == {g["uav.z_set_m"]}


def test_errors_topic_is_the_tracking_error_of_the_metrics(mission_run):
    """/usv/errors carries z_se (eq 16) per step: its mean is metrics.json's MAE z_se."""
    from rosbags.highlevel import AnyReader

    with AnyReader([mission_run / "bag"]) as r:
        conns = [c for c in r.connections if c.topic == "/usv/errors"]
        z = [r.deserialize(raw, c.msgtype).vector.x for c, _, raw in r.messages(connections=conns)]
    m = load_metrics(mission_run)
    assert len(z) == m["steps"]
    assert abs(float(np.mean(z)) - m["usv"]["mae_z_se_m"]) < 1e-3 * m["usv"]["mae_z_se_m"]


def test_default_mission_meets_the_bounds(mission_run):
    """The README's main job: the Section 5.1 mission with both vehicles, waves and wind."""
    m = load_metrics(mission_run)
    assert m["scenario"] == "mission" and not m["aborted"]
    u = m["usv"]
    assert u["path_completed"]
    assert u["mae_z_se_m"] <= 10.0
    assert u["mae_psi_e_deg"] <= 5.0
    assert u["lost_commands"] == 0
    assert u["transmission_fraction_tau_u"] <= 0.05
    assert u["transmission_fraction_tau_r"] <= 0.05
    a = m["uav"]
    assert list(a["phase_times_s"]) == ["accompany", "separate", "survey", "return", "rendezvous", "accompany_again"]
    times = list(a["phase_times_s"].values())
    assert times == sorted(times)
    assert a["mae_x_ae_m"] <= 5.0 and a["mae_y_ae_m"] <= 5.0 and a["mae_z_ae_m"] <= 0.5
    assert a["max_tilt_deg"] < 35.0
    assert a["rendezvous_distance_m"] <= 10.0
    from usvuav_sim.bag import reader as bagio

    data = bagio.read_bag(mission_run / "bag", ["/usv/disturbance", "/uav/disturbance"], decoded=True)
    _, d = bagio.wrenches(data["/usv/disturbance"])
    assert np.std(d[:, 0]) > 0.0  # the sea was on


def test_comparison_runs_three_schemes_and_writes_the_report(tmp_path):
    """Section 5.2: one run per scheme, one bag each, one report with Table 1 and figures (in one
    process per run: the comparison's report is the point here; the node processes are the mission's)."""
    out = tmp_path / "cmp"
    p = run_sh(
        "--scenario", "comparison", "--single-process", "--out", str(out), "--quiet", domain_offset=11, timeout=900
    )
    assert p.returncode == 0, p.stderr[-3000:]
    schemes = {}
    for sch in ("proposed", "static_trigger", "adaptive_fuzzy"):
        m = load_metrics(out / sch)
        assert m["scheme"] == sch and not m["aborted"]
        assert (out / sch / "bag" / "metadata.yaml").is_file()
        schemes[sch] = m["usv"]
    # [42] sends every sample; the proposed link sends far fewer
    assert schemes["adaptive_fuzzy"]["transmission_fraction_tau_u"] == 1.0
    assert schemes["proposed"]["transmissions_tau_r"] < schemes["adaptive_fuzzy"]["transmissions_tau_r"] / 5
    report = (out / "report" / "report.md").read_text()
    assert "Table 1" in report and "4.6514" in report  # the paper's number beside ours
    assert f"{schemes['proposed']['mae_z_se_m']:.4f}" in report
    for fig in (
        "fig9_comparison_trajectories.png",
        "fig10_comparison_errors.png",
        "fig11_comparison_inputs.png",
        "fig12_intervals.png",
    ):
        assert (out / "report" / fig).stat().st_size > 1000, fig


@pytest.mark.parametrize(
    "body, needle",
    [
        (
            "/**:\n  ros__parameters:\n    uav_enabled: true\nguidance:\n  ros__parameters:\n    uav:\n"
            "      w_start_s_m: 2900.0\n",
            "w_start_s_m",
        ),
        (
            "/**:\n  ros__parameters:\n    uav_enabled: true\nguidance:\n  ros__parameters:\n    uav:\n"
            "      l_a_m: -5.0\n",
            "uav.l_a_m",
        ),
        (
            "/**:\n  ros__parameters:\n    uav_enabled: true\nguidance:\n  ros__parameters:\n    uav:\n"
            "      z_set_m: 0.0\n",
            "uav.z_set_m",
        ),
    ],
)
def test_bad_uav_input_stops_with_named_message(body, needle, tmp_path):
    f = tmp_path / "bad_uav.yaml"
    f.write_text(body)
    p = run_sh("--scenario", str(f), "--out", str(tmp_path / "x"), domain_offset=12, timeout=60)
    assert p.returncode == 2, p.stderr
    assert needle in p.stderr and "must" in p.stderr


def _mission_with(tmp_path, faults: str) -> str:
    import yaml

    m = yaml.safe_load((ROOT / "config" / "scenarios" / "mission.yaml").read_text())
    m.pop("scenario")
    m["quantizer_channel"] = {"ros__parameters": yaml.safe_load(faults)}
    f = tmp_path / "faulty_mission.yaml"
    f.write_text(yaml.safe_dump(m))
    return str(f)


def test_mission_survives_20_percent_packet_loss(mission_run, tmp_path):
    scen = _mission_with(tmp_path, "usv: {faults: {loss_probability: 0.2}}\nuav: {faults: {loss_probability: 0.2}}")
    # (one process: the link's faults are the quantizer_channel node's, the same on one executor)
    p = run_sh(
        "--scenario",
        scen,
        "--out",
        str(tmp_path / "loss"),
        "--quiet",
        "--no-report",
        "--single-process",
        domain_offset=13,
        timeout=600,
    )
    assert p.returncode == 0, p.stderr[-3000:]
    m, base = load_metrics(tmp_path / "loss"), load_metrics(mission_run)
    assert m["usv"]["path_completed"]
    assert m["usv"]["mae_z_se_m"] <= 2 * base["usv"]["mae_z_se_m"]
    link = m["usv"]["link"]
    for ch in ("tau_u", "tau_r"):
        n = link[ch]["delivered"] + link[ch]["dropped"]
        assert n == m["steps"] and 0.15 < link[ch]["dropped"] / n < 0.25
    assert m["uav"]["rendezvous_distance_m"] <= 10.0


def test_mission_survives_a_10_s_outage_of_the_ship_link(tmp_path):
    scen = _mission_with(tmp_path, "usv: {faults: {outage_start_s: [300.0], outage_end_s: [310.0]}}")
    p = run_sh(
        "--scenario",
        scen,
        "--out",
        str(tmp_path / "outage"),
        "--quiet",
        "--no-report",
        "--single-process",
        domain_offset=14,
        timeout=600,
    )
    assert p.returncode == 0, p.stderr[-3000:]
    m = load_metrics(tmp_path / "outage")
    assert m["usv"]["path_completed"] and not m["aborted"]
    link = m["usv"]["link"]
    assert link["outages_s"] == [[300.0, 310.0]]
    assert link["tau_u"]["outage_steps"] == 100 and link["tau_r"]["dropped"] == 100
