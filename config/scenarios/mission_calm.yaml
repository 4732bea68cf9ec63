# Section 5.1 cooperative mission (ship + drone, separation on W2 -> W3), calm sea and air.
scenario:
  description: "Section 5.1 mission without waves or wind"
/**:
  ros__parameters:
    uav_enabled: true
