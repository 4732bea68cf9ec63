"""Logic virtual ship (LVS) of Section 3.1 and the yaw-rate-profile reference of eq (59).

The LVS is a kinematic virtual vessel (eq 13) that advances with the desired
speed u_sl. On a waypoint path its yaw rate comes from the lateral-acceleration
law of eq (11) (nonlinear L1 guidance, Park-Deyst-How 2004): straight legs are
followed exactly and the corners are rounded into arcs whose radius follows
from the speed and the look-ahead distance, not from a precomputed timetable.

The path keeps its geometry as numpy arrays (the public attributes) and as float
tuples for the per-step geometry (a leg is two numbers: numpy's per-call overhead
would dominate). The projection keeps numpy's dot product, bit for bit: the L1
loop of the LVS amplifies a last-bit change of the arc length (an FMA in the BLAS
dot against two roundings in Python) to ~1e-5 m over the mission.
"""
from __future__ import annotations

import math
from bisect import bisect_right
from dataclasses import dataclass

import numpy as np


def wrap_angle(a: float) -> float:
    """Wrap an angle to (-pi, pi]."""
    return math.atan2(math.sin(a), math.cos(a))


@dataclass(frozen=True)
class LvsState:
    """LVS pose and velocity: x_sl, y_sl [m], psi_sl [rad], u_sl [m/s], r_sl [rad/s]."""

    x: float
    y: float
    psi: float
    u: float
    r: float


@dataclass(frozen=True)
class LvsStart:
    """A clean start of the LVS from the ship's initial state (docs/equations.md, "Clean start").

    ahead_m : the LVS starts this far ahead of the ship on the ship's heading, with the ship's
        heading and yaw rate [m]: at least the controller's delta, so z_se(0) >= delta (eq 18 asks
        for no reversal) and psi_se(0) = 0 (no initial turn); on a waypoint path the L1 law of
        eq (11) then brings the LVS onto the path
    accel_mps2 : u_sl starts at the ship's surge speed and ramps to u_d at this rate [m/s^2]
    yaw_accel_max : bound on |d r_sl / dt| [rad/s^2]: the LVS turns like a ship (no step in r_sl)
    """

    ahead_m: float
    accel_mps2: float
    yaw_accel_max: float

    def __post_init__(self):
        for name in ("ahead_m", "accel_mps2", "yaw_accel_max"):
            if not getattr(self, name) > 0.0:
                raise ValueError(f"LvsStart.{name} must be > 0, got {getattr(self, name)!r}")

    def place(self, ship, u_d: float) -> tuple[float, float, float, float, float]:
        """(x, y, psi, u, r) of the LVS at t = 0 for the ship's state [x, y, psi, u, v, r]: ahead_m
        ahead on the ship's heading, with its heading and yaw rate, its surge speed within [0, u_d]."""
        if ship is None:
            raise ValueError("a clean start needs the ship's initial state")
        xs, ys, psi = float(ship[0]), float(ship[1]), float(ship[2])
        r = float(ship[5]) if len(ship) > 5 else 0.0
        return (xs + self.ahead_m * math.cos(psi), ys + self.ahead_m * math.sin(psi), psi,
                min(max(float(ship[3]), 0.0), u_d), r)


def _slew(r_prev: float, r_want: float, limit: float, h: float) -> float:
    """r_want with its change from r_prev over h bounded by limit h (limit = inf: r_want exactly)."""
    if limit == math.inf:
        return r_want
    step = limit * h
    return r_prev + max(-step, min(step, r_want - r_prev))


class WaypointPath:
    """Polyline through waypoints W_1..W_n (straight legs L_wi of Section 3.1)."""

    def __init__(self, xs, ys):
        pts = np.column_stack([np.asarray(xs, float), np.asarray(ys, float)])
        if len(pts) < 2:
            raise ValueError("a waypoint path needs at least two waypoints")
        seg = np.diff(pts, axis=0)
        lengths = np.hypot(seg[:, 0], seg[:, 1])
        if np.any(lengths <= 0.0):
            raise ValueError("consecutive waypoints must differ")
        self.points = pts
        self.lengths = lengths
        self.directions = seg / lengths[:, None]
        self.cumulative = np.concatenate([[0.0], np.cumsum(lengths)])
        self.total_length = float(self.cumulative[-1])
        # the same numbers as floats, for the per-step geometry
        self._points = tuple(map(tuple, pts.tolist()))
        self._directions = tuple(map(tuple, self.directions.tolist()))
        self._lengths = tuple(lengths.tolist())
        self._cumulative = tuple(self.cumulative.tolist())
        self._n = len(lengths)
        self._dir_rows = tuple(np.array(d) for d in self._directions)
        self._diff = np.empty(2)  # p - W_i of project
        self._last_projection = (None, None)  # ((x, y, segment), result) of the last project call

    @property
    def n_segments(self) -> int:
        return len(self.lengths)

    def point_at(self, s: float) -> np.ndarray:
        """Point at arc length s along the polyline (clamped to its ends)."""
        return np.array(self.xy_at(s))

    def xy_at(self, s: float) -> tuple[float, float]:
        """:meth:`point_at` as a tuple of floats."""
        s = min(max(s, 0.0), self.total_length)
        i = min(bisect_right(self._cumulative, s) - 1, self._n - 1)  # searchsorted(side="right") - 1
        (x0, y0), (dx, dy), l = self._points[i], self._directions[i], s - self._cumulative[i]
        return x0 + dx * l, y0 + dy * l

    def project(self, p, segment: int) -> tuple[float, int]:
        """Arc length of p projected on the current leg; moves to the next leg once past its end.

        Known limitation: inside a rounded corner the switch to the next leg makes
        the arc length (and the reference point l ahead) jump by the distance
        already covered along the next leg, so r_sl drops in one step there
        (tests/test_lvs.py::test_corner_yaw_rate_is_continuous, xfail).
        """
        key = (float(p[0]), float(p[1]), segment)
        if key == self._last_projection[0]:  # the LVS projects each position twice
            return self._last_projection[1]
        px, py = key[0], key[1]
        last, diff, dot = self._n - 1, self._diff, np.dot
        while True:
            x0, y0 = self._points[segment]
            diff[0], diff[1] = px - x0, py - y0
            t = float(dot(diff, self._dir_rows[segment]))  # (p - W_i) . d_i
            length = self._lengths[segment]
            if t > length and segment < last:
                segment += 1
                continue
            t = min(max(t, 0.0), length) if segment < last else max(t, 0.0)
            result = self._cumulative[segment] + t, segment
            self._last_projection = (key, result)
            return result

    def nearest_arc_length(self, p) -> tuple[float, int]:
        """Arc length of the point of the polyline nearest to p, and its leg; before W_1 on the
        first leg's line the arc length is negative (the ship may start behind the path)."""
        best = None
        for i, ((x0, y0), (dx, dy), length) in enumerate(zip(self._points, self._directions, self._lengths)):
            t = (p[0] - x0) * dx + (p[1] - y0) * dy
            t_on = min(max(t, 0.0 if i else -math.inf), length)
            d = math.hypot(p[0] - x0 - dx * t_on, p[1] - y0 - dy * t_on)
            if best is None or d < best[0] - 1e-9:
                best = (d, self._cumulative[i] + t_on, i)
        return best[1], best[2]

    def leg_heading(self, segment: int) -> float:
        d = self.directions[segment]
        return math.atan2(d[1], d[0])


def l1_lateral_acceleration(speed: float, heading: float, position, target) -> float:
    """a_cmd = 2 V^2 / l sin(eta), eq (11)-(12); eta from the velocity to the line of sight."""
    dx, dy = target[0] - position[0], target[1] - position[1]
    dist = math.hypot(dx, dy)
    if dist < 1e-9:
        return 0.0
    eta = wrap_angle(math.atan2(dy, dx) - heading)
    eta = max(-math.pi / 2, min(math.pi / 2, eta))  # steer at most a quarter turn from the LOS
    return 2.0 * speed * speed / dist * math.sin(eta)


def _advance_unicycle(x, y, psi, u, r, h):
    """Exact solution of eq (13) over h with constant u_sl and r_sl (an arc)."""
    if abs(r) < 1e-12:
        return x + u * h * math.cos(psi), y + u * h * math.sin(psi), psi
    psi1 = psi + r * h
    return (x + u / r * (math.sin(psi1) - math.sin(psi)),
            y - u / r * (math.cos(psi1) - math.cos(psi)), psi1)


class LogicVirtualShip:
    """LVS on a waypoint path, eq (11) and (13).

    Parameters
    ----------
    path : WaypointPath
    speed : desired surge speed u_d of the LVS [m/s]
    lookahead : l_i, distance of the reference point ahead on the path [m]
    substeps : integration sub-steps per call of :meth:`step`
    start : with ``ship`` ([x, y, psi, u, v, r] at t = 0), a clean start (:class:`LvsStart`): the
        LVS starts ``start.ahead_m`` ahead of the ship on its heading at the ship's surge speed and
        ramps to ``speed``; r_sl is slew-limited. None: at W_1 on the first leg at full speed.
    """

    def __init__(self, path: WaypointPath, speed: float, lookahead: float, substeps: int = 5,
                 start: LvsStart | None = None, ship=None):
        self.path = path
        self.u_d = float(speed)  # the cruise speed u_sl asked for
        self.speed = self.u_d  # u_sl now (ramps up from the ship's speed on a clean start)
        self.lookahead = float(lookahead)
        self.substeps = int(substeps)
        self.accel, self.yaw_accel_max = math.inf, math.inf
        if start is None:
            p0 = path.points[0]
            self.x, self.y, self.psi, self.r = float(p0[0]), float(p0[1]), path.leg_heading(0), 0.0
            self.segment, self.s = 0, 0.0
        else:
            # ahead of the ship on its heading: no initial heading error; the L1 law of eq (11)
            # then brings the LVS onto the path within its turn-rate bound
            self.x, self.y, self.psi, self.speed, self.r = start.place(ship, self.u_d)
            s0, self.segment = path.nearest_arc_length((self.x, self.y))
            self.s = max(s0, 0.0)
            self.accel, self.yaw_accel_max = start.accel_mps2, start.yaw_accel_max
        self.distance = 0.0  # distance travelled by the LVS [m]
        self.steps = 0  # calls of step (the LVA checks it is stepped once per LVS step)
        self.finished = False

    def _yaw_rate(self) -> float:
        self.s, self.segment = self.path.project((self.x, self.y), self.segment)
        target = self.path.xy_at(self.s + self.lookahead)
        a_cmd = l1_lateral_acceleration(self.speed, self.psi, (self.x, self.y), target)
        return a_cmd / self.speed if self.speed > 0 else 0.0  # r_sl = a_cmd / u_sl

    def state(self) -> LvsState:
        u = 0.0 if self.finished else self.speed
        return LvsState(self.x, self.y, self.psi, u, 0.0 if self.finished else self.r)

    @property
    def progress(self) -> float:
        """Fraction of the path covered (arc length of the projection / total length)."""
        return min(1.0, self.s / self.path.total_length)

    def step(self, dt: float) -> LvsState:
        """Advance the LVS by dt [s]; it stops at the last waypoint and sets ``finished``."""
        self.steps += 1
        if self.finished:
            return self.state()
        h = dt / self.substeps
        path = self.path
        last, total = path.n_segments - 1, path.total_length
        for _ in range(self.substeps):
            self.r = _slew(self.r, self._yaw_rate(), self.yaw_accel_max, h)
            u = self.speed
            self.x, self.y, self.psi = _advance_unicycle(self.x, self.y, self.psi, u, self.r, h)
            self.distance += u * h
            self.speed = min(self.u_d, u + self.accel * h)  # the ramp of a clean start
            self.s, self.segment = path.project((self.x, self.y), self.segment)
            if self.segment == last and self.s >= total:
                self.finished = True  # at the last waypoint: stop here, do not steer back to it
                break
        if self.finished:
            self.r = 0.0
        elif self.yaw_accel_max == math.inf:
            self.r = self._yaw_rate()  # the L1 rate at the new position
        # (slew-limited: r stays the last sub-step's, so the bound holds across steps too)
        return self.state()


@dataclass(frozen=True)
class YawRateProfile:
    """Piecewise yaw-rate profile r_d(t) of eq (59).

    Segment i covers (t_end[i-1], t_end[i]] with r_d = r0[i] exp(t / tau[i]) when
    tau[i] > 0, else the constant r0[i]. Read of the garbled eq (59) per the
    reference sheet: 0.005 exp(t/300) on [0, 30], 0 on (30, 70], -0.05 on (70, 170].
    """

    t_end: tuple
    r0: tuple
    tau: tuple

    def __call__(self, t: float) -> float:
        for te, r0, tau in zip(self.t_end, self.r0, self.tau):
            if t <= te:
                return r0 * math.exp(t / tau) if tau > 0 else r0
        return 0.0

    @property
    def duration(self) -> float:
        return float(self.t_end[-1])


class ProfileVirtualShip:
    """LVS driven by a yaw-rate profile (Section 5.2): eq (13) with r_sl = r_d(t).

    ``start`` and ``ship`` as for :class:`LogicVirtualShip`: the LVS then starts ``start.ahead_m``
    ahead of the ship on its heading, at its surge speed, and r_sl follows r_d(t) slew-limited.
    """

    def __init__(self, profile: YawRateProfile, speed: float, x0=0.0, y0=0.0, psi0=0.0, substeps: int = 5,
                 start: LvsStart | None = None, ship=None):
        self.profile = profile
        self.u_d = float(speed)
        self.speed = self.u_d
        self.x, self.y, self.psi = float(x0), float(y0), float(psi0)
        self.accel, self.yaw_accel_max = math.inf, math.inf
        self.r = profile(0.0)
        if start is not None:  # r_sl continues the ship's yaw rate
            self.x, self.y, self.psi, self.speed, self.r = start.place(ship, self.u_d)
            self.accel, self.yaw_accel_max = start.accel_mps2, start.yaw_accel_max
        self.t = 0.0
        self.substeps = int(substeps)
        self.distance = 0.0
        self.steps = 0
        self.finished = False

    def state(self) -> LvsState:
        return LvsState(self.x, self.y, self.psi, 0.0 if self.finished else self.speed,
                        0.0 if self.finished else self.r)

    @property
    def progress(self) -> float:
        return min(1.0, self.t / self.profile.duration)

    def step(self, dt: float) -> LvsState:
        self.steps += 1
        if self.finished:
            return self.state()
        h = dt / self.substeps
        for _ in range(self.substeps):
            r_d = self.profile(self.t + 0.5 * h)  # midpoint rate over the sub-step
            self.r = _slew(self.r, r_d, self.yaw_accel_max, h)
            u = self.speed
            self.x, self.y, self.psi = _advance_unicycle(self.x, self.y, self.psi, u, self.r, h)
            self.t += h
            self.distance += u * h
            self.speed = min(self.u_d, u + self.accel * h)
        if self.yaw_accel_max == math.inf:
            self.r = self.profile(self.t)  # unbounded: r_d at the new time, as published before
        if self.t >= self.profile.duration - 1e-9:
            self.finished = True
        return self.state()


def desired_heading(x_sl: float, y_sl: float, x_s: float, y_s: float) -> float:
    """psi_sd of Section 3.1: the line-of-sight angle from the ship to the LVS.

    The paper's arctan(dy/dx) + [1 - sgn(dx)] sgn(dy) pi / 2 is atan2(dy, dx).
    """
    return math.atan2(y_sl - y_s, x_sl - x_s)
