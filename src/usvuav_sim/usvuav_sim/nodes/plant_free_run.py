"""The plant off the lock-step (``free_run: true``): it integrates in steps of h = 1 / pace.state_rate_hz
of sim time, each due at R x wall time (usvuav_sim.plant.pacing), publishes the states and /clock after
each step, and never waits for a command: each vehicle applies the newest delivered command it holds
(zero-order hold) through its actuator interface, the command's age being the clock's time since its
stamp plus the link's age of the value (a controller that stopped is therefore replaced by the
vehicle's safe command after ``command_policy.*.max_age_s``). The run ends when the plant's clock has
reached the step the guidance says the path is finished at, after max_steps control periods, or when
the stall watchdog stops it.

The clock starts once every vehicle holds a command answering the state at t = 0 (bounded by
``startup_timeout_s``), as PX4 enters offboard mode only on a setpoint stream already flowing: the first
period does not measure the nodes' first-call start-up.

Recorded per vehicle: the latency of each command (the clock's time from its stamp to the plant step
that first applies it), and the plant's own step compute times and pace misses (``timing.*`` on
/diagnostics, metrics.json's ``timing``).
"""

from __future__ import annotations

import time

from usvuav_msgs_py import conversions as cv
from usvuav_msgs_py.free_run import TimingStats, latency_values
from usvuav_msgs_py.sync import StampSync
from usvuav_sim.plant.pacing import WallPacer


class HeldCommand:
    """A vehicle's newest delivered command: (stamp, values, the link's ages of the values), joined with
    its ages by stamp when the link publishes them; the latencies of first application."""

    def __init__(self, n: int, with_ages: bool):
        self.n = n
        self.sync = StampSync(("cmd", "age")) if with_ages else None
        self.stamp = None
        self.values = (0.0,) * n
        self.link_ages = (0.0,) * n
        self.applied_stamp = None
        self.latencies: list[float] = []

    def put(self, slot: str, t_ns: int, values) -> None:
        if self.sync is None:
            self._take(t_ns, values, (0.0,) * self.n)
            return
        done = self.sync.put(slot, t_ns, values)
        if done is not None:
            self._take(done[0], done[1]["cmd"], done[1]["age"])

    def _take(self, t_ns: int, values, ages) -> None:
        if self.stamp is None or t_ns > self.stamp:
            self.stamp, self.values, self.link_ages = t_ns, tuple(values), tuple(ages)

    def ages_at(self, t_ns: int) -> tuple:
        """Each value's age at plant time ``t_ns`` [s] (inf before any command), and the latency of a
        command applied here for the first time."""
        if self.stamp is None:
            return (float("inf"),) * self.n
        since = (t_ns - self.stamp) / cv.NS_PER_S
        if self.applied_stamp != self.stamp:
            self.applied_stamp = self.stamp
            self.latencies.append(since)
        return tuple(since + a for a in self.link_ages)


class FreeRunLoop:
    """The free-running plant's schedule and command holds (module docstring); ``node`` is the PlantNode."""

    def __init__(self, node, h_s: float, rate: float, max_lag_s: float, control_steps: int):
        self.node = node
        self.pacer = WallPacer(h_s / rate, max_lag_s)
        self.timing = TimingStats(h_s / rate)
        self.max_physics_steps = control_steps
        self.usv = HeldCommand(2, node.ages)
        self.uav = HeldCommand(4, node.ages) if node.uav is not None else None
        self.ended = False
        self.status_t = -1  # the stamp of the newest guidance status
        self.finish_t = None  # the stamp of the first status that says the path is finished

    # ------------------------------------------------------------ inputs
    def command(self, vehicle: str, slot: str, t_ns: int, values) -> None:
        if t_ns > self.node.t_ns:  # a command stamped after the plant's time cannot be (clocks are ours)
            self.node.hygiene.reject("future_stamp", f"{vehicle} command")
            return
        getattr(self, vehicle).put(slot, t_ns, values)

    def on_status(self, t_ns: int, values: dict) -> None:
        if self.finish_t is None and values.get("finished") == "True":
            self.finish_t = t_ns  # (the first: the guidance, a step ahead, says it again on later steps)
        if t_ns < self.status_t:
            return  # (an older status, late: the newest one's progress stands)
        self.status_t = t_ns
        self.node.progress = float(values.get("progress", self.node.progress))
        self.node.watch_stall(t_ns, values)

    # ------------------------------------------------------------ the loop
    def start(self, now: float) -> None:
        """Publish the state at t = 0; the clock runs once the first commands are in (:meth:`armed`)."""
        self.node._publish_state()
        self.t_arm = now

    def armed(self, now: float) -> bool:
        if self.pacer.t0 is not None:
            return True
        vehicles = [v for v in (self.usv, self.uav) if v is not None]
        if all(v.stamp is not None for v in vehicles):
            self.pacer.start(now)
            self.t_clock_start = now
            self.node.get_logger().info(f"first commands in after {now - self.t_arm:.2f} s: the clock runs")
            return True
        if now - getattr(self, "_t_clock0", self.t_arm) > 0.1:  # the states and the clock of t = 0 again,
            self._t_clock0 = now  # for a reader that matched after they were sent (the free run's are
            self.node.publish_vehicle_states()  # volatile) or took its tick before the state reached it
            self.node.pub_clock.publish(cv.clock_msg(0))
        if now - self.t_arm > self.node.cfg["startup_timeout_s"]:
            self.node.get_logger().error(
                f"no first command within startup_timeout_s = {self.node.cfg['startup_timeout_s']:g} s "
                "of the state at t = 0: is the controller (or the link) running?"
            )
            self.node.exit_code, self.node.done = 4, True
        return False

    def tick(self, now: float) -> None:
        """One step when it is due (the spin loop calls this between callbacks)."""
        n = self.node
        if n.stalled:
            self.ended = True  # (first: the last diagnostics say so)
            n.stop_stalled()
            return
        if not self.armed(now):
            return
        # (the guidance is a step ahead: its finished status is stamped at the step the plant ends on)
        finished = self.finish_t is not None and n.t_ns >= self.finish_t
        if finished or n.k >= self.max_physics_steps:
            n.finished = finished
            self.ended = True  # (the controllers' failsafes stand down: the states stop on purpose)
            self.run_wall_s = now - self.t_clock_start
            n._publish_diagnostics()
            n.get_logger().info(
                f"free run ends at t = {n.t_ns / 1e9:.1f} s after {n.k} plant steps "
                f"({'path finished' if finished else 'max_steps reached'}); "
                f"pace misses {self.pacer.misses}, dropped {self.pacer.dropped_s:.2f} s of wall time"
            )
            n.done = True
            return
        if not self.pacer.due(now):
            return
        t0 = time.perf_counter()
        t = n.t_ns
        n.cmd_usv = n.ship_policy.apply(*self.usv.values, *self.usv.ages_at(t))
        if self.uav is not None:
            n.cmd_uav = n.uav_policy.apply(self.uav.values, self.uav.ages_at(t), n.uav.x, n.ship.x)
        if not n.integrate():
            return
        n._publish_state()
        self.timing.add(time.perf_counter() - t0)
        self.pacer.stepped(time.monotonic())
        if n.k % n.diag_every == 0:
            n._publish_diagnostics()

    def values(self) -> dict:
        # the plant's deadline: each step within one step's wall time of its schedule (the pacer's misses)
        out = {**self.timing.values(), **self.pacer.values(), "timing.deadline_misses": self.pacer.misses}
        if self.ended:
            out["ended"] = True
            out["timing.run_wall_s"] = round(getattr(self, "run_wall_s", 0.0), 3)  # clock start to end
        out.update(latency_values("usv", self.usv.latencies))
        if self.uav is not None:
            out.update(latency_values("uav", self.uav.latencies))
        return out
