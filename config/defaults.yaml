# usvuav: every parameter of every node, as a ROS 2 params file.
# Scenarios in scenarios/ override parts of it; run.sh merges, validates and
# hands the merged file to each node with --params-file.
# Angles are in degrees here (the edges), radians inside the code.
# Each choice the paper leaves open is explained in docs/equations.md.

/**:
  ros__parameters:
    control_period_s: 0.1      # Section 5: 0.1 s sampling
    seed: 1                    # the run's one random generator
    uav_enabled: false         # the scenarios with the drone set it true
    free_run: false            # run.sh --free-run: the plant runs at its own pace (docs/free-run.md)

plant:
  ros__parameters:
    internal_step_s: 0.02      # RK4 step inside a control period
    command_timeout_s: 5.0     # wall time before a step's command counts as lost
    diagnostics_period_s: 1.0  # sim time between the plant's /diagnostics (step, losses, path progress)
    startup_timeout_s: 60.0
    startup_settle_s: 0.5
    wait_for_nodes: [guidance, usv_controller, quantizer_channel, recorder]
    max_steps: 0               # 0 = 3 x the reference's duration (path length / u_d) / dt
    stall_timeout_s: 60.0      # the stall watchdog (docs/equations.md): the run stops when the LVS has not
    stall_min_progress_m: 1.0  #   advanced this much in stall_timeout_s, or the ship, farther than
    stall_distance_m: 50.0     #   stall_distance_m from it, has not come this much nearer
    t_settle_s: 10.0           # metrics.json's "settled" block: t >= t_settle_s
    realtime_rate: 0.0         # 0 = as fast as the lock-step allows; run.sh --realtime [--rate R] sets it
    pace:                      # the free run (free_run: true)
      state_rate_hz: 20.0      # the free run's integration step, pose, twist and /clock: 20 Hz of sim time
      max_lag_s: 0.5           # a free run this far behind the wall clock drops the lost time
    command_ages: false        # set at load: true when any quantizer_channel.*.faults is on
    # the vehicles' actuator interfaces (docs/equations.md, "Commands that grow old"): a command value
    # older than max_age_s (sim time) is replaced by the vehicle's safe command
    command_policy:
      usv:
        max_age_s: 1.0         # 10 periods: beyond the delays the link is tested with (4 steps + jitter)
        thrust_ramp_s: 10.0    # tau_u ramps to 0 over this; tau_r = 0 at once (rudder amidships)
      uav:
        max_age_s: 0.5         # PX4's offboard-loss timeout is of this order
        level_omega: 4.0       # the levelling law's attitude loop [rad/s] (the paper's law's: 4 to 5)
        level_zeta: 0.9
        climb_damping: 1.0     # [1/s]
        yaw_damping: 2.0       # [1/s]
        F_max: 49.05           # the drone's actuator limits: set at load to uav_controller's [N]
        tau_rp_max: 12.26      # [N]
        tau_psi_max: 0.42      # [N m]
        hold:                  # a link down longer: hold, then return (docs/equations.md, "The drone's hold")
          after_s: 2.0         # a command this old: hold the position where the drone is
          return_after_s: 6.0  # this old: return to above the ship, at the altitude held
          position_gain: 0.3   # [1/s] v_des = v_ship + k_p e (a third of the velocity loop)
          velocity_gain: 1.0   # [1/s] a_des = k_v (v_des - v) (a quarter of level_omega)
          altitude_gain: 0.5   # [1/s] climb rate k_z (z_hold - z) (half the climb damping)
          max_speed_m_s: 8.0   # twice the ship's 4 m/s: the drone catches it up
          max_tilt_deg: 20.0
    usv:
      # Section 5.1: [x, y, psi, u, v, r] = [-10 m, 2001 m, 17.2 deg, 0, 0, 0]
      initial_state: [-10.0, 2001.0, 17.2, 0.0, 0.0, 0.0]
      # Do-Jiang-Pan monohull (reference sheet section 1)
      m_u: 1.200e+5
      m_v: 1.779e+5
      m_r: 6.360e+7
      d_u1: 2.150e+4
      d_v1: 1.470e+5
      d_r1: 8.020e+6
      d_u2_ratio: 0.2
      d_u3_ratio: 0.1
      d_v2_ratio: 0.2
      d_v3_ratio: 0.1
      d_r2_ratio: 0.2
      d_r3_ratio: 0.1
      completion_radius_m: 25.0
    uav:
      # Section 5.1: [x, y, z, phi, theta, psi] = [-5 m, 2005 m, 0 m, 0, 0, 0]
      initial_state: [-5.0, 2005.0, 0.0, 0.0, 0.0, 0.0]
      # quadrotor of the reference sheet section 2
      m: 2.0
      g: 9.81
      I_xx: 1.25
      I_yy: 1.25
      I_zz: 2.5
      k_dx: 0.01
      k_dy: 0.01
      k_dz: 0.01
      k_ax: 0.012
      k_ay: 0.012
      k_az: 0.012
      d: 0.2
      ir_omega_r: 0.0
    env:
      # Section 5: JONSWAP sea state 3, NORSOK wind 4.75 m/s from 20 deg (reference sheet section 4)
      waves:
        enabled: false         # the mission and comparison scenarios switch it on
        hs_m: 1.0
        w0_rad_s: 1.4
        gamma: 3.3
        heading_deg: 200.0     # a wind sea: travels where the wind blows to (20 + 180 deg)
        n_components: 200
        w_min_rad_s: 0.4
        w_max_rad_s: 4.0
        K_X: 4.0e+4            # load gains: sea state 3 gives RMS surge ~3 % of 3e5 N
        K_Y: 8.0e+4
        K_N: 4.0e+5
        C_X: 0.05
        C_Y: 0.2
        C_N: 0.01
        L: 70.0
        rho_w: 1025.0
      wind:
        enabled: false
        u10_mps: 4.75
        direction_deg: 20.0
        n_components: 200
        f_min_hz: 1.0e-3
        f_max_hz: 1.0
        A_F: 200.0
        A_L: 650.0
        L: 70.0
        c_x: 0.5
        c_y: 0.7
        c_n: 0.08
        rho_a: 1.224
        z_ref: 10.0

guidance:
  ros__parameters:
    usv:
      mode: waypoints          # waypoints (Section 5.1) | yaw_rate_profile (Section 5.2)
      # Section 5.1: W1 (0, 2000), W2 (1000, 2000), W3 (2200, 200), W4 (2200, 80)
      waypoints_x: [0.0, 1000.0, 2200.0, 2200.0]
      waypoints_y: [2000.0, 2000.0, 200.0, 80.0]
      u_d: 4.0                 # LVS surge speed u_sl [m/s]
      lookahead_m: 100.0       # l_i of eq (11): not given by the paper
      join_max_m: 500.0        # a clean start away from W1 joins at W1 (docs/equations.md, "Joining the path");
                               # farther than this (five look-aheads) it is refused before start
      substeps: 5
      # eq (59) as read in the reference sheet: 0.005 exp(t/300) on [0, 30], 0, -0.05
      profile_t_end: [30.0, 70.0, 170.0]
      profile_r0: [0.005, 0.0, -0.05]
      profile_tau: [300.0, 0.0, 0.0]
      profile_start: [0.0, 0.0, 0.0]
      # a clean start (docs/equations.md): the LVS starts ahead of the ship at the ship's
      # speed, ramps to u_d, and turns like a ship (its yaw acceleration bounded)
      start: from_ship
      start_ahead_m: 6.0       # >= usv_controller.delta, so z_se(0) - delta > 0: no reversal
      accel_mps2: 0.5
      yaw_accel_max_rad_s2: 0.005  # an eighth of what tau_r_max gives the ship ((3e6 - 4e5 N m) / m_r)
      decel_mps2: 0.2          # the stop at W_n over u_d / a = 20 s, six times the position loop's
                               # 1 / k_ue = 3.3 s (at 0.5 m/s^2 the ship overran the stop and reversed)
    uav:
      # Section 3.2 separation and rendezvous on the W2 -> W3 leg (s in [1000, 3163] m);
      # the paper gives no numbers: L_w = 1500 m, detour 1831 m, u_al = 4.88 m/s (eq 15)
      w_start_s_m: 1300.0
      w_end_s_m: 2800.0
      l_a_m: 200.0
      w_set_m: 1000.0
      r_turn_m: 40.0
      z_set_m: 30.0
      climb_rate_mps: 1.0
      side: left
      offset_m: [-5.0, 0.0]    # the accompany reference over the ship: delta (5 m) behind the LVS
      rendezvous_radius_m: 10.0
      accel_mps2: 0.5            # the detour's speed ramps from u_sl to eq (15)'s u_al (docs/equations.md)
      yaw_accel_max_rad_s2: 0.08   # psi_al's acceleration: half of tau_psi_max / I_zz (0.168)
      smoothing_s: 2.0           # tau of the LVA's reference smoother (docs/equations.md; 0: off)
      start_max_m: 50.0          # the UAV starts on the ship: farther from its accompany point is refused

usv_controller:
  ros__parameters:
    law: adaptive_fuzzy_dsc    # a registered ship law (docs/extending.md): adaptive_fuzzy_dsc (the paper's), los_pid
    adaptation: "on"           # on | off (the ablation: every estimate held at its initial value)
    diagnostics_period_s: 1.0  # sim time between the estimates on /diagnostics (metrics.json: adaptation)
    applied_ages: false        # set at load: whether the link has faults (and publishes the applied ages)
    applied_max_age_s: 1.0     # set at load: plant.command_policy.usv.max_age_s
    failsafe:
      max_state_age_s: 0.3     # free run: 3 periods without a fresh state -> tau_u = tau_r = 0, ERROR
    # eq (58), where they stand; the retuned ones say why in docs/equations.md ("Loops and bandwidths")
    k_ue: 0.3                  # eq (58) gives 5.1: the outer loop must be slower than the surge loop it drives
    k_re: 0.25                 # eq (58) gives 3.7: below a third of the yaw-rate loop it drives (0.88 1/s)
    k_u: 130.0
    k_r: 6.0e+5
    k_lambda_rate: 1.0         # k_lambda_zeta = k_lambda_sigma
    k_lambda_leak: 0.05        # k_lambda^zeta = k_lambda^sigma
    k_gamma_rate: 0.1          # k_Gamma_zeta = k_Gamma_sigma
    k_gamma_leak: 1.0e+3       # k_Gamma^zeta = k_Gamma^sigma
    # left free by the paper (docs/equations.md)
    delta: 5.0                 # the front of config/campaigns/delta_tradeoff.yaml
    eps_u: 0.2
    eps_r: 0.05
    cos_min: 0.2
    sway_filter_s: 5.0         # wave filtering of v in the line of sight's rate
    # hat-Gamma(0) = prior * inner_rate / k: the inner loop runs at inner_rate on the nominal ship
    prior_u: 1.200e+5          # m_u the controller assumes [kg] (the nominal ship)
    inner_rate_u: 1.0          # [1/s]: > k_ue = 0.3
    gamma_range_u: [0.5, 2.0]  # hat-Gamma_u within [0.5, 2] x hat-Gamma_u(0)
    lambda0_u: 0.0
    lambda_max_u: 100.0
    a_u: 0.7071
    w_rate_u: 100.0            # FLS weights of eq (22): gain, leakage [1/s], bound (chi units)
    w_leak_u: 0.01
    w_max_u: 1.0e+4
    prior_r: 6.360e+7          # m_r the controller assumes [kg m^2] (the nominal ship)
    inner_rate_r: 0.75         # [1/s]: + d_r1/m_r = 0.88 1/s > 3 k_re = 0.75
    gamma_range_r: [0.5, 2.0]
    lambda0_r: 0.0
    lambda_max_r: 100.0
    a_r: 0.7071
    w_rate_r: 1.0e+4
    w_leak_r: 0.01
    w_max_r: 1.0e+5
    fls_u_centres: [-8.0, -4.0, 0.0, 4.0, 8.0]
    fls_u_width: 2.0
    fls_r_centres: [-0.2, -0.1, 0.0, 0.1, 0.2]
    fls_r_width: 0.05
    # actuator limits of the vessel (docs/equations.md, "Actuator limits"): the thrust that holds
    # its top speed of 8 m/s on its own damping; the rudder's moment at full lift in the slipstream
    tau_u_max: 1.55e+6         # f_u(8 m/s) [N]
    tau_r_max: 3.0e+6          # 0.5 rho_w A_R C_L V_R^2 x_R, 5 m^2, 1.2, 7.8 m/s, 16 m [N m]
    # the classic baseline, law los_pid (docs/equations.md, "Baselines"): LOS to the LVS, PI on the speed,
    # PID on the heading, gains placed on the nominal ship at the paper's law's bandwidths
    los_pid:
      k_s: 0.3                 # along-track: k_ue of eq (18)
      surge_omega: 1.0         # speed loop s^2 + 2 zeta w s + w^2: inner_rate_u = 1 [rad/s]
      surge_zeta: 1.0
      heading_omega: 0.468     # the paper's heading cascade s^2 + 0.876 s + 0.219 (a = inner_rate_r + d_r1/m_r,
      heading_zeta: 0.936      #   then a k_re): w = 0.468 rad/s, zeta = 0.936
      integral_ratio: 0.1      # the heading's integral pole at a tenth of w (Fossen, ch. 12.2)
      prior_m_u: 1.200e+5      # the nominal ship, as prior_u / prior_r above [kg, kg m^2]
      prior_d_u1: 2.150e+4     # and its linear damping [kg/s, kg m^2/s], fed forward
      prior_m_r: 6.360e+7
      prior_d_r1: 8.020e+6
      sway_filter_s: 5.0       # the same wave filtering of v in the line of sight as above
      rate_filter_s: 0.0       # the derivative filter on the line of sight's rate (docs/equations.md, "Baselines")
      integral_limit_u: 1.0    # the speed's integral term within tau_u_max (at 0.5 it clamped on mismatch)
      integral_limit_r: 0.5    # the heading's within half tau_r_max (at 1 it wound to the limit on mismatch)

uav_controller:
  ros__parameters:
    law: adaptive_fuzzy_dsc    # a registered drone law: adaptive_fuzzy_dsc (the paper's), cascaded_pid
    adaptation: "on"
    diagnostics_period_s: 1.0
    applied_ages: false        # set at load: whether the link has faults (and publishes the applied ages)
    applied_max_age_s: 0.5     # set at load: plant.command_policy.uav.max_age_s
    failsafe:
      max_state_age_s: 0.3     # free run: 3 periods without a fresh state -> no setpoints (the drone holds), ERROR
    # eq (58), where they stand; the retuned ones say why in docs/equations.md ("UAV loops")
    k_x: 4.0                   # eq (58) gives 0.1 (was 0.5): with inner_rate_x 0.5, hat-Gamma_x(0) = 0.125 weighs
    k_y: 4.0                   # eq (27)'s -x_ae term at 0.125 1/s^2, not 1: roll/pitch changes 16 -> 9.4 % (docs)
    k_z: 4.0                   # eq (58) gives 10: the thrust limit cycle slows with it (f_f changes 13 -> 8 %)
    k_psi: 5.0                 # eq (58) gives 17: k_psi dt = 1.7 overshot each sample (tau_psi changes 36 -> 7 %)
    k_phi: 4.0                 # eq (58) gives 0.2: retuned, see docs/equations.md ("UAV loops")
    k_theta: 4.0               # eq (58) gives 0.2: retuned
    k_lambda_rate: 1.0
    k_lambda_leak: 0.05
    k_gamma_rate: 0.1
    k_gamma_leak: 1.0e+3
    # left free by the paper (docs/equations.md, laws/aircraft_fuzzy_dsc.py docstring)
    k_xe: 0.2                  # below inner_rate_x = 0.5; with eq (27)'s -x_ae one loop at 0.47 rad/s (docs)
    k_ye: 0.2
    k_ze: 1.0
    k_psie: 1.0
    k_phie: 2.25               # K0 = k_phi k_phie + 1 = 10: the attitude's own pulse cycle, K0 dt^2 / (2 - D dt) = 7 %
    k_thetae: 2.25
    eps_x: 0.1
    eps_y: 0.1
    eps_z: 0.1
    eps_psi: 0.05
    eps_phi: 0.05
    eps_theta: 0.05
    prior_x: 1.0              # Gamma chi = acceleration; m known through eq (29)
    inner_rate_x: 0.5
    gamma_range_x: [0.5, 2.0]
    lambda0_x: 0.0
    lambda_max_x: 1.0
    a_x: 0.7071
    w_rate_x: 0.0
    w_leak_x: 0.0
    w_max_x: 1.0e+6
    prior_y: 1.0
    inner_rate_y: 0.5
    gamma_range_y: [0.5, 2.0]
    lambda0_y: 0.0
    lambda_max_y: 1.0
    a_y: 0.7071
    w_rate_y: 0.0
    w_leak_y: 0.0
    w_max_y: 1.0e+6
    prior_z: 1.0
    inner_rate_z: 4.0
    gamma_range_z: [0.5, 2.0]
    lambda0_z: 0.0
    lambda_max_z: 1.0
    a_z: 0.7071
    w_rate_z: 1.0              # the z channel's FLS learns what eq (29)'s mass misses (docs/equations.md)
    w_leak_z: 0.01
    w_max_z: 20.0              # [m/s^2] (chi units): twice g
    prior_psi: 2.5            # I_zz [kg m^2]
    inner_rate_psi: 5.0
    gamma_range_psi: [0.5, 2.0]
    lambda0_psi: 0.0
    lambda_max_psi: 0.25       # keeps k_psi + lambda kappa well inside the sampled limit (2 / dt)
    a_psi: 0.7071
    w_rate_psi: 0.0
    w_leak_psi: 0.0
    w_max_psi: 1.0e+6
    prior_phi: 6.25           # I_xx / d [kg m^2/m]
    inner_rate_phi: 4.0
    gamma_range_phi: [0.5, 2.0]
    lambda0_phi: 0.0
    lambda_max_phi: 1.0
    a_phi: 0.7071
    w_rate_phi: 0.0
    w_leak_phi: 0.0
    w_max_phi: 1.0e+6
    prior_theta: 6.25         # I_yy / d [kg m^2/m]
    inner_rate_theta: 4.0
    gamma_range_theta: [0.5, 2.0]
    lambda0_theta: 0.0
    lambda_max_theta: 1.0
    a_theta: 0.7071
    w_rate_theta: 0.0
    w_leak_theta: 0.0
    w_max_theta: 1.0e+6
    fls_x_centres: [-8.0, -4.0, 0.0, 4.0, 8.0]     # xdot [m/s]
    fls_x_width: 2.0
    fls_y_centres: [-8.0, -4.0, 0.0, 4.0, 8.0]     # ydot [m/s]
    fls_y_width: 2.0
    fls_z_centres: [-4.0, -2.0, 0.0, 2.0, 4.0]     # zdot [m/s]
    fls_z_width: 1.0
    fls_psi_centres: [-2.0, -1.0, 0.0, 1.0, 2.0]   # psi_dot [rad/s]
    fls_psi_width: 0.5
    fls_phi_centres: [-2.0, -1.0, 0.0, 1.0, 2.0]   # phi_dot [rad/s]
    fls_phi_width: 0.5
    fls_theta_centres: [-2.0, -1.0, 0.0, 1.0, 2.0] # theta_dot [rad/s]
    fls_theta_width: 0.5
    # the link's known delay carried over on the nominal drone (docs/equations.md, "Delay margins"):
    # its roll / pitch loops stand one step of delay on their own, the link's nominal delay with it
    predictor:
      enabled: true
      delay_steps: 0           # set at load: quantizer_channel.uav.faults.delay_steps
      I_rp_over_d: 6.25        # I_xx / d of the nominal drone [kg m]
      I_zz: 2.5                # [kg m^2]
    m: 2.0                     # mass used in eq (29) [kg] (the plant's nominal value)
    g: 9.81
    max_tilt_deg: 25.0
    F_min: 0.0                 # [N]
    F_max: 49.05               # 2.5 m g: four rotors of 12.26 N [N] (docs/equations.md, "Actuator limits")
    tau_phi_max: 12.26         # one rotor's full thrust against its opposite at zero (x d = 2.45 N m) [N]
    tau_theta_max: 12.26
    tau_psi_max: 0.42          # rotor drag torque: Q/T = 0.017 m x 2 x 12.26 N [N m]
    psi_los_distance_m: 5.0    # closer than this to the LVA, psi_ref = psi_al (the LOS is ill-defined)
    # the classic baseline, law cascaded_pid (docs/equations.md, "Baselines"): PX4's cascade, each loop
    # at the rate of the paper's law's loop at the same place
    cascaded_pid:
      # x and y: the paper's law's closed loop there, s^2 + 0.525 s + 0.225 (its -x_ae term makes
      # position and velocity one loop, docs/equations.md "UAV loops"): K_v = 0.525, K_p = 0.225 / K_v.
      # At k_xe 0.2 / inner_rate_x 0.5 the drone lagged past psi_los_distance_m in the detour and
      # tau_psi sat at its limit on 259 steps
      k_pos_xy: 0.43
      vel_rate_xy: 0.525
      k_pos_z: 1.0             # k_ze [1/s]
      vel_rate_z: 4.0          # inner_rate_z
      k_att_rp: 2.25           # k_phie, k_thetae
      k_att_yaw: 1.0           # k_psie
      rate_rp: 4.0             # inner_rate_phi, inner_rate_theta
      rate_yaw: 5.0            # inner_rate_psi
      integral_ratio: 0.1      # each PI's slow pole at about a tenth of its loop's rate
      prior_roll_pitch: 6.25   # I_xx / d, as prior_phi [kg m^2/m]
      prior_yaw: 2.5           # I_zz, as prior_psi [kg m^2]
      integral_limit: 0.5      # the velocity integrals within g / 2, the rate integrals within half their limit

quantizer_channel:
  ros__parameters:
    diagnostics_period_s: 10.0
    # link faults (off): packet loss, delay in control steps, outage windows [s]
    usv:
      faults:
        loss_probability: 0.0
        delay_steps: 0
        delay_jitter_steps: 0
        outage_start_s: []
        outage_end_s: []
    uav:
      faults:
        loss_probability: 0.0
        delay_steps: 0
        delay_jitter_steps: 0
        outage_start_s: []
        outage_end_s: []
    # densities by the rule of docs/equations.md ("Quantizer densities"): u_min below the
    # smallest steady command that must get through; rho so that the hysteresis gap at the
    # cruise command exceeds that command's wave-frequency jitter
    tau_u:
      mode: hysteresis         # a registered link: hysteresis (proposed), static_trigger ([41]), pass_through ([42]), ...
      rho: 0.94                # gap (1-rho)/(1+rho) = 3.1 %: 2.3e4 N at the 7.5e5 N cruise (jitter ~2e4 N p-p)
      u_min: 2.0e+4            # below the first thrust of the ramp-up (the LVS starts ahead)
      trigger_d: 0.1
      trigger_m: 1.0e+3
      step: 2.4e+4             # uniform link: the hysteresis levels' spacing at the 7.5e5 N cruise (6 m/s)
    tau_r:
      mode: hysteresis
      rho: 0.3                 # coarse: the turn moment's slow wave part spans +-50 %
      u_min: 4.0e+5            # the steady turn moment of the eq (59) turn; above the straight-leg jitter;
                               # rule 3: at rho 0.3 below 4.15e5, or the top level under tau_r_max drops to u_min / 0.3
      trigger_d: 0.1
      trigger_m: 1.0e+5
      step: 4.0e+5             # uniform link: the steady turn moment, tau_r's first hysteresis level
    # the UAV's four channels (used when uav_enabled)
    f_f:
      mode: hysteresis
      rho: 0.95
      u_min: 0.05
      trigger_d: 0.05
      trigger_m: 0.05
      step: 0.5                # uniform link: the hysteresis levels' spacing at the 19.6 N hover
    tau_phi:
      mode: hysteresis
      rho: 0.95
      u_min: 1.0               # the rule: below the manoeuvre moments (99th percentile 1.1, largest 1.5), above cruise (0.004)
      trigger_d: 0.05
      trigger_m: 0.05
      step: 1.0                # uniform link: u_min: the first hysteresis level
    tau_theta:
      mode: hysteresis
      rho: 0.95
      u_min: 1.0               # the rule: below the manoeuvre moments (99th percentile 1.1, largest 1.5), above cruise (0.004)
      trigger_d: 0.05
      trigger_m: 0.05
      step: 1.0                # uniform link: u_min: the first hysteresis level
    tau_psi:
      mode: hysteresis
      rho: 0.95
      u_min: 0.05
      trigger_d: 0.05
      trigger_m: 0.05
      step: 0.05               # uniform link: u_min: the first hysteresis level

recorder:
  ros__parameters:
    bag_path: runs/bag
    idle_drain_s: 0.5
    flush_every_s: 5.0  # a recorder killed mid-run (SIGKILL) loses at most this much sim time

# live viewing (run.sh --viz [--viz-host H] [--viz-port P]): a Foxglove WebSocket server
foxglove_bridge:
  ros__parameters:
    enabled: false
    host: 127.0.0.1
    port: 8765
    backlog: 1024
