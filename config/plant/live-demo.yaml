# The live demo's plant (config/demo.yaml): six Iris in real time for 34 s, 6 m
# apart, in a light breeze with light turbulence. Vehicle 6 has no fault.
clock: realtime
duration: 34.0          # [s]
seed: 7
control_rate: 250.0     # [Hz]
imu_rate: 500.0         # [Hz]
peer_timeout: 10.0      # [s]
vehicles:
  - model: ../vehicles/iris.yaml
    id: 1
    count: 6
    spacing: 6.0
    wind: {speed: 2.0, direction: 1.0, turbulence_w20: 3.0}
