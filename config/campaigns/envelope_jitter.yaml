# The fault envelope, jitter axis: the Section 5.1 mission with both links delaying every packet by 2
# steps plus a jitter of 0 or 1 step (the unknown part, which no predictor carries), both drone
# laws, 5 seeds: 2 x 2 x 5 = 20 runs.
#   python -m usvuav_sim.campaign.envelope envelope.png runs/campaigns/envelope_*
name: envelope_jitter
description: "fault envelope: delay 2 + jitter 0..1 step on both links, both drone laws"
base: mission
schemes: [proposed]
set:
  quantizer_channel.usv.faults.delay_steps: 2
  quantizer_channel.uav.faults.delay_steps: 2
grid:
  uav_controller.law: [adaptive_fuzzy_dsc, cascaded_pid]
  "quantizer_channel.usv.faults.delay_jitter_steps, quantizer_channel.uav.faults.delay_jitter_steps": [0, 1]
seeds: {from: 1, to: 5}
keep_bags: false
