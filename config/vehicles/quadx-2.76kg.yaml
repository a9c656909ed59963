# A quad-X of 2.76 kg from the family (config/vehicles/quadx-family.yaml): vehicle 18
# of rotorguard-campaign --preset family --seed 4247, as the plant recorded it
# (meta 'flight 18 vehicle'). The live demo (config/demo.yaml) flies it beside
# the Iris.
name: "quadx-0.5-3kg #18 (2.76 kg)"
mass: 2.7558314523879286
inertia: [0.084253477085861964, 0.078124474523545484, 0.13390474441030098]
rotors:
  - {position: [0.16058527005728146, 0.27175968778924553, 0], direction: ccw, imbalance: 0.77488561576882486}
  - {position: [-0.16058527005728146, -0.24705426162658686, 0], direction: ccw, imbalance: 0.56615799404111133}
  - {position: [0.16058527005728146, -0.27175968778924553, 0], direction: cw, imbalance: 0.30380463266609026}
  - {position: [-0.16058527005728146, 0.24705426162658686, 0], direction: cw, imbalance: 0.70009231919946324}
thrust_constant: 2.2024764475160341e-05
moment_constant: 0.05993344241129777
motor_tau_up: 0.0190829474510247
motor_tau_down: 0.037580325825539926
max_rotor_speed: 807.29062324696702
linear_drag: [0.15336099286761512, 0.15336099286761512, 0.23004148930142265]
angular_drag: [0.0, 0.0, 0.00118]   # [N m s^2] yaw damping: the Iris's 6.4e-4 x mass / 1.5 kg, as the family scales it
crash_speed: 2
crash_tilt: 1
imu:
  gyro_noise_density: 0.00015509480213691591
  gyro_random_walk: 3.2227976966945001e-05
  accel_noise_density: 0.003225397866479868
  accel_random_walk: 0.010404509246709251
