# Does the adaptation matter? The proposed scheme on the mismatch scenario (a ship 30 % heavier,
# with other damping than the controller's prior, in a steady 10 m/s wind), with the adaptive laws
# on and off (off: hat-lambda held at 0, hat-Gamma at hat-Gamma(0), the FLS weights at 0),
# 10 seeds each: 20 runs.
#   ./scripts/campaign.sh config/campaigns/mismatch.yaml
name: mismatch
description: "adaptation on against off on a mismatched ship (config/scenarios/mismatch.yaml)"
base: mismatch
schemes: [proposed]
grid:
  usv_controller.adaptation: ["on", "off"]
seeds: {from: 1, to: 10}
keep_bags: false
figure:
  x: settled.mae_z_se_m
  y: [settled.mae_psi_e_lvs_deg, settled.mae_psi_e_deg]
  file: mismatch.png
