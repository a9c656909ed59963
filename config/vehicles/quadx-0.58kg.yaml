# A quad-X of 0.58 kg from the family (config/vehicles/quadx-family.yaml): vehicle 821
# of rotorguard-campaign --preset family --seed 4247, as the plant recorded it
# (meta 'flight 821 vehicle'). The live demo (config/demo.yaml) flies it beside
# the Iris.
name: "quadx-0.5-3kg #821 (0.581 kg)"
mass: 0.58126428684077114
inertia: [0.0037243320042238668, 0.0039910375178777982, 0.0076271317728669802]
rotors:
  - {position: [0.077736623594026694, 0.13155428608219902, 0], direction: ccw, imbalance: 0.15643797741907195}
  - {position: [-0.077736623594026694, -0.11959480552927185, 0], direction: ccw, imbalance: 0.11868551960176314}
  - {position: [0.077736623594026694, -0.13155428608219902, 0], direction: cw, imbalance: 0.12558551780571059}
  - {position: [-0.077736623594026694, 0.11959480552927185, 0], direction: cw, imbalance: 0.09620771841462164}
thrust_constant: 1.2530065435728452e-06
moment_constant: 0.054124595692458609
motor_tau_up: 0.010404996532125009
motor_tau_down: 0.020354534604180245
max_rotor_speed: 1674.4774844217841
linear_drag: [0.036052996138193454, 0.036052996138193454, 0.054079494207290177]
angular_drag: [0.0, 0.0, 0.000248]   # [N m s^2] yaw damping: the Iris's 6.4e-4 x mass / 1.5 kg, as the family scales it
crash_speed: 2
crash_tilt: 1
imu:
  gyro_noise_density: 0.00014392907676335847
  gyro_random_walk: 2.9907791279222386e-05
  accel_noise_density: 0.0029097385645688143
  accel_random_walk: 0.0093862534340929497
