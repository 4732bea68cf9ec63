# The classic baseline behind the paper's link: LOS-PID (law los_pid) and the hysteresis quantizer of
# eq (8) at the proposed scheme's densities: what the quantizer costs a PID.
scheme:
  title: "LOS-PID, hysteresis quantizer"
  short: "PID+Q"
  color: tab:orange
  line: ["-", 1.4]
  description: "LOS + PID surge and heading behind the hysteresis quantizer of eq (8)"
usv_controller:
  ros__parameters:
    law: los_pid
quantizer_channel:
  ros__parameters:
    tau_u:
      mode: hysteresis
    tau_r:
      mode: hysteresis
