# Nominal flights only through PX4's sensor_combined pipeline at 250 Hz
# (config/imu/px4.yaml), to measure the PX4 models' false alarms per
# flight-hour: the nominal preset's flights (the default campaign's vehicles,
# missions, winds, gusts, payloads and gain switches, no fault), 360 flights of
# 60 s (6 flight-hours), half of them in strong turbulence. The README's
# figures for px4-250 are over seeds 2, 3 and 5 (18 flight-hours):
#   rotorguard-campaign --preset px4-nominal --seed 3 --out px4-nominal-3.sqlite
#   rotorguard-eval --model config/models/px4-250.rgm --data px4-nominal-3.sqlite --flights all --report DIR
name: px4-nominal
description: nominal flights only through the px4 IMU pipeline at 250 Hz (false alarms per flight-hour of the PX4 models)
flights: 360
duration: 60.0
control_rate: 250.0
imu_rate: 250.0
imu_pipeline: ../imu/px4.yaml
vehicle: ../vehicles/iris.yaml
gains: ../gains/paper_table1.yaml
spacing: 30.0
labels: {hover: 1, stabilize: 0, abrupt: 0, destabilize: 0, loss_signal: 0, failure: 0}
rotors: [1, 2, 3, 4]
gain_switch:
  probability: 0.15
  file: ../gains/paper_table2.yaml
wind:
  speed: [0.0, 10.0]
  direction: [0.0, 6.283185307179586]
  turbulence_w20: [0.0, 8.0]
  strong_turbulence: {share_of_hover: 0.5, turbulence_w20: [12.0, 20.0]}
  gusts: {probability: 0.33, at: [5.0, 55.0], amplitude: [1.0, 6.0], duration: [0.5, 3.0]}
  change: {probability: 0.2, at: [10.0, 50.0]}
payload: [0.0, 0.5]
mission:
  kinds: {hover: 1, random: 2}
  altitude: [5.0, 12.0]
  box: 15.0
  speed: [0.5, 3.0]
  waypoints: 5
# The detector the fault reaction flies on (--fault-reaction): the model for
# this stream.
fault_reaction:
  model: ../models/px4-250.rgm
