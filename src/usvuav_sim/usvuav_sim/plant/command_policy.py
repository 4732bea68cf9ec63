"""The vehicles' actuator interfaces: what a vehicle does with a command that has grown old (pure).

The link (usvuav_control.links.faults) decides each packet's fate on the way (delivered, lost,
late, stale) and says, per channel and step, how old the value the vehicle holds is: the age of
the newest packet its receiver applied. A real vessel's actuator drive and a multicopter's
autopilot do not hold a command for seconds without a fresh one (PX4's offboard-loss failsafe,
COM_OF_LOSS_T; an autopilot's command timeout): here a value older than ``max_age_s`` (sim time)
is replaced by the vehicle's safe command, which belongs to the vehicle, not to the controller
under test (docs/equations.md, "Commands that grow old"):

- the ship (:class:`ShipCommandPolicy`), per channel: the yaw moment tau_r to zero at once (rudder
  amidships); the thrust tau_u ramped linearly from its last fresh value to zero over
  ``thrust_ramp_s`` (the drive spins down; the ship coasts on its own damping);
- the drone (:class:`AircraftCommandPolicy`), when any of its four channels is old: an on-board
  levelling law on its own state (IMU and barometer), attitude to level as
  s^2 + 2 zeta w s + w^2, the hover thrust of its own mass with the climb rate damped, the yaw
  rate damped, every output within the drone's actuator limits. A link that stays down longer
  (``hold.after_s``) turns it into a position hold where the drone is (GNSS: the levelling law's
  attitude loop then tracks the tilt a velocity loop asks for), and longer still
  (``hold.return_after_s``) into a return to the ship: the hold point becomes the point above the
  ship (the ship's position and velocity, as its beacon gives them), at the altitude held (PX4's
  offboard loss: Hold, then Return).

A fresh value is applied at once. :meth:`stats` gives the counts metrics.json records per
vehicle: engagements, the steps held on the safe command, the longest engagement.
"""

from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class ShipPolicyParams:
    max_age_s: float = 1.0  # a command value older than this is replaced [s]
    thrust_ramp_s: float = 10.0  # tau_u from its last fresh value to zero over this long [s]

    @staticmethod
    def from_config(c: dict) -> ShipPolicyParams:
        return ShipPolicyParams(float(c["max_age_s"]), float(c["thrust_ramp_s"]))


@dataclass(frozen=True)
class AircraftPolicyParams:
    max_age_s: float = 0.5  # PX4's offboard-loss timeout is of this order [s]
    level_omega: float = 4.0  # levelling attitude loop s^2 + 2 zeta w s + w^2 [rad/s]
    level_zeta: float = 0.9
    climb_damping: float = 1.0  # hover thrust m (g - k v_z) / (cos phi cos theta) [1/s]
    yaw_damping: float = 2.0  # tau_psi = -I_zz k r [1/s]
    F_max: float = 49.05  # the drone's actuator limits [N], [N], [N m]
    tau_rp_max: float = 12.26
    tau_psi_max: float = 0.42
    # the hold (docs/equations.md, "The drone's hold and return"): each loop slower than the one it drives
    hold_after_s: float = 2.0  # a command this old: hold the position [s]
    return_after_s: float = 6.0  # this old: return to the ship [s]
    position_gain: float = 0.3  # v_des = v_target + k_p e, k_p [1/s] (velocity loop / 3)
    velocity_gain: float = 1.0  # a_des = k_v (v_des - v), k_v [1/s] (attitude loop w / 4)
    altitude_gain: float = 0.5  # v_z,des = k_z (z_hold - z) [1/s] (climb damping 1 / 2)
    max_speed: float = 8.0  # |v_des - v_target| [m/s] (the ship sails at 4)
    max_tilt_deg: float = 20.0  # the hold's tilt bound [deg]

    KEYS = (
        "max_age_s",
        "level_omega",
        "level_zeta",
        "climb_damping",
        "yaw_damping",
        "F_max",
        "tau_rp_max",
        "tau_psi_max",
        "hold.after_s",
        "hold.return_after_s",
        "hold.position_gain",
        "hold.velocity_gain",
        "hold.altitude_gain",
        "hold.max_speed_m_s",
        "hold.max_tilt_deg",
    )

    @staticmethod
    def from_config(c: dict) -> AircraftPolicyParams:
        return AircraftPolicyParams(*(float(c[k]) for k in AircraftPolicyParams.KEYS))


def _wrap(a: float) -> float:
    """An angle in (-pi, pi]."""
    return math.atan2(math.sin(a), math.cos(a))


class _Engagements:
    """Counts of one vehicle's safe command: engagements, steps on it, the longest engagement."""

    def __init__(self, dt: float):
        self.dt = dt
        self.engaged = 0
        self.safe_steps = 0
        self._run = 0
        self.longest_steps = 0

    def step(self, safe: bool) -> None:
        if safe:
            if self._run == 0:
                self.engaged += 1
            self._run += 1
            self.safe_steps += 1
            self.longest_steps = max(self.longest_steps, self._run)
        else:
            self._run = 0

    def stats(self) -> dict:
        return {
            "engaged": self.engaged,
            "safe_steps": self.safe_steps,
            "longest_s": round(self.longest_steps * self.dt, 6),
        }


class ShipCommandPolicy:
    """(tau_u, tau_r) and their ages -> what the ship's drives apply (module docstring)."""

    def __init__(self, p: ShipPolicyParams, dt: float):
        self.p = p
        self.dt = dt
        self.count = _Engagements(dt)
        self.fresh_u = 0.0  # the last tau_u that was young enough to apply
        self.stale_u_steps = 0  # steps tau_u has been too old (the ramp's clock)

    def apply(self, tau_u: float, tau_r: float, age_u: float, age_r: float) -> tuple[float, float]:
        p = self.p
        if age_u <= p.max_age_s:
            self.fresh_u, self.stale_u_steps = tau_u, 0
            out_u = tau_u
        else:  # linear ramp to zero from the step the value grew too old (a newer packet still too old
            self.stale_u_steps += 1  # does not restart it)
            out_u = self.fresh_u * max(0.0, 1.0 - self.stale_u_steps * self.dt / p.thrust_ramp_s)
        out_r = tau_r if age_r <= p.max_age_s else 0.0
        self.count.step(age_u > p.max_age_s or age_r > p.max_age_s)
        return out_u, out_r

    def stats(self) -> dict:
        return dict(self.count.stats(), max_age_s=self.p.max_age_s)


class AircraftCommandPolicy:
    """(F_f, tau_phi, tau_theta, tau_psi), their ages and the drone's state -> what its rotors
    apply: the command while every value is young, else the levelling law, and past ``hold_after_s``
    the hold, past ``return_after_s`` the return (module docstring)."""

    MODES = ("command", "level", "hold", "return")

    def __init__(self, p: AircraftPolicyParams, vehicle, dt: float):
        self.p = p
        self.v = vehicle  # QuadrotorParams: m, g, I_xx, I_yy, I_zz, d
        self.dt = dt
        self.count = _Engagements(dt)
        self.mode = "command"
        self.hold_point = None  # (x, y, z) held
        self.holds = _Engagements(dt)
        self.returns = _Engagements(dt)
        self.return_closest_m = math.inf  # the nearest the drone came to above the ship while returning

    def level(
        self, x, phi_d: float = 0.0, theta_d: float = 0.0, vz_d: float = 0.0
    ) -> tuple[float, float, float, float]:
        """The levelling law on state x = [x, y, z, phi, theta, psi, vx, vy, vz, phi', theta', psi']: the
        attitude to (phi_d, theta_d) (level by default), the climb rate to vz_d."""
        p, v = self.p, self.v
        phi, theta = _wrap(x[3]), _wrap(x[4])  # (after a flip: the short way back to level)
        vz, dphi, dtheta, dpsi = x[8], x[9], x[10], x[11]
        w2, zw2 = p.level_omega**2, 2.0 * p.level_zeta * p.level_omega
        c = math.cos(phi) * math.cos(theta)  # the thrust axis's vertical component
        hover = v.m * (v.g - p.climb_damping * (vz - vz_d))
        # the vertical thrust m (g - k v_z) while tilted less than 60 deg; beyond, the thrust falls
        # linearly to zero at 90 deg (2 m g at 60, none upside down: it would drive the drone down)
        F = hover / c if c >= 0.5 else 4.0 * hover * max(c, 0.0)
        F = min(max(F, 0.0), p.F_max)
        # eq (2): the roll and pitch moments act as d tau / I
        t_phi = -(v.I_xx / v.d) * (w2 * (phi - phi_d) + zw2 * dphi)
        t_theta = -(v.I_yy / v.d) * (w2 * (theta - theta_d) + zw2 * dtheta)
        t_psi = -v.I_zz * p.yaw_damping * dpsi

        def clip(a, lim):
            return min(max(a, -lim), lim)

        return F, clip(t_phi, p.tau_rp_max), clip(t_theta, p.tau_rp_max), clip(t_psi, p.tau_psi_max)

    def hold(self, x, target_xy, target_v=(0.0, 0.0)) -> tuple[float, float, float, float]:
        """Hold above ``target_xy`` (moving at ``target_v``, earth frame) at the hold point's altitude:
        v_des = v_target + sat(k_p e), a_des = k_v (v_des - v) within the tilt bound, the tilt that
        gives it (small angles, thrust ~ m g: a = g [theta cos psi + phi sin psi, theta sin psi -
        phi cos psi]) tracked by the levelling law's attitude loop."""
        p, g = self.p, self.v.g
        ex, ey = target_xy[0] - x[0], target_xy[1] - x[1]
        vx_d, vy_d = p.position_gain * ex, p.position_gain * ey
        n = math.hypot(vx_d, vy_d)
        if n > p.max_speed:
            vx_d, vy_d = vx_d * p.max_speed / n, vy_d * p.max_speed / n
        ax = p.velocity_gain * (target_v[0] + vx_d - x[6])
        ay = p.velocity_gain * (target_v[1] + vy_d - x[7])
        a_max = g * math.tan(math.radians(p.max_tilt_deg))
        n = math.hypot(ax, ay)
        if n > a_max:
            ax, ay = ax * a_max / n, ay * a_max / n
        c, s = math.cos(x[5]), math.sin(x[5])
        theta_d = (ax * c + ay * s) / g
        phi_d = (ax * s - ay * c) / g
        return self.level(x, phi_d, theta_d, p.altitude_gain * (self.hold_point[2] - x[2]))

    def apply(self, cmd, ages, x, ship=None) -> tuple:
        """What the rotors apply; ``ship``: the ship's state [x, y, psi, u, v, r] (for the return)."""
        p = self.p
        age = max(ages)
        old = age > p.max_age_s
        self.count.step(old)
        mode = (
            "command"
            if not old
            else "return"
            if age > p.return_after_s and ship is not None
            else "hold"
            if age > p.hold_after_s
            else "level"
        )
        if mode in ("hold", "return") and self.mode not in ("hold", "return"):
            self.hold_point = (float(x[0]), float(x[1]), float(x[2]))
        self.mode = mode
        self.holds.step(mode == "hold")
        self.returns.step(mode == "return")
        if mode == "command":
            return tuple(cmd)
        if mode == "level":
            return self.level(x)
        if mode == "hold":
            return self.hold(x, self.hold_point[:2])
        cs, sn = math.cos(ship[2]), math.sin(ship[2])
        ship_v = (cs * ship[3] - sn * ship[4], sn * ship[3] + cs * ship[4])
        self.return_closest_m = min(self.return_closest_m, math.hypot(ship[0] - x[0], ship[1] - x[1]))
        return self.hold(x, ship[:2], ship_v)

    def stats(self) -> dict:
        out = dict(self.count.stats(), max_age_s=self.p.max_age_s)
        out.update({f"hold.{k}": v for k, v in self.holds.stats().items()})
        out.update({f"return.{k}": v for k, v in self.returns.stats().items()})
        if math.isfinite(self.return_closest_m):
            out["return.closest_m"] = round(self.return_closest_m, 3)
        return out
