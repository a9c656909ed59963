# The default campaign (default.yaml: the same labels, faults, winds, missions
# and gains for a seed) flown by a family of vehicles instead of the Iris
# alone: each flight draws its own quad-X of 0.5-3 kg from
# config/vehicles/quadx-family.yaml (recorded with the flight); the fault
# forces and payloads scale with the drawn vehicle (campaign.hpp).
#   rotorguard-campaign --preset family --seed 1 --out family.sqlite
name: family
description: "the default campaign on a family of quad-X vehicles of 0.5-3 kg"
flights: 880
duration: 60.0
control_rate: 250.0
imu_rate: 500.0
vehicle: ../vehicles/iris.yaml
vehicle_family: ../vehicles/quadx-family.yaml
gains: ../gains/paper_table1.yaml
spacing: 30.0
# hover is one label; each fault condition is four (its weight is spread over the rotors)
labels: {hover: 2, stabilize: 4, abrupt: 4, destabilize: 4, loss_signal: 4, failure: 4}
rotors: [1, 2, 3, 4]
fault:
  onset: [18.0, 45.0]
  severity:
    stabilize: [0.1, 0.4]
    abrupt: [0.15, 0.6]
    destabilize: [0.3, 1.0]
    loss_signal: [0.1, 0.4]
    failure: [1.0, 1.0]
  ramp: [3.0, 10.0]
  vibration_force: [1.0, 3.0]   # destabilize: imbalance [N per unit severity at hover speed]
  # abrupt: a struck blade's imbalance [N per unit severity]: 0.1 g lost at
  # 0.1 m from the hub is already 6 N at hover speed (793 rad/s)
  blade_imbalance: [5.0, 20.0]
  dropout_mean: [0.02, 0.1]
# The paper's gain change, on its own clock: switched at the fault's onset (the
# default without `at`), Table 2's oscillation only ever came with a fault, and
# a model trained so called every nominal flight on those gains faulty.
gain_switch:
  probability: 0.15
  share_of_hover: 0.5
  file: ../gains/paper_table2.yaml
  at: [5.0, 55.0]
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
