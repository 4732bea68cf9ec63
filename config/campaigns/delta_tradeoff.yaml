# How small can delta be? The proposed scheme on the Section 5.2 comparison over delta (the LVS
# starts delta ahead of the ship) and the wanted surge-loop rate a_u (which sets
# hat-Gamma_u(0) = m_u a_u / k_u), 10 seeds each: 6 x 3 x 10 = 180 runs. The figure puts the
# paper's Table 1 point beside ours; the default delta is chosen on the front (docs/equations.md).
#   ./scripts/campaign.sh config/campaigns/delta_tradeoff.yaml
name: delta_tradeoff
description: "delta and hat-Gamma_u(0) against MAE z_se, MAE psi_e and traffic (comparison scenario)"
base: comparison
schemes: [proposed]
grid:
  "usv_controller.delta, guidance.usv.start_ahead_m": [1.0, 2.0, 3.0, 5.0, 8.0, 12.0]
  usv_controller.inner_rate_u: [0.5, 1.0, 2.0]
seeds: {from: 1, to: 10}
keep_bags: false
figure:
  x: settled.mae_z_se_m
  y: [settled.mae_psi_e_deg, settled.mae_psi_e_lvs_deg, settled.transmission_fraction_tau_r]
  paper: true
  file: delta_front.png
