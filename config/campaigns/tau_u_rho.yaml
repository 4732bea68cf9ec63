# tau_u's quantizer density: what rule 2 of docs/equations.md ("Quantizer densities") leaves free.
# The proposed scheme on the Section 5.2 comparison over tau_u's rho, 10 seeds: 5 x 10 = 50 runs
# (about 45 s on 2 cores). Read with the report's intervals: MVC tau_u, both channels' traffic,
# tau_u's flip-backs.
#   ./scripts/campaign.sh config/campaigns/tau_u_rho.yaml
name: tau_u_rho
description: "tau_u's quantizer density rho: MVC tau_u, tau_u and tau_r traffic, flip-backs (proposed scheme)"
base: comparison
schemes: [proposed]
grid:
  "quantizer_channel.tau_u.rho": [0.90, 0.92, 0.93, 0.94, 0.96]
seeds: {from: 1, to: 10}
keep_bags: false
