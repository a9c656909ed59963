# The nominal set (nominal.yaml: 600 fault-free flights of 60 s, 10
# flight-hours, the default campaign's missions, winds, gusts, payloads and
# gain switches) flown by the family of vehicles (family.yaml): each flight
# draws its own quad-X of 0.5-3 kg from config/vehicles/quadx-family.yaml, the
# payload scaled to it. False alarms per flight-hour of a model meant for any
# vehicle:
#   rotorguard-campaign --preset family-nominal --seed 2 --out family-nominal.sqlite
#   rotorguard-eval --model M --data family-nominal.sqlite --flights all --report DIR
name: family-nominal
description: nominal flights only (false alarms per flight-hour) on the family of quad-X vehicles
flights: 600
duration: 60.0
control_rate: 250.0
imu_rate: 500.0
vehicle: ../vehicles/iris.yaml
vehicle_family: ../vehicles/quadx-family.yaml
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
# The detector the fault reaction flies on (--fault-reaction): the family
# model, on the IMU and the motor commands (the Iris's default.rgm had 11 of 40
# nominal family flights reacted to in a paired campaign; this one none).
fault_reaction:
  model: ../models/family-commands-3.rgm
