# The paper's law behind a uniform quantizer (link uniform, its step by the density rule): the
# hysteresis quantizer's levels against evenly spaced ones.
scheme:
  title: "adaptive fuzzy, uniform quantizer"
  short: "AF+U"
  color: tab:brown
  line: ["--", 1.2]
  description: "adaptive fuzzy DSC behind a uniform mid-tread quantizer (no memory)"
usv_controller:
  ros__parameters:
    law: adaptive_fuzzy_dsc
quantizer_channel:
  ros__parameters:
    tau_u:
      mode: uniform
    tau_r:
      mode: uniform
