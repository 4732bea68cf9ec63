"""A predictor of the link's known nominal delay, for any drone law (pure).

Behind a link that delays every command by D control steps, the command computed at step k acts
from step k + D on. The predictor hands the law the state it will act on: the measured state at
k carried D steps forward on the nominal drone model under the commands already sent and still
on their way (those of steps k - D .. k - 1, which act over steps k .. k + D - 1), and the
reference carried D steps forward at its own velocity. This is the state-prediction form of the
Smith predictor (Smith 1957; Manitius and Olbrot 1979, "Finite spectrum assignment for systems with
delays"; Krstic 2009, "Delay compensation for nonlinear, adaptive, and PDE systems"): on the
nominal model the loop no longer sees the delay, and what is left is the model's error and the
delay's unknown part (jitter, loss), which the loop's own margin must stand (docs/equations.md,
"Delay margins").

The nominal model is eq (2)-(3)'s main terms: thrust along the body z axis, gravity, and the
moments as angular accelerations of the Euler angles (d tau / I for roll and pitch, tau / I_zz for
yaw); drag, the gyroscopic terms and the wind are left out (a few steps of them are small).
D = 0 hands the state and reference through unchanged.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass


@dataclass(frozen=True)
class AircraftModel:
    m: float  # mass [kg]
    g: float  # [m/s^2]
    I_rp_over_d: float  # roll and pitch inertia over arm length, I / d [kg m]
    I_zz: float  # yaw inertia [kg m^2]


class AircraftDelayPredictor:
    """``predict(state, ref)`` -> (state, ref) D steps ahead; ``sent(u)`` after each command."""

    SUBSTEPS = 5  # Euler sub-steps per control period of the nominal model

    def __init__(self, model: AircraftModel, delay_steps: int, dt: float):
        self.model = model
        self.n = int(delay_steps)
        self.dt = float(dt)
        # before the first packet arrives the link's actuators hold zero (links.faults.FaultyChannel.held)
        self.in_flight = deque([(0.0, 0.0, 0.0, 0.0)] * self.n, maxlen=self.n) if self.n else deque()

    def sent(self, u) -> None:
        if self.n:
            self.in_flight.append(tuple(float(v) for v in u))

    def predict(self, state, ref):
        if not self.n:
            return state, ref
        x = [float(v) for v in state]
        h = self.dt / self.SUBSTEPS
        for u in self.in_flight:  # oldest first: the order they act in
            for _ in range(self.SUBSTEPS):
                x = self._euler(x, u, h)
        t = self.n * self.dt
        ahead = type(ref)(*(_ahead(ref, t)))
        return x, ahead

    def _euler(self, x, u, h):
        m = self.model
        F, t_phi, t_theta, t_psi = u
        phi, theta, psi = x[3], x[4], x[5]
        cf, sf, ct, st, cp, sp = (
            math.cos(phi),
            math.sin(phi),
            math.cos(theta),
            math.sin(theta),
            math.cos(psi),
            math.sin(psi),
        )
        a = F / m.m
        acc = ((cp * st * cf + sp * sf) * a, (sp * st * cf - cp * sf) * a, ct * cf * a - m.g)
        ang = (t_phi / m.I_rp_over_d, t_theta / m.I_rp_over_d, t_psi / m.I_zz)
        out = list(x)
        for i in range(3):
            out[i] = x[i] + h * x[6 + i]
            out[3 + i] = x[3 + i] + h * x[9 + i]
            out[6 + i] = x[6 + i] + h * acc[i]
            out[9 + i] = x[9 + i] + h * ang[i]
        return out


def _ahead(ref, t: float):
    """The reference's fields (x, y, z, vx, vy, vz, psi, r) t seconds ahead at its own velocity."""
    return (
        ref.x + t * ref.vx,
        ref.y + t * ref.vy,
        ref.z + t * ref.vz,
        ref.vx,
        ref.vy,
        ref.vz,
        ref.psi + t * ref.r,
        ref.r,
    )
