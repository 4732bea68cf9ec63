"""What the two controller nodes share: the four inputs of a step joined by stamp, hygiene
on each input, one command per complete new step, and on /diagnostics the rejection counts
and, every ``diagnostics_period_s`` of sim time, the law's ``diagnostics()`` (the adaptive
estimates, their values and how many samples each spent at a projection bound: metrics.json's
``adaptation`` block)."""

from __future__ import annotations

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseStamped, WrenchStamped
from rclpy.node import Node

from usvuav_msgs_py import cdr, qos, topics
from usvuav_msgs_py import conversions as cv
from usvuav_msgs_py.hygiene import Hygiene
from usvuav_msgs_py.ros_params import declare_validated
from usvuav_msgs_py.sync import StampSync


class LockStepControllerNode(Node):
    """Base of the controller nodes.

    ``inputs``: (slot, message type, topic, expected frame, values) per input, where
    ``values(msg)`` gives the numbers the hygiene check looks at from the decoded
    `cdr.Stamped` (the subscriptions are raw); the joined step hands :meth:`command`
    each slot's ``values(msg)``, or the `cdr.Stamped` itself when ``keep_msg``.
    ``lagged(cfg)``: inputs of the same form that step k+1 takes from step k (the ages of the
    commands the vehicle applied, which the link publishes after step k's command), as the node's
    validated parameters ask: each is joined at its stamp plus one period. A step whose step before
    had no command of this node (step 0, a node respawned mid-run, a step the plant gave up on)
    waits for no answer to it: it takes the slot's ``first`` values (:meth:`_fill_lagged`).
    """

    def __init__(self, name: str, cmd_topic: str, inputs, keep_msg: bool = False, lagged=None, **kwargs):
        super().__init__(name, **kwargs)
        self.cfg = declare_validated(self, name)
        self.diag_name = name  # the name metrics.json looks for, whatever the node is remapped to
        self.dt = self.cfg["control_period_s"]
        self.dt_ns = int(round(self.dt * cv.NS_PER_S))
        self.diag_every = max(1, round(self.cfg["diagnostics_period_s"] / self.dt))  # steps between estimates
        self.keep_msg = keep_msg
        lagged = tuple(lagged(self.cfg)) if lagged else ()  # (slot, type, topic, frame, values, first)
        self.regular = tuple(i[0] for i in inputs)
        self.sync = StampSync(self.regular + tuple(i[0] for i in lagged))
        self.lag_first = {i[0]: i[5] for i in lagged}  # lagged slot -> its values where no answer comes
        self.last_cmd_t = None  # the stamp of this node's last command
        inputs = (*inputs, *(i[:5] for i in lagged))
        self.front_ns = -1  # the newest stamp accepted on any input
        self.get_logger().info(f"law {self.cfg['law']}: its state initialised from the configuration")
        self.pub_cmd = self.create_publisher(WrenchStamped, cmd_topic, qos.LOOP)
        self.pub_diag = self.create_publisher(DiagnosticArray, topics.DIAGNOSTICS, qos.LOOP)
        self.hygiene = Hygiene(self.get_logger(), self._publish_hygiene)
        for slot, mtype, topic, frame, values in inputs:
            self.create_subscription(
                mtype, topic, self._make_cb(slot, 7 if mtype is PoseStamped else 6, frame, values), qos.LOOP, raw=True
            )

    def _publish_status(self, t_ns: int) -> None:
        """The rejection counts and the controller's estimates (none before it exists) on /diagnostics."""
        c = getattr(self, "controller", None)
        values = dict(self.hygiene.values(), **(c.diagnostics() if c is not None else {}))
        self.pub_diag.publish(cv.diagnostic_array(t_ns, self.diag_name, values))

    def _publish_hygiene(self) -> None:
        self._publish_status(max(self.sync.last_done, 0))

    def after_command(self, t: int) -> None:
        """Publish the estimates every diag_every steps (and at step 0)."""
        if (t // self.dt_ns) % self.diag_every == 0:
            self._publish_status(t)

    def _now(self):
        """The step this node is at; unknown before its first command (e.g. when respawned mid-run)."""
        return self.sync.last_done + 1 if self.sync.last_done >= 0 else None

    def _make_cb(self, slot, n_values, frame, values_of):
        lag = self.dt_ns if slot in self.lag_first else 0

        def cb(data: bytes):
            msg = cdr.decode(data, n_values)
            values = values_of(msg)
            t = msg.t_ns + lag  # (a lagged input serves the step after its own)
            if not self.hygiene.ok(slot, values, msg.frame, frame, t, self._now(), self.front_ns):
                return
            if not lag:
                self.front_ns = max(self.front_ns, t)
            done = self.sync.put(slot, t, msg if self.keep_msg else values)
            if done is None and self.lag_first and not lag:
                done = self._fill_lagged(t)
            if done is not None and self.sync.newest("pose") <= done[0]:
                # (a newer pose means history replayed to a (re)started node: only the
                # current step needs a command)
                self.command(*done)
                self.last_cmd_t = done[0]
                self.after_command(done[0])

        return cb

    def _fill_lagged(self, t: int):
        """Step ``t`` with every regular input in: when this node sent no command at the step before,
        no answer to one will come, and each lagged slot still empty takes its ``first`` values (the
        join of step t, or None)."""
        if self.last_cmd_t == t - self.dt_ns:
            return None  # the link answers our own command of the step before: wait for it
        if any(self.sync.get(s, t) is None for s in self.regular):
            return None
        done = None
        for slot, first in self.lag_first.items():
            if self.sync.get(slot, t) is None:
                done = self.sync.put(slot, t, first)
        return done

    def command(self, t: int, m: dict) -> None:
        """Compute and publish the command of step ``t`` from the joined inputs ``m``."""
        raise TypeError(f"{type(self).__name__} must define command()")
