# The paper's Section 5.2 comparative experiment: the ship follows the LVS driven by the
# yaw-rate profile of eq (59) at u_d = 6 m/s, 0.1 s sampling, sea state 3 (JONSWAP);
# start at (-1 m, -1 m, 0 deg) at rest. Run once per scheme of Table 1 (same controller,
# same gains: a scheme is a link mode, config/schemes/).
scenario:
  description: "Section 5.2: comparison of the three schemes of Table 1"
  schemes: [proposed, static_trigger, adaptive_fuzzy]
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
