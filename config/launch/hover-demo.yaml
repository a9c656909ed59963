# A hover run: the plant flies the default vehicle, the controller holds it, and
# the run is over when the plant has flown its scenario (it exits 0).
#   rotorguard-launch config/launch/hover-demo.yaml      (from the repository root)
# Schema: rotorguard-launch --help / --schema (tools/launch/launch_config.hpp).
# Relative paths in args are the launcher's working directory's.
name: hover-demo
stop_timeout: 5.0
services:
  - name: plant
    exec: rotorguard-plant
    args: [--config, config/plant/hover.yaml]
    ends_run: true
  - name: controller
    exec: rotorguard-controller
    args: [--config, config/controller/default.yaml]
