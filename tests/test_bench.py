"""The benchmark writes what it measured (numbers only: no speed is asserted here)."""
import json
import subprocess
import sys

from usvuav_sim.run import bench


def test_ratios_from_the_blocks():
    r = {"floor": {"steps_per_s": 1000.0}, "full_system": {"steps_per_s": 250.0},
         "single_process": {"steps_per_s": 1000.0}, "cores": {"steps_per_s": 5000.0}}
    assert bench.ratios(r) == {"full_system_over_floor": 0.25, "single_process_over_full_system": 4.0,
                               "cores_over_full_system": 20.0}
    assert bench.ratios({"cores": {"steps_per_s": 5000.0}}) == {}  # nothing to compare with


def test_quick_cores_block_and_machine(tmp_path):
    out = tmp_path / "sub" / "bench.json"  # the folder does not exist yet
    p = subprocess.run([sys.executable, "-m", "usvuav_sim.run.bench", "--quick", "--only", "cores", "--out", str(out)],
                       capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr[-2000:]
    r = json.loads(out.read_text())
    assert r["machine"]["cores"] >= 1 and r["versions"]["rclpy"]
    c = r["cores"]
    assert c["finished"] and not c["rclpy_imported"] and c["steps_per_s"] > 0
    assert "cores, plain Python" in p.stdout


def test_quick_viz_block_counts_what_the_viewer_got(tmp_path):
    """The viz row: the full system with --viz and a viewer reading every topic; the lock-step
    loses no step, and the viewer got at least one message per step of each per-step topic."""
    import os

    from conftest import free_domain_id
    from usvuav_msgs_py import topics

    out = tmp_path / "bench.json"
    env = dict(os.environ, ROS_DOMAIN_ID=str(free_domain_id(71)), ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")
    p = subprocess.run([sys.executable, "-m", "usvuav_sim.run.bench", "--quick", "--only", "viz", "--out", str(out)],
                       capture_output=True, text=True, timeout=600, env=env)
    assert p.returncode == 0, p.stderr[-2000:]
    v = json.loads(out.read_text())["viz"]
    assert v["returncode"] == 0 and v["bag_complete"] and v["steps"] == 832
    seen = v["viewer"]
    assert seen["error"] is None and seen["topics_subscribed"] == len(topics.recorded_topics(uav=False))
    # the viewer subscribes while the nodes discover each other (seconds before step 0: at most a
    # few steps can pass first), its backlog holds 1024 messages: the per-step topics arrive whole
    # from its subscription on, one time update per /clock
    n = seen["per_topic"]["/clock"]
    assert 0.9 * 832 <= n <= 832 and abs(seen["per_topic"]["/usv/pose"] - n) <= 1
    assert seen["time_messages"] == n
    assert "full system + --viz + viewer" in p.stdout
