# The live demo's faults (config/demo.yaml): every fault condition of docs/architecture.md
# on its own vehicle and rotor, one after the other, and one vehicle that stays
# nominal. Times are simulation seconds from the plant's start; the vehicles
# take off from the ground and hover at 6 m by 8 s.
name: demo
events:
  - {vehicle: 1, fault: {condition: abrupt, rotor: 1, severity: 0.45, onset: 12.0}}
  - {vehicle: 2, fault: {condition: destabilize, rotor: 2, severity: 0.7, onset: 14.0}}
  - {vehicle: 3, fault: {condition: loss_signal, rotor: 3, severity: 0.3, onset: 16.0}}
  - {vehicle: 4, fault: {condition: stabilize, rotor: 4, severity: 0.35, onset: 18.0, ramp: 4.0}}
  - {vehicle: 5, fault: {condition: failure, rotor: 2, onset: 22.0}}
