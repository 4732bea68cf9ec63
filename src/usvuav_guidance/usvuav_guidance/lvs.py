"""Logic virtual ship (LVS) of Section 3.1 and the yaw-rate-profile reference of eq (59).

The LVS is a kinematic virtual vessel (eq 13) that advances with the desired
speed u_sl. On a waypoint path its yaw rate comes from the lateral-acceleration
law of eq (11) (nonlinear L1 guidance, Park-Deyst-How 2004) toward a reference
point l ahead of its progress along the path: straight legs are followed exactly
and the corners are rounded into arcs whose radius follows from the speed and the
look-ahead distance, on any polyline (turns up to a reversal, legs shorter than l).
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
    decel_mps2 : at the end of a waypoint path u_sl ramps down to 0 at this rate [m/s^2], so the
        LVS stops at W_n with u_sl and r_sl going to 0
    """

    ahead_m: float
    accel_mps2: float
    yaw_accel_max: float
    decel_mps2: float = math.inf

    def __post_init__(self):
        for name in ("ahead_m", "accel_mps2", "yaw_accel_max", "decel_mps2"):
            if not getattr(self, name) > 0.0:
                raise ValueError(f"LvsStart.{name} must be > 0, got {getattr(self, name)!r}")

    def place(self, ship, u_d: float) -> tuple[float, float, float, float, float]:
        """(x, y, psi, u, r) of the LVS at t = 0 for the ship's state [x, y, psi, u, v, r]: ahead_m
        ahead on the ship's heading, with its heading and yaw rate, its surge speed within [0, u_d]."""
        if ship is None:
            raise ValueError("a clean start needs the ship's initial state")
        xs, ys, psi = float(ship[0]), float(ship[1]), float(ship[2])
        r = float(ship[5]) if len(ship) > 5 else 0.0
        return (
            xs + self.ahead_m * math.cos(psi),
            ys + self.ahead_m * math.sin(psi),
            psi,
            min(max(float(ship[3]), 0.0), u_d),
            r,
        )


def _slew(r_prev: float, r_want: float, limit: float, h: float) -> float:
    """r_want with its change from r_prev over h bounded by limit h (limit = inf: r_want exactly)."""
    if limit == math.inf:
        return r_want
    step = limit * h
    return r_prev + max(-step, min(step, r_want - r_prev))


REACH = 2.0  # the reference point lies at most REACH x l ahead of the progress along the path
PROGRESS_RATE = 2.0  # the progress s advances at most PROGRESS_RATE x u_d (docs/equations.md, "Reference point")


class WaypointPath:
    """Polyline through waypoints W_1..W_n (straight legs L_wi of Section 3.1).

    Arc lengths below 0 lie on the first leg's line before W_1, above the total length on the
    last leg's line beyond W_n (:meth:`xy_extended`, :meth:`nearest_in_window`): a reference
    point l ahead never collapses onto W_n.
    """

    def __init__(self, xs, ys):
        pts = np.column_stack([np.asarray(xs, float), np.asarray(ys, float)])
        if len(pts) < 2:
            raise ValueError("a waypoint path needs at least two waypoints")
        if not np.all(np.isfinite(pts)):
            raise ValueError("waypoints must be finite numbers")
        seg = np.diff(pts, axis=0)
        lengths = np.hypot(seg[:, 0], seg[:, 1])
        if np.any(lengths <= 0.0):
            raise ValueError("consecutive waypoints must differ")
        self.points = pts
        self.lengths = lengths
        self.directions = seg / lengths[:, None]
        self.cumulative = np.concatenate([[0.0], np.cumsum(lengths)])
        self.total_length = float(self.cumulative[-1])
        # the same numbers as floats, for the per-step geometry (numpy's per-call overhead
        # would dominate on 2-vectors)
        self._points = tuple(map(tuple, pts.tolist()))
        self._directions = tuple(map(tuple, self.directions.tolist()))
        self._lengths = tuple(lengths.tolist())
        self._cumulative = tuple(self.cumulative.tolist())
        self._n = len(lengths)

    @property
    def n_segments(self) -> int:
        return len(self.lengths)

    def segment_of(self, s: float) -> int:
        """Index of the leg that holds arc length s (the first leg before 0, the last beyond the end)."""
        return min(max(bisect_right(self._cumulative, s) - 1, 0), self._n - 1)

    def point_at(self, s: float) -> np.ndarray:
        """Point at arc length s along the polyline (clamped to its ends)."""
        return np.array(self.xy_extended(min(max(s, 0.0), self.total_length)))

    def xy_extended(self, s: float) -> tuple[float, float]:
        """Point at arc length s as floats; before 0 and beyond the end on the end legs' lines."""
        i = self.segment_of(s)
        (x0, y0), (dx, dy), l = self._points[i], self._directions[i], s - self._cumulative[i]
        return x0 + dx * l, y0 + dy * l

    def _legs_in(self, s_lo: float, s_hi: float):
        """(arc length at the leg's start, [lo, hi] of the window on the leg, its start point, its
        direction) of each leg from the one holding s_lo up to s_hi, in order; the first leg's line
        continues before W_1, the last leg's beyond W_n."""
        last = self._n - 1
        for i in range(self.segment_of(s_lo), self._n):
            c0 = self._cumulative[i]
            if c0 > s_hi:
                return
            lo = s_lo - c0 if i == 0 else max(s_lo - c0, 0.0)
            hi = s_hi - c0 if i == last else min(s_hi - c0, self._lengths[i])
            yield c0, lo, hi, self._points[i], self._directions[i]

    def nearest_in_window(self, p, s_lo: float, s_hi: float) -> float:
        """Arc length in [s_lo, s_hi] of the point of the path nearest to p (the first of equals).

        The window keeps the search local: on a path that folds back (a lawnmower's next sweep
        lies a few tens of metres away) the nearest point overall can be a later leg.
        """
        px, py = float(p[0]), float(p[1])
        best_d2, best_s = math.inf, s_lo
        for c0, lo, hi, (x0, y0), (dx, dy) in self._legs_in(s_lo, s_hi):
            if lo > hi:
                continue
            t = min(max((px - x0) * dx + (py - y0) * dy, lo), hi)  # foot of p on the leg, in the window
            ex, ey = x0 + dx * t - px, y0 + dy * t - py
            d2 = ex * ex + ey * ey
            if d2 < best_d2:
                best_d2, best_s = d2, c0 + t
        return best_s

    def circle_exit(self, p, s_lo: float, radius: float, s_hi: float) -> float:
        """First arc length in [s_lo, s_hi] where the path leaves the circle of ``radius`` about p
        (the forward intersection of Park-Deyst-How's look-ahead circle); s_lo when the path there is
        already outside it, s_hi when it does not leave before."""
        px, py = float(p[0]), float(p[1])
        for k, (c0, lo, hi, (x0, y0), (dx, dy)) in enumerate(self._legs_in(s_lo, s_hi)):
            ex, ey = px - x0, py - y0
            b = ex * dx + ey * dy  # |P(t) - p|^2 = t^2 - 2 b t + c + radius^2
            c = ex * ex + ey * ey - radius * radius
            if k == 0 and lo * lo - 2.0 * b * lo + c >= 0.0:
                return s_lo  # outside the circle already where the search starts
            t = b + math.sqrt(max(b * b - c, 0.0))  # the larger root: leaving the circle
            if lo <= t <= hi:
                return c0 + t
        return s_hi

    def nearest_arc_length(self, p, slack: float = 0.0) -> float:
        """Arc length of the point of the polyline nearest to p; before W_1 on the
        first leg's line the arc length is negative (the ship may start behind the path). Of the
        points within ``slack`` of the nearest distance the earliest along the path is taken (on a
        closed path W_1 is also W_n: the start, not the end)."""
        cands = []
        for i, ((x0, y0), (dx, dy), length) in enumerate(zip(self._points, self._directions, self._lengths)):
            t = (p[0] - x0) * dx + (p[1] - y0) * dy
            t_on = min(max(t, 0.0 if i else -math.inf), length)
            cands.append((math.hypot(p[0] - x0 - dx * t_on, p[1] - y0 - dy * t_on), self._cumulative[i] + t_on))
        d_min = min(d for d, _ in cands)
        return next(s for d, s in cands if d <= d_min + slack + 1e-9)

    def leg_heading(self, segment: int) -> float:
        d = self.directions[segment]
        return math.atan2(d[1], d[0])


def l1_lateral_acceleration(speed: float, heading: float, position, target, l1_min: float = 0.0) -> float:
    """a_cmd = 2 V^2 / L1 sin(eta), eq (11)-(12); eta from the velocity to the line of sight.

    L1 is the distance to the target, but at least ``l1_min`` (|a_cmd| <= 2 V^2 / l1_min); with
    ``l1_min`` > 0 it shrinks to ``l1_min`` as the target goes from abeam to dead astern
    (L1 = l1_min + (dist - l1_min)(1 + cos eta) there): a target far behind is turned to at the
    full rate, not on a circle that grows with the distance (an LVS pursuing a point behind it
    spiralled out). eta is clamped to +-90 deg.
    """
    dx, dy = target[0] - position[0], target[1] - position[1]
    dist = math.hypot(dx, dy)
    if dist < 1e-9:
        return 0.0
    eta = wrap_angle(math.atan2(dy, dx) - heading)
    l1 = max(dist, l1_min)
    if l1_min > 0.0 and abs(eta) > math.pi / 2:  # behind the beam
        l1 = l1_min + (l1 - l1_min) * (1.0 + math.cos(eta))
    eta = max(-math.pi / 2, min(math.pi / 2, eta))  # steer at most a quarter turn from the LOS
    return 2.0 * speed * speed / l1 * math.sin(eta)


def _advance_unicycle(x, y, psi, u, r, h):
    """Exact solution of eq (13) over h with constant u_sl and r_sl (an arc)."""
    if abs(r) < 1e-12:
        return x + u * h * math.cos(psi), y + u * h * math.sin(psi), psi
    psi1 = psi + r * h
    return (x + u / r * (math.sin(psi1) - math.sin(psi)), y - u / r * (math.cos(psi1) - math.cos(psi)), psi1)


class LogicVirtualShip:
    """LVS on a waypoint path, eq (11) and (13), for any polyline (docs/equations.md, "Reference point").

    The progress s along the path and the reference point's arc length sigma are state, neither
    goes back and both move at most PROGRESS_RATE u_d fast, so neither jumps where a projection
    would switch legs: s moves to the nearest point of the path within [s, max(s + l, sigma)],
    sigma to where the path leaves the look-ahead circle, searched from s on (at most REACH l
    ahead; on the last leg's line beyond W_n). Eq (11) steers at it with L1 >= l:
    |r_sl| <= 2 u_sl / l on every path. The LVS stops at the end of the path (s reaches its length);
    with a clean start it slows down at ``start.decel_mps2`` so that it stops there with u_sl and
    r_sl going to 0 (no step at the last waypoint).

    Parameters
    ----------
    path : WaypointPath
    speed : desired surge speed u_d of the LVS [m/s]
    lookahead : l_i, distance of the reference point ahead on the path [m]
    substeps : integration sub-steps per call of :meth:`step`
    start : with ``ship`` ([x, y, psi, u, v, r] at t = 0), a clean start (:class:`LvsStart`): the
        LVS starts ``start.ahead_m`` ahead of the ship on its heading at the ship's surge speed,
        ramps to ``speed`` and down again at the end; r_sl is slew-limited. None: at W_1 on the
        first leg at full speed, no ramps.
    """

    def __init__(
        self,
        path: WaypointPath,
        speed: float,
        lookahead: float,
        substeps: int = 5,
        start: LvsStart | None = None,
        ship=None,
        join_max_m: float = math.inf,
    ):
        self.path = path  # the path asked for, W_1..W_n: s counts from W_1 on it
        self.u_d = float(speed)  # the cruise speed u_sl asked for
        self.speed = self.u_d  # u_sl now (ramps up from the ship's speed on a clean start)
        self.lookahead = float(lookahead)
        self.substeps = int(substeps)
        self.accel, self.yaw_accel_max, self.decel = math.inf, math.inf, math.inf
        self._steer, self._s0 = path, 0.0  # the path steered along and where W_1 lies on it
        self.join_m = 0.0  # the join leg's length (0: the LVS starts on the path)
        if start is None:
            p0 = path.points[0]
            self.x, self.y, self.psi, self.r = float(p0[0]), float(p0[1]), path.leg_heading(0), 0.0
            self._s = 0.0
        else:
            # ahead of the ship on its heading: no initial heading error; the L1 law of eq (11)
            # then brings the LVS onto the path within its turn-rate bound
            self.x, self.y, self.psi, self.speed, self.r = start.place(ship, self.u_d)
            self._s = path.nearest_arc_length((self.x, self.y), 0.5 * self.lookahead)
            self.accel, self.yaw_accel_max, self.decel = start.accel_mps2, start.yaw_accel_max, start.decel_mps2
            self._join(join_max_m)
        # the reference point's arc length sigma (state, like s: it never goes back)
        self.sigma = self._steer.circle_exit(
            (self.x, self.y), self._s, self.lookahead, self._s + REACH * self.lookahead
        )
        self.distance = 0.0  # distance travelled by the LVS [m]
        self.steps = 0  # calls of step (the LVA checks it is stepped once per LVS step)
        self.finished = False
        self.passed = []  # (waypoint index 1..n, LVS step count) of each waypoint passed, in order
        self._note_passed()

    def _join(self, join_max_m: float) -> None:
        """A start away from W_1 joins the path at W_1, as an autopilot's AUTO mode does: a join leg
        from the LVS's start to W_1 is steered along first, so that W_1..W_n are all sailed in order
        (never skipped). Away means farther than one look-ahead from W_1, or nearest to the path more
        than half a look-ahead past W_1; farther than ``join_max_m`` from W_1 is refused (ValueError),
        and so is a start near W_1 heading more than 90 deg off the first leg."""
        w1 = self.path.points[0]
        d = math.hypot(self.x - w1[0], self.y - w1[1])
        if d <= self.lookahead and self._s <= 0.5 * self.lookahead:
            # on the path near W_1: steered as it is (the path's own start), so the ship must head
            # along it: facing away, the LVS would first sail from W_1 and turn back, and the
            # metrics, which count from t = 0 here, would hold the turn
            off = abs(wrap_angle(self.psi - self.path.leg_heading(0)))
            if off > 0.5 * math.pi:
                raise ValueError(
                    f"plant.usv.initial_state: the ship's heading {math.degrees(self.psi):.0f} deg is "
                    f"{math.degrees(off):.0f} deg off the first leg's {math.degrees(self.path.leg_heading(0)):.0f} deg "
                    "at W_1: the clean start begins on the ship's heading and would sail away from W_1 first; "
                    "head the ship within 90 deg of the first leg (usvuav-scenario new places it along it)"
                )
            return
        if d > join_max_m:
            raise ValueError(
                f"usv.join_max_m = {join_max_m:g} m is not allowed for this start: the LVS would start "
                f"{d:.0f} m from W_1 ({w1[0]:g}, {w1[1]:g}) (plant.usv.initial_state, usv.start_ahead_m "
                "ahead): start the ship nearer W_1, or raise usv.join_max_m to join from there"
            )
        self._steer = WaypointPath([self.x, *self.path.points[:, 0]], [self.y, *self.path.points[:, 1]])
        self._s0 = self.join_m = d
        self._s = 0.0

    @property
    def s(self) -> float:
        """Progress along the path from W_1 [m]: negative before W_1 (on the join leg, or behind W_1)."""
        return self._s - self._s0

    def _note_passed(self) -> None:
        """Record each waypoint the progress has passed since the last call (W_n when finished)."""
        cum = self.path._cumulative
        while len(self.passed) < len(cum):
            i = len(self.passed)
            if not (self.s >= cum[i] - 1e-9 or (self.finished and i == len(cum) - 1)):
                break
            self.passed.append((i + 1, self.steps))

    def _yaw_rate(self) -> float:
        """r_sl = a_cmd / u_sl of eq (11)-(12) toward the path's point l ahead of the progress s
        (on the last leg's line beyond W_n near the end)."""
        if self.speed <= 0.0:
            return 0.0
        target = self._steer.xy_extended(self.sigma)
        return l1_lateral_acceleration(self.speed, self.psi, (self.x, self.y), target, self.lookahead) / self.speed

    def _advance_progress(self, h: float) -> None:
        l, path = self.lookahead, self._steer
        p, step = (self.x, self.y), PROGRESS_RATE * self.u_d * h
        near = path.nearest_in_window(p, self._s, max(self._s + l, self.sigma))
        self._s = max(self._s, min(near, self._s + step))
        want = path.circle_exit(p, self._s, l, self._s + REACH * l)
        self.sigma = max(self.sigma, min(want, self.sigma + step))

    def state(self) -> LvsState:
        u = 0.0 if self.finished else self.speed
        return LvsState(self.x, self.y, self.psi, u, 0.0 if self.finished else self.r)

    @property
    def off_path(self) -> float:
        """The LVS's distance from the path's point at its progress s [m] (the stall watchdog's; on the join
        leg while it joins)."""
        x, y = self._steer.xy_extended(self._s)
        return math.hypot(self.x - x, self.y - y)

    @property
    def eta(self) -> float:
        """|angle| from the LVS's heading to the line to its reference point [rad] (the stall watchdog's)."""
        x, y = self._steer.xy_extended(self.sigma)
        return abs(wrap_angle(math.atan2(y - self.y, x - self.x) - self.psi))

    @property
    def progress(self) -> float:
        """Fraction of the path covered (the progress s / total length, in [0, 1])."""
        return min(1.0, max(self.s, 0.0) / self.path.total_length)

    def step(self, dt: float) -> LvsState:
        """Advance the LVS by dt [s]; it stops at the end of the path and sets ``finished``."""
        self.steps += 1
        if self.finished:
            return self.state()
        h = dt / self.substeps
        path = self._steer
        total = path.total_length
        xn, yn = path._points[-1]
        for _ in range(self.substeps):
            self.r = _slew(self.r, self._yaw_rate(), self.yaw_accel_max, h)
            u = self.speed
            self.x, self.y, self.psi = _advance_unicycle(self.x, self.y, self.psi, u, self.r, h)
            self.distance += u * h
            self._advance_progress(h)
            if self._s >= total:
                self.finished = True  # W_n abeam or passed: stop here, do not steer back to it
                break
            # the ramp of a clean start, and the stop at W_n (u^2 = 2 a left, left the larger of
            # the way along the path and the distance to W_n: an LVS still off a short last leg
            # keeps the speed it needs to turn back onto it), never slower than one increment of
            # that ramp (so W_n is reached)
            left = max(total - self._s, math.hypot(xn - self.x, yn - self.y))
            self.speed = min(self.u_d, u + self.accel * h, max(math.sqrt(2.0 * self.decel * left), self.decel * h))
        if self.finished:
            self.r = 0.0
        elif self.yaw_accel_max == math.inf:
            self.r = self._yaw_rate()  # the L1 rate at the new position
        # (slew-limited: r stays the last sub-step's, so the bound holds across steps too)
        self._note_passed()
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

    def __init__(
        self,
        profile: YawRateProfile,
        speed: float,
        x0=0.0,
        y0=0.0,
        psi0=0.0,
        substeps: int = 5,
        start: LvsStart | None = None,
        ship=None,
    ):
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
        return LvsState(
            self.x, self.y, self.psi, 0.0 if self.finished else self.speed, 0.0 if self.finished else self.r
        )

    @property
    def s(self) -> float:
        """Progress along the LVS's own path: the distance it travelled [m]."""
        return self.distance

    @property
    def off_path(self) -> float:
        """0: the profile LVS makes its own path."""
        return 0.0

    @property
    def eta(self) -> float:
        """0: the profile LVS has no reference point."""
        return 0.0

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
