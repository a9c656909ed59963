# One Iris on the ground at the origin; 30 s in lockstep.
clock: lockstep
duration: 30.0          # [s] simulated
seed: 1
control_rate: 250.0     # [Hz]
imu_rate: 500.0         # [Hz]
peer_timeout: 10.0      # [s]
vehicles:
  - model: ../vehicles/iris.yaml
    id: 1
    position: [0.0, 0.0, 0.0]
