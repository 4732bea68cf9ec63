# The mission through a bad link (config/scenarios/mission_bad_link.yaml: 20 % loss, delay 2 +
# jitter 1, a 10 s outage at 450 s on both links), 10 seeds, under the proposed scheme for the ship,
# with each drone law (the paper's adaptive fuzzy DSC and the cascaded PID) with and without the
# predictor of the link's known delay (uav_controller.predictor.enabled): 2 x 2 x 10 = 40 runs.
# The targets: the ship completes at MAE z_se <= 8 m and psi_e (eq 30) <= 3 deg with no saturated
# step; the drone's tilt <= 35 deg and it meets the ship within 5 m (docs/equations.md, "Delay
# margins", reads the result).
#   ./scripts/campaign.sh config/campaigns/bad_link.yaml
name: bad_link
description: "the mission through a bad link: both drone laws, with and without the delay predictor, 10 seeds"
base: mission_bad_link
schemes: [proposed]
grid:
  uav_controller.law: [adaptive_fuzzy_dsc, cascaded_pid]
  uav_controller.predictor.enabled: [true, false]
seeds: {from: 1, to: 10}
keep_bags: false
figure:
  x: uav.max_tilt_deg
  y: [uav.rendezvous_distance_m, uav.mae_x_ae_m, uav.saturated_steps.tau_phi]
  file: bad_link.png
