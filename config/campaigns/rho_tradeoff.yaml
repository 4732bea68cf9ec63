# Trade-off between communication and tracking (Section 5.2 setting, sea state 3):
# the proposed hysteresis quantizer at quantization densities rho of both ship channels,
# against the static event trigger [41] at thresholds d chosen to span the same
# transmission budgets. 2 schemes x 6 points x 10 seeds = 120 runs.
#   ./scripts/campaign.sh config/campaigns/rho_tradeoff.yaml [--jobs N]
name: rho_tradeoff
description: "transmissions vs tracking error: proposed (rho sweep) against static trigger (d sweep)"
base: comparison
schemes: [proposed, static_trigger]
scheme_grids:
  proposed:
    "quantizer_channel.tau_u.rho, quantizer_channel.tau_r.rho": [0.5, 0.6, 0.7, 0.8, 0.9, 0.95]
  static_trigger:
    "quantizer_channel.tau_u.trigger_d, quantizer_channel.tau_r.trigger_d": [0.02, 0.05, 0.1, 0.2, 0.3, 0.4]
seeds: {from: 1, to: 10}
keep_bags: false
