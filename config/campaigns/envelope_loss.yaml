# The fault envelope, loss axis: the Section 5.1 mission with both links losing 0 to 40 % of their
# packets (nothing else wrong), both drone laws, 5 seeds: 5 x 2 x 5 = 50 runs. With the other three
# axes (envelope_delay, envelope_jitter, envelope_outage) its figure:
#   python -m usvuav_sim.campaign.envelope envelope.png runs/campaigns/envelope_*
name: envelope_loss
description: "fault envelope: packet loss 0..40 % on both links, both drone laws"
base: mission
schemes: [proposed]
grid:
  uav_controller.law: [adaptive_fuzzy_dsc, cascaded_pid]
  "quantizer_channel.usv.faults.loss_probability, quantizer_channel.uav.faults.loss_probability": [0.0, 0.1, 0.2, 0.3, 0.4]
seeds: {from: 1, to: 5}
keep_bags: false
