"""The base schema of every node: the parameters that are the node's own, whatever law, link or
path it runs (each of those owns its parameters beside its code, found through the registry:
``SELECTORS``). Values live in config/*.yaml; params.py merges and validates them."""

from __future__ import annotations

from dataclasses import dataclass

from .registry import AIRCRAFT_CONTROLLER, LINK, PATH, SHIP_CONTROLLER
from .spec import INF, NONNEG, POS, A, F, I, S, Spec

SHARED = {
    "control_period_s": Spec("float", "control (sample) period dt [s]", 0.0, 10.0, open_lo=True),
    "seed": I("seed of the run's one random generator", 0, 2**31 - 1),
    "uav_enabled": Spec("bool", "the UAV takes part (Section 5.1 mission)"),
    "free_run": Spec(
        "bool",
        "off the lock-step: the plant (or an external vehicle) runs at its own pace and owns /clock, the "
        "other nodes act on ticks of control_period_s in its time from the freshest message (run.sh "
        "--free-run sets it; docs/free-run.md)",
    ),
}
USV_CHANNELS = ("tau_u", "tau_r")  # the ship's inputs, in message order
UAV_CHANNELS = ("f_f", "tau_phi", "tau_theta", "tau_psi")  # the drone's
LINK_CHANNELS = USV_CHANNELS + UAV_CHANNELS


SCHEMA = {
    "plant": {
        **SHARED,
        "internal_step_s": POS("RK4 internal integration step [s]"),
        "command_timeout_s": POS("wall time to wait for a step's command before it counts as lost [s]"),
        "diagnostics_period_s": POS(
            "sim-time period of the plant's step, losses and path progress on "
            "/diagnostics (the run's progress line follows them) [s]"
        ),
        "startup_timeout_s": POS("wall time to wait for the other nodes before giving up [s]"),
        "startup_settle_s": NONNEG("wall time to let discovery settle once every node is seen [s]"),
        "wait_for_nodes": Spec("str_array", "node names the plant waits for before step 0"),
        "max_steps": I(
            "hard cap on the number of steps; 0 = from the reference: (3 x its duration "
            "(path length / u_d, or the profile's length) + 60 s) / control_period_s, derived "
            "at load (a plant started alone with 0 has no cap; its stall watchdog still "
            "stops a run that cannot finish)",
            0,
            10**9,
        ),
        "stall_timeout_s": POS(
            "sim time without progress of the LVS, or without the ship coming nearer "
            "it while farther than stall_distance_m, after which the run stops [s]"
        ),
        "stall_min_progress_m": POS("what counts as progress for the stall watchdog [m]"),
        "stall_distance_m": POS("ship-LVS distance beyond which the ship must keep closing in [m]"),
        "realtime_rate": NONNEG(
            "0: lock-step as fast as the nodes allow; R > 0: sim time paced at R x wall time (the free run's "
            "clock: R > 0 required)"
        ),
        "pace.state_rate_hz": POS(
            "free run: the plant's integration step, and the rate of its pose, twist and /clock, per "
            "second of sim time [Hz]: a whole multiple of 1 / control_period_s"
        ),
        "pace.max_lag_s": POS(
            "free run: a plant this far behind its wall-clock schedule (paused, or a machine too slow for "
            "the rate) drops the lost time instead of racing to catch up, and counts it [s of wall time]"
        ),
        "command_ages": Spec(
            "bool",
            "wait each step for the link's command ages (usv/cmd_age, uav/cmd_age): set at "
            "load to whether any quantizer_channel.*.faults is on (a link without faults "
            "publishes none)",
        ),
        "command_policy.usv.max_age_s": POS(
            "a ship command value older than this is replaced by the ship's safe "
            "command (tau_r = 0, tau_u ramped to 0) [s]"
        ),
        "command_policy.usv.thrust_ramp_s": POS(
            "the ship's safe thrust: tau_u from its last fresh value to 0 over this long [s]"
        ),
        "command_policy.uav.max_age_s": POS(
            "a drone command value older than this hands the rotors to its levelling law [s]"
        ),
        "command_policy.uav.hold.after_s": POS(
            "a drone command this old turns the levelling law into a position hold where the drone is [s]"
        ),
        "command_policy.uav.hold.return_after_s": POS(
            "a drone command this old turns the hold into a return to above the ship, at the altitude held [s]"
        ),
        "command_policy.uav.hold.position_gain": POS("hold: v_des = v_target + k_p e, k_p [1/s]"),
        "command_policy.uav.hold.velocity_gain": POS("hold: a_des = k_v (v_des - v), k_v [1/s]"),
        "command_policy.uav.hold.altitude_gain": POS("hold: climb rate k_z (z_hold - z), k_z [1/s]"),
        "command_policy.uav.hold.max_speed_m_s": POS("hold: the bound on |v_des - v_target| [m/s]"),
        "command_policy.uav.hold.max_tilt_deg": Spec("float", "hold: the tilt bound [deg]", 0.0, 60.0, True),
        "command_policy.uav.level_omega": POS("levelling law: attitude loop natural frequency w [rad/s]"),
        "command_policy.uav.level_zeta": POS("levelling law: attitude loop damping ratio zeta"),
        "command_policy.uav.climb_damping": NONNEG(
            "levelling law: hover thrust m (g - k v_z) / (cos phi cos theta), k [1/s]"
        ),
        "command_policy.uav.yaw_damping": NONNEG("levelling law: tau_psi = -I_zz k r, k [1/s]"),
        "command_policy.uav.F_max": POS(
            "the drone's thrust limit, for its levelling law [N]: set at load to uav_controller.F_max"
        ),
        "command_policy.uav.tau_rp_max": POS(
            "the drone's roll and pitch moment limit, for its levelling law [N]: set "
            "at load to uav_controller.tau_phi_max / tau_theta_max (the smaller)"
        ),
        "command_policy.uav.tau_psi_max": POS(
            "the drone's yaw moment limit, for its levelling law [N m]: set at load to uav_controller.tau_psi_max"
        ),
        "usv.initial_state": A("ship initial state [x m, y m, psi deg, u m/s, v m/s, r deg/s]", 6),
        "usv.m_u": POS("surge mass m_u [kg]"),
        "usv.m_v": POS("sway mass m_v [kg]"),
        "usv.m_r": POS("yaw inertia m_r [kg m^2]"),
        "usv.d_u1": NONNEG("linear surge damping d_u1 [kg/s]"),
        "usv.d_v1": NONNEG("linear sway damping d_v1 [kg/s]"),
        "usv.d_r1": NONNEG("linear yaw damping d_r1 [kg m^2/s]"),
        "usv.d_u2_ratio": NONNEG("d_u2 / d_u1"),
        "usv.d_u3_ratio": NONNEG("d_u3 / d_u1"),
        "usv.d_v2_ratio": NONNEG("d_v2 / d_v1"),
        "usv.d_v3_ratio": NONNEG("d_v3 / d_v1"),
        "usv.d_r2_ratio": NONNEG("d_r2 / d_r1"),
        "usv.d_r3_ratio": NONNEG("d_r3 / d_r1"),
        "t_settle_s": NONNEG("metrics.json's settled blocks cover t >= t_settle_s (after the start-up) [s]"),
        "usv.completion_radius_m": POS(
            "the path counts as completed when the ship ends this close to the last point [m]"
        ),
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
        "usv.mode": S(
            "the ship's reference: a registered path (entry-point group usvuav.path: waypoints, "
            "yaw_rate_profile); its own parameters, under usv., are validated with it"
        ),
        "usv.u_d": POS("desired LVS surge speed u_sl [m/s]"),
        "usv.substeps": I("LVS integration sub-steps per control period", 1, 1000),
        "usv.start": S(
            "from_ship: the LVS starts start_ahead_m ahead of the ship's initial state at its speed "
            "and ramps up (a clean start); fixed: at W_1 (or profile_start) at u_d",
            ("from_ship", "fixed"),
        ),
        "usv.start_ahead_m": POS(
            "distance the LVS starts ahead of the ship (from_ship); at least the controller's delta [m]"
        ),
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
        "uav.accel_mps2": POS(
            "the LVA's acceleration: its detour speed ramp, its climb's start and end, its blends [m/s^2]"
        ),
        "uav.yaw_accel_max_rad_s2": POS("bound on the LVA heading's acceleration |d r_al/dt| [rad/s^2]"),
        "uav.smoothing_s": NONNEG("time constant of the LVA's reference smoother (0: none) [s]"),
        "uav.start_max_m": POS(
            "the farthest the UAV may start from its accompany point beside the ship's start; "
            "farther is refused before start [m]"
        ),
    },
    "usv_controller": {
        **SHARED,
        "law": S(
            "the ship's control law: a registered ship controller (entry-point group "
            "usvuav.ship_controller); its own parameters are validated with it"
        ),
        "diagnostics_period_s": POS("sim-time period of the controller's estimates on /diagnostics [s]"),
        "delta": NONNEG("distance delta kept behind the LVS, eq (18) [m] (every ship law keeps it)"),
        # the vessel's actuator limits (docs/equations.md, "Actuator limits"): the same for every law
        "tau_u_max": POS("actuator limit on |tau_u| [N]"),
        "tau_r_max": POS("actuator limit on |tau_r| [N m]"),
        "applied_ages": Spec(
            "bool",
            "take each step the ages of the commands the ship applied (usv/cmd_age, from the step before) "
            "and hold the law's adaptation while one is older than applied_max_age_s: set at load to "
            "whether any quantizer_channel.*.faults is on (a link without faults publishes no ages)",
        ),
        "failsafe.max_state_age_s": POS(
            "free run: a state older than this (clock time), or none for this long over the rate (wall "
            "time), engages the controller's failsafe: tau_u = tau_r = 0 (ERROR on /diagnostics) until a fresh one comes [s]"
        ),
        "applied_max_age_s": POS(
            "an applied command older than this holds the law's adaptation (its estimates, its "
            "integrators) [s]: set at load to plant.command_policy.usv.max_age_s, the age past which "
            "the ship applies its safe command"
        ),
    },
    "uav_controller": {
        **SHARED,
        "law": S(
            "the drone's control law: a registered aircraft controller (entry-point group "
            "usvuav.aircraft_controller); its own parameters are validated with it"
        ),
        "diagnostics_period_s": POS("sim-time period of the controller's estimates on /diagnostics [s]"),
        "failsafe.max_state_age_s": POS(
            "free run: a state older than this (clock time), or none for this long over the rate (wall "
            "time), engages the controller's failsafe: no setpoints, the drone's own hold takes over (ERROR on /diagnostics) until a fresh one comes [s]"
        ),
        "applied_ages": Spec(
            "bool",
            "take each step the ages of the commands the drone applied (uav/cmd_age, from the step before) "
            "and hold the law's adaptation while one is older than applied_max_age_s: set at load to "
            "whether any quantizer_channel.*.faults is on (a link without faults publishes no ages)",
        ),
        "applied_max_age_s": POS(
            "an applied command older than this holds the law's adaptation (its estimates, its "
            "integrators) [s]: set at load to plant.command_policy.uav.max_age_s, the age past which "
            "the drone flies on its own safe command"
        ),
        "psi_los_distance_m": NONNEG(
            "beyond this distance to the LVA the heading reference is the line of sight "
            "psi_ad (eq 15), closer the LVA heading [m]"
        ),
        # the nominal vehicle and its limits: the same for every law
        "predictor.enabled": Spec(
            "bool",
            "carry the state over the link's known delay before the law sees it "
            "(usvuav_control.laws.predictor; the same for every law)",
        ),
        "predictor.delay_steps": I(
            "the delay the predictor carries the state over [steps]: set at load to "
            "quantizer_channel.uav.faults.delay_steps when predictor.enabled, else 0",
            0,
            1000,
        ),
        "predictor.I_rp_over_d": POS("the predictor's nominal roll and pitch inertia over arm length I / d [kg m]"),
        "predictor.I_zz": POS("the predictor's nominal yaw inertia [kg m^2]"),
        "m": POS("UAV mass the controller assumes (eq 29, the hover thrust) [kg]"),
        "g": POS("gravitational acceleration the controller assumes [m/s^2]"),
        "max_tilt_deg": Spec("float", "largest tilt of the thrust from vertical [deg]", 0.0, 89.0, True),
        "F_min": NONNEG("lower thrust bound [N]"),
        "F_max": POS("upper thrust bound [N]"),
        "tau_phi_max": POS("bound on |tau_phi| (roll moment over the arm d) [N]"),
        "tau_theta_max": POS("bound on |tau_theta| (pitch moment over the arm d) [N]"),
        "tau_psi_max": POS("bound on |tau_psi| (yaw moment) [N m]"),
    },
    "quantizer_channel": {
        **SHARED,
        **{
            f"{ch}.mode": S(
                f"the link of {ch}: a registered link (entry-point group usvuav.link); its own "
                "parameters, under the same channel, are validated with it"
            )
            for ch in LINK_CHANNELS
        },
        "diagnostics_period_s": POS("sim-time period of the link statistics on /diagnostics [s]"),
        **{
            f"{v}.faults.{k}": spec
            for v in ("usv", "uav")
            for k, spec in {
                "loss_probability": Spec(
                    "float", f"probability that a {v} command packet is lost", 0.0, 1.0, False, True
                ),
                "delay_steps": I(f"fixed delay of the {v} link [control steps]", 0, 1000),
                "delay_jitter_steps": I(f"random extra delay of the {v} link, uniform 0..N [control steps]", 0, 1000),
                "outage_start_s": Spec("float_array", f"starts of the {v} link's outage windows [s]", 0.0, INF),
                "outage_end_s": Spec("float_array", f"ends of the {v} link's outage windows [s]", 0.0, INF),
            }.items()
        },
    },
    "recorder": {
        **SHARED,
        "bag_path": S("directory of the rosbag2 MCAP bag to write (must not exist)"),
        "idle_drain_s": POS("on shutdown, keep taking messages until none came for this long [s]"),
        "flush_every_s": Spec(
            "float",
            "put the bag's open chunk on the disk every this much sim time, so a "
            "recorder killed mid-run loses at most that (0: 1 MiB chunks) [s]",
            0.0,
            INF,
        ),
    },
    "foxglove_bridge": {
        **SHARED,
        "enabled": Spec("bool", "serve the run live to Foxglove (run.sh --viz)"),
        "host": S("address the Foxglove WebSocket server listens on (127.0.0.1: this machine only)"),
        "port": I("port of the Foxglove WebSocket server (0: any free port)", 0, 65535),
        "backlog": I("messages queued per viewer before its oldest is dropped", 1, 1_000_000),
    },
}


@dataclass(frozen=True)
class Selector:
    """A parameter that names a registered implementation: ``key`` in its node, the entry-point
    ``group`` the name is looked up in, and the ``prefix`` the implementation's own parameters
    take in the node (``PARAMS`` of the implementation, keys relative to it)."""

    key: str
    group: str
    prefix: str = ""


SELECTORS = {
    "guidance": (Selector("usv.mode", PATH, "usv."),),
    "usv_controller": (Selector("law", SHIP_CONTROLLER),),
    "uav_controller": (Selector("law", AIRCRAFT_CONTROLLER),),
    "quantizer_channel": tuple(Selector(f"{ch}.mode", LINK, f"{ch}.") for ch in LINK_CHANNELS),
}
