# The fault envelope, delay axis: the Section 5.1 mission with both links delaying every packet by 0
# to 4 steps (known: the drone's predictor carries it), both drone laws, 5 seeds: 5 x 2 x 5 = 50 runs.
#   python -m usvuav_sim.campaign.envelope envelope.png runs/campaigns/envelope_*
name: envelope_delay
description: "fault envelope: delay 0..4 steps on both links, both drone laws"
base: mission
schemes: [proposed]
grid:
  uav_controller.law: [adaptive_fuzzy_dsc, cascaded_pid]
  "quantizer_channel.usv.faults.delay_steps, quantizer_channel.uav.faults.delay_steps": [0, 1, 2, 3, 4]
seeds: {from: 1, to: 5}
keep_bags: false
