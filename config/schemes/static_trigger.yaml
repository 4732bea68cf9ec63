# Table 1, "the algorithm in [41]": the same controller behind a static event trigger
# (send when |tau - tau_k| >= d |tau| + m; d and m in defaults.yaml).
quantizer_channel:
  ros__parameters:
    tau_u:
      mode: static_trigger
    tau_r:
      mode: static_trigger
