# Controller gains after fault injection: the paper's Table 2
# ("Gain parameters of PID controller after fault injection",
# the paper "Fault Detection in Rotors of Quadcopter UAV Using Convolutional Neural Network", section 3.2). The paper injects its
# "controller fault" by switching to these gains in flight; rotorguard's
# CascadedController::set_gains() does so without a jump in any integral.
# Only the attitude cascade changes; position loops and limits stay Table 1's.
# Schema and loader: common/control/gains.hpp.
name: paper_table2

attitude:
  roll_p: 13.87      # [1/s] Table 2 row 3, Kp = 13.87
  pitch_p: 13.98     # [1/s] Table 2 row 1, Kp = 13.98
  max_rate: 3.84     # [rad/s] as Table 1 (not in the paper)

rate:
  roll:              # Table 2 row 4, Kp = 0.52, Ki = 0.03
    p: 0.52          # [1/(rad/s)] 13x Table 1: crossover ~200 rad/s with the
                     # 1000 rad/s^2 mapping, past the motor bandwidth. On the
                     # Iris this is a ~31 Hz bang-bang roll limit cycle (motors
                     # 0 <-> full, +-0.3 rad/s, +-0.002 rad of roll) that the
                     # vehicle survives: the faulty behaviour this set stands for
                     # (common/control/tests/closed_loop_test.cpp)
    i: 0.03          # [1/rad]
    integrator_limit: 0.05
  pitch:             # Table 2 row 2 reads "Ki=0.05, Ki" in the source: the Kp
                     # cell is garbled. Kp keeps Table 1's 0.04; Ki = 0.05.
    p: 0.04          # [1/(rad/s)] (garbled in Table 2, Table 1 value kept)
    i: 0.05          # [1/rad]
    integrator_limit: 0.05

yaw:                 # Table 2 row 5, Kp = 2.56, Ki = 0.06, Kd = 6.9
  p: 2.56
  i: 0.06
  d: 6.9
  integrator_limit: 1.5

# Same mapping as Table 1 (see paper_table1.yaml): a gain set, not a new vehicle.
torque_unit_angular_accel: [1000.0, 1000.0, 2.5]   # [rad/s^2]

position:            # PX4 defaults, as Table 1
  horizontal_p: 0.95
  vertical_p: 1.0
  horizontal_velocity: {p: 1.8, i: 0.4, d: 0.2, integrator_limit: 3.0}
  vertical_velocity: {p: 4.0, i: 2.0, d: 0.0, integrator_limit: 4.0}

limits:
  max_horizontal_speed: 12.0
  max_speed_up: 3.0
  max_speed_down: 1.5
  max_tilt: 0.6108652
  thrust_min: 0.12
  thrust_max: 0.9
