# PX4 SITL Iris (Gazebo iris.sdf), the default vehicle of docs/architecture.md.
# Body FRD; rotors in PX4 quad-X order.
name: iris
mass: 1.5                         # [kg]
inertia: [0.029125, 0.029125, 0.055225]  # [kg m^2]
# imbalance: each propeller's residual imbalance as fitted, the in-plane force
# it makes at hover speed (793 rad/s): 0.3 N is 0.48 g mm, a propeller balanced
# as well as a hobby balancer leaves it. It is the motor line of a real flight
# log's IMU spectrum (0.2 m/s^2 each here) and moves with the rotor's speed.
rotors:
  - {position: [ 0.13,  0.22, 0.0], direction: ccw, imbalance: 0.30}   # 1 front-right
  - {position: [-0.13, -0.20, 0.0], direction: ccw, imbalance: 0.38}   # 2 rear-left
  - {position: [ 0.13, -0.22, 0.0], direction: cw,  imbalance: 0.26}   # 3 front-left
  - {position: [-0.13,  0.20, 0.0], direction: cw,  imbalance: 0.34}   # 4 rear-right
thrust_constant: 5.84e-6          # [N s^2], thrust = k omega^2
moment_constant: 0.06             # [m], drag torque = km thrust
motor_tau_up: 0.0125              # [s]
motor_tau_down: 0.025             # [s]
max_rotor_speed: 1100.0           # [rad/s]
linear_drag: [0.1, 0.1, 0.15]     # [N s/m], body frame
# Yaw damping (the frame's and the propellers' in-plane drag), sized so that
# a vehicle that lost a rotor, its yaw given up, spins at about 25 rad/s, the
# order of the spin rates reported for quadrotors flown on three rotors;
# below 1 rad/s (every nominal flight) it is under 1e-3 N m.
angular_drag: [0.0, 0.0, 6.4e-4]  # [N m s^2], torque = -c w|w|
crash_speed: 2.0                  # [m/s] touchdown faster than this is a crash
crash_tilt: 1.0                   # [rad] touchdown tilted more than this is a crash
imu:
  gyro_noise_density: 1.8665e-4   # [rad/s/sqrt(Hz)]
  gyro_random_walk: 3.8785e-5     # [rad/s^2/sqrt(Hz)]
  accel_noise_density: 0.00186    # [m/s^2/sqrt(Hz)]
  accel_random_walk: 0.006        # [m/s^3/sqrt(Hz)]
