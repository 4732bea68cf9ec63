# A lawnmower survey of the ship alone: five 800 m sweeps 80 m apart, each 180 deg turn made of
# two 90 deg corners around a connecting leg shorter than the look-ahead (80 m < l = 100 m);
# JONSWAP sea state 3 and NORSOK wind as in the mission. The path a user brings: the guidance
# rounds every corner within |r_sl| <= 2 u_d / l (docs/equations.md, "Reference point").
scenario:
  description: "Lawnmower survey: 180 deg turns around 80 m legs, the ship alone, sea state 3"
guidance:
  ros__parameters:
    usv:
      waypoints_x: [0.0, 800.0, 800.0, 0.0, 0.0, 800.0, 800.0, 0.0, 0.0, 800.0]
      waypoints_y: [2000.0, 2000.0, 1920.0, 1920.0, 1840.0, 1840.0, 1760.0, 1760.0, 1680.0, 1680.0]
plant:
  ros__parameters:
    env:
      waves:
        enabled: true
      wind:
        enabled: true
