# Table 1, "the algorithm in [41]": the same controller behind a static event trigger
# (send when |tau - tau_k| >= d |tau| + m; d and m in defaults.yaml).
scheme:
  title: "[41] static trigger"
  short: "[41]"
  color: tab:blue
  line: ["--", 1.6]
  paper: static_trigger
  description: "Table 1's [41]: adaptive fuzzy DSC + static event trigger"
usv_controller:
  ros__parameters:
    law: adaptive_fuzzy_dsc
quantizer_channel:
  ros__parameters:
    tau_u:
      mode: static_trigger
    tau_r:
      mode: static_trigger
