"""The closed loop of the nodes with the cores called directly: no messages, no rclpy.

The same order of computation per step k as the lock-step protocol: loads at t_k,
both controllers on the states and references stamped t_k, the link, the guidance one
step ahead (with the UAV position at t_k), then the plant over dt. Not bit-identical to
a ROS run (angles there pass through quaternions and twists through the body frame), so
it is the tool for tuning and for the tests of the control core, and the benchmark's
"cores" line; the runs the README reports are the ROS runs.

    loop = ClosedLoop(load_config("comparison"))
    log = loop.run()          # a Log: arrays per step
"""

from __future__ import annotations

import math
import time
from contextlib import contextmanager
from dataclasses import dataclass, field

import numpy as np

from usvuav_control.factories import aircraft_controller, channel_links, ship_controller
from usvuav_control.heading import heading_reference
from usvuav_guidance.build import make_aircraft_reference, make_ship_reference
from usvuav_guidance.watchdog import StallLimits, StallWatchdog
from usvuav_sim.plant.disturbances import Environment
from usvuav_sim.plant.vehicles import initial_vehicles

USV_LINKS = ("tau_u", "tau_r")
UAV_LINKS = ("f_f", "tau_phi", "tau_theta", "tau_psi")
PARTS = ("environment", "guidance", "usv_controller", "uav_controller", "quantizers", "ship_model", "uav_model")


def states_of(diagnostics: dict) -> list:
    """[(channel, state)] of a law's diagnostics keys ``<channel>.<state>`` (not their ``.at_bound``
    counts): the states metrics.json's adaptation block and ``Log.usv_est`` follow."""
    return [tuple(k.split(".")) for k in diagnostics if k.count(".") == 1]


class _Ref:  # the fields an AircraftController's compute reads (nodes.uav_controller_node.LvaReference)
    __slots__ = ("x", "y", "z", "vx", "vy", "vz", "psi", "r")


@dataclass
class Log:
    """Per-step arrays of a run (rows = steps k = 0..n-1, t = k dt).

    ship: [x, y, psi, u, v, r]; lvs: [x, y, psi, u, r]; usv_raw / usv_cmd: [tau_u, tau_r] before
    and after the link; usv_est: per (channel, state) of the ship law's diagnostics (the fuzzy law's
    (tau_u, lambda), (tau_u, gamma), ...);
    uav, lva, uav_raw, uav_cmd likewise when the drone flies (lva: [x, y, z, psi]).
    """

    t: np.ndarray
    ship: np.ndarray
    lvs: np.ndarray
    usv_raw: np.ndarray
    usv_cmd: np.ndarray
    usv_est: dict
    finished: bool
    uav: np.ndarray | None = None
    lva: np.ndarray | None = None
    uav_raw: np.ndarray | None = None
    uav_cmd: np.ndarray | None = None
    controllers: dict = field(default_factory=dict)


class StartError(ValueError):
    """A part of the run that cannot be built from its configuration (what the node that builds it
    would raise at its start): ``node`` is that node, the message names its parameter."""

    def __init__(self, node: str, message: str):
        super().__init__(message)
        self.node = node


@contextmanager
def _built_by(node: str):
    """Errors while building a part are the ``node``'s that builds it (reported with the file of the node
    the error names as its ``node``, when it does: the one whose parameter is to be fixed)."""
    try:
        yield
    except StartError:
        raise
    except (ValueError, KeyError, TypeError) as e:
        raise StartError(getattr(e, "node", node), f"{node}: {e}") from e


class ClosedLoop:
    """The system of config ``cfg`` ({node: params}, as ``load_config`` returns it). Building it builds
    every part each node builds at its start (:class:`StartError` names the node that would fail):
    ``run.system.load_system_config`` does so before anything starts."""

    def __init__(self, cfg: dict):
        self.cfg = cfg
        p, g = cfg["plant"], cfg["guidance"]
        self.dt = int(round(p["control_period_s"] * 1e9)) / 1e9  # the nodes' dt_ns / 1e9
        with _built_by("plant"):
            self.ship, self.uav = initial_vehicles(p)
            if self.uav is not None:
                q = self.uav.params
                self.k_d = np.array([q.k_dx, q.k_dy, q.k_dz])
            self.env = Environment(p, np.random.default_rng(p["seed"]))
        with _built_by("guidance"):
            self.lvs = make_ship_reference(g, tuple(self.ship.x))
            self.lva = (
                make_aircraft_reference(g, self.lvs, z0=float(self.uav.x[2]), uav=self.uav.x[[0, 1, 5, 6, 7]].tolist())
                if self.uav is not None
                else None
            )
        with _built_by("usv_controller"):
            self.usv_ctl = ship_controller(cfg["usv_controller"])
        with _built_by("uav_controller"):
            self.uav_ctl = aircraft_controller(cfg["uav_controller"]) if self.uav is not None else None
        self.los = cfg["uav_controller"]["psi_los_distance_m"]
        with _built_by("quantizer_channel"):
            self.links = channel_links(
                cfg["quantizer_channel"], USV_LINKS + (UAV_LINKS if self.uav is not None else ())
            )
        # the ship law's states recorded per step (Log.usv_est): its diagnostics' <channel>.<state> values
        self.usv_states = states_of(self.usv_ctl.diagnostics())
        self.max_steps = p["max_steps"] or math.inf
        self.watchdog = StallWatchdog(StallLimits.from_config(p))
        self.stalled = ""  # the watchdog's reason, when it stopped the run

    def run(self, record: bool = True, wall_limit_s: float = math.inf, parts: dict | None = None):
        """Run to the end of the reference (or max_steps); a :class:`Log` when ``record``, else the
        number of steps. ``parts``: a dict that receives the seconds spent per part (PARTS)."""
        dt, ship, uav, lvs, lva, env = self.dt, self.ship, self.uav, self.lvs, self.lva, self.env
        usv_ctl, uav_ctl, links = self.usv_ctl, self.uav_ctl, self.links
        lu, lr = links["tau_u"], links["tau_r"]
        uav_links = [links[ch] for ch in UAV_LINKS] if uav is not None else ()
        timing = parts is not None
        if timing:
            parts.update(dict.fromkeys(PARTS, 0.0))
        pc = time.perf_counter
        rows = [] if record else None
        k, finished = 0, False
        deadline = pc() + wall_limit_s
        while True:
            t = k * dt
            a = pc() if timing else 0.0
            d_usv = env.usv(t, ship.x)
            d_uav = env.uav(t, uav.x, self.k_d) if uav is not None else None
            if timing:
                b = pc()
                parts["environment"] += b - a
            finished = lvs.finished  # the guidance status stamped t_k
            ref, s_k, off_k, eta_k = lvs.state(), lvs.s, lvs.off_path, lvs.eta
            ship_x = tuple(ship.x)
            tau_u, tau_r = usv_ctl.compute(ship_x, ref, dt)
            if timing:
                c = pc()
                parts["usv_controller"] += c - b
            if uav is not None:
                s, r = lva.state(), _Ref()
                r.x, r.y, r.z, r.vx, r.vy, r.vz, r.psi, r.r = s.x, s.y, s.z, s.vx, s.vy, s.vz, s.psi, s.r
                xa, ya = float(uav.x[0]), float(uav.x[1])
                psi_ref = heading_reference(r.x, r.y, r.psi, xa, ya, self.los)  # eq (15)
                uav_x = list(uav.x)
                raw_a = uav_ctl.compute(uav_x, r, psi_ref, dt)
            if timing:
                e = pc()
                parts["uav_controller"] += e - c
            cmd_u = (lu(tau_u), lr(tau_r))
            if uav is not None:
                cmd_a = [link(v) for link, v in zip(uav_links, raw_a)]
            if timing:
                f = pc()
                parts["quantizers"] += f - e
            if record:
                diag = usv_ctl.diagnostics()
                row = [
                    ship_x,
                    (ref.x, ref.y, ref.psi, ref.u, ref.r),
                    (tau_u, tau_r),
                    cmd_u,
                    [diag[f"{ch}.{n}"] for ch, n in self.usv_states],
                ]
                if uav is not None:
                    row += [uav_x[:6], (s.x, s.y, s.z, s.psi), raw_a, cmd_a]
                rows.append(row)
            if not lvs.finished:  # one step ahead, with the UAV position at t_k
                lvs.step(dt)
                if lva is not None:
                    lva.step(dt, (k + 1) * dt, (xa, ya))
            if timing:
                h = pc()
                parts["guidance"] += h - f
            else:
                h = pc()
            if not finished:
                self.stalled = self.watchdog.update(t, s_k, off_k, eta_k, (ref.x, ref.y), ship_x[:2]) or ""
            if finished or self.stalled or k + 1 >= self.max_steps or h > deadline:
                break
            ship.step(cmd_u[0], cmd_u[1], dt, d_usv)
            if timing:
                i = pc()
                parts["ship_model"] += i - h
            if uav is not None:
                uav.step(*cmd_a, dt, d_uav)
                if timing:
                    parts["uav_model"] += pc() - i
            k += 1
        self.finished = bool(finished)
        if not record:
            return k + 1
        return self._log(rows, finished)

    def _log(self, rows: list, finished: bool) -> Log:
        cols = list(zip(*rows))
        est = np.array(cols[4]).reshape(len(rows), len(self.usv_states))
        usv_est = {key: est[:, i] for i, key in enumerate(self.usv_states)}
        log = Log(
            t=np.arange(len(rows)) * self.dt,
            ship=np.array(cols[0]),
            lvs=np.array(cols[1]),
            usv_raw=np.array(cols[2]),
            usv_cmd=np.array(cols[3]),
            usv_est=usv_est,
            finished=bool(finished),
            controllers={"usv": self.usv_ctl, "uav": self.uav_ctl},
        )
        if self.uav is not None:
            log.uav, log.lva, log.uav_raw, log.uav_cmd = (np.array(c) for c in cols[5:9])
        return log
