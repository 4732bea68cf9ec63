# The fault envelope, outage axis: the Section 5.1 mission with both links down from t = 450 s (the
# drone away surveying) for 5, 10, 20 or 30 s, both drone laws, 5 seeds: 4 x 2 x 5 = 40 runs.
#   python -m usvuav_sim.campaign.envelope envelope.png runs/campaigns/envelope_*
name: envelope_outage
description: "fault envelope: an outage of 5..30 s from 450 s on both links, both drone laws"
base: mission
schemes: [proposed]
set:
  quantizer_channel.usv.faults.outage_start_s: [450.0]
  quantizer_channel.uav.faults.outage_start_s: [450.0]
grid:
  uav_controller.law: [adaptive_fuzzy_dsc, cascaded_pid]
  "quantizer_channel.usv.faults.outage_end_s, quantizer_channel.uav.faults.outage_end_s": [[455.0], [460.0], [470.0], [480.0]]
seeds: {from: 1, to: 5}
keep_bags: false
