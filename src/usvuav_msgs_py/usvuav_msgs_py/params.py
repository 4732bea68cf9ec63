"""Parameters: the schema (type, range, description) of every node's parameters,
loading of `config/` YAML (defaults + scenario overrides) and validation.

Values live only in `config/*.yaml`; this module knows what each parameter is
and what it may be, so a bad value stops a node (or run.sh) before anything
starts, with a message naming the parameter and the allowed range.
"""
from __future__ import annotations

import math
import os
from dataclasses import dataclass
from pathlib import Path

import yaml

INF = math.inf


class ConfigError(ValueError):
    """A configuration problem; the message names the file, node and parameter."""


@dataclass(frozen=True)
class Spec:
    kind: str  # float | int | bool | str | float_array | str_array
    description: str
    lo: float = -INF  # inclusive bounds unless open_lo / open_hi
    hi: float = INF
    open_lo: bool = False
    open_hi: bool = False
    choices: tuple = ()
    min_len: int = 0

    def allowed(self) -> str:
        if self.choices:
            return "one of " + ", ".join(self.choices)
        if self.kind in ("str", "bool", "str_array"):
            return self.kind
        lo = "(" if self.open_lo or self.lo == -INF else "["
        hi = ")" if self.open_hi or self.hi == INF else "]"
        rng = f"{lo}{self.lo:g}, {self.hi:g}{hi}"
        if self.kind == "float_array":
            return f"a list of at least {self.min_len} finite numbers in {rng}"
        return f"a finite {self.kind} in {rng}"


def F(desc, lo=-INF, hi=INF, open_lo=False, open_hi=False):
    return Spec("float", desc, lo, hi, open_lo, open_hi)


def POS(desc):
    return Spec("float", desc, 0.0, INF, open_lo=True)


def NONNEG(desc):
    return Spec("float", desc, 0.0, INF)


def I(desc, lo=-INF, hi=INF):
    return Spec("int", desc, lo, hi)


def S(desc, choices=()):
    return Spec("str", desc, choices=tuple(choices))


def A(desc, min_len=1, lo=-INF, hi=INF):
    return Spec("float_array", desc, lo, hi, min_len=min_len)


SHARED = {
    "control_period_s": Spec("float", "control (sample) period dt [s]", 0.0, 10.0, open_lo=True),
    "seed": I("seed of the run's one random generator", 0, 2**31 - 1),
    "uav_enabled": Spec("bool", "the UAV takes part (Section 5.1 mission)"),
}


def _link_channel(ch: str, unit: str) -> dict:
    return {
        f"{ch}.mode": S(f"link mode of {ch}", ("hysteresis", "static_trigger", "pass_through")),
        f"{ch}.rho": Spec("float", f"quantization density rho of {ch}, eq (8)", 0.0, 1.0, True, True),
        f"{ch}.u_min": POS(f"dead zone u_min of {ch}, eq (8) [{unit}]"),
        f"{ch}.trigger_d": Spec("float", f"static trigger relative threshold d of {ch}", 0.0, 1.0, True, True),
        f"{ch}.trigger_m": POS(f"static trigger absolute threshold m of {ch} [{unit}]"),
    }


def _loop_gains(ch: str) -> dict:
    return {
        f"k_{ch}": POS(f"gain k_{ch} of eq (27)/(41)"),
        f"prior_{ch}": POS(f"nominal inertia the controller assumes in channel {ch} (prior knowledge; "
                           f"hat-Gamma_{ch}(0) = prior_{ch} inner_rate_{ch} / k_{ch}) [kg, kg m^2, ...]"),
        f"inner_rate_{ch}": POS(f"bandwidth a_{ch} wanted of the {ch} inner loop at the prior inertia [1/s]"),
        f"gamma_range_{ch}": Spec("float_array", f"projection bounds of hat-Gamma_{ch} as [low, high] multiples "
                                  f"of hat-Gamma_{ch}(0)", 0.0, INF, open_lo=True, min_len=2),
        f"lambda0_{ch}": NONNEG(f"initial hat-lambda_{ch}(0) of eq (28)/(42)"),
        f"lambda_max_{ch}": NONNEG(f"projection upper bound of hat-lambda_{ch}"),
        f"a_{ch}": POS(f"design constant a_{ch} of kappa = gamma^2/(2 a^2)"),
        f"w_rate_{ch}": NONNEG(f"adaptation gain of the FLS weights W_{ch} of eq (22) (0: no FLS term)"),
        f"w_leak_{ch}": NONNEG(f"sigma-leakage of the FLS weights W_{ch} [1/s]"),
        f"w_max_{ch}": POS(f"projection bound |W_{ch},l| <= w_max_{ch} of the FLS weights (chi units)"),
    }


ADAPTATION = S("on: the adaptive laws run; off: hat-lambda held at 0, hat-Gamma at hat-Gamma(0), "
               "the FLS weights at 0 (the ablation)", ("on", "off"))


SCHEMA = {
    "plant": {
        **SHARED,
        "internal_step_s": POS("RK4 internal integration step [s]"),
        "command_timeout_s": POS("wall time to wait for a step's command before it counts as lost [s]"),
        "diagnostics_period_s": POS("sim-time period of the plant's step, losses and path progress on "
                                    "/diagnostics (the run's progress line follows them) [s]"),
        "startup_timeout_s": POS("wall time to wait for the other nodes before giving up [s]"),
        "startup_settle_s": NONNEG("wall time to let discovery settle once every node is seen [s]"),
        "wait_for_nodes": Spec("str_array", "node names the plant waits for before step 0"),
        "max_steps": I("hard cap on the number of steps; 0 = from the reference: (3 x its duration "
                       "(path length / u_d, or the profile's length) + 60 s) / control_period_s, derived "
                       "at load (a plant started alone with 0 has no cap; its stall watchdog still "
                       "stops a run that cannot finish)", 0, 10**9),
        "stall_timeout_s": POS("sim time without progress of the LVS, or without the ship coming nearer "
                               "it while farther than stall_distance_m, after which the run stops [s]"),
        "stall_min_progress_m": POS("what counts as progress for the stall watchdog [m]"),
        "stall_distance_m": POS("ship-LVS distance beyond which the ship must keep closing in [m]"),
        "realtime_rate": NONNEG("0: lock-step as fast as the nodes allow; R > 0: sim time paced at R x wall time"),
        "usv.initial_state": A("ship initial state [x m, y m, psi deg, u m/s, v m/s, r deg/s]", 6),
        "usv.m_u": POS("surge mass m_u [kg]"),
        "usv.m_v": POS("sway mass m_v [kg]"),
        "usv.m_r": POS("yaw inertia m_r [kg m^2]"),
        "usv.d_u1": NONNEG("linear surge damping d_u1 [kg/s]"),
        "usv.d_v1": NONNEG("linear sway damping d_v1 [kg/s]"),
        "usv.d_r1": NONNEG("linear yaw damping d_r1 [kg m^2/s]"),
        "usv.d_u2_ratio": NONNEG("d_u2 / d_u1"), "usv.d_u3_ratio": NONNEG("d_u3 / d_u1"),
        "usv.d_v2_ratio": NONNEG("d_v2 / d_v1"), "usv.d_v3_ratio": NONNEG("d_v3 / d_v1"),
        "usv.d_r2_ratio": NONNEG("d_r2 / d_r1"), "usv.d_r3_ratio": NONNEG("d_r3 / d_r1"),
        "t_settle_s": NONNEG("metrics.json's settled blocks cover t >= t_settle_s (after the start-up) [s]"),
        "usv.completion_radius_m": POS("the path counts as completed when the ship ends this close to the last point [m]"),
        "uav.initial_state": A("UAV initial state [x m, y m, z m, phi deg, theta deg, psi deg]", 6),
        "uav.m": POS("UAV mass m [kg]"),
        "uav.g": POS("gravitational acceleration g [m/s^2]"),
        "uav.I_xx": POS("roll inertia I_xx [kg m^2]"),
        "uav.I_yy": POS("pitch inertia I_yy [kg m^2]"),
        "uav.I_zz": POS("yaw inertia I_zz [kg m^2]"),
        "uav.k_dx": NONNEG("translational drag k_dx [N s/m]"),
        "uav.k_dy": NONNEG("translational drag k_dy [N s/m]"),
        "uav.k_dz": NONNEG("translational drag k_dz [N s/m]"),
        "uav.k_ax": NONNEG("rotational drag k_ax [N m s^2]"),
        "uav.k_ay": NONNEG("rotational drag k_ay [N m s^2]"),
        "uav.k_az": NONNEG("rotational drag k_az [N m s^2]"),
        "uav.d": POS("arm length d in the roll/pitch torque terms [m]"),
        "uav.ir_omega_r": NONNEG("rotor gyro term I_r omega_r [kg m^2/s]"),
        "env.waves.enabled": Spec("bool", "JONSWAP wave loads on the ship"),
        "env.waves.hs_m": NONNEG("significant wave height Hs [m] (sea state 3: 0.5 to 1.25)"),
        "env.waves.w0_rad_s": POS("JONSWAP peak frequency w0 [rad/s]"),
        "env.waves.gamma": Spec("float", "JONSWAP peak enhancement gamma", 1.0, 10.0),
        "env.waves.heading_deg": F("direction the waves travel toward [deg, from x, counter-clockwise]"),
        "env.waves.n_components": I("number of wave components", 1, 100000),
        "env.waves.w_min_rad_s": POS("lowest wave frequency [rad/s]"),
        "env.waves.w_max_rad_s": POS("highest wave frequency [rad/s]"),
        "env.waves.K_X": NONNEG("first-order surge load gain [N/m]"),
        "env.waves.K_Y": NONNEG("first-order sway load gain [N/m]"),
        "env.waves.K_N": NONNEG("first-order yaw load gain [N m/m]"),
        "env.waves.C_X": NONNEG("mean drift coefficient C_X"),
        "env.waves.C_Y": NONNEG("mean drift coefficient C_Y"),
        "env.waves.C_N": NONNEG("mean drift coefficient C_N"),
        "env.waves.L": POS("ship length in the drift loads [m]"),
        "env.waves.rho_w": POS("water density [kg/m^3]"),
        "env.wind.enabled": Spec("bool", "NORSOK wind loads on the ship and the UAV"),
        "env.wind.u10_mps": NONNEG("mean wind speed at 10 m, U10 [m/s]"),
        "env.wind.direction_deg": F("direction the wind comes from [deg, from x, counter-clockwise]"),
        "env.wind.n_components": I("number of gust components", 0, 100000),
        "env.wind.f_min_hz": POS("lowest gust frequency [Hz]"),
        "env.wind.f_max_hz": POS("highest gust frequency [Hz]"),
        "env.wind.A_F": POS("frontal projected area of the ship [m^2]"),
        "env.wind.A_L": POS("lateral projected area of the ship [m^2]"),
        "env.wind.L": POS("ship length in the wind yaw moment [m]"),
        "env.wind.c_x": NONNEG("wind coefficient c_x (C_X = -c_x cos g)"),
        "env.wind.c_y": NONNEG("wind coefficient c_y (C_Y = c_y sin g)"),
        "env.wind.c_n": NONNEG("wind coefficient c_n (C_N = c_n sin 2g)"),
        "env.wind.rho_a": POS("air density [kg/m^3]"),
        "env.wind.z_ref": POS("height of the ship's wind [m]"),
    },
    "guidance": {
        **SHARED,
        "usv.mode": S("reference of the ship", ("waypoints", "yaw_rate_profile")),
        "usv.waypoints_x": A("waypoint x coordinates W_i [m]", 2),
        "usv.waypoints_y": A("waypoint y coordinates W_i [m]", 2),
        "usv.u_d": POS("desired LVS surge speed u_sl [m/s]"),
        "usv.lookahead_m": POS("look-ahead l_i of the lateral-acceleration law, eq (11) [m]"),
        "usv.substeps": I("LVS integration sub-steps per control period", 1, 1000),
        "usv.profile_t_end": A("end times of the yaw-rate profile segments, eq (59) [s]", 1, 0.0),
        "usv.profile_r0": A("yaw rate r0 of each segment [rad/s]", 1),
        "usv.profile_tau": A("growth time constant of each segment, 0 = constant [s]", 1, 0.0),
        "usv.profile_start": A("LVS start [x m, y m, psi deg] for the profile (usv.start = fixed)", 3),
        "usv.start": S("from_ship: the LVS starts start_ahead_m ahead of the ship's initial state at its speed "
                       "and ramps up (a clean start); fixed: at W_1 (or profile_start) at u_d",
                       ("from_ship", "fixed")),
        "usv.start_ahead_m": POS("distance the LVS starts ahead of the ship (from_ship); at least the "
                                 "controller's delta [m]"),
        "usv.accel_mps2": POS("rate at which the LVS speed ramps from the ship's to u_d (from_ship) [m/s^2]"),
        "usv.yaw_accel_max_rad_s2": POS("bound on the LVS's yaw acceleration |d r_sl/dt| (from_ship) [rad/s^2]"),
        "usv.decel_mps2": POS("rate at which the LVS slows down to stop at the last waypoint (from_ship) [m/s^2]"),
        "uav.w_start_s_m": NONNEG("W_start: arc length along the ship path where the UAV separates [m]"),
        "uav.w_end_s_m": NONNEG("W_end: arc length along the ship path where the UAV is back [m]"),
        "uav.l_a_m": POS("L_a: distance of the target area from the ship path [m]"),
        "uav.w_set_m": POS("W_set: length of the target area [m]"),
        "uav.r_turn_m": POS("r_turn: radius of the detour's corners [m]"),
        "uav.z_set_m": POS("z_set: flight altitude, eq (14) [m]"),
        "uav.climb_rate_mps": POS("z_dot_set: climb rate of the altitude reference [m/s]"),
        "uav.side": S("side of the ship path the target area lies on", ("left", "right")),
        "uav.offset_m": A("[along-track, cross-track] offset of the UAV reference from the LVS [m]", 2),
        "uav.rendezvous_radius_m": POS("rendezvous ends when the UAV is this close to its accompany reference [m]"),
        "uav.accel_mps2": POS("the LVA's acceleration: its detour speed ramp, its climb's start and end, its blends [m/s^2]"),
        "uav.yaw_accel_max_rad_s2": POS("bound on the LVA heading's acceleration |d r_al/dt| [rad/s^2]"),
        "uav.smoothing_s": NONNEG("time constant of the LVA's reference smoother (0: none) [s]"),
    },
    "usv_controller": {
        **SHARED,
        "k_ue": POS("position-loop gain k_ue of eq (18)"),
        "k_re": POS("heading-loop gain k_re of eq (32)"),
        "delta": NONNEG("distance delta kept behind the LVS, eq (18) [m]"),
        "eps_u": POS("DSC filter time constant eps_u, eq (19) [s]"),
        "eps_r": POS("DSC filter time constant eps_r, eq (33) [s]"),
        "cos_min": Spec("float", "lower bound on cos(psi_se) in eq (18)", 0.0, 1.0, True, False),
        "diagnostics_period_s": POS("sim-time period of the controller's estimates on /diagnostics [s]"),
        "sway_filter_s": NONNEG("time constant of the low-pass on the sway v in omega (eq 17) and the "
                                "line-of-sight rate (eq 32) [s], 0 = none"),
        "adaptation": ADAPTATION,
        "k_lambda_rate": POS("k_lambda_zeta of eq (28)"),
        "k_lambda_leak": NONNEG("k_lambda^zeta of eq (28)"),
        "k_gamma_rate": POS("k_Gamma_zeta of eq (28)"),
        "k_gamma_leak": NONNEG("k_Gamma^zeta of eq (28)"),
        **_loop_gains("u"), **_loop_gains("r"),
        "fls_u_centres": A("FLS centres mu_l for the surge input u [m/s]", 2),
        "fls_u_width": POS("FLS width sigma for u [m/s]"),
        "fls_r_centres": A("FLS centres mu_l for the yaw-rate input r [rad/s]", 2),
        "fls_r_width": POS("FLS width sigma for r [rad/s]"),
        "tau_u_max": POS("actuator limit on |tau_u| [N]"),
        "tau_r_max": POS("actuator limit on |tau_r| [N m]"),
    },
    "uav_controller": {
        **SHARED,
        "adaptation": ADAPTATION,
        "diagnostics_period_s": POS("sim-time period of the controller's estimates on /diagnostics [s]"),
        "k_lambda_rate": POS("k_lambda_zeta = k_lambda_sigma of eq (28)/(42)"),
        "k_lambda_leak": NONNEG("k_lambda^zeta of eq (28)/(42)"),
        "k_gamma_rate": POS("k_Gamma_zeta of eq (28)/(42)"),
        "k_gamma_leak": NONNEG("k_Gamma^zeta of eq (28)/(42)"),
        **{k: v for ch in ("x", "y", "z", "psi", "phi", "theta") for k, v in {
            **_loop_gains(ch),
            f"k_{ch}e": POS(f"virtual-control gain k_{ch}e of eq (18)/(32)"),
            f"eps_{ch}": POS(f"DSC filter time constant eps_{ch} of eq (19)/(33) [s]"),
            f"fls_{ch}_centres": A(f"FLS centres for the {ch} channel's rate", 2),
            f"fls_{ch}_width": POS(f"FLS width for the {ch} channel's rate"),
        }.items()},
        "m": POS("UAV mass used in eq (29) [kg]"),
        "g": POS("gravitational acceleration used in eq (29) [m/s^2]"),
        "max_tilt_deg": Spec("float", "largest tilt of the thrust from vertical [deg]", 0.0, 89.0, True),
        "F_min": NONNEG("lower thrust bound [N]"),
        "F_max": POS("upper thrust bound [N]"),
        "tau_phi_max": POS("bound on |tau_phi| (roll moment over the arm d) [N]"),
        "tau_theta_max": POS("bound on |tau_theta| (pitch moment over the arm d) [N]"),
        "tau_psi_max": POS("bound on |tau_psi| (yaw moment) [N m]"),
        "psi_los_distance_m": NONNEG("beyond this distance to the LVA the heading reference is the line of sight psi_ad (eq 15), closer the LVA heading [m]"),
    },
    "quantizer_channel": {
        **SHARED,
        **_link_channel("tau_u", "N"), **_link_channel("tau_r", "N m"),
        **_link_channel("f_f", "N"), **_link_channel("tau_phi", "N m"),
        **_link_channel("tau_theta", "N m"), **_link_channel("tau_psi", "N m"),
        "diagnostics_period_s": POS("sim-time period of the link statistics on /diagnostics [s]"),
        **{f"{v}.faults.{k}": spec for v in ("usv", "uav") for k, spec in {
            "loss_probability": Spec("float", f"probability that a {v} command packet is lost", 0.0, 1.0, False, True),
            "delay_steps": I(f"fixed delay of the {v} link [control steps]", 0, 1000),
            "delay_jitter_steps": I(f"random extra delay of the {v} link, uniform 0..N [control steps]", 0, 1000),
            "outage_start_s": Spec("float_array", f"starts of the {v} link's outage windows [s]", 0.0, INF),
            "outage_end_s": Spec("float_array", f"ends of the {v} link's outage windows [s]", 0.0, INF),
        }.items()},
    },
    "recorder": {
        **SHARED,
        "bag_path": S("directory of the rosbag2 MCAP bag to write (must not exist)"),
        "idle_drain_s": POS("on shutdown, keep taking messages until none came for this long [s]"),
    },
    "foxglove_bridge": {
        **SHARED,
        "enabled": Spec("bool", "serve the run live to Foxglove (run.sh --viz)"),
        "host": S("address the Foxglove WebSocket server listens on (127.0.0.1: this machine only)"),
        "port": I("port of the Foxglove WebSocket server (0: any free port)", 0, 65535),
        "backlog": I("messages queued per viewer before its oldest is dropped", 1, 1_000_000),
    },
}


def check_value(node: str, name: str, value, spec: Spec, source: str = ""):
    """Return the value converted to its kind, or raise ConfigError naming it."""
    where = f"{source}: " if source else ""
    label = f"{where}{node}.{name}"

    def bad(why=""):
        return ConfigError(f"{label} = {value!r} is not allowed{why}: must be {spec.allowed()} ({spec.description})")

    def num(v):
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            raise bad(" (not a number)")
        v = float(v)
        if not math.isfinite(v):
            raise bad(" (not finite)")
        lo_ok = v > spec.lo if spec.open_lo else v >= spec.lo
        hi_ok = v < spec.hi if spec.open_hi else v <= spec.hi
        if not (lo_ok and hi_ok):
            raise bad()
        return v

    k = spec.kind
    if k == "float":
        return num(value)
    if k == "int":
        v = num(value)
        if v != int(v):
            raise bad(" (not an integer)")
        return int(v)
    if k == "bool":
        if not isinstance(value, bool):
            raise bad()
        return value
    if k == "str":
        if not isinstance(value, str) or (spec.choices and value not in spec.choices):
            raise bad()
        return value
    if k == "str_array":
        if not isinstance(value, (list, tuple)) or not all(isinstance(v, str) for v in value):
            raise bad()
        return list(value)
    if k == "float_array":
        if not isinstance(value, (list, tuple)) or len(value) < spec.min_len:
            raise bad(f" (need at least {spec.min_len} values)")
        return [num(v) for v in value]
    raise AssertionError(k)


def validate_node(node: str, params: dict, source: str = "") -> dict:
    """Validate and convert all parameters of one node; unknown or missing keys are errors."""
    schema = SCHEMA.get(node)
    if schema is None:
        raise ConfigError(f"{source}: unknown node {node!r} (known: {', '.join(SCHEMA)})")
    for key in params:
        if key not in schema and key != "use_sim_time":
            raise ConfigError(f"{source}: unknown parameter {node}.{key}")
    out = {}
    for key, spec in schema.items():
        if key not in params:
            raise ConfigError(f"{source}: missing parameter {node}.{key} ({spec.description})")
        out[key] = check_value(node, key, params[key], spec, source)
    cross_checks(node, out, source)
    return out


def cross_checks(node: str, p: dict, source: str = "") -> None:
    """Constraints between parameters."""
    def fail(msg):
        raise ConfigError(f"{source}: {node}.{msg}")

    if node == "guidance" and p["usv.mode"] == "waypoints":
        nx, ny = len(p["usv.waypoints_x"]), len(p["usv.waypoints_y"])
        if nx != ny:
            fail(f"usv.waypoints_y has {ny} values and usv.waypoints_x {nx}: they must have the same length "
                 "(one x and one y per waypoint)")
        pts = list(zip(p["usv.waypoints_x"], p["usv.waypoints_y"]))
        for i, (a, b) in enumerate(zip(pts, pts[1:])):
            if a == b:
                fail(f"usv.waypoints_x/y: W_{i + 1} and W_{i + 2} are both ({a[0]:g}, {a[1]:g}): consecutive "
                     "waypoints must differ")
    if node == "guidance" and p["usv.mode"] == "yaw_rate_profile":
        n = len(p["usv.profile_t_end"])
        if len(p["usv.profile_r0"]) != n or len(p["usv.profile_tau"]) != n:
            fail("usv.profile_t_end, usv.profile_r0 and usv.profile_tau must have the same length")
        if any(b <= a for a, b in zip(p["usv.profile_t_end"], p["usv.profile_t_end"][1:])):
            fail("usv.profile_t_end must be increasing")
    if node in ("usv_controller", "uav_controller"):
        for ch in (("u", "r") if node == "usv_controller" else ("x", "y", "z", "psi", "phi", "theta")):
            lo_hi = p[f"gamma_range_{ch}"]
            if len(lo_hi) != 2 or not lo_hi[0] <= 1.0 <= lo_hi[1]:
                fail(f"gamma_range_{ch} = {lo_hi} must be two multiples [low, high] with low <= 1 <= high "
                     f"(hat-Gamma(0) inside its projection)")
            if p[f"lambda0_{ch}"] > p[f"lambda_max_{ch}"]:
                fail(f"lambda0_{ch} must not exceed lambda_max_{ch}")
    if node == "guidance" and p["uav_enabled"] and p["usv.mode"] != "waypoints":
        fail("uav_enabled needs usv.mode = waypoints (the separation lies on a waypoint leg)")
    if node == "quantizer_channel":
        for v in ("usv", "uav"):
            a, b = p[f"{v}.faults.outage_start_s"], p[f"{v}.faults.outage_end_s"]
            if len(a) != len(b) or any(e <= s_ for s_, e in zip(a, b)):
                fail(f"{v}.faults.outage_start_s/outage_end_s must pair up, each end after its start")
    if node == "uav_controller":
        if p["F_min"] >= p["F_max"]:
            fail("F_min must be below F_max")
    if node == "plant" and p["internal_step_s"] > p["control_period_s"]:
        fail("internal_step_s must not exceed control_period_s")


def prefixed(params: dict, prefix: str) -> dict:
    """The parameters under ``prefix`` (e.g. "usv."), without it: one node's sub-block."""
    return {k[len(prefix):]: v for k, v in params.items() if k.startswith(prefix)}


# ---------------------------------------------------------------- files

def config_dir() -> Path:
    """Where `config/` is: $USVUAV_CONFIG_DIR, the ament index share, or the source tree."""
    env = os.environ.get("USVUAV_CONFIG_DIR")
    if env:
        return Path(env)
    try:
        from ament_index_python.packages import get_package_share_directory
        p = Path(get_package_share_directory("usvuav_msgs_py")) / "config"
        if (p / "defaults.yaml").is_file():
            return p
    except Exception:  # not on an ament index: fall back to the source tree
        pass
    here = Path(__file__).resolve()
    for parent in here.parents:
        if (parent / "config" / "defaults.yaml").is_file():
            return parent / "config"
    raise ConfigError("cannot find config/defaults.yaml: set USVUAV_CONFIG_DIR")


def flatten(d: dict, prefix: str = "") -> dict:
    """A nested mapping as dotted keys: {"a": {"b": 1}} -> {"a.b": 1}."""
    out = {}
    for k, v in d.items():
        key = f"{prefix}{k}"
        if isinstance(v, dict):
            out.update(flatten(v, key + "."))
        else:
            out[key] = v
    return out


# libyaml's parser when PyYAML has it (the pinned wheel does): the same data for every shipped file,
# 7 times faster on defaults.yaml (2.2 against 16.7 ms), read by every node and every run of a
# campaign. A file it refuses is parsed again by PyYAML's own parser: what that one reads is
# returned (a file the pure-Python parser accepts is never refused), and where it refuses too its
# messages say more at the same line and column ("found undefined alias 'x'" where libyaml says
# "found undefined alias").
_FAST_LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


def _load_yaml(text: str):
    try:
        return yaml.load(text, Loader=_FAST_LOADER)
    except yaml.YAMLError as fast_error:
        if _FAST_LOADER is yaml.SafeLoader:
            raise
        try:
            return yaml.load(text, Loader=yaml.SafeLoader)
        except yaml.YAMLError:
            raise
        except Exception:  # e.g. RecursionError on a file nested a thousand levels deep
            raise fast_error from None


def read_yaml_mapping(path: Path, kind: str, top: str = "a mapping") -> dict:
    """The mapping a YAML file holds; raises ConfigError when the ``kind`` file is missing,
    is not YAML, or its top level is not ``top``."""
    path = Path(path)
    if not path.is_file():
        raise ConfigError(f"{kind} file not found: {path}")
    try:
        data = _load_yaml(path.read_text()) or {}
    except yaml.YAMLError as e:
        mark = getattr(e, "problem_mark", None)
        at = f" at line {mark.line + 1}, column {mark.column + 1}" if mark is not None else ""
        what = getattr(e, "problem", None) or str(e).splitlines()[0]
        raise ConfigError(f"{path}: not valid YAML{at}: {what} (the file must be a YAML mapping)") from None
    if not isinstance(data, dict):
        raise ConfigError(f"{path}: top level must be {top}")
    return data


def read_params_file(path: Path) -> tuple[dict, dict]:
    """Read a ROS 2 params YAML: returns ({node: {param: value}}, shared `/**` params)."""
    path = Path(path)
    data = read_yaml_mapping(path, "scenario", "a mapping of node names")
    layer = {}
    for node, body in data.items():
        if node == "scenario":
            continue  # metadata block (name, description)
        if not isinstance(body, dict) or set(body) != {"ros__parameters"}:
            raise ConfigError(f"{path}: {node} must hold exactly one key, ros__parameters")
        layer[node] = body["ros__parameters"] or {}
    return _check_layer(str(path), layer)


def _check_layer(src: str, layer: dict) -> tuple[dict, dict]:
    """Split {node: params, "/**": shared} into (nodes, shared), flattened and checked for unknown names."""
    nodes, shared = {}, {}
    for node, params in layer.items():
        params = flatten(params or {})
        if node == "/**":
            for key in params:
                if key not in SHARED:
                    raise ConfigError(f"{src}: unknown shared parameter /**.{key} (known: {', '.join(SHARED)})")
            shared.update(params)
            continue
        if node not in SCHEMA:
            raise ConfigError(f"{src}: unknown node {node!r} (known: {', '.join(SCHEMA)})")
        for key in params:
            if key not in SCHEMA[node]:
                raise ConfigError(f"{src}: unknown parameter {node}.{key}")
        nodes[node] = params
    return nodes, shared


def scenario_path(name_or_file: str) -> Path:
    p = Path(name_or_file)
    if p.suffix in (".yaml", ".yml") or "/" in name_or_file:
        return p
    return config_dir() / "scenarios" / f"{name_or_file}.yaml"


def load_config(scenario: str | None = None, overrides: dict | None = None, extra_files=(),
                checks: dict | None = None) -> dict:
    """Defaults, then the scenario file, then each of `extra_files` (e.g. a scheme preset),
    then `overrides` ({node: {k: v}} or {"/**": {...}}).

    ``checks``: {node: f(params)} of the packages that own a rule over a node's parameters (e.g. the
    guidance's: does the separation window fit the path); f raises ValueError naming the parameter,
    reported as a ConfigError naming the file that set that node.
    Returns {node: validated params} for every node of the schema.
    """
    defaults_file = config_dir() / "defaults.yaml"
    nodes, shared = read_params_file(defaults_file)
    merged = {n: dict(shared, **nodes.get(n, {})) for n in SCHEMA}
    sources = {n: str(defaults_file) for n in SCHEMA}
    layers = []
    if scenario:
        sp = scenario_path(scenario)
        layers.append((str(sp), *read_params_file(sp)))
    for f in extra_files:
        layers.append((str(f), *read_params_file(Path(f))))
    if overrides:
        layers.append(("overrides", *_check_layer("overrides", overrides)))
    for src, lnodes, lshared in layers:
        for n in SCHEMA:
            for k, v in lshared.items():
                if k in SCHEMA[n]:
                    merged[n][k] = v
                    sources[n] = src
            if n in lnodes:
                merged[n].update(lnodes[n])
                sources[n] = src
    out = {n: validate_node(n, merged[n], sources[n]) for n in SCHEMA}
    cross_node_checks(out, sources)
    for node, check in (checks or {}).items():
        try:
            check(out[node])
        except ValueError as e:
            raise ConfigError(f"{sources[node]}: {node}.{e}") from None
    if out["plant"]["max_steps"] == 0:
        out["plant"]["max_steps"] = max_steps_from_reference(out)
    return out


def max_steps_from_reference(cfg: dict) -> int:
    """plant.max_steps = 0: 3 x the reference's duration + 60 s over the control period, the duration
    being the path length / u_d (plus the clean start's ramps) or the yaw-rate profile's length."""
    g, dt = cfg["guidance"], cfg["plant"]["control_period_s"]
    if g["usv.mode"] == "waypoints":
        xs, ys = g["usv.waypoints_x"], g["usv.waypoints_y"]
        length = sum(math.hypot(x1 - x0, y1 - y0) for x0, y0, x1, y1 in zip(xs, ys, xs[1:], ys[1:]))
        ramps = g["usv.u_d"] / g["usv.accel_mps2"] + g["usv.u_d"] / g["usv.decel_mps2"]
        duration = length / g["usv.u_d"] + (ramps if g["usv.start"] == "from_ship" else 0.0)
    else:
        duration = g["usv.profile_t_end"][-1]
    return int(math.ceil((3.0 * duration + 60.0) / dt))  # (+ 60 s: sharp turns on a short path take longer)


def cross_node_checks(cfg: dict, sources: dict) -> None:
    """Constraints between the parameters of different nodes."""
    g, c = cfg["guidance"], cfg["usv_controller"]
    if g["usv.start"] == "from_ship" and g["usv.start_ahead_m"] < c["delta"]:
        raise ConfigError(f"{sources['guidance']}: guidance.usv.start_ahead_m = {g['usv.start_ahead_m']:g} is not "
                          f"allowed: must be at least usv_controller.delta = {c['delta']:g} (the LVS starts that far "
                          f"ahead of the ship, so z_se(0) >= delta and eq (18) asks for no reversal)")


def scenario_name(scenario: str | None) -> str:
    if not scenario:
        return "default"
    return Path(scenario).stem


def params_text(cfg: dict, namespace: str = "") -> str:
    """Validated config as the text of a ROS 2 params file (one section per node, keyed by the
    node's fully qualified name when the system runs under a namespace)."""
    ns = namespace.rstrip("/")
    data = {(f"{ns}/{n}" if ns else n): {"ros__parameters": dict(p)} for n, p in cfg.items()}
    return yaml.safe_dump(data, sort_keys=False, default_flow_style=None)


def write_params_file(cfg: dict, path: Path, namespace: str = "") -> None:
    """Write :func:`params_text` of ``cfg`` to ``path``."""
    Path(path).write_text(params_text(cfg, namespace))


def scenario_meta(scenario: str | None) -> dict:
    """The `scenario:` block of a scenario file (description, schemes, ...)."""
    if not scenario:
        return {}
    path = scenario_path(scenario)
    if not path.is_file():
        raise ConfigError(f"scenario file not found: {path}")
    meta = read_yaml_mapping(path, "scenario", "a mapping of node names").get("scenario") or {}
    if not isinstance(meta, dict):
        raise ConfigError(f"{path}: scenario must be a mapping (description, schemes)")
    unknown = set(meta) - {"description", "schemes"}
    if unknown:
        raise ConfigError(f"{path}: unknown key(s) in scenario: {sorted(unknown)} (known: description, schemes)")
    return meta


SCHEMES = ("proposed", "static_trigger", "adaptive_fuzzy")


def scheme_file(name: str) -> Path:
    if name not in SCHEMES:
        raise ConfigError(f"unknown scheme {name!r}: must be one of {', '.join(SCHEMES)}")
    return config_dir() / "schemes" / f"{name}.yaml"


def scheme_of(cfg: dict) -> str:
    """Which comparison scheme of Table 1 a configuration's ship link is."""
    q = cfg["quantizer_channel"]
    modes = {q["tau_u.mode"], q["tau_r.mode"]}
    by_mode = {"hysteresis": "proposed", "static_trigger": "static_trigger", "pass_through": "adaptive_fuzzy"}
    return by_mode[modes.pop()] if len(modes) == 1 else "mixed"
