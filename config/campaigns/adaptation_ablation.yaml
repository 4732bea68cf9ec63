# Which of the ship's adaptive estimates matters? The proposed scheme on the mismatch scenario (a
# ship 30 % heavier, with other damping than the controller's prior, in a steady 10 m/s wind), with
# hat-lambda held at 0 (lambda_max 0) and hat-Gamma held at hat-Gamma(0) (k_Gamma_zeta 1e12: its
# law of eq (28)/(42) no longer moves it), each alone and both; the FLS weights of eq (22) stay on
# (mismatch.yaml switches everything off at once). 10 seeds each: 40 runs.
#   ./scripts/campaign.sh config/campaigns/adaptation_ablation.yaml
name: adaptation_ablation
description: "hat-lambda and hat-Gamma held in turn, on the mismatched ship (config/scenarios/mismatch.yaml)"
base: mismatch
schemes: [proposed]
grid:
  "usv_controller.lambda_max_u, usv_controller.lambda_max_r": [100.0, 0.0]
  usv_controller.k_gamma_rate: [0.1, 1.0e+12]
seeds: {from: 1, to: 10}
keep_bags: false
figure:
  x: settled.mae_z_se_m
  y: [settled.mae_psi_e_lvs_deg, settled.transmission_fraction_tau_u]
  file: adaptation_ablation.png
