# Model mismatch (issue 12): the Section 5.2 comparison (eq (59) profile at 6 m/s, sea state 3)
# on a ship that is not the one the controller's prior assumes: 30 % heavier in surge and yaw,
# 40 % more surge damping, 30 % less yaw damping, and a steady 10 m/s wind from 20 deg (a bias
# load of about 2e4 N and 3e5 N m). The controller keeps its prior (prior_u, prior_r = the
# nominal ship; the LOS-PID places its gains on it too). config/campaigns/mismatch.yaml runs the proposed
# scheme with adaptation on and off, config/campaigns/mismatch_schemes.yaml the five schemes, 10 seeds each.
scenario:
  description: "model mismatch: the comparison on a heavier, differently damped ship in a steady wind"
  schemes: [proposed, static_trigger, adaptive_fuzzy, los_pid, los_pid_hysteresis]
plant:
  ros__parameters:
    usv:
      initial_state: [-1.0, -1.0, 0.0, 0.0, 0.0, 0.0]
      m_u: 1.560e+5
      m_r: 8.268e+7
      d_u1: 3.010e+4
      d_r1: 5.614e+6
    env:
      waves:
        enabled: true
      wind:
        enabled: true
        u10_mps: 10.0
guidance:
  ros__parameters:
    usv:
      mode: yaw_rate_profile
      u_d: 6.0
