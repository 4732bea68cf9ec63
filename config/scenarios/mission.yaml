# The paper's Section 5.1 mission: the USV on the W1..W4 path, the UAV with it,
# separating at W_start (W2 -> W3 leg) to survey the target area and meeting
# the ship again after W_end; JONSWAP sea state 3 and NORSOK wind 4.75 m/s
# from 20 deg. The default of run.sh.
scenario:
  description: "Section 5.1: cooperative mission, sea state 3, wind 4.75 m/s from 20 deg"
/**:
  ros__parameters:
    uav_enabled: true
plant:
  ros__parameters:
    env:
      waves:
        enabled: true
      wind:
        enabled: true
