"""A mission of one's own without traps: a path is sailed from W_1, in order, whatever the ship's start
(a join leg from a start away from W_1, refused beyond usv.join_max_m), each waypoint's passing time
in metrics.json, and everything a node would refuse at its start found by run.sh --check."""

import json
import os
import re
import subprocess
import sys
import textwrap

import numpy as np
import pytest
from conftest import ROOT, free_domain_id

from usvuav_msgs_py.params import ConfigError
from usvuav_sim.run.closed_loop import ClosedLoop
from usvuav_sim.run.system import load_system_config

pytestmark = pytest.mark.slow

ZIGZAG = {"usv": {"waypoints_x": [0.0, 600.0, 1200.0, 1800.0, 2400.0], "waypoints_y": [0.0, 400.0, 0.0, 400.0, 0.0]}}
AWAY = [-300.0, -200.0, 90.0, 0.0, 0.0, 0.0]  # 357 m from W_1 once the LVS is placed 6 m ahead
DRONE = {"uav": {"w_start_s_m": 780.0, "w_end_s_m": 1380.0, "w_set_m": 300.0, "l_a_m": 100.0}}


def zigzag_scenario(tmp_path, drone: bool, ship=AWAY) -> str:
    text = textwrap.dedent(f"""\
        /**:
          ros__parameters:
            uav_enabled: {str(drone).lower()}
        plant:
          ros__parameters:
            max_steps: 12000
            usv:
              initial_state: {ship}
            uav:
              initial_state: [{ship[0] + 5}, {ship[1] + 4}, 0.0, 0.0, 0.0, 0.0]
        guidance:
          ros__parameters:
            usv:
              waypoints_x: {ZIGZAG["usv"]["waypoints_x"]}
              waypoints_y: {ZIGZAG["usv"]["waypoints_y"]}
        """)
    if drone:  # a window that fits the zigzag's second leg (the defaults' spans a 67 deg turn)
        text += "    uav:\n" + "".join(f"      {k}: {v}\n" for k, v in DRONE["uav"].items())
    f = tmp_path / ("zigzag_drone.yaml" if drone else "zigzag.yaml")
    f.write_text(text)
    return str(f)


def test_a_start_away_from_w1_joins_it_and_sails_every_waypoint_in_order(tmp_path):
    cfg = load_system_config(zigzag_scenario(tmp_path, drone=False))
    loop = ClosedLoop(cfg)
    lvs = loop.lvs
    assert lvs.join_m == pytest.approx(357.3, abs=0.5) and lvs.s == pytest.approx(-lvs.join_m) and lvs.progress == 0.0
    log = loop.run()
    assert log.finished
    assert [i for i, _ in lvs.passed] == [1, 2, 3, 4, 5]
    steps = [k for _, k in lvs.passed]
    assert (
        steps == sorted(steps) and steps[0] > 0.8 * lvs.join_m / cfg["guidance"]["usv.u_d"] / 0.1
    )  # W_1 after the join
    # the LVS passed each waypoint within the L1 law's corner cut (l = 100 m, the turns 67 deg)
    wp = np.column_stack([ZIGZAG["usv"]["waypoints_x"], ZIGZAG["usv"]["waypoints_y"]])
    closest = [np.min(np.hypot(*(log.lvs[:, :2] - w).T)) for w in wp]
    assert max(closest[1:-1]) < 40.0 and closest[0] < 20.0 and closest[-1] < 25.0


def test_the_papers_start_does_not_join_and_is_unchanged():
    """The mission's ship starts 10 m from W_1: the LVS starts on the path as before (no join leg)."""
    loop = ClosedLoop(load_system_config("mission"))
    assert loop.lvs.join_m == 0.0 and -6.0 < loop.lvs.s <= 0.0


def test_a_start_too_far_from_w1_is_refused_before_start(tmp_path):
    with pytest.raises(
        ConfigError,
        match=r"zigzag\.yaml: guidance: usv\.join_max_m = 500 m is not allowed for this "
        r"start: the LVS would start 2003 m from W_1",
    ):
        load_system_config(zigzag_scenario(tmp_path, drone=False, ship=[-10.0, 2001.0, 17.2, 0.0, 0.0, 0.0]))


@pytest.mark.parametrize("heading,refused", [(0.0, False), (89.0, False), (91.0, True), (170.0, True), (-120.0, True)])
def test_a_ship_at_w1_facing_away_from_the_first_leg_is_refused_before_start(tmp_path, heading, refused):
    """At W_1 the LVS starts on the path, on the ship's heading: facing more than 90 deg from the
    first leg (here 33.7 deg), it would sail away from W_1 and back with the metrics counting."""
    ship = [0.0, 0.0, 33.7 + heading, 0.0, 0.0, 0.0]
    if not refused:
        assert ClosedLoop(load_system_config(zigzag_scenario(tmp_path, drone=False, ship=ship))).lvs.join_m == 0.0
        return
    with pytest.raises(
        ConfigError,
        match=r"zigzag\.yaml: guidance: plant\.usv\.initial_state: the ship's heading "
        rf"{33.7 + heading:.0f} deg is {abs(heading):.0f} deg off the first leg's 34 deg at W_1",
    ):
        load_system_config(zigzag_scenario(tmp_path, drone=False, ship=ship))


def _run_sh(args, tmp_path, offset, timeout=300):
    env = dict(os.environ, ROS_DOMAIN_ID=str(free_domain_id(offset)), ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")
    return subprocess.run(
        [sys.executable, "-m", "usvuav_sim.run.launcher", *args],
        capture_output=True,
        text=True,
        timeout=timeout,
        env=env,
        cwd=ROOT,
    )


@pytest.mark.parametrize("drone", [False, True])
def test_run_sh_sails_the_zigzag_from_w1_in_order(tmp_path, drone):
    out = tmp_path / "run"
    p = _run_sh(
        [
            "--scenario",
            zigzag_scenario(tmp_path, drone),
            "--single-process",
            "--quiet",
            "--no-report",
            "--out",
            str(out),
        ],
        tmp_path,
        40 + drone,
    )
    assert p.returncode == 0, p.stderr[-2000:]
    m = json.loads((out / "metrics.json").read_text())
    u = m["usv"]
    passed = u["waypoints_passed_s"]
    assert len(passed) == 5 and passed == sorted(passed) and u["path_completed"]
    assert u["join"]["join_m"] == pytest.approx(357.3, abs=0.5) and u["join"]["w1_reached_s"] == passed[0]
    # the metrics count from W_1: the join leg's steps are not in them
    assert u["settled"]["steps"] <= round((m["sim_time_s"] - passed[0]) / 0.1) + 1
    # each passing told on /diagnostics as it happened, in order, at the times metrics.json has
    from usvuav_sim.bag import export as X

    diag = [r for r in X.rows(out / "bag", "/diagnostics")]
    col = diag[0].index("guidance/waypoint_passed")
    told = [(int(r[col]), float(r[0])) for r in diag[1:] if r[col]]
    assert [i for i, _ in told] == [1, 2, 3, 4, 5] and [t for _, t in told] == pytest.approx(passed, abs=0.11)
    if drone:
        a = m["uav"]
        assert a["rendezvous_distance_m"] < 5.0 and a["max_tilt_deg"] < 35.0
        assert list(a["phase_times_s"]) == [
            "accompany",
            "separate",
            "survey",
            "return",
            "rendezvous",
            "accompany_again",
        ]


def test_check_validates_without_starting_anything(tmp_path):
    ok = _run_sh(
        ["--scenario", zigzag_scenario(tmp_path, drone=True), "--check", "--out", str(tmp_path / "a")],
        tmp_path,
        43,
        timeout=120,
    )
    assert ok.returncode == 0 and "valid, nothing started" in ok.stderr and not (tmp_path / "a").exists()
    bad = _run_sh(
        [
            "--scenario",
            zigzag_scenario(tmp_path, drone=True, ship=[-10.0, 2001.0, 17.2, 0.0, 0.0, 0.0]),
            "--check",
            "--out",
            str(tmp_path / "b"),
        ],
        tmp_path,
        44,
        timeout=120,
    )
    assert bad.returncode == 2 and len(bad.stderr.strip().splitlines()) == 1 and "Traceback" not in bad.stderr
    assert "usv.join_max_m = 500 m is not allowed" in bad.stderr and not (tmp_path / "b").exists()


def test_a_shared_parameter_set_for_one_node_only_is_refused(tmp_path):
    f = tmp_path / "half.yaml"
    f.write_text("plant:\n  ros__parameters:\n    uav_enabled: true\n")
    with pytest.raises(
        ConfigError,
        match=r"uav_enabled = (True|False) but .*uav_enabled = (True|False): uav_enabled is "
        r"shared by every node, set it once under /\*\*",
    ):
        load_system_config(str(f))


def test_a_window_that_does_not_fit_the_path_is_found_before_start(tmp_path):
    """The zigzag with the defaults' window (W_start 1300 m to W_end 2800 m, across the 67 deg turns):
    what the guidance node would raise at its start comes from run.sh's validation, one line naming the
    file and the parameters."""
    f = zigzag_scenario(tmp_path, drone=True)
    text = open(f).read()
    open(f, "w").write(text[: text.index("    uav:\n      w_start_s_m")])
    p = _run_sh(["--scenario", f, "--check"], tmp_path, 45, timeout=120)
    assert p.returncode == 2 and len(p.stderr.strip().splitlines()) == 1, p.stderr
    assert f in p.stderr and "the separation window spans the turn of 67 deg at W_3" in p.stderr
    assert "r_turn_m" in p.stderr and "l_a_m" in p.stderr


def test_a_node_that_dies_says_why(tmp_path):
    """A law that raises mid-run (an outside plugin, on the path as pip would leave it): run.sh names the
    node, its exit code, the exception's line and the log; metrics.json is aborted with that line; the
    report says so at the top and has no NaN cell."""
    from test_registry import fake_distribution

    site = tmp_path / "site"
    fake_distribution(
        site,
        "boom_law",
        "usvuav.ship_controller",
        "boom = boom_law:Boom",
        '''\
        from usvuav_control.laws.ship_los_pid import LosPidShipController

        class Boom(LosPidShipController):
            def compute(self, ship, ref, dt):
                self.n = getattr(self, "n", 0) + 1
                if self.n > 30:
                    raise RuntimeError("boom at step 30")
                return super().compute(ship, ref, dt)
        ''',
        "boom_law",
    )
    scen = tmp_path / "boom.yaml"
    scen.write_text("usv_controller:\n  ros__parameters:\n    law: boom\n")
    out = tmp_path / "run"
    env = dict(
        os.environ,
        PYTHONPATH=str(site),
        ROS_DOMAIN_ID=str(free_domain_id(46)),
        ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST",
    )
    p = subprocess.run(
        [
            sys.executable,
            "-m",
            "usvuav_sim.run.launcher",
            "--scenario",
            "ship_short",
            "--quiet",
            "--out",
            str(out),
            "--schemes",
            str(scen),
        ],
        capture_output=True,
        text=True,
        timeout=240,
        env=env,
        cwd=ROOT,
    )
    log = out / "boom" / "logs" / "usv_controller.log"
    line = f"node usv_controller died with exit code 1: RuntimeError: boom at step 30 (log: {log})"
    assert p.returncode == 1 and line in p.stderr, p.stderr[-3000:]
    m = json.loads((out / "boom" / "metrics.json").read_text(), parse_constant=_no_nan)  # strict JSON
    assert m["aborted"] and m["reason"] == line
    report = (out / "report" / "report.md").read_text()
    assert report.splitlines()[2].startswith("**ABORTED**: " + line)
    assert not re.search(r"\bnan\b", report.lower())  # (n/a where a number is missing)


def _no_nan(constant):
    raise AssertionError(f"metrics.json holds {constant}: not JSON")


def test_a_run_aborted_before_its_first_sample_writes_strict_json_and_says_n_a(tmp_path, capsys):
    """What a run had no sample for (an abort in its first steps) is null in metrics.json, NaN again
    for the tools that read it back (read_metrics), and n/a in run.sh's summary."""
    from usvuav_sim.analysis.runs import read_metrics, write_metrics
    from usvuav_sim.run.system import print_summary

    m = {
        "aborted": True,
        "reason": "node guidance died with exit code -9",
        "steps": 0,
        "sim_time_s": 0.0,
        "wall_time_s": 1.5,
        "usv": {
            "path_completed": False,
            "mae_z_se_m": np.float64("nan"),
            "mae_psi_e_deg": float("nan"),
            "mci_tau_u": float("inf"),
            "mci_tau_r": 0.0,
            "transmissions_tau_u": 0,
            "transmission_fraction_tau_u": float("nan"),
            "transmissions_tau_r": 0,
            "transmission_fraction_tau_r": float("nan"),
            "lost_commands": 0,
            "waypoints_passed_s": [1.0, float("nan")],
        },
    }
    path = write_metrics(tmp_path, m)
    strict = json.loads(path.read_text(), parse_constant=_no_nan)
    assert strict["usv"]["mae_z_se_m"] is None and strict["usv"]["waypoints_passed_s"] == [1.0, None]
    back = read_metrics(path)
    assert np.isnan(back["usv"]["mae_psi_e_deg"]) and back["usv"]["mci_tau_r"] == 0.0 and back["steps"] == 0
    print_summary(m, tmp_path)
    err = capsys.readouterr().err
    assert "MAE z_se n/a m" in err and "tau_u n/a N" in err and "nan" not in err.lower(), err


def test_a_drone_that_starts_off_the_ship_is_refused_before_start(tmp_path):
    """The drone's start against the ship's: its clean start joins its accompany point at up to
    1.875 sqrt(a g / 6) (guidance.uav.start_max_m's rule); 300 m off would ask 9.4 m/s of it."""
    f = tmp_path / "drone_off.yaml"
    f.write_text("plant:\n  ros__parameters:\n    uav:\n      initial_state: [290.0, 2001.0, 0.0, 0.0, 0.0, 0.0]\n")
    with pytest.raises(
        ConfigError,
        match=r"drone_off\.yaml: guidance: uav\.start_max_m = 50 m is not allowed for "
        r"this start: the UAV starts 29\d m from its accompany point .* \(the join "
        r"would fly at up to 9\.\d m/s\): start it on the ship",
    ):
        load_system_config("mission", extra_files=[str(f)])
