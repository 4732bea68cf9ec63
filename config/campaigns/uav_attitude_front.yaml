# What the drone's roll and pitch links send, against what its position tracking gives up: the
# proposed scheme on the Section 5.1 mission (the UAV's links are the same hysteresis quantizers in
# all three schemes) over the x/y velocity gain k_x = k_y (with inner_rate_x = 0.5 kept, so
# hat-Gamma_x(0) = 0.5 / k_x weighs eq (27)'s -x_ae term: 1, 0.5, 0.25, 0.125) and the attitude
# gain k_phie = k_thetae (k_phi = k_theta = 4: K0 = k_phi k_phie + 1 = 10 or 13), 10 seeds:
# 4 x 2 x 10 = 80 runs. The default is k_x 4, k_phie 2.25. Issue 12 asks <= 10 % of the steps on
# each UAV channel; docs/equations.md ("UAV loops") reads the figure: a stiff -x_ae term makes the
# position loop push the quantized attitude loop into a slow cycle; a large K0 gives the attitude
# loop its own pulse cycle, about K0 dt^2 / (2 - D dt) of the steps (D = k_phi + k_phie).
#   ./scripts/campaign.sh config/campaigns/uav_attitude_front.yaml
name: uav_attitude_front
description: "UAV roll/pitch traffic against x/y tracking: k_x = k_y (eq 27's -x_ae weight) and k_phie = k_thetae on the mission"
base: mission
schemes: [proposed]
grid:
  "uav_controller.k_x, uav_controller.k_y": [0.5, 1.0, 2.0, 4.0]
  "uav_controller.k_phie, uav_controller.k_thetae": [2.25, 3.0]
seeds: {from: 1, to: 10}
keep_bags: false
figure:
  x: uav.transmission_fraction_tau_phi
  y: [uav.transmission_fraction_tau_theta, uav.mae_y_ae_m, uav.mae_x_ae_m]
  file: uav_attitude_front.png
