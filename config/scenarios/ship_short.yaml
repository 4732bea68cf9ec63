# A short path for quick end-to-end tests (about 1 minute of sim time).
scenario:
  description: "a 200 m leg and a turn, for tests"
guidance:
  ros__parameters:
    usv:
      waypoints_x: [0.0, 150.0, 250.0]
      waypoints_y: [2000.0, 2000.0, 1900.0]
