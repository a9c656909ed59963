# The live demo's plant (config/demo.yaml): six quad-X of three sizes in real
# time for 34 s, 6 m apart, in a light breeze with light turbulence: the Iris
# (1.5 kg: vehicles 1, 2 and 6), and two of the family the default model was
# trained on (config/vehicles/quadx-family.yaml), 2.76 kg (3 and 4) and
# 0.58 kg (5). Vehicle 6 has no fault.
clock: realtime
duration: 34.0          # [s]
seed: 7
control_rate: 250.0     # [Hz]
imu_rate: 500.0         # [Hz]
peer_timeout: 10.0      # [s]
vehicles:
  - {model: ../vehicles/iris.yaml, id: 1, position: [0, 0, 0], wind: &breeze {speed: 2.0, direction: 1.0, turbulence_w20: 3.0}}
  - {model: ../vehicles/iris.yaml, id: 2, position: [0, 6, 0], wind: *breeze}
  - {model: ../vehicles/quadx-2.76kg.yaml, id: 3, position: [0, 12, 0], wind: *breeze}
  - {model: ../vehicles/quadx-2.76kg.yaml, id: 4, position: [6, 0, 0], wind: *breeze}
  - {model: ../vehicles/quadx-0.58kg.yaml, id: 5, position: [6, 6, 0], wind: *breeze}
  - {model: ../vehicles/iris.yaml, id: 6, position: [6, 12, 0], wind: *breeze}
