# Nominal flights only, to measure false alarms per flight-hour: the default
# campaign's vehicles, missions, winds, gusts, payloads and gain switches, no
# fault, 600 flights of 60 s (10 flight-hours: none in them bounds the rate
# below 0.37 per hour, 95%; 0.1 per hour takes 37 h), half of them in strong
# turbulence as in the default campaign's nominal flights. Evaluate a model on
# all of its flights:
#   rotorguard-campaign --preset nominal --seed 2 --out nominal.sqlite
#   rotorguard-eval --model M --data nominal.sqlite --flights all --report DIR
name: nominal
description: nominal flights only (false alarms per flight-hour), the default campaign otherwise
flights: 600
duration: 60.0
control_rate: 250.0
imu_rate: 500.0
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
