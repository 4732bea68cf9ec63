"""What the two controller nodes share: the four inputs of a step joined by stamp, hygiene
on each input, one command per complete new step, and on /diagnostics the rejection counts
and, every ``diagnostics_period_s`` of sim time, the law's ``diagnostics()`` (the adaptive
estimates, their values and how many samples each spent at a projection bound: metrics.json's
``adaptation`` block).

With ``free_run: true`` (docs/free-run.md) the node joins nothing: it acts on ticks of its period in
the clock's time (``free_run.ClockTicks``), from the newest message of each input stamped at or
before the tick (``free_run.Freshest``), stamps its command with the tick, and fails safe on a stale
state (the subclass's :meth:`safe_command`), reporting ERROR on /diagnostics until a fresh state
comes. Its subscriptions are then volatile (``qos.LIVE``): a controller respawned mid-run starts on
the clock's current tick, not on the run's history."""

from __future__ import annotations

import time

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseStamped, WrenchStamped
from rclpy.node import Node
from rosgraph_msgs.msg import Clock

from usvuav_msgs_py import cdr, qos, topics
from usvuav_msgs_py import conversions as cv
from usvuav_msgs_py.free_run import ClockRate, ClockTicks, Freshest, StateWatch, TimingStats
from usvuav_msgs_py.hygiene import Hygiene
from usvuav_msgs_py.ros_params import declare_validated
from usvuav_msgs_py.sync import StampSync

ERROR = 2  # diagnostic_msgs/DiagnosticStatus ERROR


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
        self.free = self.cfg["free_run"]
        if self.free:
            self._init_free_run(inputs)
            return
        for slot, mtype, topic, frame, values in inputs:
            self.create_subscription(
                mtype, topic, self._make_cb(slot, 7 if mtype is PoseStamped else 6, frame, values), qos.LOOP, raw=True
            )

    # ------------------------------------------------------------ the free run
    def _init_free_run(self, inputs) -> None:
        self.fresh = Freshest(i[0] for i in inputs)
        self.ticks = ClockTicks(self.dt_ns)
        self.clock_rate = ClockRate()
        self.watch = StateWatch(self.cfg["failsafe.max_state_age_s"], 1.0)
        self.timing = TimingStats(self.dt)  # (the budget is rescaled by the clock's rate once known)
        self.last_state_wall = None  # wall time the newest state arrived
        self.last_tick = 0
        self.failsafe_commands = 0
        for slot, mtype, topic, frame, values in inputs:
            self.create_subscription(
                mtype, topic, self._free_cb(slot, 7 if mtype is PoseStamped else 6, frame, values), qos.LIVE, raw=True
            )
        self.create_subscription(Clock, topics.CLOCK, self._on_clock, qos.LIVE, raw=True)
        # the end of the run (the plant ended it, or the guidance finished the path; an external
        # vehicle may then stop) stops the states on purpose: no failsafe for that
        self.mission_done = False
        self.create_subscription(DiagnosticArray, topics.DIAGNOSTICS, self._on_diagnostics, qos.LIVE, raw=True)
        self.create_subscription(DiagnosticArray, topics.GUIDANCE_STATUS, self._on_status, qos.LIVE, raw=True)
        self.spin_timeout_s = 0.02
        self.events = 0  # callbacks run (tick judges the wall-time bound on idle turns only)
        self._events_seen = 0
        self._prev_turn = None  # wall time of the node's last loop turn

    def _on_diagnostics(self, data: bytes) -> None:
        self.events += 1
        if not self.mission_done:
            _, name, values = cdr.decode_diagnostics(data)
            self.mission_done = name == "plant" and values.get("ended") == "True"

    def _on_status(self, data: bytes) -> None:
        self.events += 1
        if not self.mission_done:
            self.mission_done = cdr.decode_diagnostics(data)[2].get("finished") == "True"

    def _free_cb(self, slot, n_values, frame, values_of):
        def cb(data: bytes):
            self.events += 1
            msg = cdr.decode(data, n_values)
            values = values_of(msg)
            if not self.hygiene.ok(slot, values, msg.frame, frame):
                return
            self.fresh.put(slot, msg.t_ns, msg if self.keep_msg else values)
            if slot in ("pose", "twist"):
                self.last_state_wall = time.monotonic()

        return cb

    def _on_clock(self, data: bytes) -> None:
        self.events += 1
        t = cdr.decode_clock(data)
        now = time.monotonic()
        if self.clock_rate.update(t / cv.NS_PER_S, now):  # the wall-time bounds follow the clock's rate
            self.watch.set_rate(self.clock_rate.rate)
            self.timing.budget_s = self.dt / self.clock_rate.rate
        due = self.ticks.due(t)
        if not due:
            return
        self.timing.missed_ticks = self.ticks.missed
        self._free_tick(due[-1], now)

    def _free_tick(self, t: int, now: float) -> None:
        """The command of tick ``t`` from the newest inputs stamped <= t, or the failsafe's."""
        self.last_tick = t
        m, stamps = {}, {}
        for slot in self.fresh.data:
            got = self.fresh.at(slot, t)
            if got is None:
                got = (None, self.lag_first[slot]) if slot in self.lag_first else None
            if got is None:
                if self.last_cmd_t is None:  # the start: take this tick again on the next clock reading
                    self.ticks.next_ns = t
                return  # an input not yet heard of: no command
            stamps[slot], m[slot] = got
        age = (t - min(stamps["pose"], stamps["twist"])) / cv.NS_PER_S
        if self.last_cmd_t is not None and not self.mission_done and self._watch(age, now, t):
            self.failsafe_commands += 1
            self.safe_command(t)
            self.after_command(t)  # (the ERROR status every diagnostics period while it lasts)
            return
        t0 = time.perf_counter()
        self.command(t, m)
        ref = min(stamp for slot, stamp in stamps.items() if slot.startswith("ref_"))  # its oldest part
        self.timing.add(time.perf_counter() - t0, age, (t - ref) / cv.NS_PER_S)
        self.last_cmd_t = t
        self.after_command(t)

    def _watch(self, age, now: float, t: int) -> bool:
        """Update the stale-state failsafe at a tick; True while it is engaged. (A tick means the clock
        moved: only the state's age in the clock's time is judged here, the wall time in tick().)"""
        change = self.watch.update(age, None if self.last_state_wall is None else 0.0, now)
        if change == "engaged":
            why = f"state {age:.2f} s old" if age is not None and age > self.watch.max_age_s else "no state"
            self.get_logger().error(
                f"t = {t / cv.NS_PER_S:.1f} s: failsafe engaged ({why}, more than "
                f"{self.watch.max_age_s:g} s): {self.safe_action}"
            )
            self._publish_status(t)
        elif change == "released":
            self.get_logger().info(f"t = {t / cv.NS_PER_S:.1f} s: failsafe released (fresh state)")
            self._publish_status(t)
        return self.watch.engaged

    def tick(self) -> None:
        """Between callbacks: the wall-time side of the stale-state watch (a stopped plant stops its
        clock, so no tick would come to notice it), judged on an idle turn only (no callback ran since
        the last: nothing waits in the node's queue, so a node that was itself not running, on a loaded
        machine, does not take the states waiting for it for states that do not come)."""
        if not self.free:
            return
        now, prev = time.monotonic(), self._prev_turn
        self._prev_turn = now
        idle, self._events_seen = self.events == self._events_seen, self.events
        if self.last_cmd_t is None or self.mission_done or not idle:
            return  # (the failsafe arms with the node's first command)
        if prev is None or now - prev > 5 * self.spin_timeout_s:
            return  # the node itself was not running (descheduled): its DDS queue may not be handed over yet
        if self.watch.update(None, self._wall_since(), now) == "engaged":
            self.get_logger().error(
                f"t = {self.last_tick / cv.NS_PER_S:.1f} s: failsafe engaged (no state for "
                f"{self._wall_since():.2f} s of wall time): {self.safe_action}"
            )
            self._publish_status(self.last_tick)

    def _wall_since(self):
        return None if self.last_state_wall is None else time.monotonic() - self.last_state_wall

    safe_action = "no command"

    def safe_command(self, t: int) -> None:
        """What the node commands at tick ``t`` while its failsafe is engaged (the subclass's)."""

    def free_run_values(self) -> dict:
        if not self.free:
            return {}
        now = time.monotonic()
        return {
            **{f"failsafe.{k}": v for k, v in self.watch.stats(now).items()},
            "failsafe.commands": self.failsafe_commands,
            **self.timing.values(),
        }

    def _publish_status(self, t_ns: int) -> None:
        """The rejection counts and the controller's estimates (none before it exists) on /diagnostics."""
        c = getattr(self, "controller", None)
        values = dict(self.hygiene.values(), **(c.diagnostics() if c is not None else {}), **self.free_run_values())
        engaged = self.free and self.watch.engaged
        self.pub_diag.publish(
            cv.diagnostic_array(
                t_ns,
                self.diag_name,
                values,
                ERROR if engaged else 0,
                f"failsafe: {self.safe_action}" if engaged else "",
            )
        )

    def _publish_hygiene(self) -> None:
        self._publish_status(self.last_tick if self.free else max(self.sync.last_done, 0))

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

    def hold_on_old_commands(self, channels, ages) -> None:
        """With ``applied_ages`` (the caller's inputs hold them): tell the law (its optional
        ``hold_adaptation``) which of ``channels`` the vehicle applied a command older than
        ``applied_max_age_s`` on, over the step before."""
        hold = getattr(self.controller, "hold_adaptation", None)
        if hold is not None:
            hold({ch: age > self.cfg["applied_max_age_s"] for ch, age in zip(channels, ages)})

    def command(self, t: int, m: dict) -> None:
        """Compute and publish the command of step ``t`` from the joined inputs ``m``."""
        raise TypeError(f"{type(self).__name__} must define command()")
