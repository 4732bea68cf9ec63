"""Recorder node: every topic of the run into a rosbag2 MCAP bag (rosbags writer).

- Raw subscriptions: the CDR bytes go straight into the bag, no deserialisation.
- Message definitions are embedded (rosbags typestore), so Foxglove and
  PlotJuggler decode the topics.
- Log time = the message's own stamp (header.stamp, or the Clock value), i.e.
  sim time, as `ros2 bag record --use-sim-time` would write, and deterministic.
- SIGINT/SIGTERM do not kill it mid-write: they set a flag, the node keeps
  taking messages until none came for ``idle_drain_s``, then closes the bag
  (rosbags' Writer aborts instead of closing when left by an exception).
"""

from __future__ import annotations

import importlib
import os
import sys
import time
from pathlib import Path

import rclpy
from diagnostic_msgs.msg import DiagnosticArray
from rclpy.node import Node

from usvuav_msgs_py import cdr, qos, topics
from usvuav_msgs_py import conversions as cv
from usvuav_msgs_py.params import ConfigError
from usvuav_msgs_py.ros_params import declare_validated
from usvuav_msgs_py.runtime import run_node
from usvuav_sim.bag.writer import BagWriter, BagWriterProcess


def msg_class(type_name: str):
    pkg, _, name = type_name.split("/")
    return getattr(importlib.import_module(f"{pkg}.msg"), name)


def _relative(topic: str, ns: str) -> str:
    """The relative name of a resolved topic under namespace ``ns``."""
    ns = "" if ns == "/" else ns
    return topic[len(ns) + 1 :] if ns and topic.startswith(ns + "/") else topic.lstrip("/")


class RecorderNode(Node):
    """Records the run's topics to an MCAP bag, through raw subscriptions; or, with
    ``tap=True`` (the single-process mode, where every publisher lives in this process),
    through :meth:`record`, called by the tapped publishers themselves (see
    `intra_process.in_process`): the same bytes, without a second DDS delivery of every
    message inside the process, and written to the bag by a child process
    (`bag_writer.BagWriterProcess`) unless ``bag_in_child`` is False (a campaign's runs, where
    every core already runs a run of its own)."""

    def __init__(self, topic_types: dict | None = None, tap: bool = False, bag_in_child: bool = True, **kwargs):
        super().__init__("recorder", **kwargs)
        self.tap = tap
        p = self.cfg = declare_validated(self, "recorder")
        ns = self.get_namespace()
        self.topic_types = topic_types or topics.recorded_topics("" if ns == "/" else ns, uav=p["uav_enabled"])
        bag = Path(p["bag_path"])
        if bag.exists():
            raise ConfigError(f"recorder.bag_path = {str(bag)!r}: the bag directory already exists")
        bag.parent.mkdir(parents=True, exist_ok=True)
        # tapped, the recorder shares its process with the loop: the writing goes to a child
        self.bag = (BagWriterProcess if tap and bag_in_child else BagWriter)(bag, self.topic_types, p["flush_every_s"])
        self.last_clock_ns = 0
        self.clock_topic = topics.resolve(topics.CLOCK, "" if ns == "/" else ns)
        self.last_message_wall = time.monotonic()
        self.subscriptions_by_topic = {}
        self.record_by_topic = {topic: self._make_cb(topic, ty) for topic, ty in self.topic_types.items()}
        for topic, type_name in self.topic_types.items():
            if not tap:
                self.subscriptions_by_topic[topic] = self.create_subscription(
                    msg_class(type_name), topic, self.record_by_topic[topic], qos.RECORDER, raw=True
                )
        self.expected_publishers = {
            t: topics.publisher_count(_relative(t, ns), p["uav_enabled"]) for t in self.topic_types
        }
        self.pub_status = self.create_publisher(DiagnosticArray, topics.RECORDER_STATUS, qos.LOOP)
        self.ready = False
        self.get_logger().info(f"recording {len(self.topic_types)} topics to {bag}")

    def tick(self) -> None:
        """Announce readiness once every recorded topic's publishers are matched (tapped: once
        the bag writer has the bag open), so the plant does not start stepping before the
        recorder can hear the whole system."""
        if self.ready:
            return
        if self.tap:
            if self.bag.ready():
                self.ready = True
                self.pub_status.publish(cv.diagnostic_array(0, "recorder", {"ready": True}))
                self.get_logger().info("the bag writer has the bag open: ready")
            return
        missing = [
            t
            for t, sub in self.subscriptions_by_topic.items()
            if sub.get_publisher_count() < self.expected_publishers[t]
        ]
        if not missing:
            self.ready = True
            self.pub_status.publish(cv.diagnostic_array(0, "recorder", {"ready": True}))
            self.get_logger().info("every recorded topic is matched: ready")

    def record(self, topic: str, data: bytes) -> None:
        """Record one serialized message of a recorded (resolved) topic."""
        self.record_by_topic[topic](data)

    def _make_cb(self, topic: str, type_name: str):
        def cb(data: bytes) -> None:
            t = cdr.log_time_ns(type_name, data)
            if t is None:
                t = self.last_clock_ns
            elif topic == self.clock_topic:
                self.last_clock_ns = t
            self.bag.write(topic, t, data)
            self.last_message_wall = time.monotonic()

        return cb

    def drain(self, executor) -> None:
        """Once asked to stop (`runtime.run_node`): take what is still queued until the line has
        been quiet for idle_drain_s, 10 s at most. (Not sooner once the publishers are gone: a
        recorder the machine starves can still have their messages to take then:
        ending after one empty spin lost the last 26 steps of a mission under the full suite once.)"""
        deadline = time.monotonic() + 10.0
        self.last_message_wall = time.monotonic()
        while (
            rclpy.ok(context=self.context)
            and time.monotonic() < deadline
            and time.monotonic() - self.last_message_wall < self.cfg["idle_drain_s"]
        ):
            executor.spin_once(timeout_sec=0.05)

    def close(self) -> None:
        self.bag.close()
        self.get_logger().info(f"bag closed: {self.bag.count} messages in {self.bag.path}")


def main(args=None) -> None:
    # off the loop's critical path: on a busy machine the recorder yields the CPU to the loop
    # (measured +17-21 % steps/s on 2 cores); its deep reliable queues keep every message
    try:
        os.nice(10)
    except OSError:
        pass
    sys.exit(run_node(RecorderNode, args if args is not None else sys.argv))


if __name__ == "__main__":
    main()
