# The paper's data set ("Fault Detection in Rotors of Quadcopter UAV Using Convolutional Neural Network": 100 flights, six conditions), flown for real:
# every flight 60 s with the IMU at 500 Hz, airborne at 25 m (the altitude of the
# paper's samples), random waypoints at up to 4 m/s, steady wind of 0-6 m/s from
# any direction with light Dryden turbulence (the paper's section 3.2 varies wind
# speed and angle; its samples show 1.9-5.1 m/s). The paper injects its faults by
# switching the PID gains from its Table 1 to its Table 2: half of the flights get
# that switch at the fault's onset (for hover flights at a drawn time), recorded
# beside the label, not as one (docs/architecture.md).
#   rotorguard-campaign --preset paper --seed 1 --out paper.sqlite
name: paper
description: the paper's 100 flights, six conditions, Table 2 gain switches, wind speed and angle
flights: 100
duration: 60.0
control_rate: 250.0
imu_rate: 500.0
vehicle: ../vehicles/iris.yaml
gains: ../gains/paper_table1.yaml
start_altitude: 25.0
spacing: 60.0
labels: {hover: 1, stabilize: 1, abrupt: 1, destabilize: 1, loss_signal: 1, failure: 1}
rotors: [1, 2, 3, 4]
fault:
  onset: [10.0, 40.0]
  severity:
    stabilize: [0.1, 0.4]
    abrupt: [0.15, 0.6]
    destabilize: [0.3, 1.0]
    loss_signal: [0.1, 0.4]
    failure: [1.0, 1.0]
gain_switch:
  probability: 0.5
  file: ../gains/paper_table2.yaml
wind:
  speed: [0.0, 6.0]
  direction: [0.0, 6.283185307179586]
  turbulence_w20: [0.0, 5.0]
payload: [0.0, 0.0]
mission:
  kinds: {hover: 0, random: 1}
  box: 30.0
  speed: [2.0, 4.0]
  waypoints: 6
