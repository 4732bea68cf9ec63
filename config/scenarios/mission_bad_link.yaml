# The Section 5.1 mission (waves, wind, the drone) through a bad link: both links lose 20 % of their
# packets, delay each by 2 steps plus a jitter of 0 or 1, and go down for 10 s at t = 450 s, while
# the drone is away surveying. The vehicles' safe commands (plant.command_policy) take over what
# grows old; the drone's predictor carries the known 2 steps, and each drone law's attitude loop
# runs at the largest gain that gives it 2 steps of sampled delay margin (laws/delay_margin.py) for
# the jitter beyond the prediction: k_phie = k_thetae = 1.0 for the paper's law, k_att_rp = 1.5 for
# the cascaded PID (both 1 step at the nominal 2.25). The same rule for both laws, the link-aware
# tuning a deployment on a link known to jitter makes; its price: docs/equations.md, "Delay margins".
# For the same reason tau_r's link is one level finer (below).
#   ./scripts/run.sh --scenario mission_bad_link [--seed N]
#   ./scripts/campaign.sh config/campaigns/bad_link.yaml     (10 seeds, both drone laws)
scenario:
  description: "Section 5.1 mission through a bad link: 20 % loss, delay 2 + jitter 1, a 10 s outage at 450 s"
/**:
  ros__parameters:
    uav_enabled: true
uav_controller:
  ros__parameters:
    k_phie: 1.0
    k_thetae: 1.0
    cascaded_pid:
      k_att_rp: 1.5
plant:
  ros__parameters:
    env:
      waves:
        enabled: true
      wind:
        enabled: true
quantizer_channel:
  ros__parameters:
    # tau_r one level finer (rho 0.3 -> 0.4, gap 54 -> 43 %): behind the loss and the delay the
    # coarse levels leave the heading's recovery after the outage so little damping that the ask
    # hits tau_r_max (seed 6: 30 steps at 0.3, none at 0.4 in 10 seeds, for 8 % more tau_r
    # transmissions; docs/equations.md, "Delay margins")
    tau_r:
      rho: 0.4
    usv:
      faults:
        loss_probability: 0.2
        delay_steps: 2
        delay_jitter_steps: 1
        outage_start_s: [450.0]
        outage_end_s: [460.0]
    uav:
      faults:
        loss_probability: 0.2
        delay_steps: 2
        delay_jitter_steps: 1
        outage_start_s: [450.0]
        outage_end_s: [460.0]
