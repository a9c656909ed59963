# A heavy-lift quad-X of 4.5 kg: outside quadx-family.yaml's 0.5-3 kg, the
# vehicle rotorguard's figures are reported on "out of family". The Iris
# scaled as the family scales it (arms as (mass / 1.5 kg)^0.5, inertia as
# mass x size^2, top rotor speed as 1 / size, motor lags as size),
# thrust-to-weight 2.0, residual imbalances 8% of the hover thrust, IMU noise
# 1.5x the Iris's. Fly a campaign on it with
#   rotorguard-campaign --preset default --vehicle config/vehicles/heavy-lift-4.5kg.yaml --out heavy.sqlite
name: heavy-lift-4.5kg
mass: 4.5                          # [kg]
inertia: [0.2621, 0.2621, 0.4970]  # [kg m^2]
rotors:
  - {position: [0.2252, 0.3811, 0], direction: ccw, imbalance: 0.8826}
  - {position: [-0.2252, -0.3464, 0], direction: ccw, imbalance: 0.8826}
  - {position: [0.2252, -0.3811, 0], direction: cw, imbalance: 0.8826}
  - {position: [-0.2252, 0.3464, 0], direction: cw, imbalance: 0.8826}
thrust_constant: 5.4707e-05        # [N s^2]
moment_constant: 0.06              # [m]
motor_tau_up: 0.02165              # [s]
motor_tau_down: 0.04330            # [s]
max_rotor_speed: 635.1             # [rad/s]
linear_drag: [0.30, 0.30, 0.45]
angular_drag: [0.0, 0.0, 0.00192]   # [N m s^2] yaw damping: the Iris's 6.4e-4 x mass / 1.5 kg, as the family scales it
crash_speed: 2
crash_tilt: 1
imu:
  gyro_noise_density: 0.000280
  gyro_random_walk: 5.818e-05
  accel_noise_density: 0.00279
  accel_random_walk: 0.0090
