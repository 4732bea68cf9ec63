# The three schemes of Table 1 across sea states 2 to 5 (JONSWAP significant wave height
# Hs: sea state 2 ~0.3 m, 3 ~1.0 m, 4 ~2.0 m, 5 ~3.25 m). 3 schemes x 4 points x 10 seeds = 120 runs.
#   ./scripts/campaign.sh config/campaigns/sea_states.yaml [--jobs N]
name: sea_states
description: "the three schemes of Table 1 from sea state 2 to sea state 5"
base: comparison
schemes: [proposed, static_trigger, adaptive_fuzzy]
grid:
  plant.env.waves.hs_m: [0.3, 1.0, 2.0, 3.25]
seeds: {from: 1, to: 10}
keep_bags: false
