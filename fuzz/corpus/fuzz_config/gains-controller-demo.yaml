# Demo: take off, fly a 10 m square at 5 m, come back and land.
vehicle: ../vehicles/iris.yaml
gains: ../gains/paper_table1.yaml
peer_timeout: 30.0
missions:
  default:
    type: waypoints
    cruise_speed: 2.0          # [m/s]
    waypoints:                 # NED relative to the start [m]; z = 0 is the ground
      - {position: [0, 0, -5], hold_s: 2.0}
      - {position: [10, 0, -5]}
      - {position: [10, 10, -5]}
      - {position: [0, 10, -5]}
      - {position: [0, 0, -5], hold_s: 2.0}
      - {position: [0, 0, 0]}  # land
