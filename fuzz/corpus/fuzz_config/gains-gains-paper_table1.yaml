# Controller gains before fault injection: the paper's Table 1
# ("Gain parameters of PID controller before fault injection",
# the paper "Fault Detection in Rotors of Quadcopter UAV Using Convolutional Neural Network", section 3.2). rotorguard's default set.
# Schema and loader: common/control/gains.hpp (every key optional, these are the defaults).
name: paper_table1

attitude:            # outer proportional loops on the tilt error
  roll_p: 8.57       # [1/s] Table 1 row 3 "Outer proportional loop control for roll", Kp = 8.57
  pitch_p: 8.5       # [1/s] Table 1 row 1 "Outer proportional loop control for pitch", Kp = 8.5
  max_rate: 3.84     # [rad/s] rate setpoint limit; not in the paper (PX4 MC_ROLLRATE_MAX 220 deg/s)

rate:                # inner PI loops on body rate, output in normalised torque (see below)
  roll:              # Table 1 row 4 "Inner PI control for roll angular velocity", Kp = Ki = 0.04
    p: 0.04          # [1/(rad/s)]
    i: 0.04          # [1/rad]
    integrator_limit: 0.05  # [1] not in the paper: 1.46 N m on the Iris, ~half its roll authority
  pitch:             # Table 1 row 2 "Inner PI control for pitch angular velocity", Kp = Ki = 0.04
    p: 0.04
    i: 0.04
    integrator_limit: 0.05

yaw:                 # Table 1 row 5 "PID control for yaw", Kp = Ki = Kd = 4.28
  p: 4.28            # [1/rad]     on the yaw angle error, wrapped to [-pi, pi]
  i: 4.28            # [1/(rad s)]
  d: 4.28            # [1/(rad/s)] on the measured body yaw rate
  integrator_limit: 1.5   # [1] not in the paper: 0.21 N m on the Iris

# Unit mapping of the paper's dimensionless torque (not in the paper; gains.hpp):
# one unit of normalised torque about axis j = I_jj * alpha_ref_j [N m].
# roll/pitch 1000 rad/s^2: rate-loop crossover Kp*alpha_ref = 40 rad/s (36 with
#   the motor lag), 4.7x the 8.5 rad/s attitude loop, 60 deg phase margin with the
#   12.5 ms motor lag and a 250 Hz loop (46 deg with the 25 ms spin-down lag).
# yaw 2.5 rad/s^2: the yaw loop s^3 + Kd a s^2 + Kp a s + Ki a has its real pole
#   at 9.7 rad/s and a dominant pair with zeta 0.47 (Kp = Ki = Kd caps zeta at
#   0.5 for any a: ~35% overshoot to a yaw step is the paper's own gains);
#   1 rad of yaw error asks 0.59 N m, inside the Iris's ~0.8 N m at hover.
torque_unit_angular_accel: [1000.0, 1000.0, 2.5]   # [rad/s^2] roll, pitch, yaw

position:            # not in the paper: PX4 multicopter defaults (acceleration units)
  horizontal_p: 0.95 # [1/s] MPC_XY_P
  vertical_p: 1.0    # [1/s] MPC_Z_P
  horizontal_velocity:
    p: 1.8           # [(m/s^2)/(m/s)] MPC_XY_VEL_P_ACC
    i: 0.4           # [(m/s^2)/m]     MPC_XY_VEL_I_ACC
    d: 0.2           # [(m/s^2)/(m/s^2)] MPC_XY_VEL_D_ACC
    integrator_limit: 3.0  # [m/s^2] ~ 17 deg of tilt for wind
  vertical_velocity:
    p: 4.0           # MPC_Z_VEL_P_ACC
    i: 2.0           # MPC_Z_VEL_I_ACC
    d: 0.0           # MPC_Z_VEL_D_ACC
    integrator_limit: 4.0  # [m/s^2] covers a +-40% thrust/mass mismatch

limits:
  max_horizontal_speed: 12.0  # [m/s] MPC_XY_VEL_MAX
  max_speed_up: 3.0           # [m/s] MPC_Z_VEL_MAX_UP
  max_speed_down: 1.5         # [m/s] MPC_Z_VEL_MAX_DN
  max_tilt: 0.6108652         # [rad] 35 deg
  thrust_min: 0.12            # [1] of the total max thrust (MPC_THR_MIN)
  thrust_max: 0.9             # [1] keeps 10% headroom for attitude control
