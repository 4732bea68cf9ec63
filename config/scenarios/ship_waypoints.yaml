# Section 5.1 waypoint path, the ship alone (defaults.yaml already holds it).
scenario:
  description: "Section 5.1: the USV on the W1..W4 waypoint path at u_d = 4 m/s"
