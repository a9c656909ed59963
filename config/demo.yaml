# The main job (README quick start, deploy/demo.sh): the whole live system in
# real time, every service its own process over Fast DDS. Six quad-X of three
# sizes take off (config/plant/live-demo.yaml);
# the fault injector strikes five of them, each with another fault condition on
# another rotor (config/scenarios/demo.yaml); rotorguard-inference runs the
# default model (config/models/family-commands-3.rgm: three networks trained on a
# family of quad-X vehicles of 0.5-3 kg, on the IMU and the motor commands) on
# every IMU sample with its command; the controller acts on each alarm (re-
# allocates around a weak rotor, lands the vehicle whose propeller is damaged,
# flies the one that lost rotor 2 on three rotors down to the ground); the
# recorder keeps everything, detections included; rotorguard-monitor shows each
# vehicle live, each fault being caught and each reaction, then a summary. The run ends with the plant's
# 34 s; Ctrl-C stops every process cleanly. Logs and the recording go to the
# run directory.
#   build/bin/rotorguard-launch config/demo.yaml
name: demo
run_dir: output/demo-{time}
stop_timeout: 10.0
services:
  - name: injector
    exec: rotorguard-fault-injector
    args: [--scenario, config/scenarios/demo.yaml]
    log: "{run_dir}/injector.log"
  - name: recorder
    exec: rotorguard-recorder
    args: [--out, "{run_dir}/demo.sqlite"]
    log: "{run_dir}/recorder.log"
  - name: inference
    exec: rotorguard-inference
    args: [--model, config/models/family-commands-3.rgm, --wait-detection-readers, "2"]
    log: "{run_dir}/inference.log"
  - name: monitor
    exec: rotorguard-monitor
    args: [--summary, "{run_dir}/monitor.json", --silence, "5"]
    console: true
  - name: controller
    exec: rotorguard-controller
    args: [--config, config/controller/live-demo.yaml, --log-level, warn]
    log: "{run_dir}/controller.log"
  - name: plant
    exec: rotorguard-plant
    args: [--config, config/plant/live-demo.yaml, --status-period, "0", --wait-imu-readers, "2",
           --wait-truth-readers, "1", --wait-recorders, "1", --wait-injector]
    log: "{run_dir}/plant.log"
    ends_run: true
    delay: 1.0
