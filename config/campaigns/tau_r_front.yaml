# What each per cent of tau_r traffic buys: the proposed scheme's tau_r quantizer over its dead
# zone u_min and density rho, beside [41] and [42] (the same controller), on the Section 5.2
# comparison, 10 seeds: (4 x 3 + 2) x 10 = 140 runs. The figure: tau_r changes (fraction of the
# settled steps) against MVC tau_r and MAE psi_e.
#   ./scripts/campaign.sh config/campaigns/tau_r_front.yaml
name: tau_r_front
description: "tau_r traffic against MVC tau_r and MAE psi_e: the proposed quantizer's u_min and rho, beside [41] and [42]"
base: comparison
schemes: [proposed, static_trigger, adaptive_fuzzy]
scheme_grids:
  proposed:
    quantizer_channel.tau_r.u_min: [1.5e+5, 2.0e+5, 3.0e+5, 5.0e+5]
    quantizer_channel.tau_r.rho: [0.3, 0.5, 0.7]
seeds: {from: 1, to: 10}
keep_bags: false
figure:
  x: settled.transmission_fraction_tau_r
  y: [settled.mvc_tau_r, settled.mae_psi_e_deg]
  file: tau_r_front.png
