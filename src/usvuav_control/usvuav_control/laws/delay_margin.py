"""Each loop's delay margin behind the link, from its linearisation (pure numpy).

Every loop of both vehicles, linearised as docs/equations.md writes it ("Loops and bandwidths",
"UAV loops", "Baselines"), is a double integrator closed by a PD: e'' = u, u = -a0 e - a1 e', the
closed loop s^2 + a1 s + a0 (a first-order loop e' = -a e is the case a1 = a, a0 = 0 on e'). The
link delays the command by whole control steps. Two margins:

- continuous: the gain crossover w_c of L(s) = (a1 s + a0) / s^2, its phase margin PM = atan(a1 w_c
  / a0), and the delay margin PM / w_c [s];
- sampled, the one that counts: the largest n such that the loop sampled at dt with a zero-order
  hold, u_k = -a0 e_k - a1 e'_k applied at step k + n, is stable (the spectral radius of the
  sampled loop with its n-step delay line below one). About (PM / w_c - dt / 2) / dt, the hold's
  half step taken out, rounded down.

:func:`drone_loops` and :func:`ship_loops` give each law's polynomials from its parameters (the
paper's law, eq (40)-(41) near rest: D = k + k_e, K0 = k k_e + 1 with hat-Gamma at its prior;
the PIDs: s^2 + rate s + rate k).
"""

from __future__ import annotations

import math

import numpy as np


def continuous_margin(a1: float, a0: float) -> dict:
    """{omega_c [rad/s], phase_margin_deg, delay_margin_s} of L(s) = (a1 s + a0) / s^2."""
    x = (a1 * a1 + math.sqrt(a1**4 + 4.0 * a0 * a0)) / 2.0  # |L(jw)| = 1: w^4 = a1^2 w^2 + a0^2
    w = math.sqrt(x)
    pm = math.atan2(a1 * w, a0)
    return {"omega_c": w, "phase_margin_deg": math.degrees(pm), "delay_margin_s": pm / w}


def sampled_loop(a1: float, a0: float, dt: float, n: int) -> np.ndarray:
    """The sampled loop's transition matrix with an n-step delay line: state [e, e', u_{k-1}, ...,
    u_{k-n}] (the double integrator under a zero-order hold of dt)."""
    ad = np.array([[1.0, dt], [0.0, 1.0]])
    bd = np.array([dt * dt / 2.0, dt])
    k = np.array([a0, a1])
    m = np.zeros((2 + n, 2 + n))
    if n == 0:
        m[:2, :2] = ad - np.outer(bd, k)
        return m
    m[:2, :2] = ad
    m[:2, 1 + n] = bd  # the command sent n steps ago is applied now
    m[2, :2] = -k  # this step's command enters the line
    for i in range(1, n):
        m[2 + i, 1 + i] = 1.0
    return m


def stable(a1: float, a0: float, dt: float, n: int) -> bool:
    return float(np.max(np.abs(np.linalg.eigvals(sampled_loop(a1, a0, dt, n))))) < 1.0


def margin_steps(a1: float, a0: float, dt: float, n_max: int = 100) -> int:
    """The largest delay in steps the sampled loop stands (-1: unstable without delay)."""
    n = -1
    while n + 1 <= n_max and stable(a1, a0, dt, n + 1):
        n += 1
    return n


def loop_margins(a1: float, a0: float, dt: float) -> dict:
    """:func:`continuous_margin` and :func:`margin_steps` of s^2 + a1 s + a0; a first-order loop
    (a0 = 0: e' = -a1 e) as an integrator closed by a1: w_c = a1, PM = 90 deg."""
    if a0 == 0.0:
        steps, n = -1, 0
        while n <= 100 and _first_order_stable(a1, dt, n):
            steps, n = n, n + 1
        return {
            "omega_c": a1,
            "phase_margin_deg": 90.0,
            "delay_margin_s": math.pi / 2.0 / a1,
            "steps": steps,
            "poly": (a1, a0),
        }
    return dict(continuous_margin(a1, a0), steps=margin_steps(a1, a0, dt), poly=(a1, a0))


def _first_order_stable(a: float, dt: float, n: int) -> bool:
    """e_{k+1} = e_k - a dt e_{k-n}: its companion matrix's spectral radius below one."""
    m = np.zeros((n + 1, n + 1))
    m[0, 0] = 1.0
    m[0, n] -= a * dt
    for i in range(1, n + 1):
        m[i, i - 1] = 1.0
    return float(np.max(np.abs(np.linalg.eigvals(m)))) < 1.0


def drone_loops(law: str, c: dict) -> dict:
    """{loop: (a1, a0)} of the drone's law ``law`` (adaptive_fuzzy_dsc or cascaded_pid) at its
    parameters ``c`` (uav_controller's)."""
    if law == "cascaded_pid":
        p = {k.split(".", 1)[1]: v for k, v in c.items() if k.startswith("cascaded_pid.")}

        def pid(rate, k):
            return (rate, rate * k)

        return {
            "x / y": (p["vel_rate_xy"], p["vel_rate_xy"] * p["k_pos_xy"]),
            "z": pid(p["vel_rate_z"], p["k_pos_z"]),
            "roll / pitch": pid(p["rate_rp"], p["k_att_rp"]),
            "yaw": pid(p["rate_yaw"], p["k_att_yaw"]),
        }

    def dsc(k, ke):  # eq (40)-(41) near rest, hat-Gamma at its prior
        return (k + ke, k * ke + 1.0)

    # x / y: eq (27)'s -x_ae term and hat-Gamma_x on beta_dot make velocity and position one loop,
    # s^2 + (a + G k_xe) s + (a k_xe + G), a = inner_rate_x, G = hat-Gamma_x(0) = prior_x a / k_x
    # (docs/equations.md, "UAV loops": 0.525 and 0.225 at the defaults)
    a, g = c["inner_rate_x"], c["prior_x"] * c["inner_rate_x"] / c["k_x"]
    return {
        "x / y": (a + g * c["k_xe"], a * c["k_xe"] + g),
        "z": dsc(c["k_z"], c["k_ze"]),
        "roll / pitch": dsc(c["k_phi"], c["k_phie"]),
        "yaw": dsc(c["k_psi"], c["k_psie"]),
    }


def ship_loops(law: str, c: dict, m_r: float, d_r1: float) -> dict:
    """{loop: (a1, a0)} of the ship's law ``law`` (adaptive_fuzzy_dsc or los_pid) at its parameters
    ``c`` (usv_controller's) on a ship of yaw inertia m_r and linear yaw damping d_r1: the surge loop
    first order (a1 = its rate, a0 = 0), the heading cascade s^2 + a s + a k_re with a =
    inner_rate_r + d_r1 / m_r (bandwidths.ship_loop_rates)."""
    if law == "los_pid":
        p = {k.split(".", 1)[1]: v for k, v in c.items() if k.startswith("los_pid.")}
        w, z = p["heading_omega"], p["heading_zeta"]
        ws, zs = p["surge_omega"], p["surge_zeta"]  # (a PI on the first-order surge: L = (Kp s + Ki) / (m s^2))
        return {"surge": (2.0 * zs * ws, ws * ws), "heading": (2.0 * z * w, w * w)}
    a = c["inner_rate_r"] + d_r1 / m_r
    return {"surge": (c["inner_rate_u"], 0.0), "heading": (a, a * c["k_re"])}
