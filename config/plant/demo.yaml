# Demo: one Iris in real time for 55 s.
clock: realtime
duration: 55.0          # [s]
seed: 1
control_rate: 250.0     # [Hz]
imu_rate: 500.0         # [Hz]
peer_timeout: 10.0      # [s]
vehicles:
  - model: ../vehicles/iris.yaml
    id: 1
