"""Off the lock-step (docs/free-run.md): the free run's pure parts (clock ticks, freshest inputs, the
stale-state failsafe, the plant's wall-clock pace, the drone's hold and return), and the free run of
ship_short and of a short mission with the drone against the lock-step run of the same seed, a plant
paused, a controller killed, a drone link down for 10 s while the drone is away, the bag replayed."""

import json
import math
import os
import signal
import subprocess
import sys
import threading
import time

import numpy as np
import pytest
from conftest import ROOT, free_domain_id
from hypothesis import given, settings
from hypothesis import strategies as st

from usvuav_msgs_py.free_run import ClockRate, ClockTicks, Freshest, StateWatch, TimingStats, timing_block
from usvuav_msgs_py.params import ConfigError, load_config
from usvuav_sim.plant.command_policy import AircraftCommandPolicy, AircraftPolicyParams
from usvuav_sim.plant.pacing import WallPacer
from usvuav_sim.plant.quadrotor_model import Quadrotor, QuadrotorParams

RUN = str(ROOT / "scripts" / "run.sh")
DT_NS = 100_000_000


# ------------------------------------------------------------------ the pure parts
@settings(max_examples=200, deadline=None, derandomize=True)
@given(st.lists(st.integers(0, 5 * DT_NS), min_size=1, max_size=40))
def test_clock_ticks_fall_on_every_multiple_once(steps):
    """Whatever the clock's readings after its first at 0 (increasing, at any spacing), every multiple of
    dt up to the last reading is due exactly once, in order, and the ones passed in a single reading
    beyond the newest count as missed."""
    ticks = ClockTicks(DT_NS)
    t, seen, missed = 0, ticks.due(0), 0
    for dt in steps:
        t += dt
        due = ticks.due(t)
        seen += due
        missed += max(0, len(due) - 1)
    assert seen == list(range(0, t + 1, DT_NS))
    assert ticks.missed == missed and ticks.ticks == len(seen)


def test_a_node_started_while_the_clock_runs_misses_nothing():
    ticks = ClockTicks(DT_NS)
    assert ticks.due(123 * DT_NS + 5) == [123 * DT_NS] and ticks.missed == 0
    assert ticks.due(124 * DT_NS) == [124 * DT_NS]


def test_the_freshest_input_is_the_newest_stamped_at_or_before_the_tick():
    f = Freshest(("pose",), keep=3)
    for t in (0, 50, 100, 150):
        f.put("pose", t, t)
    assert f.at("pose", 120) == (100, 100) and f.at("pose", 150) == (150, 150)
    assert f.at("pose", 10) is None  # (0 was dropped: only the newest 3 are kept)


def test_the_state_watch_engages_on_an_old_state_or_none_and_releases_on_a_fresh_one():
    w = StateWatch(0.3, rate=1.0)
    assert w.update(None, None, 0.0) is None  # no state yet: nothing to fail safe from
    assert w.update(0.1, 0.05, 1.0) is None and not w.engaged
    assert w.update(0.4, 0.05, 2.0) == "engaged"  # a state 0.4 s old at the tick
    assert w.update(0.0, 0.01, 3.5) == "released"
    assert w.update(None, 0.45, 3.9) is None  # (under MIN_WALL_S: a busy machine's jitter)
    assert w.update(None, 0.6, 4.0) == "engaged"  # no state for 0.6 s of wall time (a stopped clock)
    assert w.update(None, 0.7, 4.1) is None  # (no tick, no fresh state: still engaged)
    assert w.update(0.0, 0.0, 6.0) == "released"
    s = w.stats(6.0)
    assert s["engaged"] == 2 and s["reason.state_too_old"] == 1 and s["reason.no_state"] == 1
    assert s["longest_s"] == 2.0 and s["total_s"] == 3.5 and not s["active"]
    # at 10 x real time the wall bound is 0.3 / 10, but never under MIN_WALL_S
    assert StateWatch(0.3, 10.0).max_wall_s == StateWatch.MIN_WALL_S


def test_the_clock_rate_leaves_out_a_clock_that_stood_still():
    """R = 4 after 2 s of the clock at 0 (the plant waiting for its first commands), then a 2 s pause:
    the rate is 4 from the first second of a moving clock on, through and after the pause (within the
    one repeated reading's period, 0.1 s, the clock may have stood still before it moved: 5 %)."""
    r = ClockRate()
    for i in range(20):
        r.update(0.0, 0.1 * i)  # t = 0 repeated for 2 s
    w = 2.0
    for _ in range(40):  # the clock runs at 4 x wall time, a reading every 50 ms of wall
        w += 0.05
        r.update((w - 2.0) * 4.0, w)
    assert r.rate == pytest.approx(4.0, rel=0.05)
    paused_sim = (w - 2.0) * 4.0
    w += 2.0  # the plant stopped: no reading for 2 s of wall
    for k in range(1, 30):
        r.update(paused_sim + 0.2 * k, w + 0.05 * k)
        assert r.rate == pytest.approx(4.0, rel=0.05), k


def test_the_plant_pace_counts_late_steps_and_drops_a_long_lag():
    p = WallPacer(0.05, max_lag_s=0.5)
    p.start(0.0)
    assert not p.due(0.04) and p.due(0.05)
    p.stepped(0.05)
    p.stepped(0.2)  # step 2 due at 0.1, taken 0.1 late: a miss
    assert p.misses == 1 and p.drops == 0
    p.stepped(2.15)  # step 3 due at 0.15, taken 2 s late (a pause): dropped, the schedule moves
    assert p.drops == 1 and math.isclose(p.dropped_s, 2.0) and p.due(2.2) and not p.due(2.19)


def test_timing_keys_nest_in_metrics():
    t = TimingStats(0.1)
    t.add(0.5, 9.0, 9.0)  # the warm-up: reported apart, not a miss
    t.add(0.01, 0.0, 0.1)
    t.add(0.2, 0.05, 0.0)  # over budget: a miss
    t.missed_ticks = 2
    b = timing_block({**t.values(), "other": 1})
    assert b["deadline_misses"] == 3 and b["ticks"] == 5 and b["reference_late"] == 1
    assert b["compute_ms"]["max"] == 200.0 and b["state_age_ms"]["max"] == 50.0 and b["first_compute_ms"] == 500.0


def _hover_at(x, y, z, vx=0.0, vy=0.0):
    x0 = np.zeros(12)
    x0[:3], x0[6], x0[7] = (x, y, z), vx, vy
    return x0


def test_the_drone_on_a_link_down_levels_then_holds_then_returns_to_the_ship():
    """A drone flying at 5 m/s whose commands stop: below hold.after_s the levelling law (it drifts),
    then the hold stops it near where the hold began (within its drift at the hold's loops: v / k_v +
    the overshoot, under 10 m) and keeps it there, then the return brings it over the sailing ship
    (4 m/s) within 1 m: each loop slower than the one it drives, the tilt within the hold's bound
    (plus what the attitude loop overshoots), the altitude within 1 m of the one held."""
    p, v, dt = AircraftPolicyParams(), QuadrotorParams(), 0.1
    quad = Quadrotor(v, _hover_at(100.0, 50.0, 20.0, vx=5.0), 0.02)
    pol = AircraftCommandPolicy(p, v, dt)
    ship = np.array([0.0, 0.0, 0.3, 4.0, 0.0, 0.0])
    modes, tilts, z = [], [], []
    hold_start = None
    for k in range(500):
        age = 0.6 + k * dt
        cmd = pol.apply((0.0, 0.0, 0.0, 0.0), (age,) * 4, quad.x, ship)
        if pol.mode == "hold" and hold_start is None:
            hold_start = quad.x[:2].copy()
        if pol.mode == "hold":
            assert np.hypot(*(quad.x[:2] - hold_start)) < 10.0
        quad.step(*cmd, dt, np.zeros(6))
        ship[0] += dt * 4.0 * math.cos(0.3)
        ship[1] += dt * 4.0 * math.sin(0.3)
        modes.append(pol.mode)
        if pol.mode != "level":
            tilts.append(math.degrees(max(abs(quad.x[3]), abs(quad.x[4]))))
            z.append(quad.x[2])
    assert modes[0] == "level" and "hold" in modes and modes[-1] == "return"
    assert modes.index("hold") == round((p.hold_after_s - 0.6) / dt) + 1
    assert np.hypot(*(quad.x[:2] - ship[:2])) < 1.0
    assert max(tilts) < p.max_tilt_deg + 5.0 and max(abs(np.array(z) - 20.0)) < 1.0
    s = pol.stats()
    assert s["hold.engaged"] == 1 and s["return.engaged"] == 1 and s["return.closest_m"] < 1.0


@settings(max_examples=100, deadline=None, derandomize=True)
@given(age=st.floats(0.51, 2.0))
def test_a_short_outage_still_gets_the_levelling_law(age):
    """Below hold.after_s the drone's safe command is the levelling law it always was (the lock-step
    runs through a lossy link are unchanged by the hold)."""
    p, v = AircraftPolicyParams(), QuadrotorParams()
    x = _hover_at(3.0, 4.0, 10.0, vx=2.0)
    x[3] = 0.2
    pol = AircraftCommandPolicy(p, v, 0.1)
    assert pol.apply((1.0, 2.0, 3.0, 4.0), (age,) * 4, x, np.zeros(6)) == pol.level(x)


def test_the_free_run_is_refused_without_a_rate_or_with_a_plant_step_off_the_ticks():
    with pytest.raises(ConfigError, match="plant.realtime_rate = 0 is not allowed with free_run"):
        load_config("ship_short", {"/**": {"free_run": True}})
    with pytest.raises(ConfigError, match="plant.pace.state_rate_hz = 15 is not allowed: must be a whole multiple"):
        load_config(
            "ship_short", {"/**": {"free_run": True}, "plant": {"realtime_rate": 1.0, "pace.state_rate_hz": 15.0}}
        )


def test_a_remapping_rule_that_is_not_one_is_refused_naming_the_file(tmp_path):
    from usvuav_msgs_py.params import scenario_meta

    f = tmp_path / "v.yaml"
    f.write_text("scenario:\n  remappings: ['usv/pose=/wamv/pose']\n")
    with pytest.raises(ConfigError, match=r"v.yaml: scenario.remappings: 'usv/pose=/wamv/pose' is not allowed"):
        scenario_meta(str(f))
    for bad in ("__ns:=/x", "usv/pose:=__node", "~cmd:=/x", "usv/pose:=~/cmd", "usv/pose:=", "a/__b:=/c"):
        f.write_text(f"scenario:\n  remappings: ['{bad}']\n")
        with pytest.raises(ConfigError, match="is not allowed: a ROS remapping rule"):
            scenario_meta(str(f))
    f.write_text("scenario:\n  remappings: ['usv/pose:=/wamv/pose', 'uav/cmd:=wamv/uav_cmd']\n")
    assert scenario_meta(str(f))["remappings"] == ["usv/pose:=/wamv/pose", "uav/cmd:=wamv/uav_cmd"]


def test_run_sh_refuses_the_free_run_with_the_paced_lock_step():
    p = subprocess.run([RUN, "--free-run", "--realtime", "--check"], capture_output=True, text=True, timeout=120)
    assert p.returncode == 2 and "--free-run runs every node in its own process" in p.stderr


# ------------------------------------------------------------------ end to end
def env_for(domain: int) -> dict:
    return dict(os.environ, ROS_DOMAIN_ID=str(domain), ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")


def run_sh(out, *args, domain, timeout=400, during=None):
    """run.sh with ``args`` to ``out``; ``during(proc)`` is called while it runs. Its metrics.json."""
    proc = subprocess.Popen(
        [RUN, "--out", str(out), "--quiet", "--no-report", *args],  # (the metrics are what these tests read)
        env=env_for(domain),
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,  # (its nodes in its process group: a run that times out leaves none behind)
    )
    try:
        if during is not None:
            during(proc)
        _, err = proc.communicate(timeout=timeout)
    finally:
        try:  # (also a launcher that died on its own: none of its nodes stays behind)
            os.killpg(proc.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        if proc.returncode is None:
            proc.communicate()
    assert proc.returncode == 0, err[-3000:]
    return json.loads((out / "metrics.json").read_text())


def node_pid(run_dir, module: str, timeout_s: float = 60.0) -> int:
    """The pid of the node process of ``module`` that runs with ``run_dir``'s params file."""
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        for pid in os.listdir("/proc"):
            if not pid.isdigit():
                continue
            try:
                cmd = open(f"/proc/{pid}/cmdline", "rb").read().split(b"\0")
            except OSError:
                continue
            if module.encode() in cmd and str(run_dir / "params.yaml").encode() in cmd:
                return int(pid)
        time.sleep(0.2)
    raise AssertionError(f"no {module} process for {run_dir}")


def wait_for_log(path, text: str, timeout_s: float = 90.0) -> None:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if path.exists() and text in path.read_text(errors="replace"):
            return
        time.sleep(0.1)
    raise AssertionError(f"{text!r} not in {path} within {timeout_s} s")


def nothing_late(m: dict) -> bool:
    """No command reached a vehicle a plant step late, and no controller took an old state or reference."""
    t = m["timing"]
    late_cmd = any(t["plant"].get(f"{v}_latency_ms", {}).get("max", 0.0) > 0.0 for v in ("usv", "uav"))
    ctl = [t[c] for c in ("usv_controller", "uav_controller") if c in t]
    late_in = any(c.get("reference_late", 0) > 0 or c.get("state_age_ms", {}).get("max", 0.0) > 0.0 for c in ctl)
    return not (late_cmd or late_in)


@pytest.mark.slow
@pytest.mark.parametrize("scenario", ["ship_short", "drone_short"])
def test_the_free_run_completes_near_the_lock_step_of_the_same_seed(tmp_path, scenario):
    """The free run (R = 2) completes, with the timing of each node recorded, and its MAE z_se and psi_e
    are those of the lock-step run of the same seed: equal (to 0.5 %) when every message came within
    its period (then the free run is the lock-step's discrete system: the command held over each
    period from the state at its start; measured: equal to the printed digits at R = 2), else within
    5 % (z_se) and 20 % (psi_e): a reference or a command one period late moves the heading loop most
    (measured at R = 5 on 2 busy cores: psi_e +7 %, z_se +0.0 %)."""
    scen = str(ROOT / "config" / "scenarios" / "ship_short.yaml")
    if scenario == "drone_short":
        scen = tmp_path / "drone_short.yaml"
        scen.write_text(DRONE_SHORT + "plant:\n  ros__parameters:\n    max_steps: 400\n")
    domain = free_domain_id(60)
    # (the lock-step run in one process: its metrics are the multi-process run's, test_single_process.py)
    lock = run_sh(tmp_path / "lock", "--scenario", str(scen), "--single-process", domain=domain)
    free = run_sh(tmp_path / "free", "--scenario", str(scen), "--free-run", "--rate", "2", domain=domain)
    assert free["mode"] == "free_run" and free["realtime_rate"] == 2.0
    if scenario == "ship_short":
        assert free["usv"]["path_completed"] and lock["usv"]["path_completed"]
    else:
        assert free["uav"]["max_tilt_deg"] < 30.0 and abs(free["sim_time_s"] - lock["sim_time_s"]) < 0.2
    exact = nothing_late(free)
    for key, margin in (("mae_z_se_m", 0.05), ("mae_psi_e_deg", 0.20)):
        a, b = free["usv"][key], lock["usv"][key]
        assert abs(a - b) <= (0.005 if exact else margin) * b, (key, a, b, free["timing"])
    t = free["timing"]
    nodes = {"plant", "guidance", "usv_controller"} | ({"uav_controller"} if scenario == "drone_short" else set())
    assert nodes <= set(t), t
    for n in nodes - {"plant"}:
        assert t[n]["ticks"] >= 0.9 * free["sim_time_s"] / 0.1, (n, t[n])
        assert t[n]["compute_ms"]["p50"] < t[n]["budget_ms"], (n, t[n])
    assert t["plant"]["usv_latency_n"] >= 0.9 * free["sim_time_s"] / 0.1
    # (a plant step is 50 ms of sim time: a command applied a step late shows as 50 ms)
    assert t["plant"]["usv_latency_ms"]["p50"] in (0.0, 50.0)
    # the failsafe engages only where the plant itself fell behind (a busy machine can stall it 0.5 s)
    late_plant = t["plant"]["pace_misses"] + t["plant"]["drops"] > 0
    assert free["failsafe"]["usv_controller"]["engaged"] == 0 or late_plant, (free["failsafe"], t["plant"])


# a mission leg of 600 m with the drone's separation early on (it flies 50 to 75 m away from 30 s to 115 s)
DRONE_SHORT = """/**:
  ros__parameters:
    uav_enabled: true
guidance:
  ros__parameters:
    usv:
      waypoints_x: [0.0, 400.0, 600.0]
      waypoints_y: [2000.0, 2000.0, 1900.0]
    uav:
      w_start_s_m: 40.0
      w_end_s_m: 500.0
      l_a_m: 60.0
      w_set_m: 150.0
      r_turn_m: 30.0
      z_set_m: 20.0
"""


@pytest.mark.slow
def test_a_paused_plant_engages_the_controllers_failsafe_and_fresh_state_releases_it(tmp_path):
    """SIGSTOP the plant for 2 s mid-run: its clock stops with it, so the controller's failsafe engages
    on the wall clock (no state for 0.3 s / R, at least 0.5 s), says ERROR and why in its log, and
    releases on the first fresh state after SIGCONT; the plant drops the 2 s instead of racing; the
    run completes."""
    out = tmp_path / "paused"

    def pause(proc):
        wait_for_log(out / "logs" / "plant.log", "the clock runs")
        time.sleep(3.0)
        pid = node_pid(out, "usvuav_sim.nodes.plant_node")
        os.kill(pid, signal.SIGSTOP)
        time.sleep(2.0)
        os.kill(pid, signal.SIGCONT)

    m = run_sh(out, "--scenario", "ship_short", "--free-run", "--rate", "4", domain=free_domain_id(64), during=pause)
    f = m["failsafe"]["usv_controller"]
    assert f["engaged"] >= 1 and f["reasons"].get("no_state", 0) >= 1 and not f["active"], f
    assert 1.0 <= f["longest_s"] <= 3.0, f  # (2 s less the 0.5 s to notice, on the wall clock)
    assert m["timing"]["plant"]["dropped_wall_s"] >= 1.5, m["timing"]["plant"]
    log = (out / "logs" / "usv_controller.log").read_text()
    assert "failsafe engaged (no state for" in log and "failsafe released (fresh state)" in log
    assert m["usv"]["path_completed"]


@pytest.mark.slow
def test_a_killed_controller_leaves_the_ship_on_its_safe_command_until_it_is_back(tmp_path):
    """SIGKILL the ship's controller (run.sh --respawn starts it again): the ship's commands stop, and
    its actuator interface, in the clock's time, replaces the last one by the safe command (tau_r = 0,
    tau_u ramped down) after max_age_s = 1 s, for as long as the controller is away; the respawned
    controller resumes on the clock's current tick and the run completes."""
    out = tmp_path / "killed"

    def kill(proc):
        wait_for_log(out / "logs" / "plant.log", "the clock runs")
        time.sleep(3.0)
        os.kill(node_pid(out, "usvuav_control.nodes.usv_controller_node"), signal.SIGKILL)

    m = run_sh(
        out,
        "--scenario",
        "ship_short",
        "--free-run",
        "--rate",
        "4",
        "--respawn",
        domain=free_domain_id(68),
        during=kill,
    )
    assert [r["node"] for r in m["respawns"]] == ["usv_controller"]
    s = m["safe_command"]["usv"]
    # away for the respawn (some seconds of wall, x 4 in sim time), less the 1 s before the policy acts
    assert s["engaged"] >= 1 and s["longest_s"] >= 2.0, s
    assert m["usv"]["path_completed"], m["usv"]


@pytest.mark.slow
@pytest.mark.serial
def test_a_drone_whose_link_is_down_10_s_while_away_holds_then_returns(tmp_path):
    """The drone's link down from 50 s to 60 s while the drone is 55 m from the ship (the free run of
    DRONE_SHORT at R = 4): it levels, holds from 2 s into the outage, returns from 6 s, and is nearer
    the ship at the end of the outage than where its return began; once the link is back its law
    takes it to the rendezvous as before. (Each rung lasts 4 s of the clock, within a few plant steps
    and the command's latency at the end of the outage: 0.5 s.) Serial: the drone's loop at R = 4 needs
    a host that keeps the pace; beside the parallel part it once missed it on 34 % of the plant's steps
    (1156 of 3360), its commands came late and it tipped to 71 deg."""
    scen = tmp_path / "away.yaml"
    scen.write_text(
        DRONE_SHORT + "quantizer_channel:\n  ros__parameters:\n    uav:\n"
        "      faults: {outage_start_s: [50.0], outage_end_s: [60.0]}\n"
    )
    m = run_sh(tmp_path / "away", "--scenario", str(scen), "--free-run", "--rate", "4", domain=free_domain_id(72))
    u = m["safe_command"]["uav"]
    assert u["hold"]["engaged"] >= 1 and abs(u["hold"]["longest_s"] - 4.0) <= 0.5, u
    assert u["return"]["engaged"] >= 1 and abs(u["return"]["longest_s"] - 4.0) <= 0.5, u
    from pathlib import Path

    from usvuav_sim.analysis.runs import read_run_data

    d = read_run_data(Path(tmp_path / "away" / "bag"))
    t_s, ship = d.series["pose"]
    t_u, uav = d.series["uav_pose"]

    def dist(t):
        i, j = np.searchsorted(t_s, int(t * 1e9)), np.searchsorted(t_u, int(t * 1e9))
        return float(np.hypot(*(uav[j, :2] - ship[i, :2])))

    assert dist(50.0) > 30.0  # (away)
    assert dist(60.0) < dist(56.0) - 5.0, (dist(56.0), dist(60.0))
    assert m["uav"]["rendezvous_distance_m"] < 2.0 and m["usv"]["path_completed"]


@pytest.mark.slow
def test_the_bag_of_a_free_run_replays(tmp_path, ros_context):
    """A free run's bag (states at the plant's 20 Hz, the rest at 10 Hz) replays whole."""
    from usvuav_sim.bag.info import bag_info
    from usvuav_sim.bag.replay import replay

    scen = tmp_path / "short.yaml"
    scen.write_text("plant:\n  ros__parameters:\n    max_steps: 100\n")
    run_sh(tmp_path / "fr", "--scenario", str(scen), "--free-run", "--rate", "4", domain=free_domain_id(76))
    info = bag_info(tmp_path / "fr" / "bag")
    counts = {t["name"]: t["count"] for t in info["topics"]}
    assert counts["/usv/pose"] >= 2 * counts["/usv/cmd"] - 2, counts
    seen = {}
    lock = threading.Lock()

    def sink(topic, data, t_ns):
        with lock:
            seen[topic] = seen.get(topic, 0) + 1

    res = replay(tmp_path / "fr" / "bag", rate=50.0, sink=sink, context=ros_context)
    assert res.published == sum(counts.values()) and seen == counts


VESSEL = ["usv/pose:=/vessel/pose", "usv/twist:=/vessel/twist", "usv/cmd:=/vessel/cmd"]


@pytest.mark.slow
def test_an_external_vehicle_on_remapped_topics_closes_the_loop(tmp_path):
    """run.sh --external-plant starts every node but the plant, their vehicle topics renamed by the
    scenario's remappings; the project's own plant, started apart as a vehicle that publishes
    /vessel/pose and /vessel/twist and takes /vessel/cmd, closes the loop: the path is sailed, the run
    ends when the guidance says it is finished, and the bag holds the states under the system's own
    names, at the vehicle's 20 Hz."""
    scen = tmp_path / "vessel.yaml"
    scen.write_text(
        "scenario:\n  remappings: [" + ", ".join(f"'{r}'" for r in VESSEL) + "]\n"
        "guidance:\n  ros__parameters:\n    usv:\n      waypoints_x: [0.0, 150.0, 250.0]\n"
        "      waypoints_y: [2000.0, 2000.0, 1900.0]\n"
    )
    out = tmp_path / "ext"
    domain = free_domain_id(80)
    vehicle = {}

    def start_vehicle(proc):
        params = out / "params.yaml"
        deadline = time.monotonic() + 60  # (the nodes start once the params file is whole)
        while not (out / "logs" / "recorder.log").exists() and time.monotonic() < deadline:
            time.sleep(0.1)
        cmd = [sys.executable, "-m", "usvuav_sim.nodes.plant_node", "--ros-args", "--params-file", str(params)]
        cmd += [a for r in VESSEL for a in ("-r", r)]
        vehicle["p"] = subprocess.Popen(
            cmd, env=env_for(domain), stdout=open(tmp_path / "vehicle.log", "w"), stderr=subprocess.STDOUT
        )

    try:
        m = run_sh(out, "--scenario", str(scen), "--external-plant", "--rate", "4", domain=domain, during=start_vehicle)
        vehicle["p"].wait(timeout=30)
    finally:
        if "p" in vehicle and vehicle["p"].poll() is None:
            vehicle["p"].kill()
    assert m["mode"] == "external_plant" and m["remappings"] == VESSEL
    assert m["usv"]["path_completed"] and m["usv"]["mae_z_se_m"] < 8.0, m["usv"]
    assert not (out / "logs" / "plant.log").exists()  # (not ours to start)
    from usvuav_sim.bag.info import bag_info

    counts = {t["name"]: t["count"] for t in bag_info(out / "bag")["topics"]}
    assert counts["/usv/pose"] >= 2 * counts["/usv/cmd"] - 4, counts
