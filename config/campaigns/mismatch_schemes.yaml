# The five schemes of the comparison on the mismatched ship (config/scenarios/mismatch.yaml: 30 %
# heavier, other damping, a steady 10 m/s wind; every law keeps the nominal ship's prior), 10 seeds:
# does the adaptive fuzzy DSC beat a tuned PID when the model is wrong? 5 x 10 = 50 runs.
#   ./scripts/campaign.sh config/campaigns/mismatch_schemes.yaml
# Its intervals beside a run: usvuav-report RUN_DIR... --campaign runs/campaigns/mismatch_schemes
name: mismatch_schemes
description: "the five schemes on the mismatched ship: the paper's law against the LOS-PID baseline"
base: mismatch
schemes: [proposed, static_trigger, adaptive_fuzzy, los_pid, los_pid_hysteresis]
seeds: {from: 1, to: 10}
keep_bags: false
