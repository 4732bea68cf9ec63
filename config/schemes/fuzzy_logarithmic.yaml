# The paper's law behind the static logarithmic quantizer (link logarithmic: eq (8)'s levels without
# its hysteresis): what the hysteresis buys.
scheme:
  title: "adaptive fuzzy, logarithmic quantizer"
  short: "AF+L"
  color: tab:olive
  line: [":", 1.2]
  description: "adaptive fuzzy DSC behind the static logarithmic quantizer of Fu and Xie (2005)"
usv_controller:
  ros__parameters:
    law: adaptive_fuzzy_dsc
quantizer_channel:
  ros__parameters:
    tau_u:
      mode: logarithmic
    tau_r:
      mode: logarithmic
