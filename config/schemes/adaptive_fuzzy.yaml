# Table 1, "the algorithm in [42]": the same adaptive fuzzy controller, every sample sent.
scheme:
  title: "[42] adaptive fuzzy"
  short: "[42]"
  color: tab:green
  line: [":", 1.6]
  paper: adaptive_fuzzy
  description: "Table 1's [42]: adaptive fuzzy DSC, every sample sent (the continuous link)"
usv_controller:
  ros__parameters:
    law: adaptive_fuzzy_dsc
quantizer_channel:
  ros__parameters:
    tau_u:
      mode: pass_through
    tau_r:
      mode: pass_through
