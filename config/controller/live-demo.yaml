# The live demo's controller (config/demo.yaml): every vehicle takes off and
# holds 6 m above its start; vehicle 6 flies a 6 m square instead. Vehicles 3,
# 4 and 5 are not the Iris: each is flown with its own vehicle file. The
# fault reaction is on: each vehicle's controller acts on the live detector's
# alarm (vehicle 5, its rotor 2 lost, flies on three and lands).
vehicle: ../vehicles/iris.yaml
gains: ../gains/paper_table1.yaml
peer_timeout: 30.0
fault_reaction: {enabled: true}
missions:
  default: {type: hover, altitude_m: 6.0}
  waypoints_relative_to_start: true
  vehicles:
    - {id: 3, vehicle: ../vehicles/quadx-2.76kg.yaml, mission: {type: hover, altitude_m: 6.0}}
    - {id: 4, vehicle: ../vehicles/quadx-2.76kg.yaml, mission: {type: hover, altitude_m: 6.0}}
    - {id: 5, vehicle: ../vehicles/quadx-0.58kg.yaml, mission: {type: hover, altitude_m: 6.0}}
    - id: 6
      mission:
        type: waypoints
        cruise_speed: 1.5          # [m/s]
        waypoints:                 # NED relative to the start [m]
          - {position: [0, 0, -6], hold_s: 2.0}
          - {position: [6, 0, -6]}
          - {position: [6, 6, -6]}
          - {position: [0, 6, -6]}
          - {position: [0, 0, -6]}
