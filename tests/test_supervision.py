"""Supervision: a node killed mid-run, Ctrl-C at a random moment; nothing recorded is lost."""

import json
import os
import random
import re
import signal
import subprocess
import time

import pytest
from conftest import ROOT, free_domain_id

# the tests that bound a wall-clock time (nodes gone within 2 s or 5 s, a paced run's last step)
# are `serial`: run alone, after the parallel part; the respawn is not bounded by the wall clock
pytestmark = pytest.mark.slow

RUN = str(ROOT / "scripts" / "run.sh")


def start(run_dir, *args, offset):
    env = dict(os.environ, ROS_DOMAIN_ID=str(free_domain_id(offset)), ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")
    return subprocess.Popen(
        [RUN, "--scenario", "ship_waypoints", "--out", str(run_dir), "--quiet", *args],
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )


def node_pids(run_dir, module=None):
    """pids of the node processes started for this run (their command line holds its params file)."""
    marker = str((run_dir / "params.yaml").resolve())
    out = subprocess.run(["ps", "-ww", "-eo", "pid=,args="], capture_output=True, text=True).stdout
    return [
        int(line.split(None, 1)[0])
        for line in out.splitlines()
        if marker in line and (module is None or module in line)
    ]


def wait_started(run_dir, limit=60.0):
    log = run_dir / "logs" / "plant.log"
    t_end = time.monotonic() + limit
    while time.monotonic() < t_end:
        if log.exists() and "starting" in log.read_text():
            return time.monotonic()
        time.sleep(0.05)
    raise AssertionError("the run did not start")


def gone_within(run_dir, seconds):
    t_end = time.monotonic() + seconds
    while time.monotonic() < t_end:
        if not node_pids(run_dir):
            return True
        time.sleep(0.1)
    return False


def cleanup(run, run_dir):
    """Whatever the test's outcome, leave no process of the run behind."""
    if run.poll() is None:
        run.kill()
        run.wait()
    for pid in node_pids(run_dir):
        try:
            os.kill(pid, signal.SIGKILL)
        except ProcessLookupError:
            pass


def read_clock_stamps(bag):
    from usvuav_sim.bag import reader as bagio

    data = bagio.read_bag(bag, ["/clock", "/usv/pose"])
    return [m.clock.sec + m.clock.nanosec * 1e-9 for _, m in data["/clock"]], len(data["/usv/pose"])


def kill_usv_controller_mid_run(d):
    """SIGKILL the run's USV controller 2 s after the lock-step started."""
    wait_started(d)
    time.sleep(2.0)
    pids = node_pids(d, "usvuav_control.nodes.usv_controller_node")
    assert len(pids) == 1
    os.kill(pids[0], signal.SIGKILL)


@pytest.mark.serial
def test_killed_controller_aborts_the_run_cleanly(tmp_path):
    d = tmp_path / "kill"
    run = start(d, "--no-report", offset=100)
    try:
        kill_usv_controller_mid_run(d)
        assert gone_within(d, 5.0), "node processes still up 5 s after the kill"
        _, err = run.communicate(timeout=60)
    finally:
        cleanup(run, d)
    assert run.returncode == 1
    assert "usv_controller" in err and "-9" in err
    m = json.loads((d / "metrics.json").read_text())
    assert m["aborted"] and "usv_controller" in m["reason"]
    stamps, n_pose = read_clock_stamps(d / "bag")  # the bag is closed and readable
    assert n_pose > 100 and stamps == sorted(stamps)


@pytest.mark.serial
def test_ctrl_c_at_a_random_moment_keeps_everything_recorded(tmp_path):
    d = tmp_path / "int"
    rate = 5.0  # paced: sim time = rate x wall time since the start, so the signal's sim time is known
    run = start(d, "--realtime", "--rate", str(rate), offset=101)
    try:
        t0 = wait_started(d)
        time.sleep(random.uniform(3.0, 8.0))
        t_sig = time.monotonic()
        run.send_signal(signal.SIGINT)
        assert gone_within(d, 2.0), "node processes still up 2 s after Ctrl-C"
        _, err = run.communicate(timeout=60)
    finally:
        cleanup(run, d)
    assert (
        "SIGINT: stopping the nodes, closing the bag and writing metrics.json; the report follows (Ctrl-C "
        "again to skip it)"
        in err
        and "run.sh: writing the report (Ctrl-C again to skip it)" in err
    )
    assert (d / "report" / "report.md").is_file() and "Traceback" not in err
    m = json.loads((d / "metrics.json").read_text())
    assert m["aborted"] and "interrupted" in m["reason"]
    stamps, n_pose = read_clock_stamps(d / "bag")
    sim_at_signal = rate * (t_sig - t0)
    # the last recorded step is from the last second (of wall time) before the signal
    assert sim_at_signal - rate * 1.0 <= stamps[-1] <= sim_at_signal + rate * 0.5, (stamps[-1], sim_at_signal)
    assert n_pose == len(stamps)


@pytest.mark.serial
@pytest.mark.parametrize("second_after_s", [0.3, 1.5])
def test_two_ctrl_c_stop_the_nodes_within_2_s_and_skip_the_report(tmp_path, second_after_s):
    """Ctrl-C twice, the second 0.3 s after the first (while the nodes stop) or once they are gone
    (while metrics.json or the report is written): the nodes gone within 2 s all the same, the bag
    closed and metrics.json written, no report, no traceback."""
    d = tmp_path / "twice"
    run = start(d, offset=104 + int(2 * second_after_s))
    try:
        wait_started(d)
        time.sleep(random.uniform(1.0, 3.0))
        run.send_signal(signal.SIGINT)
        t_sig = time.monotonic()
        time.sleep(second_after_s)
        run.send_signal(signal.SIGINT)
        assert gone_within(d, 2.0 - (time.monotonic() - t_sig)), "node processes still up 2 s after Ctrl-C"
        _, err = run.communicate(timeout=60)
    finally:
        cleanup(run, d)
    assert run.returncode == 1 and "report skipped (Ctrl-C)" in err and "Traceback" not in err, err[-2000:]
    assert not (d / "report" / "report.md").exists()
    m = json.loads((d / "metrics.json").read_text())
    assert m["aborted"] and m["reason"] == "interrupted by signal SIGINT" and m["steps"] > 0
    stamps, n_pose = read_clock_stamps(d / "bag")  # closed by its recorder: readable without a reindex
    assert (d / "bag" / "metadata.yaml").is_file() and n_pose == len(stamps) and abs(m["steps"] - len(stamps)) <= 1


def test_killed_controller_is_respawned_and_the_path_completes(tmp_path):
    d = tmp_path / "respawn"
    run = start(d, "--respawn", "--no-report", offset=102)
    try:
        kill_usv_controller_mid_run(d)
        _, err = run.communicate(timeout=300)
    finally:
        cleanup(run, d)
    assert run.returncode == 0, err[-2000:]
    m = json.loads((d / "metrics.json").read_text())
    assert not m["aborted"] and m["usv"]["path_completed"]
    assert [r["node"] for r in m["respawns"]] == ["usv_controller"] and m["respawns"][0]["exit_code"] == -9
    log = (d / "logs" / "usv_controller.log").read_text()
    assert log.count("law adaptive_fuzzy_dsc: its state initialised from the configuration") == 2  # start, respawn


def test_a_sigint_is_kept_when_a_sigterm_follows():
    """Ctrl-C of a run with a respawned node: the terminal's SIGINT, then the launcher's SIGTERM;
    the node keeps SIGINT's acknowledgement budget (runtime.run_node), a SIGTERM alone gets its own."""
    from usvuav_msgs_py.runtime import stop_signal

    assert stop_signal(None, signal.SIGTERM) == signal.SIGTERM
    assert stop_signal(signal.SIGINT, signal.SIGTERM) == signal.SIGINT
    assert stop_signal(signal.SIGTERM, signal.SIGINT) == signal.SIGINT


def test_ctrl_c_of_a_run_without_its_report_promises_none(capsys):
    """run.sh --no-report: the first Ctrl-C says what is still written, no report after it; the
    second says nothing of one."""
    from usvuav_sim.run.interrupts import Interrupts

    for report in (True, False):
        it = Interrupts(report=report)
        it(signal.SIGINT, None)
        it(signal.SIGINT, None)
        err = capsys.readouterr().err
        assert "closing the bag and writing metrics.json" in err and it.first == signal.SIGINT
        assert ("report" in err) == report, err


@pytest.mark.serial
def test_a_recorder_killed_at_a_random_step_loses_only_what_had_not_reached_its_disk(tmp_path):
    """SIGKILL the recorder at a random moment of a paced run: run.sh says so, reindexes the bag (no
    metadata.yaml, no MCAP summary) and computes the metrics of what was recorded, marked aborted. The
    recorder puts its chunk on the disk every recorder.flush_every_s of sim time, so what is lost is at
    most that, plus the one wall second of slack of the paced run (the recorder keeps up at 10x)."""
    d = tmp_path / "rec"
    rate = 10.0
    run = start(d, "--realtime", "--rate", str(rate), offset=103)
    delay = random.uniform(2.0, 6.0)
    try:
        t0 = wait_started(d)
        time.sleep(delay)
        pids = node_pids(d, "usvuav_sim.nodes.recorder_node")
        assert len(pids) == 1
        t_kill = time.monotonic()
        os.kill(pids[0], signal.SIGKILL)
        assert gone_within(d, 5.0), "node processes still up 5 s after the recorder's death"
        _, err = run.communicate(timeout=120)
    finally:
        cleanup(run, d)
    assert run.returncode == 1, err[-2000:]
    assert "node recorder died with exit code -9 (killed by SIGKILL)" in err
    assert "the recorder did not close the bag: reindexed" in err
    m = json.loads((d / "metrics.json").read_text())
    assert m["aborted"] and "node recorder died" in m["reason"] and "bag unreadable" not in m["reason"]
    stamps, n_pose = read_clock_stamps(d / "bag")  # the reindexed bag reads like any other
    flush_s = 5.0  # config/defaults.yaml recorder.flush_every_s
    sim_at_kill = rate * (t_kill - t0)
    assert sim_at_kill - flush_s - rate * 1.0 <= stamps[-1] <= sim_at_kill + rate * 0.5, (delay, stamps[-1])
    # (the recorder takes each topic as it comes: the bag's last message may be a few steps past its last
    # /clock, which the bag may not hold for the step the last chunk closed at)
    assert stamps[-1] <= m["bag_reindexed"]["end_s"] <= stamps[-1] + 1.0 and stamps == sorted(stamps)
    assert abs(m["steps"] - len(stamps)) <= 1 and n_pose >= len(stamps) - 1
    report = (d / "report" / "report.md").read_text()
    assert report.lstrip().startswith("#") and "**ABORTED**" in report and not re.search(r"\bnan\b", report, re.I)


def test_a_ctrl_c_between_two_schemes_runs_no_more_and_exits_1(monkeypatch, tmp_path, capsys):
    """--schemes a,b,c with a Ctrl-C just after a's run ended well: b and c are not run, run.sh
    says so and exits 1 (the series is cut short, though no run aborted)."""
    from types import SimpleNamespace

    from usvuav_sim.run import launcher
    from usvuav_sim.run.interrupts import Interrupts

    it, ran = Interrupts(report=False), []

    def run_one(args, cfg, name, d, sch, interrupts):
        ran.append(sch)
        interrupts(signal.SIGINT, None)  # the Ctrl-C lands as the run ends, not aborted
        return {"aborted": False}

    monkeypatch.setattr(launcher, "run_one", run_one)
    schemes = ["a", "b", "c"]
    code = launcher._run_variants(
        SimpleNamespace(no_report=True),
        "x",
        schemes,
        [(s, {}) for s in schemes],
        [tmp_path / s for s in schemes],
        tmp_path,
        it,
    )
    assert code == 1 and ran == ["a"]
    assert "run.sh: 2 of 3 schemes not run (interrupted): b, c" in capsys.readouterr().err
