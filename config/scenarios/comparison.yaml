# The paper's Section 5.2 comparative experiment: the ship follows the LVS driven by the
# yaw-rate profile of eq (59) at u_d = 6 m/s, 0.1 s sampling, sea state 3 (JONSWAP);
# start at (-1 m, -1 m, 0 deg) at rest. Run once per scheme (config/schemes/): the three of Table 1
# (the same adaptive fuzzy DSC law behind three links) and the classic baseline, LOS-PID, behind the
# continuous link and behind the hysteresis quantizer.
scenario:
  description: "Section 5.2: the three schemes of Table 1 and the LOS-PID baseline, continuous and quantized"
  schemes: [proposed, static_trigger, adaptive_fuzzy, los_pid, los_pid_hysteresis]
plant:
  ros__parameters:
    usv:
      initial_state: [-1.0, -1.0, 0.0, 0.0, 0.0, 0.0]
    env:
      waves:
        enabled: true
guidance:
  ros__parameters:
    usv:
      mode: yaw_rate_profile
      u_d: 6.0
