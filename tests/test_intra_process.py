"""Intra-process delivery of the single-process mode: per-topic FIFO, transient-local history,
callbacks never run inside publish, each message delivered once, DDS kept for outside readers."""

import time

from geometry_msgs.msg import PoseStamped

from usvuav_msgs_py import cdr, qos
from usvuav_sim.run.intra_process import IntraProcessRoutes, in_process


def test_fifo_and_a_drain_runs_only_what_was_queued():
    routes = IntraProcessRoutes(["/a", "/b"])
    got = []

    def on_a(data):
        got.append(("a", data))
        routes.publish("/b", data + b"!", depth=10)  # published from a callback: next drain

    routes.subscribe("/a", on_a, depth=10)
    routes.subscribe("/b", lambda d: got.append(("b", d)), depth=10)
    for k in range(3):
        routes.publish("/a", bytes([k]), depth=10)
    assert routes.drain() == 3
    assert got == [("a", b"\x00"), ("a", b"\x01"), ("a", b"\x02")]
    assert routes.drain() == 3
    assert got[3:] == [("b", b"\x00!"), ("b", b"\x01!"), ("b", b"\x02!")]
    assert routes.drain() == 0


def test_late_subscriber_gets_the_history_up_to_its_depth():
    routes = IntraProcessRoutes(["/a"])
    for k in range(7):
        routes.publish("/a", bytes([k]), depth=5)  # the writer keeps the last 5
    got = []
    routes.subscribe("/a", got.append, depth=3)  # the reader takes at most 3 of them
    routes.drain()
    assert got == [b"\x04", b"\x05", b"\x06"]


def _spin_until(executor, cond, timeout=10.0):
    deadline = time.monotonic() + timeout
    while not cond() and time.monotonic() < deadline:
        executor.spin_once(timeout_sec=0.05)
    return cond()


def test_node_subclass_routes_records_and_keeps_dds(ros_context):
    import rclpy
    from rclpy.node import Node

    from usvuav_msgs_py.runtime import make_executor

    class Talker(Node):
        def __init__(self, **kw):
            super().__init__("talker", **kw)
            self.pub = self.create_publisher(PoseStamped, "usv/pose", qos.LOOP)
            self.pub.publish(cdr.encode(0, "map", (0.0,) * 6 + (1.0,)))  # from the constructor

    class Listener(Node):
        def __init__(self, **kw):
            super().__init__("listener", **kw)
            self.got = []
            self.create_subscription(PoseStamped, "usv/pose", self.got.append, qos.LOOP, raw=True)

    class Recorder:
        def __init__(self):
            self.recorded = []

        def record(self, topic, data):
            self.recorded.append((topic, data))

    rec = Recorder()
    routes = IntraProcessRoutes(["/usv/pose"])
    talker = in_process(Talker, routes, rec)(context=ros_context)
    listener = in_process(Listener, routes, rec)(context=ros_context)
    outside = rclpy.create_node("outside", context=ros_context)  # a plain node: a DDS reader
    seen = []
    outside.create_subscription(PoseStamped, "usv/pose", seen.append, qos.LOOP)
    executor = make_executor(ros_context)
    for n in (talker, listener, outside):
        executor.add_node(n)
    try:
        assert type(talker).__name__ == "Talker" and isinstance(talker, Talker)
        assert _spin_until(executor, lambda: talker.pub.get_subscription_count() == 1)  # only `outside`
        msg = cdr.encode(100_000_000, "map", (1.0, 2.0, 0.0, 0.0, 0.0, 0.0, 1.0))
        talker.pub.publish(msg)
        assert routes.drain() == 2  # the constructor's message (history) and this one, once each
        assert [cdr.decode_pose(d).t_ns for d in listener.got] == [0, 100_000_000]
        assert [t for t, _ in rec.recorded] == ["/usv/pose", "/usv/pose"]
        assert _spin_until(executor, lambda: len(seen) >= 1)
        assert seen[-1].pose.position.y == 2.0  # the outside reader got it through DDS
        time.sleep(0.2)
        executor.spin_once(timeout_sec=0.1)
        assert len(listener.got) == 2  # nothing came twice (no DDS subscription for the listener)
    finally:
        for n in (talker, listener, outside):
            executor.remove_node(n)
            n.destroy_node()
