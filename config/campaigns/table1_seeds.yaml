# Table 1 with intervals: the Section 5.2 comparison (config/scenarios/comparison.yaml) under
# the three schemes of Table 1 and the LOS-PID baseline (continuous and behind the hysteresis
# quantizer) at their default configuration (config/schemes/), 10 seeds (the seed drives the waves
# and the wind). No grid: 5 schemes x 10 seeds = 50 runs.
#   ./scripts/campaign.sh config/campaigns/table1_seeds.yaml [--jobs N]
# campaign_report.md then holds Table 1 as mean ± 95 % t half-width beside the paper's, and
#   usvuav-report RUN_DIR... --campaign runs/campaigns/table1_seeds
# puts the same intervals beside a single comparison run (./scripts/run.sh --scenario comparison).
name: table1_seeds
description: "Table 1 of Section 5.2 across seeds: the three schemes of Table 1 and the LOS-PID baseline"
base: comparison
schemes: [proposed, static_trigger, adaptive_fuzzy, los_pid, los_pid_hysteresis]
seeds: {from: 1, to: 10}
keep_bags: false
