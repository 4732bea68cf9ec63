"""The ROS-way tools: usvuav-replay (ros2 bag play), usvuav-bag info (ros2 bag info) and
usvuav-topic (ros2 topic list/echo/hz/info), on a bag the project records and on bags
written by hand with rosbags.

Isolation: in-process tests share the `ros_context` (own domain, discovery OFF);
tests with child processes give each its own ROS_DOMAIN_ID (offsets 40..49) with
discovery on this host only, and the test's own context joins that domain.
Every wait is bounded; timing is only checked as a loose sanity bound.
"""

import csv
import os
import re
import signal
import subprocess
import sys
import threading
import time
from contextlib import contextmanager

import pytest
from conftest import ROOT, free_domain_id

pytestmark = pytest.mark.slow

RUN = str(ROOT / "scripts" / "run.sh")
REPLAYED = ["/clock", "/usv/pose", "/usv/cmd"]
HAND_START_NS = 1_700_000_000 * 10**9  # a wall-clock bag: Nov 14 2023
HAND_N = 5


def child_env(domain: int) -> dict:
    return dict(os.environ, ROS_DOMAIN_ID=str(domain), ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST", PYTHONUNBUFFERED="1")


def py_module(module: str, *args) -> list:
    return [sys.executable, "-m", module, *map(str, args)]


@contextmanager
def localhost_context(domain: int):
    """A context on ``domain`` that talks to child processes on this host."""
    import rclpy
    from rclpy.context import Context

    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
        ctx = Context()
        rclpy.init(context=ctx, domain_id=domain, signal_handler_options=rclpy.signals.SignalHandlerOptions.NO)
        try:
            yield ctx
        finally:
            rclpy.try_shutdown(context=ctx)


def read_raw(bag, topics=None) -> dict:
    """{topic: [(log_time_ns, cdr bytes)]} as rosbags reads the bag."""
    from rosbags.rosbag2 import Reader

    out: dict = {}
    with Reader(bag) as r:
        conns = [c for c in r.connections if topics is None or c.topic in topics]
        for c, t, data in r.messages(connections=conns):
            out.setdefault(c.topic, []).append((t, bytes(data)))
    return out


def write_hand_bag(path, storage: str) -> None:
    """/chatter (std_msgs/String) at k * 0.1 s and /pose (PoseStamped, x = k) at k * 0.1 + 0.05 s."""
    from rosbags.rosbag2 import StoragePlugin, Writer
    from rosbags.typesys import Stores, get_typestore

    store = get_typestore(Stores.ROS2_JAZZY)
    T = store.types
    writer = Writer(path, version=9, storage_plugin=StoragePlugin[storage.upper()])
    writer.open()
    try:
        chatter = writer.add_connection("/chatter", "std_msgs/msg/String", typestore=store)
        pose = writer.add_connection("/pose", "geometry_msgs/msg/PoseStamped", typestore=store)
        for k in range(HAND_N):
            t = HAND_START_NS + k * 100_000_000
            writer.write(
                chatter, t, store.serialize_cdr(T["std_msgs/msg/String"](data=f"hello {k}"), "std_msgs/msg/String")
            )
            tp = t + 50_000_000
            msg = T["geometry_msgs/msg/PoseStamped"](
                header=T["std_msgs/msg/Header"](
                    stamp=T["builtin_interfaces/msg/Time"](sec=tp // 10**9, nanosec=tp % 10**9), frame_id="map"
                ),
                pose=T["geometry_msgs/msg/Pose"](
                    position=T["geometry_msgs/msg/Point"](x=float(k), y=2.0 * k, z=-1.0),
                    orientation=T["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=0.0, w=1.0),
                ),
            )
            writer.write(pose, tp, store.serialize_cdr(msg, "geometry_msgs/msg/PoseStamped"))
    finally:
        writer.close()


def transient_qos(depth=1000):
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST,
        depth=depth,
        reliability=ReliabilityPolicy.RELIABLE,
        durability=DurabilityPolicy.TRANSIENT_LOCAL,
    )


class Listener:
    """A node with subscriptions that collect what arrives; spun by ``spin_until``."""

    def __init__(self, ctx, subs: dict, qos, raw=False, name="replay_listener"):
        import rclpy

        from usvuav_msgs_py.runtime import make_executor

        self.node = rclpy.create_node(name, context=ctx)
        self.got = {t: [] for t in subs}
        for topic, cls in subs.items():
            self.node.create_subscription(cls, topic, lambda m, t=topic: self.got[t].append(m), qos, raw=raw)
        self.executor = make_executor(ctx)
        self.executor.add_node(self.node)

    def count(self) -> int:
        return sum(len(v) for v in self.got.values())

    def spin_until(self, done, wall_limit_s: float) -> None:
        end = time.monotonic() + wall_limit_s
        while time.monotonic() < end and not done():
            self.executor.spin_once(timeout_sec=0.05)

    def close(self) -> None:
        self.node.destroy_node()


def replay_in_thread(**kwargs):
    """replay(**kwargs) in a thread; returns (thread, stop event, box with result or error)."""
    from usvuav_sim.bag.replay import replay

    stop = threading.Event()
    box = {}

    def target():
        try:
            box["result"] = replay(stop_event=stop, **kwargs)
        except BaseException as e:  # reported by the test
            box["error"] = e

    th = threading.Thread(target=target, daemon=True)
    th.start()
    return th, stop, box


# ship_short's path, cut at 400 steps (40 s of sim time) so the replay tests stay short
SHORT_RUN = """\
scenario:
  description: "ship_short, at most 400 steps (replay tests)"
guidance:
  ros__parameters:
    usv:
      waypoints_x: [0.0, 150.0, 250.0]
      waypoints_y: [2000.0, 2000.0, 1900.0]
plant:
  ros__parameters:
    max_steps: 400
"""


@pytest.fixture(scope="module")
def recorded_bag(tmp_path_factory):
    """A bag recorded by scripts/run.sh (five processes, the project's recorder)."""
    base = tmp_path_factory.mktemp("rec")
    scenario = base / "short_run.yaml"
    scenario.write_text(SHORT_RUN)
    p = subprocess.run(
        [RUN, "--scenario", str(scenario), "--out", str(base / "run"), "--quiet", "--no-report"],
        env=child_env(free_domain_id(40)),
        capture_output=True,
        text=True,
        timeout=180,
    )
    assert p.returncode == 0, p.stderr[-3000:]
    return base / "run" / "bag"


# ------------------------------------------------------------------ replay


def test_replay_recorded_run_in_order_with_recorded_content_and_clock(ros_context, recorded_bag):
    from geometry_msgs.msg import PoseStamped, WrenchStamped
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
    from rclpy.serialization import deserialize_message
    from rosgraph_msgs.msg import Clock

    expected = read_raw(recorded_bag, REPLAYED)
    n_expected = sum(len(v) for v in expected.values())
    assert all(len(expected[t]) > 100 for t in REPLAYED)
    # reliable + volatile (a viewer's QoS) matches the replay's reliable + transient-local publishers
    viewer = QoSProfile(
        history=HistoryPolicy.KEEP_LAST,
        depth=5000,
        reliability=ReliabilityPolicy.RELIABLE,
        durability=DurabilityPolicy.VOLATILE,
    )
    lis = Listener(ros_context, dict(zip(REPLAYED, [Clock, PoseStamped, WrenchStamped])), viewer, raw=True)
    th, stop, box = replay_in_thread(
        bag_path=recorded_bag,
        rate=10.0,
        topics=REPLAYED,
        context=ros_context,
        wait_for_subscriber=REPLAYED,
        timeout_s=20.0,
    )
    try:
        lis.spin_until(lambda: not th.is_alive() and (lis.count() >= n_expected or "error" in box), 90.0)
    finally:
        stop.set()
        th.join(10.0)
        lis.close()
    assert "error" not in box, repr(box.get("error"))
    r = box["result"]
    assert not r.interrupted and r.per_topic == {t: len(expected[t]) for t in REPLAYED}
    for t in REPLAYED:
        got = lis.got[t]
        assert len(got) == len(expected[t]), t
        # byte for byte what the recorder wrote, in the recorded order
        assert got == [data for _, data in expected[t]], t
    clock_ns = [
        m.clock.sec * 10**9 + m.clock.nanosec for m in (deserialize_message(b, Clock) for b in lis.got["/clock"])
    ]
    assert clock_ns == [t for t, _ in expected["/clock"]]  # log time = the clock's own value
    assert all(b > a for a, b in zip(clock_ns, clock_ns[1:]))
    # rate 10: about a tenth of the recorded span (loose: only that scaling happens)
    assert r.span_s > 10.0
    assert 0.5 * r.span_s / 10 <= r.wall_s <= 3.0 * r.span_s / 10, (r.wall_s, r.span_s)


def test_replay_cli_plays_a_handwritten_mcap_bag(tmp_path, recorded_bag):
    from geometry_msgs.msg import PoseStamped
    from std_msgs.msg import String

    bag = tmp_path / "hand"
    write_hand_bag(bag, "mcap")
    domain = free_domain_id(41)
    with localhost_context(domain) as ctx:
        # transient-local subscribers: one that matches after the start still gets the history
        lis = Listener(ctx, {"/chatter": String, "/pose": PoseStamped}, transient_qos())
        proc = subprocess.Popen(
            py_module("usvuav_sim.bag.replay", bag, "--rate", "2", "--wait-for-subscriber", "--timeout", "30"),
            env=child_env(domain),
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
        )
        try:
            lis.spin_until(lambda: lis.count() >= 2 * HAND_N or proc.poll() not in (None, 0), 45.0)
            out, err = proc.communicate(timeout=30)
        finally:
            if proc.poll() is None:
                proc.kill()
                proc.wait()
            lis.close()
    assert proc.returncode == 0, err
    assert "replay: done" in err and "Traceback" not in err
    assert [m.data for m in lis.got["/chatter"]] == [f"hello {k}" for k in range(HAND_N)]
    poses = lis.got["/pose"]
    assert [(p.pose.position.x, p.pose.position.y, p.pose.position.z) for p in poses] == [
        (float(k), 2.0 * k, -1.0) for k in range(HAND_N)
    ]
    assert all(p.header.frame_id == "map" and p.pose.orientation.w == 1.0 for p in poses)
    assert poses[0].header.stamp.sec == HAND_START_NS // 10**9


def test_replay_sqlite3_bag_from_a_start_offset(ros_context, tmp_path):
    from geometry_msgs.msg import PoseStamped
    from std_msgs.msg import String

    bag = tmp_path / "hand_db3"
    write_hand_bag(bag, "sqlite3")
    assert (bag / "hand_db3.db3").exists()
    lis = Listener(ros_context, {"/chatter": String, "/pose": PoseStamped}, transient_qos())
    th, stop, box = replay_in_thread(
        bag_path=bag,
        rate=4.0,
        start_offset_s=0.2,
        context=ros_context,
        wait_for_subscriber=["/chatter", "/pose"],
        timeout_s=20.0,
    )
    try:
        lis.spin_until(lambda: not th.is_alive() and (lis.count() >= 6 or "error" in box), 30.0)
    finally:
        stop.set()
        th.join(10.0)
        lis.close()
    assert "error" not in box, repr(box.get("error"))
    # messages at 0.2 s and later: strings 2..4, poses 2..4
    assert [m.data for m in lis.got["/chatter"]] == ["hello 2", "hello 3", "hello 4"]
    assert [m.pose.position.x for m in lis.got["/pose"]] == [2.0, 3.0, 4.0]
    assert box["result"].published == 6


def test_replay_loops_until_stopped(ros_context, tmp_path):
    from std_msgs.msg import String

    bag = tmp_path / "hand"
    write_hand_bag(bag, "mcap")
    lis = Listener(ros_context, {"/chatter": String}, transient_qos())
    th, stop, box = replay_in_thread(
        bag_path=bag,
        rate=5.0,
        topics=["/chatter"],
        loop=True,
        context=ros_context,
        wait_for_subscriber="/chatter",
        timeout_s=20.0,
    )
    try:
        lis.spin_until(lambda: lis.count() >= 3 * HAND_N or "error" in box, 30.0)
    finally:
        stop.set()
        th.join(10.0)
        lis.close()
    assert "error" not in box, repr(box.get("error"))
    assert not th.is_alive()
    r = box["result"]
    assert r.interrupted and r.passes >= 3 and r.per_topic == {"/chatter": r.published}
    got = [m.data for m in lis.got["/chatter"]]
    assert got[: 3 * HAND_N] == [f"hello {k}" for k in range(HAND_N)] * 3


def test_replay_errors_are_named(tmp_path, recorded_bag):
    from usvuav_sim.bag.info import BagError
    from usvuav_sim.bag.replay import replay

    with pytest.raises(BagError, match="no such bag"):
        replay(tmp_path / "nothing")
    with pytest.raises(BagError, match="/not_there"):
        replay(recorded_bag, topics=["/not_there"])
    with pytest.raises(ValueError, match="rate"):
        replay(recorded_bag, rate=0.0)
    p = subprocess.run(
        py_module("usvuav_sim.bag.replay", recorded_bag, "--topics", "/not_there", "-q"),
        env=child_env(free_domain_id(42)),
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert p.returncode == 2 and "/not_there" in p.stderr and "Traceback" not in p.stderr


def test_replay_stops_cleanly_on_sigint_and_sigterm(tmp_path, recorded_bag):
    procs = {}
    for i, sig in enumerate((signal.SIGINT, signal.SIGTERM)):
        err = tmp_path / f"replay_{sig.name}.err"
        procs[sig] = (
            subprocess.Popen(
                py_module("usvuav_sim.bag.replay", recorded_bag, "--rate", "1"),
                env=child_env(free_domain_id(43 + i)),
                stdout=subprocess.DEVNULL,
                stderr=open(err, "w"),
            ),
            err,
        )
    try:
        end = time.monotonic() + 30.0
        while time.monotonic() < end and not all("replay: playing" in e.read_text() for _, e in procs.values()):
            time.sleep(0.1)
        time.sleep(0.5)
        for sig, (p, _) in procs.items():
            assert p.poll() is None, "replay ended before the signal"
            p.send_signal(sig)
        for sig, (p, e) in procs.items():
            rc = p.wait(timeout=15)
            text = e.read_text()
            assert rc == 0, (sig.name, text)
            assert "Traceback" not in text and "replay: stopped" in text, text
    finally:
        for p, _ in procs.values():
            if p.poll() is None:
                p.kill()
                p.wait()


# the signal arrives while the main thread holds the event's lock, as it does inside event.wait(t)
# (the replay's pacing) or event.set(): deterministic, where the race in a replay is not
_SIGNAL_WHILE_LOCKED = """
import signal, sys, threading
ev = threading.Event()
if sys.argv[1] == "helper":
    from usvuav_msgs_py.runtime import stop_on_signals
    stop_on_signals(ev)
else:
    signal.signal(signal.SIGINT, lambda signum, frame: ev.set())
with ev._cond:
    signal.raise_signal(signal.SIGINT)
print("stopped" if ev.wait(10) else "not stopped", flush=True)
"""


def test_a_stop_signal_never_deadlocks_on_the_event():
    """The replay's and the topic tools' SIGINT/SIGTERM handler (runtime.stop_on_signals) sets their
    stop event even when the signal lands while the main thread holds that event's lock. Calling
    event.set() in the handler, as both did, hangs there for good (the replay that once did not
    exit within 15 s of its signal, test above)."""
    p = subprocess.run(
        [sys.executable, "-c", _SIGNAL_WHILE_LOCKED, "helper"], capture_output=True, text=True, timeout=30
    )
    assert p.returncode == 0 and p.stdout.strip() == "stopped", (p.stdout, p.stderr)
    with pytest.raises(subprocess.TimeoutExpired):  # what the helper replaces: a lasting hang
        subprocess.run([sys.executable, "-c", _SIGNAL_WHILE_LOCKED, "naive"], capture_output=True, timeout=3)


def test_wait_for_subscriber_is_bounded(recorded_bag):
    t0 = time.monotonic()
    p = subprocess.run(
        py_module("usvuav_sim.bag.replay", recorded_bag, "--wait-for-subscriber", "/usv/pose", "--timeout", "1"),
        env=child_env(free_domain_id(42)),
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert p.returncode == 1 and "no subscriber on /usv/pose within 1 s" in p.stderr, p.stderr
    assert time.monotonic() - t0 < 30.0


# ------------------------------------------------------------------ bag info


def test_bag_info_matches_what_rosbags_reads(recorded_bag, capsys):
    from collections import Counter

    from usvuav_sim.bag import cli as bag_cli
    from usvuav_sim.bag import info as bag_info

    raw = read_raw(recorded_bag)
    counts = Counter({t: len(v) for t, v in raw.items()})
    times = [t for v in raw.values() for t, _ in v]
    info = bag_info.bag_info(recorded_bag)
    assert {t["name"]: t["count"] for t in info["topics"]} == counts
    assert info["message_count"] == sum(counts.values())
    assert info["start_ns"] == min(times) and info["end_ns"] == max(times)
    assert info["duration_ns"] == max(times) - min(times)
    assert info["storage_id"] == "mcap" and [f["path"] for f in info["files"]] == ["bag.mcap"]
    assert info["bag_size_bytes"] == (recorded_bag / "bag.mcap").stat().st_size
    assert {t["name"]: t["type"] for t in info["topics"]}["/usv/pose"] == "geometry_msgs/msg/PoseStamped"
    assert all(t["serialization_format"] == "cdr" for t in info["topics"])
    with pytest.raises(SystemExit) as e:
        bag_cli.main(["info", str(recorded_bag)])
    assert e.value.code == 0
    text = capsys.readouterr().out
    assert "Storage id:        mcap" in text and f"Messages:          {sum(counts.values())}" in text
    assert f"Duration:          {info['duration_ns'] / 1e9:.9f}s" in text
    assert f"sim t = {info['end_s']:.3f} s" in text
    for t, n in counts.items():
        assert re.search(rf"Topic: {re.escape(t)} +\| Type: \S+ +\| Count: {n} \|", text), t


def test_bag_info_on_a_handwritten_sqlite3_bag(tmp_path, capsys):
    from usvuav_sim.bag import cli as bag_cli
    from usvuav_sim.bag import info as bag_info

    bag = tmp_path / "hand"
    write_hand_bag(bag, "sqlite3")
    info = bag_info.bag_info(bag)
    assert info["storage_id"] == "sqlite3" and info["message_count"] == 2 * HAND_N
    assert info["start_ns"] == HAND_START_NS
    assert info["duration_ns"] == (HAND_N - 1) * 100_000_000 + 50_000_000
    assert "Nov 14 2023" in info["start_date"]
    assert {(t["name"], t["type"], t["count"]) for t in info["topics"]} == {
        ("/chatter", "std_msgs/msg/String", HAND_N),
        ("/pose", "geometry_msgs/msg/PoseStamped", HAND_N),
    }
    # one storage file on its own reads the same
    single = bag_info.bag_info(bag / "hand.db3")
    assert (single["message_count"], single["start_ns"], single["duration_ns"]) == (
        info["message_count"],
        info["start_ns"],
        info["duration_ns"],
    )
    with pytest.raises(SystemExit) as e:
        bag_cli.main(["info", str(tmp_path / "missing")])
    assert e.value.code == 2 and "missing" in capsys.readouterr().err


# ------------------------------------------------------------------ topic tool

TOOL_TOPIC = "/tool_test/pose"
TOOL_HZ = 20.0
SILENT_TOPIC = "/tool_test/silent"  # advertised, never published


@pytest.fixture(scope="module")
def topic_tool_runs(tmp_path_factory):
    """Every usvuav-topic verb (child processes, a batch at a time) against a 20 Hz publisher here."""
    import rclpy
    from geometry_msgs.msg import PoseStamped

    from usvuav_msgs_py.conversions import planar_pose
    from usvuav_sim.bag.replay import REPLAY_QOS

    base = tmp_path_factory.mktemp("topic_tool")
    domain = free_domain_id(45)
    # two batches: the first has no subscriber on TOOL_TOPIC, so `info` counts exactly the talker
    batches = [
        {
            "list": ["list", "-t", "--timeout", "15"],
            "info": ["info", TOOL_TOPIC, "-v", "--timeout", "15"],
            "missing": ["echo", "/no_such_topic", "--timeout", "2"],
            "silent": ["hz", SILENT_TOPIC, "--duration", "1", "--timeout", "10"],
        },
        {
            "echo": ["echo", TOOL_TOPIC, "--once", "--timeout", "15"],
            "csv": ["echo", TOOL_TOPIC, "--csv", "-n", "3", "--timeout", "15"],
            "hz": ["hz", TOOL_TOPIC, "--duration", "3", "--window", "40", "--timeout", "15"],
        },
    ]
    with localhost_context(domain) as ctx:
        node = rclpy.create_node("tool_talker", context=ctx)
        pub = node.create_publisher(PoseStamped, TOOL_TOPIC, REPLAY_QOS)
        node.create_publisher(PoseStamped, SILENT_TOPIC, REPLAY_QOS)
        stop = threading.Event()

        def talk():
            k = 0
            while not stop.wait(1.0 / TOOL_HZ):
                pub.publish(planar_pose(k * 50_000_000, float(k), 2000.0, 0.1, "map"))
                k += 1

        talker = threading.Thread(target=talk, daemon=True)
        talker.start()
        procs, ended, started = {}, {}, {}
        try:
            for runs in batches:
                for name, args in runs.items():
                    started[name] = time.monotonic()
                    procs[name] = subprocess.Popen(
                        py_module("usvuav_sim.tools.topic", *args),
                        env=child_env(domain),
                        stdout=open(base / f"{name}.out", "w"),
                        stderr=open(base / f"{name}.err", "w"),
                    )
                end = time.monotonic() + 45.0
                while len(ended) < len(procs) and time.monotonic() < end:
                    for name, p in procs.items():
                        if name not in ended and p.poll() is not None:
                            ended[name] = time.monotonic()
                    time.sleep(0.05)
        finally:
            for p in procs.values():
                if p.poll() is None:
                    p.kill()
                    p.wait()
            stop.set()
            talker.join(5.0)
            node.destroy_node()
    return {
        name: {
            "rc": procs[name].returncode,
            "out": (base / f"{name}.out").read_text(),
            "err": (base / f"{name}.err").read_text(),
            "wall_s": ended.get(name, float("inf")) - started[name],
        }
        for name in procs
    }


def test_topic_list_shows_topic_and_type(topic_tool_runs):
    r = topic_tool_runs["list"]
    assert r["rc"] == 0, r["err"]
    assert f"{TOOL_TOPIC} [geometry_msgs/msg/PoseStamped]" in r["out"].splitlines()


def test_topic_echo_once_prints_readable_fields(topic_tool_runs):
    r = topic_tool_runs["echo"]
    assert r["rc"] == 0, r["err"]
    out = r["out"]
    assert out.count("\n---\n") == 1 or out.rstrip().endswith("---")
    for needle in (
        "header:\n  stamp:\n    sec:",
        "  frame_id: map",
        "pose:\n  position:\n    x: ",
        "    y: 2000.0",
        "  orientation:\n",
        "    w: ",
    ):
        assert needle in out, (needle, out)


def test_topic_echo_csv_has_header_and_one_line_per_message(topic_tool_runs):
    r = topic_tool_runs["csv"]
    assert r["rc"] == 0, r["err"]
    rows = list(csv.reader(r["out"].splitlines()))
    assert len(rows) == 4
    head = rows[0]
    assert head[:3] == ["header.stamp.sec", "header.stamp.nanosec", "header.frame_id"]
    assert "pose.position.x" in head and "pose.orientation.w" in head
    xs = [float(row[head.index("pose.position.x")]) for row in rows[1:]]
    assert xs == sorted(xs) and len(set(xs)) == 3
    assert all(row[2] == "map" and len(row) == len(head) for row in rows[1:])


def test_topic_info_verbose_shows_endpoints_and_qos(topic_tool_runs):
    r = topic_tool_runs["info"]
    assert r["rc"] == 0, r["err"]
    out = r["out"]
    assert "Type: geometry_msgs/msg/PoseStamped" in out and "Publisher count: 1" in out
    assert "Node name: tool_talker" in out and "Endpoint type: PUBLISHER" in out
    assert "Reliability: RELIABLE" in out and "Durability: TRANSIENT_LOCAL" in out
    assert "Subscription count:" in out


def test_topic_hz_reports_about_the_publisher_rate(topic_tool_runs):
    r = topic_tool_runs["hz"]
    assert r["rc"] == 0, r["err"]
    rates = [float(x) for x in re.findall(r"average rate: ([0-9.]+)", r["out"])]
    assert rates, r["out"]
    assert 0.25 * TOOL_HZ <= rates[-1] <= 3.0 * TOOL_HZ  # sanity only, not a timing test
    assert re.search(r"min: [0-9.]+s max: [0-9.]+s std dev: [0-9.]+s window: \d+", r["out"])


def test_topic_hz_on_a_silent_publisher_fails_after_its_timeout(topic_tool_runs):
    r = topic_tool_runs["silent"]
    assert r["rc"] == 1
    assert f"no message on {SILENT_TOPIC} [geometry_msgs/msg/PoseStamped] within 10 s (publishers: 1)" in r["err"]
    assert "Traceback" not in r["err"] and "average rate" not in r["out"]


def test_topic_that_never_appears_fails_with_its_name(topic_tool_runs):
    r = topic_tool_runs["missing"]
    assert r["rc"] == 1
    assert "/no_such_topic" in r["err"] and "within 2 s" in r["err"] and "Traceback" not in r["err"]
    assert r["wall_s"] < 30.0  # bounded by --timeout plus start-up on a loaded machine


def test_message_formatting_without_ros_graph():
    from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
    from geometry_msgs.msg import PoseWithCovariance

    from usvuav_sim.tools.topic import flatten, message_to_yaml

    arr = DiagnosticArray(status=[DiagnosticStatus(name="plant", values=[KeyValue(key="k", value="0.5")])])
    text = message_to_yaml(arr)
    assert "status:\n- level: 0\n  name: plant\n" in text and "  values:\n  - key: k\n    value: '0.5'" in text
    cov = PoseWithCovariance()
    cov.covariance[7] = 2.5
    cols = dict(flatten(cov))
    assert cols["covariance[7]"] == "2.5" and len([k for k in cols if k.startswith("covariance[")]) == 36
    assert dict(flatten(arr))["status"].startswith("[{level: 0, name: plant")
