# The example ship law example_pd (a PD on the line of sight, no integrator) with every sample sent.
scheme:
  title: "Example PD, continuous"
  short: "PD"
  color: tab:green
  line: ["--", 1.6]
  description: "an outside package's PD law on the line of sight to the LVS (usvuav-example-law); every sample sent"
usv_controller:
  ros__parameters:
    law: example_pd
quantizer_channel:
  ros__parameters:
    tau_u:
      mode: pass_through
    tau_r:
      mode: pass_through
