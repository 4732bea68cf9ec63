# Model mismatch for the drone (issue 12): the calm Section 5.1 mission with a drone 30 % heavier
# (2.6 kg) than the 2.0 kg its controller's eq (29) assumes. Without adaptation it hangs 0.59 m
# below its reference; the z channel's FLS weights (eq 22) learn the missing thrust.
#   ./scripts/run.sh --scenario uav_mismatch      (adaptation on, the default)
# and with uav_controller.adaptation: "off" in a copy of this file for the ablation.
scenario:
  description: "the calm mission with a drone 30 % heavier than its controller assumes"
/**:
  ros__parameters:
    uav_enabled: true
plant:
  ros__parameters:
    uav:
      m: 2.6
