# What the drone's roll and pitch links send, against the attitude loop's stiffness: the proposed
# scheme on the Section 5.1 mission (the UAV's links are the same hysteresis quantizers in all
# three schemes) over k_phi = k_theta (with hat-Gamma's rate prior inner_rate = k) and
# k_phie = k_thetae, 3 seeds: 5 x 2 x 3 = 30 runs. The default is 5 | 3. Issue 12 asks <= 10 % of
# the steps on each UAV channel; docs/equations.md ("UAV loops") reads the figure: stiffer loops
# send about K0 dt^2 (K0 = k_phi k_phie + 1), softer ones are pushed by the position loop.
#   ./scripts/campaign.sh config/campaigns/uav_attitude_front.yaml
name: uav_attitude_front
description: "UAV roll/pitch traffic against the attitude gains (k_phi = k_theta, k_phie = k_thetae) on the mission"
base: mission
schemes: [proposed]
grid:
  "uav_controller.k_phi, uav_controller.k_theta, uav_controller.inner_rate_phi, uav_controller.inner_rate_theta": [3.0, 4.0, 5.0, 7.0, 9.0]
  "uav_controller.k_phie, uav_controller.k_thetae": [2.0, 3.0]
seeds: {from: 1, to: 3}
keep_bags: false
figure:
  x: uav.transmission_fraction_tau_phi
  y: [uav.transmission_fraction_tau_theta, uav.mae_y_ae_m, uav.mae_x_ae_m]
  file: uav_attitude_front.png
