# The classic baseline: LOS guidance with PID surge and heading control (law los_pid), every sample
# sent (the continuous link, as [42]'s): what a tuned PID does without a quantizer.
scheme:
  title: "LOS-PID, continuous"
  short: "PID"
  color: tab:purple
  line: ["-.", 1.6]
  description: "LOS + PID surge and heading (Fossen), gains placed at the paper's law's bandwidths; every sample sent"
usv_controller:
  ros__parameters:
    law: los_pid
quantizer_channel:
  ros__parameters:
    tau_u:
      mode: pass_through
    tau_r:
      mode: pass_through
