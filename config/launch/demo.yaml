# The smallest live run: the plant and the controller as two processes over
# Fast DDS in real time (the main job, with every service, is config/demo.yaml).
# One Iris takes off, flies a 10 m square at 5 m, comes back and lands; the
# plant prints what the vehicle does once a second. The run ends when the plant's 55 s are up; Ctrl-C stops it earlier.
#   build/bin/rotorguard-launch config/launch/demo.yaml
name: demo
stop_timeout: 5.0
services:
  - name: controller
    exec: rotorguard-controller
    args: [--config, config/controller/demo.yaml]
  - name: plant
    exec: rotorguard-plant
    args: [--config, config/plant/demo.yaml, --status-period, "1.0"]
    ends_run: true
    delay: 0.5
