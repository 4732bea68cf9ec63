"""Guidance node: the LVS of Section 3.1 (or the eq (59) profile) as ROS topics.

It is one step ahead of the plant: on /clock = t_k it advances the LVS to
t_(k+1) and publishes the reference (and status) stamped t_(k+1), so the
controller already holds the reference when the plant's state for that step
arrives (one hop less per step). The LVS does not depend on the vehicles, so
this changes nothing in the result.

With ``usv.start: from_ship`` (a clean start) the LVS is placed from the ship's
state at t = 0, and the LVA begins at the drone's: the node waits for the ship's
(and the drone's) first pose and twist (stamped 0) before it publishes the
reference of step 0, then drops those subscriptions.

With ``free_run: true`` the clock is the free-running plant's (or a vehicle's): on each reading the node
takes every step it has passed, still one ahead (the reference of t_(k+1) once the clock reaches t_k),
the LVA from the drone's newest pose. The reference's time origin t_0 is then the vehicle's: the stamp
of the first state (the clean start), or of the first clock reading, down to a multiple of the period
(an external vehicle's clock need not start at 0); step k is stamped t_0 + k dt.
"""

from __future__ import annotations

import math
import time

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseStamped, TwistStamped
from nav_msgs.msg import Path
from rclpy.node import Node
from rosgraph_msgs.msg import Clock
from visualization_msgs.msg import MarkerArray

from usvuav_msgs_py import cdr, qos, topics
from usvuav_msgs_py import conversions as cv
from usvuav_msgs_py.free_run import ClockRate, TimingStats
from usvuav_msgs_py.hygiene import Hygiene
from usvuav_msgs_py.ros_params import declare_validated
from usvuav_msgs_py.runtime import main_for
from usvuav_msgs_py.sync import StampSync

from .build import make_aircraft_reference, make_ship_reference, needs_ship_state
from .checks import check_guidance
from .scene import plan_scene


class GuidanceNode(Node):
    def __init__(self, **kwargs):
        super().__init__("guidance", **kwargs)
        p = self.cfg = declare_validated(self, "guidance", check_guidance)
        self.dt_ns = int(round(p["control_period_s"] * cv.NS_PER_S))
        self.lvs = None
        self.lva = None
        self.k = 0
        self.t0_ns = 0  # the reference's time origin (free run: the vehicle's first stamp)
        self._waypoints_told = 0  # waypoints passed and said on /diagnostics so far
        self.pub_pose = self.create_publisher(PoseStamped, topics.USV_REF_POSE, qos.LOOP)
        self.pub_twist = self.create_publisher(TwistStamped, topics.USV_REF_TWIST, qos.LOOP)
        self.pub_status = self.create_publisher(DiagnosticArray, topics.GUIDANCE_STATUS, qos.LOOP)
        self.pub_diag = self.create_publisher(DiagnosticArray, topics.DIAGNOSTICS, qos.LOOP)
        self.pub_path = self.create_publisher(Path, topics.USV_PATH, qos.LATCHED)
        self.pub_markers = self.create_publisher(MarkerArray, topics.GUIDANCE_MARKERS, qos.LATCHED)
        self.hygiene = Hygiene(self.get_logger(), lambda: self._publish_diag(self._stamp(self.k)))
        self.free = p["free_run"]
        if self.free:
            self.timing = TimingStats(self.dt_ns / cv.NS_PER_S)  # (its budget: dt / the clock's rate)
            self.clock_rate = ClockRate()
            self.last_clock = -1
            self.uav_xy = None  # the drone's newest (x, y)
            # what was published while the vehicle's clock stood at its start (it waits for the first
            # commands, sending that clock again): sent again with it, for a reader that matched after
            # (the references are volatile; the plant does the same with its states), until it moves
            self.held: list | None = []
            self.diag_every = max(1, round(1.0 / (self.dt_ns / cv.NS_PER_S)))  # timing on /diagnostics every 1 s
        # (free run: the newest clock reading is all it needs, it takes every step passed by itself)
        qos_live = qos.LIVE if p["free_run"] else qos.LOOP
        self.create_subscription(Clock, topics.CLOCK, self.on_clock, qos_live, raw=True)
        if p["uav_enabled"]:
            self.pub_uav_pose = self.create_publisher(PoseStamped, topics.UAV_REF_POSE, qos.LOOP)
            self.pub_uav_twist = self.create_publisher(TwistStamped, topics.UAV_REF_TWIST, qos.LOOP)
            # the rendezvous needs the UAV's position: join the clock with the UAV pose of that step
            self.sync = StampSync(("clock", "uav_pose"))
            self.create_subscription(PoseStamped, topics.UAV_POSE, self.on_uav_pose, qos_live, raw=True)
        self._pending = None  # a joined step that arrived before the LVS was placed
        if needs_ship_state(p):
            # the clean start: the ship's state at t = 0 places the LVS (module docstring)
            self._ship0 = {}
            self._ship_subs = [
                self.create_subscription(PoseStamped, topics.USV_POSE, self._ship_cb("pose", 7), qos.LOOP, raw=True),
                self.create_subscription(TwistStamped, topics.USV_TWIST, self._ship_cb("twist", 6), qos.LOOP, raw=True),
            ]
            if p["uav_enabled"]:  # (the drone's pose at t = 0 comes through on_uav_pose)
                self._ship_subs.append(
                    self.create_subscription(
                        TwistStamped, topics.UAV_TWIST, self._ship_cb("uav_twist", 6), qos.LOOP, raw=True
                    )
                )
        else:
            self._start(None)

    @property
    def progress(self) -> float:
        """Fraction of the reference covered (0 before the LVS is placed)."""
        return self.lvs.progress if self.lvs is not None else 0.0

    def _ship_cb(self, slot: str, n_values: int):
        frame = {
            "pose": topics.MAP_FRAME,
            "twist": topics.USV_FRAME,
            "uav_pose": topics.MAP_FRAME,
            "uav_twist": topics.UAV_FRAME,
        }[slot]

        def cb(data: bytes) -> None:
            if self.lvs is not None:
                return  # started: later states are not needed (single-process delivery keeps sending them)
            msg = cdr.decode(data, n_values)
            values = (
                cv.unpack_planar_pose(msg)
                if slot == "pose"
                else cv.unpack_planar_twist(msg)
                if slot == "twist"
                else msg.v
            )
            self._origin(msg.t_ns)
            if (msg.t_ns != self.t0_ns and not self.free) or not self.hygiene.ok(
                slot.replace("_", " ") if "uav" in slot else f"ship {slot}", values, msg.frame, frame
            ):
                return
            self._store_start(slot, values if not slot.startswith("uav") else msg)

        return cb

    def _origin(self, t_ns: int) -> None:
        """Free run: the first state of the clean start sets the reference's origin (module docstring)."""
        if self.free and not getattr(self, "_origin_set", False):
            self._origin_set = True
            self.t0_ns = t_ns - t_ns % self.dt_ns

    def _store_start(self, slot: str, value) -> None:
        """Keep one of the states at t = 0 the clean start needs; with all of them, start."""
        self._ship0[slot] = value
        if len(self._ship0) == (4 if self.cfg["uav_enabled"] else 2):
            x, y, psi = self._ship0["pose"]
            u, v, r = self._ship0["twist"]
            uav = None
            if self.cfg["uav_enabled"]:
                q = cv.unpack_uav_state(self._ship0["uav_pose"], self._ship0["uav_twist"])
                uav = (q[0], q[1], q[5], q[6], q[7], q[2])  # x, y, psi, x_dot, y_dot (map frame); z
            self._start((x, y, psi, u, v, r), uav)
            for sub in self._ship_subs:
                if sub is not None:  # (None: served in-process, nothing to destroy)
                    self.destroy_subscription(sub)

    def _start(self, ship, uav=None) -> None:
        """Build the LVS (and the LVA) and publish the reference of step 0; then run a step that
        was already joined."""
        p = self.cfg
        self.lvs = make_ship_reference(p, ship)
        if p["uav_enabled"]:
            # the altitude reference climbs from the drone's altitude at t = 0 (clean start), else
            # from sea level (the paper's UAV starts at z = 0)
            self.lva = make_aircraft_reference(p, self.lvs, z0=uav[5] if uav else 0.0, uav=uav and uav[:5])
            self.phase = self.lva.phase
        self._publish_scene()
        self._publish(0)
        if self._pending is not None:
            pending, self._pending = self._pending, None
            self._advance(*pending)

    def _publish_scene(self) -> None:
        """The planned path and its markers, once (latched), stamped 0."""
        scene = plan_scene(self.lvs, self.lva, self.dt_ns / cv.NS_PER_S)
        self.pub_path.publish(cv.nav_path(0, scene.path, topics.MAP_FRAME))
        self.pub_markers.publish(cv.scene_markers(0, scene.waypoints, scene.lines, topics.MAP_FRAME))

    def _stamp(self, k: int) -> int:
        """The stamp of step k: t_0 + k dt."""
        return self.t0_ns + k * self.dt_ns

    def _send(self, pub, data: bytes) -> None:
        pub.publish(data)
        if self.free and self.held is not None:
            self.held.append((pub, data))

    def _publish(self, k: int) -> None:
        t = self._stamp(k)
        s = self.lvs.state()
        self._send(self.pub_pose, cv.planar_pose(t, s.x, s.y, s.psi, topics.MAP_FRAME))
        self._send(self.pub_twist, cv.planar_twist(t, s.u, 0.0, s.r, topics.LVS_FRAME))
        status = {
            "progress": round(self.lvs.progress, 6),
            "finished": self.lvs.finished,
            "lvs_distance_m": round(self.lvs.distance, 3),
            "s_m": round(self.lvs.s, 3),
            "off_path_m": round(self.lvs.off_path, 3),
            "eta_rad": round(self.lvs.eta, 4),
            "x_sl": round(s.x, 3),
            "y_sl": round(s.y, 3),
        }
        if self.free:
            status["step"] = k  # (the step, whatever the vehicle's clock began at: an external run's length)
        passed = getattr(self.lvs, "passed", None)  # (a waypoint path's LVS: the waypoints it has passed)
        if passed is not None:
            status["waypoint"] = len(passed)  # W_1..W_k passed
            if self.lvs.join_m > 0.0:
                status["join_m"] = round(self.lvs.join_m, 3)
            self._tell_waypoints(t, passed)
        if self.lva is not None:
            a = self.lva.state()
            c, sn = math.cos(a.psi), math.sin(a.psi)
            self._send(self.pub_uav_pose, cv.uav_pose(t, a.x, a.y, a.z, 0.0, 0.0, a.psi, topics.MAP_FRAME))
            # reference velocity in the LVA frame (x along psi_al), yaw rate r_al
            self._send(
                self.pub_uav_twist,
                cv.planar_twist(t, c * a.vx + sn * a.vy, -sn * a.vx + c * a.vy, a.r, topics.LVA_FRAME, w=a.vz),
            )
            status["phase"] = a.phase
        self._send(self.pub_status, cv.diagnostic_array(t, "guidance", status))

    def _tell_waypoints(self, t: int, passed: list) -> None:
        """Each waypoint passed since the last step, on /diagnostics and in the log (metrics.json's
        ``usv.waypoints_passed_s`` comes from the status's ``waypoint``)."""
        while self._waypoints_told < len(passed):
            i, _ = passed[self._waypoints_told]
            self._waypoints_told += 1
            self._publish_diag(t, {"waypoint_passed": i})
            self.get_logger().info(
                f"t = {t / cv.NS_PER_S:.1f} s: W{i} passed"
                + (f" (after a {self.lvs.join_m:.0f} m join leg)" if i == 1 and self.lvs.join_m > 0.0 else "")
            )

    def _publish_diag(self, t_ns: int, extra=None) -> None:
        values = {**self.hygiene.values(), **(self.timing.values() if self.free else {}), **(extra or {})}
        self.pub_diag.publish(cv.diagnostic_array(t_ns, "guidance", values))

    def _on_free_clock(self, t: int) -> None:
        """Every step the clock has passed (free run): the steps past the first are late (missed)."""
        if t < self.last_clock:
            self.hygiene.reject("stale_stamp", "clock")
            return
        if self.held is not None and self.last_clock >= 0:
            if t == self.last_clock:  # the clock standing at its start: the references again
                for pub, data in self.held:
                    pub.publish(data)
            else:
                self.held = None  # it runs: every reader has had them
        if self.last_clock < 0 and not needs_ship_state(self.cfg) and t >= self.dt_ns:
            # a fixed start on a clock that began before us: the origin is the clock's (step 0 again)
            self.t0_ns = t - t % self.dt_ns
            self.held = []  # (step 0 stamped 0, from the start, is not the reference any more)
            self._publish(0)
        self.last_clock = t
        if self.clock_rate.update(t / cv.NS_PER_S, time.monotonic()):
            self.timing.budget_s = self.dt_ns / cv.NS_PER_S / self.clock_rate.rate
        if self.lvs is None:
            return  # the clean start waits for the vehicles' first states
        first = True
        while self._stamp(self.k) <= t:
            if self.cfg["uav_enabled"] and self.uav_xy is None:
                return
            t0 = time.perf_counter()
            self._advance(self._stamp(self.k), {"uav_pose": self.uav_xy} if self.cfg["uav_enabled"] else None)
            self.timing.add(time.perf_counter() - t0)
            if not first:
                self.timing.missed_ticks += 1
            first = False
            if self.k % self.diag_every == 0:
                self._publish_diag(self._stamp(self.k))

    def on_clock(self, data: bytes) -> None:
        t = cdr.decode_clock(data)
        if self.free:
            self._on_free_clock(t)
            return
        if not self.hygiene.ok("clock", (), t_ns=t, now_ns=self.k * self.dt_ns):
            return
        if not self.cfg["uav_enabled"]:  # (not `self.lva is None`: before the start the LVA is None too)
            self._advance(t, None)
        else:
            done = self.sync.put("clock", t, None)
            if done is not None:
                self._advance(*done)

    def on_uav_pose(self, data: bytes) -> None:
        msg = cdr.decode_pose(data)
        x, y = msg.v[0], msg.v[1]
        t = msg.t_ns
        if self.free:  # the newest pose serves the next step
            if self.hygiene.ok("uav pose", msg.v, msg.frame, topics.MAP_FRAME):
                self.uav_xy = (x, y)
                if self.lvs is None and needs_ship_state(self.cfg):
                    self._origin(t)
                    self._store_start("uav_pose", msg)  # (any stamp: the vehicle's clock is its own)
            return
        if not self.hygiene.ok("uav pose", msg.v, msg.frame, topics.MAP_FRAME, t, self.k * self.dt_ns):
            return
        if self.lvs is None and t == 0 and needs_ship_state(self.cfg):
            self._store_start("uav_pose", msg)  # the clean start's drone pose at t = 0
        done = self.sync.put("uav_pose", t, (x, y))
        if done is not None:
            self._advance(*done)

    def _advance(self, t: int, joined) -> None:
        if self.lvs is None:  # the clock of step 0 before the ship's first state: wait for it
            self._pending = (t, joined)
            return
        k = (t - self.t0_ns) // self.dt_ns
        if k != self.k:
            return  # not the step we are at (a duplicate or an out-of-order clock)
        dt = self.dt_ns / cv.NS_PER_S
        if not self.lvs.finished:
            self.lvs.step(dt)
            if self.lva is not None:
                self.lva.step(dt, (k + 1) * dt, joined["uav_pose"])
                if self.lva.phase != self.phase:
                    self.phase = self.lva.phase
                    self.get_logger().info(f"t = {(k + 1) * dt:.1f} s: UAV phase -> {self.phase}")
        self.k = k + 1
        self._publish(self.k)


main = main_for(GuidanceNode)

if __name__ == "__main__":
    main()
