# Table 1, "the algorithm in [42]": the same adaptive fuzzy controller, every sample sent.
quantizer_channel:
  ros__parameters:
    tau_u:
      mode: pass_through
    tau_r:
      mode: pass_through
