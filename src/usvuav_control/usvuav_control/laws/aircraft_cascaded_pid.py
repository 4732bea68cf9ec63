"""``cascaded_pid`` (entry-point group usvuav.aircraft_controller): the classic baseline of the drone,
a cascaded PID structured as PX4's multicopter controller (mc_pos_control, mc_att_control,
mc_rate_control): position P -> velocity PI -> acceleration -> thrust and attitude (eq 29, the same
``attitude_references`` the paper's law uses) -> attitude P -> angular-rate PI -> moments.

Each loop's rate is the paper's law's at the same place (docs/equations.md, "Baselines"), so the two
are compared at equal bandwidth: position k_pos (k_xe, k_ye, k_ze), velocity vel_rate (inner_rate_x,
inner_rate_y, inner_rate_z), attitude k_att (k_phie, k_thetae, k_psie), rate rate_* (the attitude
inner rates). The moments are the rate loop's angular acceleration times the nominal inertia over the
arm (I/d for roll and pitch, the model's d tau form) and I_zz for yaw; the thrust uses the nominal
mass m of the node. Integrators: velocity and rate, each with anti-windup (``pid.PidAxis``) and its
term bounded (integral_limit of g, or of the moment's limit). Reference rates of the attitude are 0,
as in the paper's law (the LVA's motion enters through the velocity reference).
"""

from __future__ import annotations

import math

from usvuav_guidance.lvs import wrap_angle
from usvuav_msgs_py.params import prefixed
from usvuav_msgs_py.spec import POS, Spec

from .attitude import AircraftErrors, attitude_references
from .pid import PidAxis, PidGains, pid_diagnostics

PREFIX = "cascaded_pid."
PARAMS = {
    f"{PREFIX}{k}": v
    for k, v in {
        "k_pos_xy": POS("position gain in x and y: the velocity asked per metre of error [1/s]"),
        "k_pos_z": POS("position gain in z [1/s]"),
        "vel_rate_xy": POS("bandwidth of the velocity loop in x and y (its proportional gain) [1/s]"),
        "vel_rate_z": POS("bandwidth of the velocity loop in z [1/s]"),
        "k_att_rp": POS("attitude gain in roll and pitch: the rate asked per radian of error [1/s]"),
        "k_att_yaw": POS("attitude gain in yaw [1/s]"),
        "rate_rp": POS("bandwidth of the roll and pitch rate loops [1/s]"),
        "rate_yaw": POS("bandwidth of the yaw rate loop [1/s]"),
        "integral_ratio": Spec(
            "float",
            "each PI's integral gain over its proportional gain squared (its slow pole "
            "at about that fraction of the loop's bandwidth)",
            0.0,
            1.0,
            False,
            True,
        ),
        "prior_roll_pitch": POS("nominal roll and pitch inertia over the arm, I/d [kg m^2/m]"),
        "prior_yaw": POS("nominal yaw inertia I_zz [kg m^2]"),
        "integral_limit": Spec(
            "float",
            "bound on each integral term: a fraction of g (velocity loops) or of the moment's limit (rate loops)",
            0.0,
            1.0,
            True,
            False,
        ),
    }.items()
}


def _pi(rate: float, ratio: float, scale: float, i_max: float) -> PidAxis:
    """A PI of bandwidth ``rate`` on a first-order loop of inertia ``scale``: kp = scale rate,
    ki = scale ratio rate^2."""
    return PidAxis(PidGains(scale * rate, scale * ratio * rate * rate, 0.0, i_max))


class CascadedPidAircraftController:
    """The drone's cascaded PID baseline (a ``usvuav_control.interfaces.AircraftController``)."""

    PARAMS = PARAMS

    @classmethod
    def from_params(cls, params: dict) -> CascadedPidAircraftController:
        return cls(params)

    def __init__(self, params: dict):
        p = prefixed(params, PREFIX)
        self.p = p
        self.m, self.g = float(params["m"]), float(params["g"])
        self.max_tilt = math.radians(float(params["max_tilt_deg"]))
        self.f_lim = (float(params["F_min"]), float(params["F_max"]))
        self.tau_max = {ch: float(params[f"{ch}_max"]) for ch in ("tau_phi", "tau_theta", "tau_psi")}
        ratio, lim = p["integral_ratio"], p["integral_limit"]
        a_max = lim * self.g
        self.velocity = {
            "x": _pi(p["vel_rate_xy"], ratio, 1.0, a_max),
            "y": _pi(p["vel_rate_xy"], ratio, 1.0, a_max),
            "z": _pi(p["vel_rate_z"], ratio, 1.0, a_max),
        }
        self.rate = {
            "phi": _pi(p["rate_rp"], ratio, p["prior_roll_pitch"], lim * self.tau_max["tau_phi"]),
            "theta": _pi(p["rate_rp"], ratio, p["prior_roll_pitch"], lim * self.tau_max["tau_theta"]),
            "psi": _pi(p["rate_yaw"], ratio, p["prior_yaw"], lim * self.tau_max["tau_psi"]),
        }
        self.axes = {**self.velocity, **self.rate}
        self.reset()

    @property
    def errors(self) -> AircraftErrors | None:
        return self._errors

    def reset(self) -> None:
        for ax in self.axes.values():
            ax.reset()
        self._errors = None
        self.saturated = dict.fromkeys(("f_f", "tau_phi", "tau_theta", "tau_psi"), 0)
        self.held = False

    def hold_adaptation(self, held: dict) -> None:
        """Hold every integrator at the next sample while any of ``held``'s channels is: the drone is on
        its own safe command (levelling, holding, returning), so the errors say nothing of this law's
        commands and integrating them would wind up (docs/equations.md, "The drone's hold and return")."""
        self.held = any(bool(v) for v in held.values())

    def diagnostics(self) -> dict:
        return pid_diagnostics(self.axes)

    def _advance_velocity(self, errors: list, acc: list, f_f: float, dt: float) -> None:
        """The velocity integrators, held where the demand is cut (anti-windup): x and y while eq (29)
        scales the horizontal demand down to max_tilt and the error pushes it further out, z while the
        thrust is clipped and the error pushes it further."""
        c = max(acc[2] + self.g, 0.1 * self.g)  # attitude_references' lift floor
        tilted = math.hypot(acc[0], acc[1]) > c * math.tan(self.max_tilt)
        f_lo, f_hi = self.f_lim
        held = (
            tilted and errors[0] * acc[0] > 0.0,
            tilted and errors[1] * acc[1] > 0.0,
            (f_f > f_hi and errors[2] > 0.0) or (f_f < f_lo and errors[2] < 0.0),
        )
        for ch, e, h in zip(("x", "y", "z"), errors, held):
            if self.held:  # (the drone is on its safe command: not a sample at a bound)
                self.velocity[ch].samples += 1
            else:
                self.velocity[ch].advance(e, dt, h)

    def compute(self, uav, ref, psi_ref: float, dt: float) -> tuple[float, float, float, float]:
        """F_f, tau_phi, tau_theta, tau_psi for the 12-vector ``uav``, the LVA's ``ref`` and ``psi_ref``."""
        p = self.p
        x, y, z, phi, theta, psi, vx, vy, vz, w_phi, w_theta, w_psi = map(float, uav)
        errors, acc = [], []
        for ch, pos, vel, p_ref, v_ref, k in (
            ("x", x, vx, ref.x, ref.vx, p["k_pos_xy"]),
            ("y", y, vy, ref.y, ref.vy, p["k_pos_xy"]),
            ("z", z, vz, ref.z, ref.vz, p["k_pos_z"]),
        ):
            e_v = v_ref + k * (p_ref - pos) - vel  # position P (mc_pos_control), then the velocity error
            errors.append(e_v)
            acc.append(self.velocity[ch].output(e_v, 0.0, 0.0))  # velocity PI
        f_f, phi_al, theta_al = attitude_references(*acc, psi, self.g, self.m, self.max_tilt)  # eq (29)
        f_lo, f_hi = self.f_lim
        sat_f = not f_lo <= f_f <= f_hi
        self._advance_velocity(errors, acc, f_f, dt)
        f_f = min(max(f_f, f_lo), f_hi)
        self.saturated["f_f"] += sat_f
        out = [f_f]
        for ch, att, att_sp, w, k, tau in (
            ("phi", phi, phi_al, w_phi, p["k_att_rp"], "tau_phi"),
            ("theta", theta, theta_al, w_theta, p["k_att_rp"], "tau_theta"),
            ("psi", psi, psi_ref, w_psi, p["k_att_yaw"], "tau_psi"),
        ):
            rate_sp = k * wrap_angle(att_sp - att)  # attitude P (mc_att_control)
            m = self.tau_max[tau]
            moment, sat = self.rate[ch](rate_sp - w, 0.0, dt, 0.0, -m, m, hold=self.held)  # rate PI (mc_rate_control)
            self.saturated[tau] += sat
            out.append(moment)
        self._errors = AircraftErrors(
            x - ref.x,
            y - ref.y,
            z - ref.z,
            wrap_angle(psi - psi_ref),
            wrap_angle(phi - phi_al),
            wrap_angle(theta - theta_al),
            psi_ref,
            phi_al,
            theta_al,
        )
        return out[0], out[1], out[2], out[3]
