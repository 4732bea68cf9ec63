"""Plant simulator node: owns simulated time and advances the vehicles in lock-step.

Step protocol (one control period dt per step k, t_k = k dt):
1. publish /clock = t_k and the vehicle states stamped t_k;
2. wait until the delivered command stamped t_k (from the link) and the
   guidance status stamped t_k have arrived;
3. integrate the plant over dt with the command held (RK4), k += 1, go to 1.
A command that does not arrive within ``command_timeout_s`` of wall time is
lost: the plant holds the last delivered command and counts the loss. The run
ends after the step whose guidance status says the path is finished.

With ``free_run: true`` the plant does not wait at all: it runs at its own pace and owns the clock
(plant_free_run.py).

What the vehicles apply is the delivered command through their actuator interfaces
(``plant.command_policy``): with a faulty link (``command_ages``) the plant also waits for the
command's ages, and a value older than its ``max_age_s`` is replaced by the vehicle's safe command.
"""

from __future__ import annotations

import math
import time

import numpy as np
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseStamped, TwistStamped, WrenchStamped
from rclpy.node import Node
from rosgraph_msgs.msg import Clock

from usvuav_guidance.watchdog import StallLimits, StallWatchdog
from usvuav_msgs_py import cdr, qos, topics
from usvuav_msgs_py import conversions as cv
from usvuav_msgs_py.hygiene import Hygiene
from usvuav_msgs_py.params import prefixed
from usvuav_msgs_py.ros_params import declare_validated
from usvuav_msgs_py.runtime import main_for
from usvuav_msgs_py.sync import StampSync
from usvuav_sim.plant.command_policy import (
    AircraftCommandPolicy,
    AircraftPolicyParams,
    ShipCommandPolicy,
    ShipPolicyParams,
)
from usvuav_sim.plant.disturbances import Environment
from usvuav_sim.plant.vehicles import initial_vehicles

from .plant_free_run import FreeRunLoop


class PlantNode(Node):
    def __init__(self, **kwargs):
        super().__init__("plant", **kwargs)
        p = self.cfg = declare_validated(self, "plant")
        self.dt_ns = int(round(p["control_period_s"] * cv.NS_PER_S))
        control_dt_ns = self.dt_ns
        if p["free_run"]:  # a plant step is the free run's integration step h, not a control period
            self.dt_ns = int(round(cv.NS_PER_S / p["pace.state_rate_hz"]))
        self.dt = self.dt_ns / cv.NS_PER_S
        self.ship, self.uav = initial_vehicles(p)
        # the run's one random generator: everything random in the plant comes from it
        self.rng = np.random.default_rng(p["seed"])
        self.env = Environment(p, self.rng)
        self.d_usv = np.zeros(3)
        self.d_uav = np.zeros(6)
        self.k = 0
        self.cmd_usv = (0.0, 0.0)  # zero-order hold of the last delivered commands
        self.cmd_uav = (0.0, 0.0, 0.0, 0.0)
        self.ages = p["command_ages"]
        self.sync = StampSync(
            ("cmd", "status")
            + (("uav_cmd",) if self.uav else ())
            + (("age",) + (("uav_age",) if self.uav else ()) if self.ages else ())
        )
        self.ship_policy = ShipCommandPolicy(ShipPolicyParams.from_config(prefixed(p, "command_policy.usv.")), self.dt)
        self.uav_policy = (
            AircraftCommandPolicy(
                AircraftPolicyParams.from_config(prefixed(p, "command_policy.uav.")), self.uav.params, self.dt
            )
            if self.uav
            else None
        )
        self.lost_commands = 0
        self.progress = 0.0  # the path fraction of the last guidance status
        self.diag_every = max(1, int(round(p["diagnostics_period_s"] / self.dt)))
        self.hygiene = Hygiene(self.get_logger(), self._publish_diagnostics)
        self.finished = False
        self.watchdog = StallWatchdog(StallLimits.from_config(p))
        self.stalled = ""  # the watchdog's reason, when it stopped the run
        self.max_steps = p["max_steps"] or math.inf  # (0: no cap; the launchers derive one from the path)
        self.done = False
        self.exit_code = 0
        self.started = False
        self.spin_timeout_s = 0.05
        self._t_wait0 = time.monotonic()
        self._t_published = None
        self._t_due = None  # real-time mode: wall time at which the next state is due
        self.realtime_rate = p["realtime_rate"]
        if self.realtime_rate > 0:
            self.spin_timeout_s = min(0.005, self.dt / self.realtime_rate / 10)
        self.free = (
            FreeRunLoop(
                self,
                self.dt,
                self.realtime_rate,
                p["pace.max_lag_s"],
                # (the lock-step's last state is that of step max_steps - 1: the same end)
                int(min((self.max_steps - 1) * control_dt_ns / self.dt_ns, 2**62)),
            )
            if p["free_run"]
            else None
        )

        # what the plant reads: in the free run only the newest matters, and a backlog must not build up
        # behind a node that cannot keep up (volatile, shallow: usvuav_msgs_py.qos.LIVE)
        self.qos_in = qos.LIVE if p["free_run"] else qos.LOOP
        self.pub_clock = self.create_publisher(Clock, topics.CLOCK, qos.LOOP)
        self.pub_pose = self.create_publisher(PoseStamped, topics.USV_POSE, qos.LOOP)
        self.pub_twist = self.create_publisher(TwistStamped, topics.USV_TWIST, qos.LOOP)
        self.pub_diag = self.create_publisher(DiagnosticArray, topics.DIAGNOSTICS, qos.LOOP)
        self.pub_usv_dist = self.create_publisher(WrenchStamped, topics.USV_DISTURBANCE, qos.LOOP)
        self.create_subscription(WrenchStamped, topics.USV_CMD, self.on_cmd, self.qos_in, raw=True)
        if self.ages:
            self.create_subscription(WrenchStamped, topics.USV_CMD_AGE, self.on_age, self.qos_in, raw=True)
        if self.uav is not None:
            self.pub_uav_pose = self.create_publisher(PoseStamped, topics.UAV_POSE, qos.LOOP)
            self.pub_uav_twist = self.create_publisher(TwistStamped, topics.UAV_TWIST, qos.LOOP)
            self.pub_uav_dist = self.create_publisher(WrenchStamped, topics.UAV_DISTURBANCE, qos.LOOP)
            self.uav_k_d = np.array([self.uav.params.k_dx, self.uav.params.k_dy, self.uav.params.k_dz])
            self.create_subscription(WrenchStamped, topics.UAV_CMD, self.on_uav_cmd, self.qos_in, raw=True)
            if self.ages:
                self.create_subscription(WrenchStamped, topics.UAV_CMD_AGE, self.on_uav_age, self.qos_in, raw=True)
        self.create_subscription(DiagnosticArray, topics.GUIDANCE_STATUS, self.on_status, self.qos_in, raw=True)
        self.recorder_ready = "recorder" not in p["wait_for_nodes"]
        self.create_subscription(DiagnosticArray, topics.RECORDER_STATUS, self.on_recorder_status, qos.LOOP)

    # ------------------------------------------------------------ protocol
    @property
    def t_ns(self) -> int:
        return self.k * self.dt_ns

    def _command_ok(self, what: str, msg: cdr.Stamped, values, frame: str) -> bool:
        if not self.started:
            return False
        if self.free is not None:  # (any stamp up to the plant's time: the newest is held)
            return self.hygiene.ok(what, values, msg.frame, frame)
        if not self.hygiene.ok(what, values, msg.frame, frame, msg.t_ns, self.t_ns):
            return False
        return msg.t_ns == self.t_ns  # a stamp a little ahead cannot be a command of this step: wait

    def _put(self, vehicle: str, slot: str, t_ns: int, values) -> None:
        if self.free is not None:
            self.free.command(vehicle, "age" if slot.endswith("age") else "cmd", t_ns, values)
        else:
            self._joined(self.sync.put(slot, t_ns, values))

    def on_cmd(self, data: bytes) -> None:
        msg = cdr.decode_vector6(data)
        tau = cv.unpack_ship_wrench(msg)
        if self._command_ok("usv command", msg, tau, topics.USV_FRAME):
            self._put("usv", "cmd", msg.t_ns, tau)

    def on_uav_cmd(self, data: bytes) -> None:
        msg = cdr.decode_vector6(data)
        cmd = cv.unpack_uav_wrench(msg)
        if self._command_ok("uav command", msg, cmd, topics.UAV_FRAME):
            self._put("uav", "uav_cmd", msg.t_ns, cmd)

    def on_age(self, data: bytes) -> None:
        msg = cdr.decode_vector6(data)
        ages = cv.unpack_ship_wrench(msg)
        if self._command_ok("usv command age", msg, ages, topics.USV_FRAME):
            self._put("usv", "age", msg.t_ns, ages)

    def on_uav_age(self, data: bytes) -> None:
        msg = cdr.decode_vector6(data)
        ages = cv.unpack_uav_wrench(msg)
        if self._command_ok("uav command age", msg, ages, topics.UAV_FRAME):
            self._put("uav", "uav_age", msg.t_ns, ages)

    def on_recorder_status(self, msg: DiagnosticArray) -> None:
        if cv.diagnostic_values(msg).get("ready") == "True":
            self.recorder_ready = True

    def on_status(self, data: bytes) -> None:
        t, _, values = cdr.decode_diagnostics(data)
        if self.free is not None:
            if self.started:
                self.free.on_status(t, values)
            return
        self._joined(self.sync.put("status", t, values))

    def _joined(self, done) -> None:
        if done is None or done[0] != self.t_ns:
            return
        status = done[1]["status"]
        self.progress = float(status.get("progress", self.progress))
        # through the vehicles' actuator interfaces (without the link's ages every value is fresh)
        self.cmd_usv = self.ship_policy.apply(*done[1]["cmd"], *done[1].get("age", (0.0, 0.0)))
        if self.uav is not None:
            self.cmd_uav = self.uav_policy.apply(
                done[1]["uav_cmd"], done[1].get("uav_age", (0.0,)), self.uav.x, self.ship.x
            )
        self.watch_stall(self.t_ns, status)
        self._advance(status.get("finished") == "True")

    def watch_stall(self, t_ns: int, status: dict) -> None:
        """The stall watchdog on a guidance status stamped ``t_ns`` (``stalled``: its reason, "" if none)."""
        if "s_m" in status and status.get("finished") != "True":
            self.stalled = (
                self.watchdog.update(
                    t_ns / cv.NS_PER_S,
                    float(status["s_m"]),
                    float(status["off_path_m"]),
                    float(status["eta_rad"]),
                    (float(status["x_sl"]), float(status["y_sl"])),
                    self.ship.x[:2],
                )
                or ""
            )

    def stop_stalled(self) -> None:
        """End the run for the stall watchdog (exit code 5), its reason in the log and on /diagnostics."""
        self.get_logger().error(f"run stopped by the stall watchdog: {self.stalled}")
        self._publish_diagnostics()
        self.exit_code = 5
        self.done = True

    def publish_vehicle_states(self) -> None:
        """Both vehicles' pose and twist, stamped with the plant's time."""
        t = self.t_ns
        x = self.ship.x
        self.pub_pose.publish(cv.planar_pose(t, x[0], x[1], x[2], topics.MAP_FRAME))
        self.pub_twist.publish(cv.planar_twist(t, x[3], x[4], x[5], topics.USV_FRAME))
        if self.uav is not None:
            q = self.uav.x
            self.pub_uav_pose.publish(cv.uav_pose(t, q[0], q[1], q[2], q[3], q[4], q[5], topics.MAP_FRAME))
            self.pub_uav_twist.publish(cv.uav_twist(t, q, topics.UAV_FRAME))

    def _publish_state(self) -> None:
        t = self.t_ns
        x = self.ship.x
        # the states first (the controllers wait for them), then the clock (the guidance,
        # one step ahead, is not on the critical path), then the loads for the next period
        self.publish_vehicle_states()
        self.pub_clock.publish(cv.clock_msg(t))
        self._t_published = time.monotonic()
        # the loads held over the coming period, published with the state they act on
        self.d_usv = self.env.usv(t / cv.NS_PER_S, x)
        self.pub_usv_dist.publish(cv.ship_disturbance(t, self.d_usv, topics.USV_FRAME))
        if self.uav is not None:
            self.d_uav = self.env.uav(t / cv.NS_PER_S, self.uav.x, self.uav_k_d)
            self.pub_uav_dist.publish(cv.uav_disturbance(t, self.d_uav, topics.MAP_FRAME))

    def _advance(self, finished: bool) -> None:
        if self.stalled:
            self.stop_stalled()
            return
        if finished or self.k + 1 >= self.max_steps:
            self.finished = finished
            self._publish_diagnostics()
            self.get_logger().info(
                f"run ends at t = {self.t_ns / 1e9:.1f} s after {self.k + 1} steps "
                f"({'path finished' if finished else 'max_steps reached'}), lost commands: {self.lost_commands}"
            )
            self.done = True
            return
        if not self.integrate():
            return
        if self.k % self.diag_every == 0:
            self._publish_diagnostics()
        if self.realtime_rate > 0:
            self._t_due = self._t_start + self.k * self.dt / self.realtime_rate  # published by tick()
        else:
            self._publish_state()

    def integrate(self) -> bool:
        """Both vehicles over one plant step with the commands held, k += 1; False (the run ends, exit
        code 3) when a state became non-finite."""
        self.ship.step(self.cmd_usv[0], self.cmd_usv[1], self.dt, self.d_usv)
        if self.uav is not None:
            self.uav.step(*self.cmd_uav, self.dt, self.d_uav)
        if not (np.all(np.isfinite(self.ship.x)) and (self.uav is None or np.all(np.isfinite(self.uav.x)))):
            self.get_logger().error(f"vehicle state became non-finite at t = {self.t_ns / 1e9:.1f} s")
            self.exit_code = 3
            self.done = True
            return False
        self.k += 1
        return True

    def _publish_diagnostics(self) -> None:
        policies = {"usv": self.ship_policy, "uav": self.uav_policy}
        self.pub_diag.publish(
            cv.diagnostic_array(
                self.t_ns,
                "plant",
                {
                    "step": self.k,
                    "progress": self.progress,
                    "lost_commands": self.lost_commands,
                    **self.hygiene.values(),
                    "finished": self.finished,
                    "stalled": self.stalled,
                    **{
                        f"safe_command.{v}.{k}": x for v, pol in policies.items() if pol for k, x in pol.stats().items()
                    },
                    **(self.free.values() if self.free is not None else {}),
                },
            )
        )

    # ------------------------------------------------------------ wall-clock duties
    def _nodes_up(self) -> set:
        """Names of the nodes up in this plant's namespace (another system may run beside it)."""
        ns = self.get_namespace()
        return {n for n, n_ns in self.get_node_names_and_namespaces() if n_ns == ns}

    def _graph_ready(self) -> bool:
        up = self._nodes_up()
        return self.recorder_ready and all(n in up for n in self.cfg["wait_for_nodes"])

    def tick(self) -> None:
        now = time.monotonic()
        if not self.started:
            if self._graph_ready():
                if getattr(self, "_t_ready", None) is None:
                    self._t_ready = now
                elif now - self._t_ready >= self.cfg["startup_settle_s"]:
                    self.started = True
                    self._t_start = now
                    mode = f"paced at {self.realtime_rate} x real time" if self.realtime_rate > 0 else "lock-step"
                    if self.free is not None:
                        mode = f"free-running at {self.realtime_rate} x real time"
                    self.get_logger().info(f"all nodes up, starting {mode} at dt = {self.dt} s")
                    if self.free is not None:
                        self.free.start(now)
                    else:
                        self._publish_state()
            elif now - self._t_wait0 > self.cfg["startup_timeout_s"]:
                missing = set(self.cfg["wait_for_nodes"]) - self._nodes_up()
                why = f"nodes not up: {sorted(missing)}" if missing else "the recorder never reported ready"
                self.get_logger().error(f"after {self.cfg['startup_timeout_s']} s, {why}")
                self.exit_code = 4
                self.done = True
            return
        if self.free is not None:
            self.free.tick(now)
            return
        if self._t_due is not None:
            if now >= self._t_due:
                self._t_due = None
                self._publish_state()
            return
        if self._t_published is not None and now - self._t_published > self.cfg["command_timeout_s"]:
            self.lost_commands += 1
            self.get_logger().warn(
                f"step {self.k}: no command within {self.cfg['command_timeout_s']} s, holding the last one",
                throttle_duration_sec=1.0,
            )
            status = self.sync.get("status", self.t_ns) or {}
            self.sync.last_done = self.t_ns  # this step is closed: a late command is ignored
            self._advance(status.get("finished") == "True")


main = main_for(PlantNode)

if __name__ == "__main__":
    main()
