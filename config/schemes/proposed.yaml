# Table 1, "the proposed algorithm": the adaptive fuzzy DSC controller behind the hysteresis
# quantizer of eq (8).
scheme:
  title: proposed
  short: proposed
  color: tab:red
  line: ["-", 2.4]
  paper: proposed
  description: "the paper's scheme: adaptive fuzzy DSC + hysteresis quantizer, eq (8)"
usv_controller:
  ros__parameters:
    law: adaptive_fuzzy_dsc
quantizer_channel:
  ros__parameters:
    tau_u:
      mode: hysteresis
    tau_r:
      mode: hysteresis
