# Table 1 with intervals: the Section 5.2 comparison (config/scenarios/comparison.yaml) under
# the three schemes at their default configuration (config/schemes/), 10 seeds (the seed
# drives the waves and the wind). No grid: 3 schemes x 10 seeds = 30 runs.
#   ./scripts/campaign.sh config/campaigns/table1_seeds.yaml [--jobs N]
# campaign_report.md then holds Table 1 as mean ± 95 % t half-width beside the paper's, and
#   usvuav-report RUN_DIR... --campaign runs/campaigns/table1_seeds
# puts the same intervals beside a single comparison run (./scripts/run.sh --scenario comparison).
name: table1_seeds
description: "Table 1 of Section 5.2 across seeds: the three schemes at their default configuration"
base: comparison
schemes: [proposed, static_trigger, adaptive_fuzzy]
seeds: {from: 1, to: 10}
keep_bags: false
