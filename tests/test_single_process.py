"""Single-process mode (every node in one process, one executor) against the multi-process
run.sh: same seed, same bag contents on the loop, same metrics. No timing assertions."""

import json
import os
import signal
import subprocess
import sys
import time

import pytest
from conftest import ROOT, free_domain_id

pytestmark = pytest.mark.slow

RUN = str(ROOT / "scripts" / "run.sh")
SEED = 3
# the ship and the drone on the short path (tests/test_inprocess_loop.py UAV_SHORT)
UAV_SHORT_YAML = """\
scenario:
  description: "ship_short with the UAV: a short detour"
/**:
  ros__parameters:
    uav_enabled: true
guidance:
  ros__parameters:
    usv:
      waypoints_x: [0.0, 150.0, 250.0]
      waypoints_y: [2000.0, 2000.0, 1900.0]
    uav:
      w_start_s_m: 20.0
      w_end_s_m: 130.0
      l_a_m: 30.0
      w_set_m: 60.0
      r_turn_m: 5.0
      z_set_m: 10.0
      climb_rate_mps: 1.0
"""
CASES = {"ship_short": 60, "uav_short": 62}  # domain offsets: run.sh gets offset, single process offset + 1
COMPARED_TOPICS = ["/usv/pose", "/usv/twist", "/usv/cmd", "/uav/pose", "/uav/twist", "/uav/cmd"]


def ros_env(offset: int) -> dict:
    return dict(os.environ, ROS_DOMAIN_ID=str(free_domain_id(offset)), ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")


def raw_by_stamp(bag, topics):
    """{topic: [(log time, CDR bytes)]} sorted by log time (the sim-time stamp)."""
    from rosbags.rosbag2 import Reader

    out = {}
    with Reader(bag) as reader:
        conns = [c for c in reader.connections if topics is None or c.topic in topics]
        for conn, t, raw in reader.messages(connections=conns):
            out.setdefault(conn.topic, []).append((t, bytes(raw)))
    return {k: sorted(v) for k, v in out.items()}


@pytest.fixture(scope="module", params=list(CASES))
def both_modes(request, tmp_path_factory):
    """One scenario run twice with seed 3: run.sh (a process per node), then
    run_single_process in this process. One after the other, not side by side: on a
    2-core machine a starved multi-process recorder can lose the end of a run when the
    plant exits before its last samples are acknowledged."""
    from usvuav_msgs_py.params import load_config
    from usvuav_sim.run.single_process import run_single_process

    base = tmp_path_factory.mktemp(request.param)
    scenario = request.param
    if scenario == "uav_short":
        scenario = str(base / "uav_short.yaml")
        (base / "uav_short.yaml").write_text(UAV_SHORT_YAML)
    offset = CASES[request.param]
    multi, single = base / "multi", base / "single"
    p = subprocess.run(
        [RUN, "--scenario", scenario, "--out", str(multi), "--seed", str(SEED), "--quiet", "--no-report"],
        env=ros_env(offset),
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert p.returncode == 0, p.stderr[-3000:]
    cfg = load_config(scenario, {"/**": {"seed": SEED}})
    res = run_single_process(cfg, single, quiet=True, domain_id=free_domain_id(offset + 1), wall_limit_s=60.0)
    return {"cfg": load_config(scenario, {"/**": {"seed": SEED}}), "res": res, "multi": multi, "single": single}


def test_single_process_run_completes(both_modes):
    res = both_modes["res"]
    assert not res["aborted"], res["reason"]
    assert res["exit_code"] == 0 and res["lost_commands"] == 0
    assert 300 <= res["steps"] <= 2000
    assert res["bag_messages"] > res["steps"]
    assert set(res["nodes"]) >= {"recorder", "guidance", "usv_controller", "quantizer_channel", "plant"}
    assert ("uav_controller" in res["nodes"]) == both_modes["cfg"]["plant"]["uav_enabled"]


def test_metrics_identical_to_multi_process(both_modes):
    from usvuav_sim.analysis.runs import compute_metrics, json_default

    cfg = both_modes["cfg"]
    m_multi = compute_metrics(both_modes["multi"], cfg)
    m_single = compute_metrics(both_modes["single"], cfg)
    assert m_single["steps"] == m_multi["steps"] == both_modes["res"]["steps"]
    assert m_single["usv"] == m_multi["usv"]
    assert m_single["usv"]["path_completed"]
    if cfg["plant"]["uav_enabled"]:
        assert "uav" in m_single and m_single["uav"] == m_multi["uav"]
        assert "accompany_again" in m_single["uav"]["phase_times_s"]
    assert m_single == m_multi
    # and what run.sh wrote itself agrees
    written = json.loads((both_modes["multi"] / "metrics.json").read_text())
    assert {k: written[k] for k in m_multi} == json.loads(json.dumps(m_multi, default=json_default))


def test_loop_messages_bit_identical(both_modes):
    """The states and the delivered commands of every step, byte for byte (CDR)."""
    steps = both_modes["res"]["steps"]
    a = raw_by_stamp(both_modes["multi"] / "bag", COMPARED_TOPICS)
    b = raw_by_stamp(both_modes["single"] / "bag", COMPARED_TOPICS)
    assert set(a) == set(b) and "/usv/cmd" in a
    for topic in a:
        assert len(a[topic]) == len(b[topic]) == steps, topic
        assert a[topic] == b[topic], topic


def test_whole_bags_identical(both_modes):
    """Every recorded topic, clock, references, status and diagnostics included: the same
    messages, byte for byte (compared as sets per stamp: several nodes publish /diagnostics)."""
    a = raw_by_stamp(both_modes["multi"] / "bag", None)
    b = raw_by_stamp(both_modes["single"] / "bag", None)
    assert set(a) == set(b) and {"/clock", "/guidance/status", "/diagnostics"} <= set(a)
    for topic in a:
        assert sorted(a[topic]) == sorted(b[topic]), topic


def test_sigint_stops_and_closes_the_bag(tmp_path):
    """Ctrl-C in the middle of the mission: the run stops, the bag is closed and readable."""
    from usvuav_sim.bag import reader as bagio

    out = tmp_path / "run"
    log = tmp_path / "stderr.txt"
    with open(log, "w") as err:
        p = subprocess.Popen(
            [sys.executable, "-m", "usvuav_sim.run.single_process", "--out", str(out), "--wall-limit", "120"],
            env=ros_env(64),
            stdout=subprocess.DEVNULL,
            stderr=err,
        )
    try:
        deadline = time.monotonic() + 30
        while "starting lock-step" not in log.read_text() and time.monotonic() < deadline and p.poll() is None:
            time.sleep(0.1)
        assert "starting lock-step" in log.read_text(), log.read_text()[-2000:]
        time.sleep(1.0)
        p.send_signal(signal.SIGINT)
        rc = p.wait(timeout=30)
    finally:
        if p.poll() is None:
            p.kill()
            p.wait()
    assert rc == 1, log.read_text()[-2000:]
    m = json.loads((out / "metrics.json").read_text())
    assert m["aborted"] and m["reason"].startswith("interrupted by signal SIGINT")
    assert m["steps"] > 0
    data = bagio.read_bag(out / "bag", ["/usv/pose"])
    assert len(data["/usv/pose"]) == m["steps"] == m["single_process"]["steps"]
