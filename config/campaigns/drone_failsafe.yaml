# The drone's own failsafe on a long link loss (docs/equations.md, "The drone's hold and return"):
# mission_bad_link (its 10 s outage at 450 s finds the drone on its detour, away from the ship), both
# drone laws with the predictor, 10 seeds, each rung of the ladder switched off in turn:
#   hold.after_s 2, return_after_s 6: level, hold, return (the default)
#   hold.after_s 2, return_after_s 1e6: level, hold (no return)
#   hold.after_s 1e6, return_after_s 6: level, return
#   hold.after_s 1e6, return_after_s 1e6: the levelling law alone
# 2 x 2 x 2 x 10 = 80 runs. The price of each rung: what the drone's law has to recover once the
# link is back (its largest tilt, its errors), against the targets (tilt <= 35 deg, rendezvous <= 5 m).
#   ./scripts/campaign.sh config/campaigns/drone_failsafe.yaml
name: drone_failsafe
description: "the drone's hold and return on the bad link's 10 s outage: each rung off in turn, both laws, 10 seeds"
base: mission_bad_link
schemes: [proposed]
set:
  uav_controller.predictor.enabled: true
grid:
  uav_controller.law: [adaptive_fuzzy_dsc, cascaded_pid]
  plant.command_policy.uav.hold.after_s: [2.0, 1.0e+6]
  plant.command_policy.uav.hold.return_after_s: [6.0, 1.0e+6]
seeds: {from: 1, to: 10}
keep_bags: false
figure:
  x: uav.max_tilt_deg
  y: [uav.rendezvous_distance_m, uav.mae_x_ae_m]
  file: drone_failsafe.png
