"""Logic virtual aircraft (LVA) of Section 3.2: separation, survey and rendezvous.

The LVA is the UAV's reference (eq 14). While the UAV accompanies the ship it
is the LVS of Section 3.1 plus a fixed offset, at the altitude z_set. When the
LVS passes W_start the LVA leaves the ship's path: it flies out L_a to one
side, along a line parallel to the leg (the target area of length W_set is
the middle of it) and back to the path at W_end, with four rounded corners of
radius r_turn (Figure 3). Its speed is fixed by eq (15) so that it covers the
2 L_a + L_w + (2 pi - 8) r_turn of the detour while the LVS covers the
L_w = W_end - W_start of the leg: both reach W_end together. After W_end the
reference is the LVS again, and the rendezvous is over once the real UAV is
back within a radius of it.

Pure numpy/math: no rclpy here. The per-step reference is float math (numpy's
per-call overhead dominates on 2-vectors); the public geometry returns arrays.
"""

from __future__ import annotations

import math
from bisect import bisect_right
from dataclasses import dataclass, fields

import numpy as np

from .lvs import LogicVirtualShip, WaypointPath

# phase names, in the order they occur
ACCOMPANY = "accompany"
SEPARATE = "separate"
SURVEY = "survey"
RETURN = "return"
RENDEZVOUS = "rendezvous"
ACCOMPANY_AGAIN = "accompany_again"  # key of the second accompany in phase_times; the phase reads "accompany"
PHASES = (ACCOMPANY, SEPARATE, SURVEY, RETURN, RENDEZVOUS)
_DETOUR = (SEPARATE, SURVEY, RETURN)

HEADING_TIME_S = 2.0  # [s] time constant of the LVA's heading joining the path's near it (_govern_heading)
SYNC_TIME_S = 30.0  # [s] time constant of the detour's sigma catching up with the LVS's progress
_SIGMA_TOL = 1e-6  # [m] arc length within which the end of the detour counts as reached
_SIDES = {"left": 1.0, "right": -1.0}


@dataclass(frozen=True)
class LvaParams:
    """Separation geometry, altitude and rendezvous settings of Section 3.2.

    Defaults: the Section 5.1 mission (W1 (0, 2000), W2 (1000, 2000),
    W3 (2200, 200), W4 (2200, 80)), separating on the W2 -> W3 leg, which
    spans s in [1000, 3163.3] m. The paper gives no numbers for these.

    Attributes
    ----------
    w_start_s_m, w_end_s_m : arc lengths along the ship's waypoint path of W_start
        (separation begins) and W_end (the UAV is back on the path) [m]; both on one
        straight leg, at least r_turn_m inside its ends. L_w = w_end_s_m - w_start_s_m.
    l_a_m : L_a, distance of the target area from the ship's path [m], > 0
    w_set_m : W_set, length of the target area [m], in (0, L_w - 4 r_turn]
        (the straight part of the parallel leg)
    r_turn_m : radius of the four corners of the detour [m], in (0, min(L_a/2, L_w/4)]
    z_set_m : z_set, the flight altitude [m], > 0 (z up)
    climb_rate_mps : z_dot_set of eq (14): rate at which the altitude reference
        moves from the start altitude to z_set [m/s], > 0
    side : "left" or "right" of the ship's direction of travel
    offset_m : [along-track, cross-track (left > 0)] offset of the accompany
        reference from the LVS, in the LVS frame [m]
    rendezvous_radius_m : the rendezvous ends when the UAV is within this
        horizontal distance of its accompany reference [m], > 0
    accel_mps2 : the most the LVA's speed along the detour changes per second [m/s^2], > 0:
        at W_start it goes from the LVS's speed to eq (15)'s u_al at this rate instead of in
        one step (a step of 0.9 m/s in one sample asked the drone for 160 in tau_theta)
    smoothing_s : time constant tau of the filter the LVA's position and velocity pass through
        [s], >= 0 (0: none): y = x - H^3 x, H(z) = (z - 1)/(z - e^(-dt/tau)), which keeps a
        reference of constant acceleration exactly and spreads a step of its acceleration (where
        the detour's arcs begin and end) over about tau (`ReferenceSmoother`)
    yaw_accel_max_rad_s2 : the most the LVA's heading psi_al accelerates [rad/s^2], > 0: its
        heading follows the path's (whose rate steps where the detour's arcs begin and end) at
        most this fast, half of what tau_psi_max gives the drone (0.42 N m / I_zz 2.5 kg m^2)
    start_max_m : the farthest the UAV may start from its accompany point (a clean start) [m], > 0:
        the reference joins that point from the UAV over T = sqrt(6 g / accel_mps2), at a peak
        speed of 1.875 g / T = 1.875 sqrt(accel_mps2 g / 6) relative to the ship (3.8 m/s at 50 m
        with 0.5 m/s^2, below the paper mission's detour speed of 4.9 m/s); farther is refused
    """

    w_start_s_m: float = 1300.0
    w_end_s_m: float = 2800.0
    l_a_m: float = 200.0
    w_set_m: float = 1000.0
    r_turn_m: float = 40.0
    z_set_m: float = 30.0
    climb_rate_mps: float = 1.0
    side: str = "left"
    offset_m: tuple = (0.0, 0.0)
    rendezvous_radius_m: float = 10.0
    accel_mps2: float = 0.5
    yaw_accel_max_rad_s2: float = 0.08
    smoothing_s: float = 0.0
    start_max_m: float = 50.0

    @staticmethod
    def from_config(cfg: dict) -> LvaParams:
        """Build from a dict of the field names (all required; unknown keys are errors)."""
        names = [f.name for f in fields(LvaParams)]
        unknown = set(cfg) - set(names)
        if unknown:
            raise KeyError(f"unknown LvaParams keys: {sorted(unknown)}")
        missing = [n for n in names if n not in cfg]
        if missing:
            raise KeyError(f"missing LvaParams keys: {missing}")
        vals = {n: float(cfg[n]) for n in names if n not in ("side", "offset_m")}
        offset = tuple(float(v) for v in cfg["offset_m"])
        return LvaParams(**vals, side=str(cfg["side"]), offset_m=offset)

    @property
    def l_w(self) -> float:
        """L_w of eq (15): the ship's distance from W_start to W_end [m]."""
        return self.w_end_s_m - self.w_start_s_m

    @property
    def side_sign(self) -> float:
        """+1 for a detour to the left of the direction of travel, -1 to the right."""
        return _SIDES[self.side]

    @property
    def excursion_m(self) -> float:
        """Distance the UAV flies out from its accompany line: L_a less the cross-track
        offset toward the detour side, so the target area stays L_a from the ship's path [m]."""
        return self.l_a_m - self.side_sign * self.offset_m[1]

    def validate(self, path: WaypointPath | None = None) -> LvaParams:
        """Raise ValueError naming the parameter and its allowed range; return self.

        With ``path``, also check that W_start and W_end each lie on a leg, at least r_turn_m
        inside it (where the LVS's arc length s is exact), and that the detour fits the path
        (:meth:`SeparationPath.on_path`: no turn too sharp for it, room for its corners and W_set).
        """
        if self.side not in _SIDES:
            raise ValueError(f"side must be 'left' or 'right', got {self.side!r}")
        if len(self.offset_m) != 2 or not all(math.isfinite(v) for v in self.offset_m):
            raise ValueError(f"offset_m must be two finite numbers [along, cross] in m, got {self.offset_m!r}")
        for name in (
            "w_start_s_m",
            "w_end_s_m",
            "l_a_m",
            "w_set_m",
            "r_turn_m",
            "z_set_m",
            "climb_rate_mps",
            "rendezvous_radius_m",
            "accel_mps2",
            "yaw_accel_max_rad_s2",
            "smoothing_s",
            "start_max_m",
        ):
            if not math.isfinite(getattr(self, name)):
                raise ValueError(f"{name} must be finite, got {getattr(self, name)}")
        if self.w_start_s_m < 0.0:
            raise ValueError(f"w_start_s_m must be >= 0 m, got {self.w_start_s_m}")
        if self.w_end_s_m <= self.w_start_s_m:
            raise ValueError(
                f"w_start_s_m ({self.w_start_s_m} m) must come before w_end_s_m "
                f"({self.w_end_s_m} m): need w_start_s_m < w_end_s_m"
            )
        if self.l_a_m <= 0.0:
            raise ValueError(f"l_a_m (L_a) must be > 0 m, got {self.l_a_m}")
        if self.z_set_m <= 0.0:
            raise ValueError(f"z_set_m must be > 0 m, got {self.z_set_m}")
        if self.climb_rate_mps <= 0.0:
            raise ValueError(f"climb_rate_mps must be > 0 m/s, got {self.climb_rate_mps}")
        if self.accel_mps2 <= 0.0:
            raise ValueError(f"accel_mps2 must be > 0 m/s^2, got {self.accel_mps2}")
        if self.smoothing_s < 0.0:
            raise ValueError(f"smoothing_s must be >= 0 s, got {self.smoothing_s}")
        if self.yaw_accel_max_rad_s2 <= 0.0:
            raise ValueError(f"yaw_accel_max_rad_s2 must be > 0 rad/s^2, got {self.yaw_accel_max_rad_s2}")
        if self.start_max_m <= 0.0:
            raise ValueError(f"start_max_m must be > 0 m, got {self.start_max_m}")
        if self.rendezvous_radius_m <= 0.0:
            raise ValueError(f"rendezvous_radius_m must be > 0 m, got {self.rendezvous_radius_m}")
        e, lw, r = self.excursion_m, self.l_w, self.r_turn_m
        if e <= 0.0:
            raise ValueError(
                f"offset_m cross-track ({self.offset_m[1]} m) puts the accompany line beyond "
                f"the target area: need side-ward offset < l_a_m = {self.l_a_m} m"
            )
        r_max = min(e / 2.0, lw / 4.0)  # a quarter arc out and one back on each side
        if not 0.0 < r <= r_max:
            raise ValueError(
                f"r_turn_m must be in (0, {r_max:g}] m = (0, min(L_a/2 = {e / 2:g}, "
                f"L_w/4 = {lw / 4:g})] (L_a less any side-ward offset), got {r}"
            )
        if path is not None:
            self._validate_on(path)  # W_set against the parallel leg on this path
        elif not 0.0 < self.w_set_m <= lw - 4.0 * r:
            raise ValueError(
                f"w_set_m (W_set) must be in (0, L_w - 4 r_turn = {lw - 4 * r:g}] m "
                f"(the straight of the parallel leg on a straight window), got {self.w_set_m}"
            )
        return self

    def _validate_on(self, path: WaypointPath) -> None:
        cum, r = path.cumulative, self.r_turn_m
        for name in ("w_start_s_m", "w_end_s_m"):
            v = getattr(self, name)
            if not 0.0 <= v <= cum[-1]:
                raise ValueError(
                    f"{name} = {v:g} m is off the path (the LVS's arc length s runs from 0 at W_1 to "
                    f"{cum[-1]:g} m at W_n; legs {', '.join(f'[{a:g}, {b:g}]' for a, b in zip(cum[:-1], cum[1:]))} m): "
                    f"it must lie on a leg, r_turn_m = {r:g} m inside it"
                )
            i = path.segment_of(v)
            if name == "w_end_s_m" and v == cum[i] and i > 0:
                i -= 1
            lo, hi = cum[i] + r, cum[i + 1] - r
            if not lo <= v <= hi:
                raise ValueError(
                    f"{name} = {v:g} m must lie on a leg, r_turn_m = {r:g} m inside it (where the "
                    f"LVS's arc length s is exact): it is on leg {i + 1} (s in [{cum[i]:g}, "
                    f"{cum[i + 1]:g}] m), so in [{lo:g}, {hi:g}] m"
                )
        SeparationPath.on_path(path, self)  # raises when the detour does not fit the path


def separation_length_closed_form(l_a: float, l_w: float, r_turn: float) -> float:
    """2 L_a + L_w + (2 pi - 8) r_turn [m], the detour length of eq (15) on a straight window (the
    LVA's u_al is its detour's length, on any window, over L_w / u_sl)."""
    return 2.0 * l_a + l_w + (2.0 * math.pi - 8.0) * r_turn


@dataclass(frozen=True)
class _Primitive:
    """A constant-curvature piece (straight when kappa = 0) from p0 with heading psi0."""

    sigma0: float  # arc length at its start [m]
    length: float  # [m]
    p0: tuple  # start point [m]
    psi0: float  # start heading [rad]
    kappa: float  # signed curvature [1/m], > 0 turning left

    def point(self, l: float) -> np.ndarray:
        return np.array(self.xy(l))

    def xy(self, l: float) -> tuple[float, float]:
        """:meth:`point` as a tuple of floats."""
        x0, y0 = self.p0
        if self.kappa == 0.0:
            return x0 + l * math.cos(self.psi0), y0 + l * math.sin(self.psi0)
        psi1 = self.psi0 + self.kappa * l
        return (
            x0 + (math.sin(psi1) - math.sin(self.psi0)) / self.kappa,
            y0 - (math.cos(psi1) - math.cos(self.psi0)) / self.kappa,
        )


class SeparationPath:
    """The detour of Figure 3 as straight and arc primitives, by arc length sigma.

    Out-turn, out-leg (excursion - 2 r), in-turn, parallel leg (L_w - 4 r),
    in-turn, back-leg (excursion - 2 r), out-turn: length
    2 e + L_w + (2 pi - 8) r, eq (15) with e = L_a for a zero cross-track offset.
    :meth:`on_path` builds it across corners of the ship's path too: the parallel leg then
    follows the ship's legs at L_a, its corners rounded with r_turn.

    Parameters
    ----------
    start : (2,) start point [m] (on the accompany line at W_start)
    heading : direction of the leg [rad]
    l_w : along-track length L_w [m]
    excursion : cross-track distance e flown out [m]
    r_turn : corner radius [m]
    side_sign : +1 for a detour to the left, -1 to the right
    w_set : length of the target area, centred on the parallel leg [m]
    parallel : the parallel leg as (length, curvature) pieces; default one straight of L_w - 4 r
    """

    def __init__(
        self,
        start,
        heading: float,
        l_w: float,
        excursion: float,
        r_turn: float,
        side_sign: float,
        w_set: float,
        parallel=None,
    ):
        k = side_sign / r_turn
        quarter = 0.5 * math.pi * r_turn
        parallel = list(parallel) if parallel is not None else [(l_w - 4 * r_turn, 0.0)]
        spec = [
            (quarter, k),
            (excursion - 2 * r_turn, 0.0),
            (quarter, -k),
            *parallel,
            (quarter, -k),
            (excursion - 2 * r_turn, 0.0),
            (quarter, k),
        ]
        prims, p, psi, sigma = [], np.asarray(start, float), float(heading), 0.0
        for length, kappa in spec:
            prim = _Primitive(sigma, length, (float(p[0]), float(p[1])), psi, kappa)
            prims.append(prim)
            p, psi, sigma = prim.point(length), psi + kappa * length, sigma + length
        self.primitives = tuple(prims)
        self.length = sigma
        self.start = np.asarray(start, float)
        self.heading = float(heading)
        self.end = p
        par_start = prims[3].sigma0  # the target area is the middle W_set of the parallel leg
        par_length = sum(length for length, _ in parallel)
        self.survey_start = par_start + 0.5 * (par_length - w_set)
        self.survey_end = self.survey_start + w_set
        self._starts = tuple(float(q.sigma0) for q in prims)

    @staticmethod
    def on_path(path: WaypointPath, params: LvaParams) -> SeparationPath:
        """The detour of ``params`` on the ship's ``path``, W_start and W_end on any legs.

        The parallel leg runs on the ship's legs offset by L_a to the detour's side, from 2 r_turn
        after W_start to 2 r_turn before W_end along their legs; at a corner inside the turn the
        offset legs meet, rounded with r_turn, outside it an arc of radius L_a about the corner
        joins them (every point of the parallel leg at least L_a from the path). Raises ValueError naming the parameters when it does not fit: a turn too
        sharp for r_turn and L_a, or a window too short for the corners and W_set.
        """
        p, r, side = params, params.r_turn_m, params.side_sign
        i0, i1 = path.segment_of(p.w_start_s_m), path.segment_of(p.w_end_s_m)
        d = [path.directions[i] for i in range(i0, i1 + 1)]
        n = [np.array([-v[1], v[0]]) for v in d]  # left normals
        a, c = p.offset_m
        start = path.point_at(p.w_start_s_m) + a * d[0] + c * n[0]
        # the parallel leg: from E (2 r along leg i0 from the out-turns) through the vertices X_j
        # of the offset legs to F (2 r before the back-turns on leg i1)
        e_pt = path.point_at(p.w_start_s_m) + (a + 2 * r) * d[0] + side * p.l_a_m * n[0]
        f_pt = path.point_at(p.w_end_s_m) + (a - 2 * r) * d[-1] + side * p.l_a_m * n[-1]
        pieces, here, where = [], e_pt, "W_start"
        for j in range(len(d) - 1):
            v, w = path.points[i0 + j + 1], i0 + j + 2  # the corner, and its number W_w
            cos_t = float(d[j] @ d[j + 1])
            theta = math.atan2(float(d[j][0] * d[j + 1][1] - d[j][1] * d[j + 1][0]), cos_t)  # turn, left > 0
            turn = f"the turn of {math.degrees(abs(theta)):.0f} deg at W_{w}"
            if theta * side > 0.0:  # the detour inside the turn: its legs meet at the miter, rounded with r
                if cos_t <= -1.0 + 1e-9:
                    raise ValueError(
                        f"the separation window (w_start_s_m = {p.w_start_s_m:g} m to w_end_s_m = "
                        f"{p.w_end_s_m:g} m) spans the reversal at W_{w}: a turn too sharp for a "
                        "detour inside it (it must lie on the other side, or off the corner)"
                    )
                x = v + side * p.l_a_m * (n[j] + n[j + 1]) / (1.0 + cos_t)
                t = r * math.tan(0.5 * abs(theta))
                entry, leave, arc = x - t * d[j], x + t * d[j + 1], (r * abs(theta), math.copysign(1.0 / r, theta))
            else:  # outside it: an arc of radius L_a about the corner (the points L_a from the path)
                entry, leave = v + side * p.l_a_m * n[j], v + side * p.l_a_m * n[j + 1]
                arc = (p.l_a_m * abs(theta), math.copysign(1.0 / p.l_a_m, theta) if theta else 0.0)
            straight = float((entry - here) @ d[j])
            if straight < 0.0:
                raise ValueError(
                    f"the separation window spans {turn}, too sharp for it: the detour at l_a_m = "
                    f"{p.l_a_m:g} m with r_turn_m = {r:g} m lacks {-straight:.1f} m of its leg between "
                    f"{where} and that corner (the window must leave it that room, or l_a_m and "
                    "r_turn_m be smaller)"
                )
            pieces += [(straight, 0.0), arc]
            here, where = leave, f"W_{w}"
        straight = float((f_pt - here) @ d[-1])
        if straight < 0.0:
            raise ValueError(
                f"the separation window is too short for its corners: the detour at l_a_m = "
                f"{p.l_a_m:g} m with r_turn_m = {r:g} m lacks {-straight:.1f} m of its leg between "
                f"{where} and W_end (w_end_s_m = {p.w_end_s_m:g} m must leave it that room)"
            )
        pieces.append((straight, 0.0))
        par_length = sum(length for length, _ in pieces)
        if not 0.0 < p.w_set_m <= par_length:
            raise ValueError(
                f"w_set_m (W_set) must be in (0, {par_length:g}] m (the parallel leg of this window), got {p.w_set_m}"
            )
        heading = math.atan2(d[0][1], d[0][0])
        return SeparationPath(start, heading, p.l_w, p.excursion_m, r, side, p.w_set_m, pieces)

    def _locate(self, sigma: float) -> tuple[_Primitive, float]:
        sigma = min(max(sigma, 0.0), self.length)
        i = bisect_right(self._starts, sigma) - 1  # searchsorted(side="right") - 1
        prim = self.primitives[min(max(i, 0), len(self.primitives) - 1)]
        return prim, sigma - prim.sigma0

    def point_at(self, sigma: float) -> np.ndarray:
        """(2,) point at arc length sigma [m] (clamped to [0, length])."""
        prim, l = self._locate(sigma)
        return prim.point(l)

    def heading_at(self, sigma: float) -> float:
        """Tangent heading psi_al at sigma [rad] (unwrapped from the leg heading)."""
        prim, l = self._locate(sigma)
        return prim.psi0 + prim.kappa * l

    def curvature_at(self, sigma: float) -> float:
        """Signed curvature at sigma [1/m] (> 0 turning left)."""
        return self._locate(sigma)[0].kappa


class ReferenceSmoother:
    """y = x - H^3 x per signal, H(z) = (z - 1)/(z - p), p = exp(-dt / tau): (z - p)^3 - (z - 1)^3
    over (z - p)^3, so 1 - F has a triple zero at z = 1 and a reference of constant position,
    velocity or acceleration passes unchanged, while F itself is strictly proper (a step of the
    acceleration comes out with a continuous acceleration, spread over about tau). Starts in the
    steady state of constant velocity ``rates`` (per signal, d/dt; 0 for a velocity signal)."""

    def __init__(self, tau: float, dt: float, values, rates):
        self.p = math.exp(-dt / tau)
        self.last = list(values)
        # H's first stage holds dt x rate / (1 - p) on a ramp, the others 0
        self.w = [[dt * r / (1.0 - self.p), 0.0, 0.0] for r in rates]

    def __call__(self, values) -> list:
        out = []
        p = self.p
        for i, x in enumerate(values):
            w = self.w[i]
            d = x - self.last[i]
            w1 = p * w[0] + d
            w2 = p * w[1] + w1 - w[0]
            w3 = p * w[2] + w2 - w[1]
            self.w[i] = [w1, w2, w3]
            self.last[i] = x
            out.append(x - w3)
        return out


@dataclass(frozen=True)
class LvaState:
    """LVA reference: x_al, y_al, z_al [m], psi_al [rad], u_al [m/s] (speed along its path),
    r_al [rad/s], earth-frame velocity x_dot_al, y_dot_al, z_dot_al [m/s], and the phase."""

    x: float
    y: float
    z: float
    psi: float
    u: float
    r: float
    vx: float
    vy: float
    vz: float
    phase: str


@dataclass(frozen=True)
class LvaEvent:
    """Something that happened at sim time t [s], with the reference position then [m]."""

    name: str
    t: float
    x: float
    y: float


class LogicVirtualAircraft:
    """LVA of Section 3.2 (eq 14-15), computed each step from a LogicVirtualShip.

    Stepping contract: the LVA never steps the LVS. Each control period the
    caller steps the LVS once (``lvs.step(dt)``) and then calls
    ``lva.step(dt, t, uav_xy)`` with the same dt, t being the sim time the new
    states refer to (the end of the step). The LVA checks this: if the LVS
    stepped other than once since the last ``lva.step`` (not
    stepped, or stepped twice), ``step`` raises RuntimeError. One LVS so
    drives both the ship's and the UAV's guidance.

    Phases: "accompany" (reference = LVS + offset), "separate" (from the
    LVS's arc length s reaching W_start, on the detour), "survey" (in the
    target area), "return" (on the detour after it), "rendezvous" (from s
    reaching W_end: reference = LVS + offset again, until the UAV position
    passed to ``step`` is within rendezvous_radius_m of it; without a UAV
    position it stays in "rendezvous"), then "accompany" again (recorded as
    "accompany_again" in ``phase_times``).

    On the detour the arc length sigma advances by u_al dt per step with the
    eq (15) speed; it starts from the LVS's overshoot past W_start converted
    to the LVA's speed, and it catches up with the LVS's progress (SYNC_TIME_S),
    so the two stay in step across corners. The rendezvous begins when the LVS
    reaches W_end or sigma the end of the detour, whichever comes first. Any
    gap between the accompany reference and the detour's start at W_start
    (the LVS a little off the leg) fades out over the out-turn and out-leg.

    Parameters
    ----------
    lvs : the ship's LogicVirtualShip on its WaypointPath (not yet past W_start)
    params : LvaParams (validated against ``lvs.path`` here)
    z0 : start altitude of the altitude reference [m], e.g. the UAV's z_a(0)
    """

    def __init__(self, lvs: LogicVirtualShip, params: LvaParams, z0: float = 0.0, start=None):
        params.validate(lvs.path)
        if not lvs.u_d > 0.0:
            raise ValueError(f"the LVS speed u_sl must be > 0 m/s for eq (15), got {lvs.u_d}")
        if lvs.s >= params.w_start_s_m:
            raise ValueError(
                f"uav.w_start_s_m = {params.w_start_s_m:g} m is not allowed: the LVS starts at s = "
                f"{lvs.s:g} m on the path (placed from plant.usv.initial_state), past it: put the "
                "window after the LVS's start, or start the ship before W_start"
            )
        self.lvs = lvs
        self.params = params
        path = lvs.path
        self.detour = SeparationPath.on_path(path, params)
        self.u_al_sep = self.detour.length / (params.l_w / lvs.u_d)  # eq (15), at the cruise u_sl
        self.sigma = 0.0  # arc length flown on the detour [m]
        self.speed = lvs.u_d  # the LVA's speed along the detour [m/s]: eq (15)'s u_al, reached at accel_mps2
        self.z = float(z0)
        self.phase = ACCOMPANY
        self.phase_times = {ACCOMPANY: 0.0}
        self.events: list[LvaEvent] = []
        self.completed = False  # rendezvous over, accompanying again
        self._last_steps = lvs.steps
        self._vz = 0.0  # z_dot_al over the last step [m/s]
        self._blend, self._blend_t = None, 0.0  # see _start_blend
        self._overrun = 0.0  # how far past the detour's end the last step went [m]
        self._fade = np.zeros(2)  # see _start_fade [m]
        self._fade_xy = (0.0, 0.0)  # the same as floats
        self._fade_length = self.detour.primitives[2].sigma0  # out-turn + out-leg [m]
        if start is not None:  # a clean start: the reference begins where the UAV is, as it moves
            x, y, psi, vx, vy = start
            self._check_start(x, y)
            self._start_blend(LvaState(x, y, self.z, psi, math.hypot(vx, vy), 0.0, vx, vy, 0.0, ACCOMPANY))
        self._state = self._compute()
        self._psi, self._r = self._state.psi, 0.0  # the governed heading and its rate (_govern_heading)
        self._smooth = None  # the ReferenceSmoother, made at the first step (it needs dt)
        if abs(self.z - params.z_set_m) <= 1e-12:
            self.events.append(LvaEvent("altitude_reached", 0.0, self._state.x, self._state.y))

    # --- geometry ------------------------------------------------------------

    def separation_length(self) -> float:
        """Length of the detour [m]: 2 L_a + L_w + (2 pi - 8) r_turn (eq 15, L_a from the accompany line)."""
        return self.detour.length

    def separation_speed(self) -> float:
        """u_al during separation [m/s], eq (15)."""
        return self.u_al_sep

    def event_time(self, name: str) -> float | None:
        """Sim time of the first event called ``name`` [s], or None."""
        return next((e.t for e in self.events if e.name == name), None)

    # --- stepping ------------------------------------------------------------

    def state(self) -> LvaState:
        """The current reference, without stepping."""
        return self._state

    def step(self, dt: float, t: float, uav_xy=None) -> LvaState:
        """Update the LVA after the LVS has been stepped by dt [s]; t is the new sim time [s].

        ``uav_xy``: the UAV's actual horizontal position [m], used only to end the rendezvous.
        """
        self._check_lvs_stepped(dt)
        if self._blend is not None:  # (a blend begun in this step starts at 0 below)
            self._blend_t += dt
        p, s = self.params, self.lvs.s
        was_rendezvous = self.phase == RENDEZVOUS  # the rendezvous lasts at least one step
        if self.phase == ACCOMPANY and not self.completed and s >= p.w_start_s_m:
            # the LVS passed W_start during this step: start at the matching arc length
            self.sigma = min((s - p.w_start_s_m) * self.u_al_sep / self.lvs.u_d, self.detour.length)
            self.speed = self.lvs.state().u  # from the LVS's speed, not in one step to u_al
            self._start_fade()
            self._enter(SEPARATE, t, "w_start")
        elif self.phase in _DETOUR:
            # eq (14) at the u_al of eq (15), kept in step with the LVS's progress: across a corner the
            # LVS's arc length s runs a little ahead of u_sl t (it cuts the corner)
            sync = (s - p.w_start_s_m) * self.u_al_sep / self.lvs.u_d
            rate = max(self.u_al_sep + (sync - self.sigma) / SYNC_TIME_S, 0.0)
            dv = p.accel_mps2 * dt  # the speed follows that rate at most accel_mps2 (the lag is caught up by sync)
            self.speed += min(max(rate - self.speed, -dv), dv)
            # beyond the detour's end the reference runs on along its last heading (the rest of
            # the last step), so the hand-over starts from where it would be, not short of it
            self._overrun = max(0.0, self.sigma + self.speed * dt - self.detour.length)
            self.sigma = min(self.sigma + self.speed * dt, self.detour.length)
        if self.phase in _DETOUR:
            if self.phase == SEPARATE and self.sigma >= self.detour.survey_start:
                self._enter(SURVEY, t, "target_area_entered")
            if self.phase == SURVEY and self.sigma >= self.detour.survey_end:
                self._enter(RETURN, t, "target_area_left")
            if self.sigma >= self.detour.length - _SIGMA_TOL and self.event_time("detour_end") is None:
                self._event("detour_end", t, self.detour.end)
            if s >= p.w_end_s_m or self.sigma >= self.detour.length - _SIGMA_TOL:
                # the LVS at W_end, or the detour flown (its end is W_end's accompany point): the
                # accompany reference takes over, the two within a step of each other (eq 15 in step);
                # what is left between them in position and velocity is blended out (_start_blend)
                on_detour = self._compute()
                self._enter(RENDEZVOUS, t, "w_end")
                self._start_blend(on_detour)
        self._climb(dt, t)
        state = self._smoothed(self._govern_heading(self._compute(), dt), dt)
        if was_rendezvous and uav_xy is not None:
            ax, ay, _, _ = self._accompany(self.lvs.state())  # (the accompany point itself, not the blend)
            if math.hypot(uav_xy[0] - ax, uav_xy[1] - ay) <= p.rendezvous_radius_m:
                self.phase, self.completed = ACCOMPANY, True
                self.phase_times[ACCOMPANY_AGAIN] = float(t)
                self._event("rendezvous_complete", t, (state.x, state.y))
                state = LvaState(
                    state.x, state.y, state.z, state.psi, state.u, state.r, state.vx, state.vy, state.vz, ACCOMPANY
                )
        self._state = state
        return state

    def _start_fade(self) -> None:
        """Offset that joins the detour to where the accompany reference is now.

        The L1 LVS may still be a metre or so off the leg at W_start (it converges
        after a corner); rather than a step in the UAV's reference, that gap fades
        out linearly over the out-turn and out-leg.
        """
        gap = np.array(self._accompany(self.lvs.state())[:2]) - self.detour.point_at(self.sigma)
        left = 1.0 - self.sigma / self._fade_length
        self._fade = gap / left if left > 0.0 else np.zeros(2)
        self._fade_xy = (float(self._fade[0]), float(self._fade[1]))

    def _smoothed(self, state: LvaState, dt: float) -> LvaState:
        """``state`` with its horizontal position and velocity through the ReferenceSmoother
        (started at the first step from the state at t = 0, moving at constant velocity)."""
        if self.params.smoothing_s <= 0.0:
            return state
        if self._smooth is None:
            s0 = self._state
            self._smooth = ReferenceSmoother(
                self.params.smoothing_s, dt, (s0.x, s0.y, s0.vx, s0.vy), (s0.vx, s0.vy, 0.0, 0.0)
            )
        x, y, vx, vy = self._smooth((state.x, state.y, state.vx, state.vy))
        return LvaState(x, y, state.z, state.psi, state.u, state.r, vx, vy, state.vz, state.phase)

    def _govern_heading(self, state: LvaState, dt: float) -> LvaState:
        """psi_al and r_al following the reference's heading with |d r_al / dt| <= yaw_accel_max:
        the rate that stops on the heading (sqrt(2 a |e|), linear within HEADING_TIME_S near it)
        plus the heading's own rate, slewed. The quadrotor's position loop does not depend on
        its heading (eq 29 uses the measured yaw), so the lag costs no tracking."""
        a = self.params.yaw_accel_max_rad_s2
        e = math.remainder(state.psi - self._psi, math.tau)
        r_want = state.r + math.copysign(min(math.sqrt(2.0 * a * abs(e)), abs(e) / HEADING_TIME_S), e)
        self._r += min(max(r_want - self._r, -a * dt), a * dt)
        self._psi = math.remainder(self._psi + self._r * dt, math.tau)
        return LvaState(
            state.x, state.y, state.z, self._psi, state.u, self._r, state.vx, state.vy, state.vz, state.phase
        )

    def _check_start(self, x: float, y: float) -> None:
        """Refuse a UAV that starts farther than start_max_m from its accompany point."""
        ax, ay, _, _ = self._accompany(self.lvs.state())
        gap, lim = math.hypot(x - ax, y - ay), self.params.start_max_m
        if gap > lim:
            v = 1.875 * math.sqrt(self.params.accel_mps2 * gap / 6.0)
            e = ValueError(
                f"uav.start_max_m = {lim:g} m is not allowed for this start: the UAV starts {gap:.0f} m "
                f"from its accompany point ({ax:.1f}, {ay:.1f}) m beside the ship's start (the join "
                f"would fly at up to {v:.1f} m/s): start it on the ship, plant.uav.initial_state "
                f"within {lim:g} m of that point, or raise uav.start_max_m"
            )
            e.node = "plant"  # the file to fix is the one that placed the vehicles
            raise e

    def _start_blend(self, here: LvaState) -> None:
        """Join the accompany reference from ``here`` (the detour's reference at the hand-over, or
        the UAV at a clean start): the gap g0 and velocity gap dv0 between the two are added to
        the accompany reference and taken out along a quintic Hermite curve over T, so the
        reference's position, velocity and acceleration stay continuous (a step of 0.9 m/s at the
        hand-over asked the drone for 165 in tau_theta). T = max(sqrt(6 |g0| / a), 4 |dv0| / a)
        keeps each of the two terms' acceleration within accel_mps2 (5.77 |g0| / T^2 and
        3.94 |dv0| / T at most); together, when both gaps point the same way, up to twice that."""
        ls = self.lvs.state()
        x, y, vx, vy = self._accompany(ls)
        g = (here.x - x, here.y - y)
        dv = (here.vx - vx, here.vy - vy)
        dpsi = math.remainder(here.psi - ls.psi, math.tau)
        a = self.params.accel_mps2
        length = max(math.sqrt(6.0 * math.hypot(*g) / a), 4.0 * math.hypot(*dv) / a, 1e-3)
        self._blend, self._blend_t = (g, dv, dpsi, length), 0.0

    def _blend_at(self) -> tuple[float, float, float, float]:
        """The blend's offset and its rate at the time since the hand-over (0 once it is over)."""
        if self._blend is None or self._blend_t >= self._blend[3]:
            return 0.0, 0.0, 0.0, 0.0
        (gx, gy), (dx, dy), _, T = self._blend
        s = self._blend_t / T
        # quintic Hermite basis: h0(0) = 1, h1'(0) = 1, both with zero rate at 1 and zero
        # acceleration at 0 and 1 (no step in the drone's attitude reference at either end)
        h0, h1 = 1 - 10 * s**3 + 15 * s**4 - 6 * s**5, s - 6 * s**3 + 8 * s**4 - 3 * s**5
        d0, d1 = (-30 * s**2 + 60 * s**3 - 30 * s**4) / T, (1 - 18 * s**2 + 32 * s**3 - 15 * s**4) / T
        return (gx * h0 + dx * T * h1, gy * h0 + dy * T * h1, gx * d0 + dx * T * d1, gy * d0 + dy * T * d1)

    def _heading_blend_at(self) -> float:
        """The heading gap of the blend at the time since it began (0 once it is over)."""
        if self._blend is None or self._blend_t >= self._blend[3]:
            return 0.0
        s = self._blend_t / self._blend[3]
        return self._blend[2] * (1 - 10 * s**3 + 15 * s**4 - 6 * s**5)

    def _fade_at(self, sigma: float) -> np.ndarray:
        return np.array(self._fade_xy_at(sigma))

    def _fade_xy_at(self, sigma: float) -> tuple[float, float]:
        f = max(0.0, 1.0 - sigma / self._fade_length)
        return self._fade_xy[0] * f, self._fade_xy[1] * f

    def _check_lvs_stepped(self, dt: float) -> None:
        if self.lvs.steps != self._last_steps + 1:
            raise RuntimeError(
                f"the LVS was stepped {self.lvs.steps - self._last_steps} times since the last LVA "
                "step: step the LVS exactly once before LogicVirtualAircraft.step"
            )
        self._last_steps = self.lvs.steps

    def _enter(self, phase: str, t: float, event: str) -> None:
        self.phase = phase
        self.phase_times.setdefault(phase, float(t))
        if phase in _DETOUR:
            pos = self.detour.point_at(self.sigma) + self._fade_at(self.sigma)
        else:
            pos = self._accompany(self.lvs.state())[:2]
        self._event(event, t, pos)

    def _event(self, name: str, t: float, pos) -> None:
        self.events.append(LvaEvent(name, float(t), float(pos[0]), float(pos[1])))

    def _climb(self, dt: float, t: float) -> None:
        """z_dot_al = z_dot_set (eq 14) until z_set is reached, then hold; the climb rate starts and
        ends at accel_mps2 (u^2 = 2 a gap before z_set) rather than in one step (a step of 1 m/s at
        z_set asked the drone for 63 in tau_theta through eq (29)'s thrust and attitudes)."""
        gap = self.params.z_set_m - self.z
        if gap == 0.0:
            self._vz = 0.0
            return
        a = self.params.accel_mps2
        rate = min(self.params.climb_rate_mps, abs(self._vz) + a * dt, math.sqrt(2.0 * a * abs(gap)))
        dz = math.copysign(min(abs(gap), max(rate, a * dt) * dt), gap)  # (never slower than a dt: it ends)
        self.z += dz
        self._vz = dz / dt if dt > 0 else 0.0
        if self.z == self.params.z_set_m or abs(self.params.z_set_m - self.z) <= 1e-12:
            self.z = self.params.z_set_m
            pos = (self._state.x, self._state.y)
            self.events.append(LvaEvent("altitude_reached", float(t), float(pos[0]), float(pos[1])))

    # --- reference -----------------------------------------------------------

    def _accompany(self, ls) -> tuple[float, float, float, float]:
        """LVS + offset rotated by psi_sl, and its velocity (d/dt of that point) [m, m/s]."""
        a, c = self.params.offset_m
        cp, sp = math.cos(ls.psi), math.sin(ls.psi)
        x = ls.x + a * cp - c * sp
        y = ls.y + a * sp + c * cp
        vx = ls.u * cp + ls.r * (-a * sp - c * cp)
        vy = ls.u * sp + ls.r * (a * cp - c * sp)
        return x, y, vx, vy

    def _compute(self) -> LvaState:
        vz = self._vz
        if self.phase in _DETOUR:
            sig = self.sigma
            prim, l = self.detour._locate(sig)  # point_at, heading_at, curvature_at
            px, py = prim.xy(l)
            fx, fy = self._fade_xy_at(sig)
            x, y = px + fx, py + fy
            psi = prim.psi0 + prim.kappa * l
            if self._overrun:
                x, y = x + self._overrun * math.cos(psi), y + self._overrun * math.sin(psi)
            u = self.speed
            r = u * prim.kappa  # r_al = a_cmd / u_al = u_al / r_turn on an arc (eq 12, 14)
            vx, vy = u * math.cos(psi), u * math.sin(psi)  # eq (14)
            if sig < self._fade_length:
                vx, vy = vx - self._fade_xy[0] * u / self._fade_length, vy - self._fade_xy[1] * u / self._fade_length
            return LvaState(x, y, self.z, math.atan2(math.sin(psi), math.cos(psi)), u, r, vx, vy, vz, self.phase)
        ls = self.lvs.state()
        x, y, vx, vy = self._accompany(ls)
        bx, by, bvx, bvy = self._blend_at()
        x, y, vx, vy = x + bx, y + by, vx + bvx, vy + bvy
        psi = math.remainder(ls.psi + self._heading_blend_at(), math.tau)
        return LvaState(x, y, self.z, psi, math.hypot(vx, vy), ls.r, vx, vy, vz, self.phase)
