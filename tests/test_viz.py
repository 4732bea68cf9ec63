"""Live viewing: the Foxglove bridge (usvuav_sim.viz, nodes/foxglove_bridge_node) against a real
WebSocket client (`websockets`), the shipped layout, and what it draws.

The client (`usvuav_sim.viz.viewer.Viewer`, on `websockets`) speaks the Foxglove WebSocket
protocol (subprotocol foxglove.sdk.v1), as the Foxglove app does.
"""

import json
import os
import socket
import subprocess
import time

import pytest
from conftest import ROOT, free_domain_id, free_port

from usvuav_sim.viz.viewer import Viewer

pytestmark = pytest.mark.slow

RUN = str(ROOT / "scripts" / "run.sh")
REPLAY = str(ROOT / "scripts" / "replay.sh")


def _env(offset: int) -> dict:
    return dict(os.environ, ROS_DOMAIN_ID=str(free_domain_id(offset)), ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")


def _bag_messages(bag, topic):
    """[(log time, raw CDR bytes)] of a topic in a bag."""
    from rosbags.highlevel import AnyReader

    with AnyReader([bag]) as r:
        conns = [c for c in r.connections if c.topic == topic]
        return [(t, bytes(raw)) for _, t, raw in r.messages(connections=conns)]


def _decoded_poses(payloads):
    from usvuav_msgs_py import cdr

    return [cdr.decode_pose(p) for p in payloads]


def _assert_contiguous_part_of(received, recorded, what: str, min_count: int) -> None:
    """``received`` is a run of consecutive elements of ``recorded``, in order, ending with
    its last one (a viewer that joined after the start misses only the beginning)."""
    assert len(received) >= min_count, f"{what}: only {len(received)} received"
    start = len(recorded) - len(received)
    assert start >= 0 and received == recorded[start:], (
        f"{what}: not the bag's messages in the bag's order (received {len(received)}, bag {len(recorded)})"
    )


def _assert_served_the_bag(returncode: int, stderr: str, port: int, viewer, bag) -> None:
    """A --viz process ended well, printed its URL, and the viewer got the bag's /usv/pose bytes
    in the bag's order up to its last message."""
    assert returncode == 0, stderr[-3000:]
    assert f"open connection ws://127.0.0.1:{port}" in stderr
    recorded = _bag_messages(bag, "/usv/pose")
    _assert_contiguous_part_of(viewer.messages["/usv/pose"], recorded, "/usv/pose", min_count=len(recorded) // 2)


# ----------------------------------------------------------------------- the core, without ROS


def test_bridge_forwards_bytes_with_stamps_and_resends_latched_topics():
    from usvuav_msgs_py import cdr
    from usvuav_sim.viz.bridge import FoxgloveBridge

    bridge = FoxgloveBridge(
        {
            "/clock": "rosgraph_msgs/msg/Clock",
            "/usv/pose": "geometry_msgs/msg/PoseStamped",
            "/usv/path": "nav_msgs/msg/Path",
        },
        port=0,
        latched=["/usv/path"],
    )
    try:
        path = cdr.encode(0, "map", ())  # a header alone is a valid empty nav_msgs/Path
        bridge.forward("/usv/path", path + b"\x00\x00\x00\x00")
        bridge.forward("/no/such/topic", b"\x00\x01\x00\x00")  # ignored
        v = Viewer(bridge.port, timeout_s=10)
        v.wait_for_topics(["/clock", "/usv/pose", "/usv/path"], 10)
        adv = {c["topic"]: c for c in v.channels.values()}
        assert adv["/usv/pose"]["schemaName"] == "geometry_msgs/msg/PoseStamped"
        assert adv["/usv/pose"]["schema"].startswith("std_msgs/Header header\ngeometry_msgs/Pose pose")
        assert "time" in v.server_info["capabilities"]
        v.subscribe(["/clock", "/usv/pose", "/usv/path"])
        v.wait_for_messages(["/usv/path"], 10)
        deadline = time.monotonic() + 10
        assert v.messages["/usv/path"] == [(0, path + b"\x00\x00\x00\x00")], "the latched path on subscribing"
        pose = cdr.encode(2_300_000_000, "map", (1.0, 2.0, 0.0, 0.0, 0.0, 0.0, 1.0))
        bridge.forward("/clock", cdr.encode_clock(2_300_000_000))
        bridge.forward("/usv/pose", pose)
        while (len(v.messages.get("/usv/pose", [])) < 1 or not v.times) and time.monotonic() < deadline:
            v.pump(0.2)
        assert v.messages["/usv/pose"] == [(2_300_000_000, pose)], "the bytes as given, log time = the stamp"
        assert v.times == [2_300_000_000], "/clock sets the server's time"
        v.close()
    finally:
        bridge.close()


def test_a_viewer_waiting_for_messages_hears_the_server_close():
    """A run that ends before its first message on a topic: the wait stops with the topics, not at
    its timeout."""
    from usvuav_sim.viz.bridge import FoxgloveBridge

    bridge = FoxgloveBridge({"/usv/pose": "geometry_msgs/msg/PoseStamped"}, port=0)
    try:
        v = Viewer(bridge.port, timeout_s=10)
        v.wait_for_topics(["/usv/pose"], 10)
        v.subscribe(["/usv/pose"])
    finally:
        bridge.close()
    t0 = time.monotonic()
    with pytest.raises(ConnectionError, match=r"the server closed before a message on \['/usv/pose'\]"):
        v.wait_for_messages(["/usv/pose"], 60)
    assert time.monotonic() - t0 < 30
    v.close()


def test_marker_array_log_time_is_its_first_markers_stamp():
    from rclpy.serialization import serialize_message
    from visualization_msgs.msg import Marker, MarkerArray

    from usvuav_msgs_py import cdr

    m = Marker()
    m.header.stamp.sec, m.header.stamp.nanosec = 12, 500
    assert (
        cdr.log_time_ns("visualization_msgs/msg/MarkerArray", serialize_message(MarkerArray(markers=[m])))
        == 12 * 10**9 + 500
    )
    assert cdr.log_time_ns("visualization_msgs/msg/MarkerArray", serialize_message(MarkerArray())) is None
    assert cdr.log_time_ns("rosgraph_msgs/msg/Clock", cdr.encode_clock(7)) == 7


def test_viz_address_errors_name_the_option():
    from usvuav_sim.viz.bridge import check_viz_address, open_wide_warning

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        s.listen()
        taken = s.getsockname()[1]
        with pytest.raises(ValueError, match=f"--viz-port {taken}: cannot listen there"):
            check_viz_address("127.0.0.1", taken)
    with pytest.raises(ValueError, match="a port is 0..65535"):
        check_viz_address("127.0.0.1", 70000)
    assert check_viz_address("127.0.0.1", 0) > 0
    assert open_wide_warning("127.0.0.1") == "" and open_wide_warning("localhost") == ""
    assert "open to every host" in open_wide_warning("0.0.0.0")


def test_scene_of_the_mission_holds_path_window_and_detour():
    from usvuav_guidance.build import make_aircraft_reference, make_ship_reference
    from usvuav_guidance.scene import plan_scene
    from usvuav_msgs_py.params import load_config

    p = load_config("mission")["guidance"]
    lvs = make_ship_reference(p, (0.0, 1990.0, 0.0, 0.0, 0.0, 0.0))
    scene = plan_scene(lvs, make_aircraft_reference(p, lvs, uav=(-5.0, 2005.0, 0.0, 0.0, 0.0)))
    assert scene.path == scene.waypoints == tuple(zip(p["usv.waypoints_x"], p["usv.waypoints_y"]))
    lines = {line.name: line for line in scene.lines}
    assert set(lines) == {"separation_window", "detour", "target_area"}
    import numpy as np

    det = np.array(lines["detour"].points)
    assert np.all(det[:, 2] == p["uav.z_set_m"])
    # the target area lies L_a from the ship's path (the W2 -> W3 leg), the window on it
    w2, w3 = np.array(scene.waypoints[1]), np.array(scene.waypoints[2])
    d = (w3 - w2) / np.linalg.norm(w3 - w2)
    offset = lambda q: abs((q[0] - w2[0]) * d[1] - (q[1] - w2[1]) * d[0])  # noqa: E731
    assert all(abs(offset(q) - p["uav.l_a_m"]) < 1e-6 for q in lines["target_area"].points)
    assert all(offset(q) < 1e-6 for q in lines["separation_window"].points)


def test_scene_of_the_profile_is_the_lvs_trajectory():
    from usvuav_guidance.build import make_ship_reference
    from usvuav_guidance.scene import plan_scene
    from usvuav_msgs_py.params import load_config

    p = load_config("comparison")["guidance"]
    lvs = make_ship_reference(p, (0.0, 0.0, 0.0, 4.0, 0.0, 0.0))
    scene = plan_scene(lvs, None, dt=0.1)
    assert scene.waypoints == () and scene.lines == ()
    steps = [((a[0] - b[0]) ** 2 + (a[1] - b[1]) ** 2) ** 0.5 for a, b in zip(scene.path, scene.path[1:])]
    assert max(steps) <= p["usv.u_d"] * 1.0 + 1e-6  # a point every second at most u_d apart
    assert lvs.steps == 0, "planning does not move the LVS itself"


# ------------------------------------------------------------------------------ the layout


def test_shipped_layout_is_the_built_one_and_names_real_topics_and_fields():
    from rosbags.typesys import Stores, get_typestore

    from usvuav_msgs_py import topics
    from usvuav_sim.viz.layout import layout_json, shipped_layout_path

    text = shipped_layout_path().read_text()
    assert text == layout_json(), "config/foxglove/usvuav.json is stale: python -m usvuav_sim.viz.layout"
    layout = json.loads(text)
    recorded = topics.recorded_topics(uav=True)
    kinds = {pid.split("!")[0] for pid in layout["configById"]}
    assert kinds == {"3D", "Plot", "StateTransitions", "DiagnosticStatusPanel"}
    store = get_typestore(Stores.ROS2_JAZZY)

    def field_type(type_name, names):
        for name in names:
            fields = dict(store.fielddefs[type_name][1])
            assert name in fields, f"{type_name} has no field {name}"
            kind, spec = fields[name]
            type_name = spec[0] if isinstance(spec, tuple) else spec
        return type_name

    paths = [s["value"] for cfg in layout["configById"].values() for s in cfg.get("paths", [])]
    assert len(paths) == 8
    for path in paths:
        topic, _, rest = path.partition(".")
        assert topic in recorded, path
        if "[" not in rest:  # a plain field path: every name exists, the leaf is a number
            assert field_type(recorded[topic], rest.split(".")) == "float64", path
    three_d = next(c for pid, c in layout["configById"].items() if pid.startswith("3D"))
    assert set(three_d["topics"]) <= set(recorded)
    assert {"/usv/path", "/guidance/markers", "/usv/pose", "/uav/pose"} <= set(three_d["topics"])


# ------------------------------------------------------------------------- live, end to end


@pytest.mark.parametrize("mode", ["processes", "single_process"])
def test_live_run_serves_the_bags_messages_to_a_viewer(mode, tmp_path):
    """A run with --viz --realtime: every loop topic advertised as cdr/ros2msg; the /usv/pose
    bytes a viewer gets are the bag's, in its order; the server's time follows /clock; a viewer
    that joins mid-run gets the latched path and markers; one that drops its connection
    abruptly changes nothing (the run completes with the same metrics as without --viz)."""
    from usvuav_msgs_py import topics

    port = free_port()
    out = tmp_path / "viz"
    offset = 61 if mode == "processes" else 62
    cmd = [
        RUN,
        "--scenario",
        "ship_short",
        "--out",
        str(out),
        "--viz",
        "--viz-port",
        str(port),
        "--realtime",
        "--rate",
        "10",
        "--quiet",
        "--no-report",
    ] + (["--single-process"] if mode == "single_process" else [])
    proc = subprocess.Popen(cmd, env=_env(offset), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        viewer = Viewer(port, timeout_s=90)
        loop_topics = list(topics.recorded_topics(uav=False))
        viewer.wait_for_topics(loop_topics, 60)
        for c in viewer.channels.values():
            assert (c["encoding"], c["schemaEncoding"]) == ("cdr", "ros2msg"), c
        viewer.subscribe(loop_topics)
        deadline = time.monotonic() + 60
        while len(viewer.messages.get("/usv/pose", [])) < 50:
            assert time.monotonic() < deadline and proc.poll() is None, "no poses from the live run"
            viewer.pump(1.0)
        late = Viewer(port, timeout_s=10)  # joins mid-run
        late.wait_for_topics(["/usv/path", "/guidance/markers"], 10)
        late.subscribe(["/usv/path", "/guidance/markers"])
        crash = Viewer(port, timeout_s=10)  # subscribes to everything, then drops the connection
        crash.wait_for_topics(loop_topics, 10)
        crash.subscribe(loop_topics)
        t_late = time.monotonic() + 10
        while not {"/usv/path", "/guidance/markers"} <= set(late.messages) and time.monotonic() < t_late:
            late.pump(0.2)
            viewer.pump(0.0)
        crash.abort()
        assert {"/usv/path", "/guidance/markers"} <= set(late.messages), "a late viewer gets the latched topics"
        late.close()
        viewer.read_until_closed(120)
        stdout, stderr = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    bag = out / "bag"
    _assert_served_the_bag(proc.returncode, stderr, port, viewer, bag)
    recorded = _bag_messages(bag, "/usv/pose")
    assert _decoded_poses(p for _, p in viewer.messages["/usv/pose"])[-1] == _decoded_poses([recorded[-1][1]])[0]
    clock = [t for t, _ in _bag_messages(bag, "/clock")]
    assert viewer.times == sorted(viewer.times) and set(viewer.times) <= set(clock)
    assert viewer.times[-1] == clock[-1], "the server's time ends at the run's last /clock"
    m = json.loads((out / "metrics.json").read_text())
    assert not m["aborted"] and m["steps"] == len(clock) == 832
    plain = subprocess.run(
        [
            RUN,
            "--scenario",
            "ship_short",
            "--out",
            str(tmp_path / "plain"),
            "--single-process",
            "--quiet",
            "--no-report",
        ],
        env=_env(offset + 2),
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert plain.returncode == 0, plain.stderr[-3000:]
    assert m["usv"] == json.loads((tmp_path / "plain" / "metrics.json").read_text())["usv"]


def test_replay_serves_a_bag_to_a_viewer(tmp_path):
    out = tmp_path / "run"
    p = subprocess.run(
        [RUN, "--scenario", "ship_short", "--out", str(out), "--single-process", "--quiet", "--no-report"],
        env=_env(64),
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert p.returncode == 0, p.stderr[-3000:]
    port = free_port()
    proc = subprocess.Popen(
        [REPLAY, str(out / "bag"), "--viz", "--viz-port", str(port), "--rate", "10", "--quiet"],
        env=_env(65),
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        viewer = Viewer(port, timeout_s=60)
        viewer.wait_for_topics(["/usv/pose", "/usv/path", "/clock"], 30)
        viewer.subscribe(["/usv/pose", "/usv/path", "/clock"])
        viewer.read_until_closed(60)
        _, stderr = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    bag = out / "bag"
    _assert_served_the_bag(proc.returncode, stderr, port, viewer, bag)
    assert viewer.messages["/usv/path"] == _bag_messages(bag, "/usv/path")


def test_run_with_a_taken_viz_port_stops_before_start(tmp_path):
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        s.listen()
        port = s.getsockname()[1]
        p = subprocess.run(
            [RUN, "--scenario", "ship_short", "--out", str(tmp_path / "x"), "--viz", "--viz-port", str(port)],
            env=_env(66),
            capture_output=True,
            text=True,
            timeout=60,
        )
    assert p.returncode == 2
    lines = p.stderr.strip().splitlines()
    assert (
        lines[-1] == f"run.sh: --viz-host 127.0.0.1 --viz-port {port}: cannot listen there (Address already "
        "in use); choose another port (0: any free one)"
    )
    assert not (tmp_path / "x").exists()


@pytest.mark.slow
def test_a_free_run_watched_live(tmp_path):
    """run.sh --free-run --rate 4 --viz: a viewer gets the vehicles' states as the free-running plant
    publishes them (20 Hz of its clock), its time following the plant's /clock; the run completes."""
    port = free_port()
    out = tmp_path / "free"
    cmd = [RUN, "--scenario", "ship_short", "--out", str(out), "--viz", "--viz-port", str(port)]
    cmd += ["--free-run", "--rate", "4", "--quiet", "--no-report"]
    proc = subprocess.Popen(cmd, env=_env(63), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        viewer = Viewer(port, timeout_s=90)
        viewer.wait_for_topics(["/usv/pose", "/usv/cmd"], 60)
        viewer.subscribe(["/usv/pose", "/usv/cmd"])
        viewer.read_until_closed(180)
        _, stderr = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert proc.returncode == 0, stderr[-3000:]
    poses, cmds = len(viewer.messages.get("/usv/pose", [])), len(viewer.messages.get("/usv/cmd", []))
    assert poses > 1000 and poses >= 1.8 * cmds, (poses, cmds)
    clock = [t for t, _ in _bag_messages(out / "bag", "/clock")]
    assert viewer.times == sorted(viewer.times) and set(viewer.times) <= set(clock)
    assert json.loads((out / "metrics.json").read_text())["usv"]["path_completed"]
