"""Foxglove bridge node: every topic of the run, live, on a Foxglove WebSocket server
(`usvuav_sim.viz.bridge`), in its own process like the recorder.

- Raw subscriptions with the recorder's QoS (reliable, transient local, deep): the CDR bytes
  go on as they came, from step 0 on even if the bridge matched late, and the latched path
  and markers arrive whenever the bridge joins.
- It is off the loop's critical path: the plant waits for it to be up (so a viewer sees step 0),
  never for it to keep up; its callbacks only hand bytes to the server (which sends from its own
  threads and drops a slow viewer's oldest messages), and it runs at nice 10 like the recorder.
- It is stopped after the nodes that publish (once their readers, it among them, have acknowledged
  what they sent), takes what is still queued, and gives its viewers time to get it.
- With ``tap=True`` (the single-process mode) it makes no subscriptions: the tapped publishers
  call :meth:`record` (see `usvuav_sim.run.intra_process`).
"""

from __future__ import annotations

import os
import sys
import time

import rclpy
from rclpy.node import Node

from usvuav_msgs_py import qos, topics
from usvuav_msgs_py.params import ConfigError
from usvuav_msgs_py.ros_params import declare_validated
from usvuav_msgs_py.runtime import run_node
from usvuav_sim.nodes.recorder_node import msg_class
from usvuav_sim.viz.bridge import LATCHED_NAMES, FoxgloveBridge

DRAIN_S = 1.0  # [s] spent taking what is queued once asked to stop


class FoxgloveBridgeNode(Node):
    def __init__(self, tap: bool = False, **kwargs):
        super().__init__("foxglove_bridge", **kwargs)
        p = self.cfg = declare_validated(self, "foxglove_bridge")
        ns = "" if self.get_namespace() == "/" else self.get_namespace()
        self.topic_types = topics.recorded_topics(ns, uav=p["uav_enabled"])
        try:
            self.bridge = FoxgloveBridge(
                self.topic_types,
                p["host"],
                p["port"],
                clock_topic=topics.resolve(topics.CLOCK, ns),
                latched=[topics.resolve(t, ns) for t in LATCHED_NAMES],
                backlog=p["backlog"],
            )
        except Exception as e:  # the port is taken, the host not ours: one line, no traceback
            raise ConfigError(f"foxglove_bridge: cannot serve on {p['host']}:{p['port']}: {e}") from None
        self.record = self.bridge.forward  # (topic, data): the tapped publishers' entry
        if not tap:
            for topic, type_name in self.topic_types.items():
                self.create_subscription(msg_class(type_name), topic, self._make_cb(topic), qos.RECORDER, raw=True)
        self.get_logger().info(f"serving {len(self.topic_types)} topics on {self.bridge.url}")

    def _make_cb(self, topic: str):
        return self.bridge.sender(topic)

    def drain(self, executor) -> None:
        """Once asked to stop (`runtime.run_node`): take what is still queued for ``DRAIN_S``
        (spin_once returns at once while messages wait); close() then gives the viewers
        `bridge.FLUSH_S` to get the rest."""
        deadline = time.monotonic() + DRAIN_S
        while rclpy.ok(context=self.context) and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.05)

    def close(self) -> None:
        self.bridge.close()


def main(args=None) -> None:
    try:
        os.nice(10)  # off the loop's critical path, as the recorder
    except OSError:
        pass
    sys.exit(run_node(FoxgloveBridgeNode, args if args is not None else sys.argv))


if __name__ == "__main__":
    main()
