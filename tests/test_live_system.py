"""A live system seen the ROS way: topic inspection during a real-time run, and two
systems in two namespaces on one domain."""

import json
import os
import re
import subprocess
import sys
import time

import pytest
from conftest import ROOT, free_domain_id

pytestmark = pytest.mark.slow

RUN = str(ROOT / "scripts" / "run.sh")


def env_for(domain: int) -> dict:
    return dict(os.environ, ROS_DOMAIN_ID=str(domain), ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST", PYTHONUNBUFFERED="1")


def topic_tool(domain, *args, timeout=60):
    return subprocess.run(
        [sys.executable, "-m", "usvuav_sim.tools.topic", *args],
        env=env_for(domain),
        capture_output=True,
        text=True,
        timeout=timeout,
    )


def short_scenario(tmp_path, steps):
    f = tmp_path / "short.yaml"
    f.write_text(
        f"plant:\n  ros__parameters:\n    max_steps: {steps}\n"
        "guidance:\n  ros__parameters:\n    usv:\n      waypoints_x: [0.0, 150.0, 250.0]\n"
        "      waypoints_y: [2000.0, 2000.0, 1900.0]\n"
    )
    return f


# what `usvuav-topic list -t` must show during a ship-only run
LIVE_TOPICS = {
    "/clock": "rosgraph_msgs/msg/Clock",
    "/usv/pose": "geometry_msgs/msg/PoseStamped",
    "/usv/twist": "geometry_msgs/msg/TwistStamped",
    "/usv/reference/pose": "geometry_msgs/msg/PoseStamped",
    "/usv/reference/twist": "geometry_msgs/msg/TwistStamped",
    "/usv/cmd_raw": "geometry_msgs/msg/WrenchStamped",
    "/usv/cmd": "geometry_msgs/msg/WrenchStamped",
    "/guidance/status": "diagnostic_msgs/msg/DiagnosticArray",
    "/diagnostics": "diagnostic_msgs/msg/DiagnosticArray",
}


def listed(listing: str, topic: str, mtype: str) -> bool:
    return re.search(rf"^{re.escape(topic)} \[{re.escape(mtype)}\]", listing, re.M) is not None


def test_inspection_during_a_realtime_run(tmp_path):
    domain = free_domain_id(90)
    scen = short_scenario(tmp_path, 600)  # 60 s of sim time, 60 s wall in real time
    run = subprocess.Popen(
        [
            RUN,
            "--scenario",
            str(scen),
            "--out",
            str(tmp_path / "rt"),
            "--quiet",
            "--no-report",
            "--realtime",
            "--rate",
            "1",
        ],
        env=env_for(domain),
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        time.sleep(4.0)  # let the system come up (the tools below wait for discovery themselves)
        # run.sh's checks and five node start-ups can take 20 s on a loaded machine, and discovery is
        # gradual: look again until every topic is seen, for at most 40 s of wall time (the run has
        # more topics than these, so a count of lines says nothing)
        deadline = time.monotonic() + 40.0
        while True:
            listing = topic_tool(domain, "list", "-t", "--timeout", "20")
            if all(listed(listing.stdout, t, m) for t, m in LIVE_TOPICS.items()) or time.monotonic() > deadline:
                break
            time.sleep(1.0)
        hz = topic_tool(domain, "hz", "/usv/pose", "--duration", "10", "--timeout", "20")
        echo = topic_tool(domain, "echo", "/usv/pose", "--once", "--timeout", "20")
        out, err = run.communicate(timeout=120)
    finally:
        if run.poll() is None:
            run.kill()
    assert run.returncode == 0, err[-2000:]
    for topic, mtype in LIVE_TOPICS.items():
        assert listed(listing.stdout, topic, mtype), (topic, listing.stdout)
    # the control rate, 10 Hz in real time, within 10 %, over hz's whole window (its last report)
    rates = re.findall(r"average rate: ([0-9.]+)", hz.stdout)
    assert rates, hz.stdout + hz.stderr
    assert abs(float(rates[-1]) - 10.0) <= 1.0, hz.stdout
    assert "position:" in echo.stdout and "frame_id: map" in echo.stdout
    metrics = json.loads((tmp_path / "rt" / "metrics.json").read_text())
    assert metrics["realtime_rate"] == 1.0 and metrics["usv"]["lost_commands"] == 0


def test_two_namespaced_systems_on_one_domain(tmp_path):
    from usvuav_sim.bag.info import bag_info

    domain = free_domain_id(95)
    scen = short_scenario(tmp_path, 300)
    procs = {
        ns: subprocess.Popen(
            [
                RUN,
                "--scenario",
                str(scen),
                "--out",
                str(tmp_path / ns),
                "--quiet",
                *(() if ns == "alpha" else ("--no-report",)),  # (alpha's report: a namespaced bag's figures)
                "--namespace",
                ns,
                "--seed",
                "5",
            ],
            env=env_for(domain),
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
        )
        for ns in ("alpha", "beta")
    }
    results = {ns: p.communicate(timeout=240) for ns, p in procs.items()}
    metrics = {}
    for ns, p in procs.items():
        assert p.returncode == 0, results[ns][1][-2000:]
        info = bag_info(tmp_path / ns / "bag")
        names = [t["name"] for t in info["topics"]]
        assert names and all(n.startswith(f"/{ns}/") for n in names), names
        counts = {t["name"]: t["count"] for t in info["topics"]}
        # its own steps only, none of the other system's (on failure: what the recorder said)
        rec_log = tmp_path / ns / "logs" / "recorder.log"
        assert counts[f"/{ns}/usv/pose"] == 300, (
            counts,
            rec_log.read_text()[-3000:] if rec_log.is_file() else "",
            results[ns][1][-2000:],
        )
        metrics[ns] = json.loads((tmp_path / ns / "metrics.json").read_text())
    a, b = metrics["alpha"], metrics["beta"]
    assert a["usv"] == b["usv"]  # same seed, same run, side by side
    report = tmp_path / "alpha" / "report"
    assert (report / "fig5_trajectories.png").stat().st_size > 1000 and not (tmp_path / "beta" / "report").exists()


def test_two_runs_at_once_do_not_see_each_other(tmp_path):
    """Each run (and each test run) has its own domain: two runs side by side, same topic
    names, different seeds and lengths, each bag holds only its own messages."""
    from usvuav_sim.bag.info import bag_info

    runs = {}
    for i, steps in enumerate((200, 260)):
        (tmp_path / f"s{i}").mkdir()
        scen = short_scenario(tmp_path / f"s{i}", steps)
        runs[steps] = subprocess.Popen(
            [
                RUN,
                "--scenario",
                str(scen),
                "--out",
                str(tmp_path / f"r{steps}"),
                "--quiet",
                "--no-report",
                "--seed",
                str(i + 1),
            ],
            env=env_for(free_domain_id(97 + i)),
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
        )
    for steps, p in runs.items():
        _, err = p.communicate(timeout=240)
        assert p.returncode == 0, err[-2000:]
        counts = {t["name"]: t["count"] for t in bag_info(tmp_path / f"r{steps}" / "bag")["topics"]}
        assert counts["/usv/pose"] == steps and counts["/clock"] == steps
