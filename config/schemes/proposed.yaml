# Table 1, "the proposed algorithm": adaptive fuzzy controller + hysteresis quantizer (eq 8).
quantizer_channel:
  ros__parameters:
    tau_u:
      mode: hysteresis
    tau_r:
      mode: hysteresis
