"""What the guidance plans, as geometry to draw (ROS-free): the ship's path, its waypoints, the
separation window and the drone's detour (Figure 3). The guidance node publishes it as
nav_msgs/Path (/usv/path) and visualization_msgs/MarkerArray (/guidance/markers), once.
"""

from __future__ import annotations

import copy
import math
from dataclasses import dataclass, field

import numpy as np

from .lva import LogicVirtualAircraft
from .lvs import LogicVirtualShip


@dataclass(frozen=True)
class Polyline:
    """A drawn line: ``points`` [(x, y, z)] in the map frame [m], its width [m] and RGBA colour."""

    name: str
    points: tuple
    width_m: float
    rgba: tuple


@dataclass(frozen=True)
class Scene:
    """The planned geometry of a run: the ship's path (what /usv/path carries), the waypoints
    with their labels, and (with the drone) the separation window on the path and the detour."""

    path: tuple  # [(x, y)] of the ship's path [m]
    waypoints: tuple = ()  # [(x, y)] W_1..W_n; empty for the eq (59) profile
    lines: tuple = field(default_factory=tuple)  # Polyline: the window, the detour, its target area


def _profile_path(lvs, dt: float, every: int) -> list:
    """The eq (59) profile's LVS run to its end on a copy: every ``every``-th position."""
    ghost = copy.deepcopy(lvs)
    pts = [(ghost.x, ghost.y)]
    k = 0
    while not ghost.finished:
        ghost.step(dt)
        k += 1
        if k % every == 0 or ghost.finished:
            pts.append((ghost.x, ghost.y))
    return pts


def _sampled(fn, length: float, spacing_m: float) -> list:
    """fn(s) for s from 0 to ``length`` at most ``spacing_m`` apart (both ends included)."""
    n = max(2, int(math.ceil(length / spacing_m)) + 1)
    return [fn(float(s)) for s in np.linspace(0.0, length, n)]


def plan_scene(lvs, lva: LogicVirtualAircraft | None = None, dt: float = 0.1, spacing_m: float = 5.0) -> Scene:
    """The scene of the ship's reference ``lvs`` (an LVS on waypoints, or the profile) and the
    drone's ``lva``; arcs sampled every ``spacing_m``."""
    if isinstance(lvs, LogicVirtualShip):
        path = lvs.path
        waypoints = tuple(map(tuple, path.points.tolist()))
        scene_path = waypoints
    else:
        waypoints = ()
        scene_path = tuple(_profile_path(lvs, dt, every=max(1, int(round(1.0 / dt)))))
    lines = []
    if lva is not None:
        p, det, z = lva.params, lva.detour, lva.params.z_set_m
        window = _sampled(lambda s: (*lvs.path.point_at(p.w_start_s_m + s).tolist(), 0.0), p.l_w, spacing_m)
        lines.append(Polyline("separation_window", tuple(window), 6.0, (1.0, 0.55, 0.0, 0.9)))
        lines.append(
            Polyline(
                "detour",
                tuple(_sampled(lambda s: (*det.point_at(s).tolist(), z), det.length, spacing_m)),
                3.0,
                (0.1, 0.6, 1.0, 0.9),
            )
        )
        area = _sampled(
            lambda s: (*det.point_at(det.survey_start + s).tolist(), z), det.survey_end - det.survey_start, spacing_m
        )
        lines.append(Polyline("target_area", tuple(area), 8.0, (0.2, 0.85, 0.3, 0.9)))
    return Scene(scene_path, waypoints, tuple(lines))
