# Two faults in one flight: the family campaign (family.yaml: the same first
# faults, winds, missions, gains and vehicles for a seed) where half of the
# fault flights get a second fault on another rotor, its condition drawn with
# equal weights, its values from the same ranges; 40% of those start it with
# the first, the others 2-10 s after (both then last to the end of the
# flight). The flights' labels stay their first fault's; every sample's
# ground truth says each rotor's condition and remaining effectiveness.
#   rotorguard-campaign --preset family-double --seed 1 --out double.sqlite
name: family-double
description: "the family campaign with a second fault on another rotor in half of the fault flights"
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
  second:
    probability: 0.5
    together: 0.4
    gap: [2.0, 10.0]
    conditions: {stabilize: 1, abrupt: 1, destabilize: 1, loss_signal: 1, failure: 1}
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
