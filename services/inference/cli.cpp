#include "inference/cli.hpp"

#include <spdlog/spdlog.h>

#include <cstdlib>

#include "labels/holds.hpp"
#include "util/app.hpp"

namespace rotorguard::inference {

const char* inference_about() {
  return
      "rotorguard-inference: subscribes to rotorguard/imu (every vehicle, keyed by vehicle_id; or rotorguard/imu/batch "
      "with --imu-batch), pushes each sample "
      "from the DDS callback into a lock-free ring, and on its own thread runs the CNN sample by sample (each causal "
      "layer computes only its newest output) with one window per vehicle. Publishes rotorguard/detection for every "
      "sample (or every --stride-th): the label of the window ending there, class probabilities, margin, a debounced "
      "state (ALARM once a fault label held for its condition's hold, cleared after --release-ms of hover), every "
      "rotor's condition and remaining effectiveness (a model with per-rotor heads estimates both; without them the "
      "label's rotor has its condition), and the sample-to-publish latency; rotorguard/fault_status per vehicle when its debounced state changes and every "
      "--status-period otherwise (PX4's motor_failure_mask, per-rotor condition and confidence); alarms only in the "
      "air (--arm); and "
      "rotorguard/inference_health about once a second: samples in, drops by reason, "
      "ring high-water mark, latency p50/p99. Non-finite, implausible, duplicate and out-of-order samples are dropped "
      "and counted; a gap in a vehicle's stamps restarts its window; a vehicle silent for --forget-after is "
      "forgotten. With --source px4 or ardupilot it reads the autopilot's own IMU topic instead (see --source). "
      "Stop it with SIGINT or SIGTERM.";
}

void add_inference_options(CLI::App& app, InferenceCommandLine& cl) {
  app.add_option("--source", cl.source,
                 "Whose IMU stream: rotorguard (rotorguard/imu, keyed by vehicle_id), px4 (PX4's uXRCE-DDS "
                 "rt/[<ns>/]fmu/out/sensor_combined, px4_msgs::msg::dds_::SensorCombined_) or ardupilot (AP_DDS's "
                 "rt/[<ns>/]ap/imu/experimental/data, sensor_msgs::msg::dds_::Imu_, FLU converted to FRD); the "
                 "foreign ones best effort, one reader per vehicle's namespace")
      ->check(CLI::IsMember({"rotorguard", "px4", "ardupilot"}))->capture_default_str();
  app.add_option("--model", cl.o.model,
                 "Model file (rotorguard-train); it must end its time axis in last_step. Default: "
                 "config/models/family-commands-3.rgm for --source rotorguard (the quad-X family's, which reads "
                 "rotorguard/motor_command beside the IMU; config/models/default.rgm reads the IMU alone); for px4 "
                 "and ardupilot the shipped config/models/<source>[-*].rgm whose IMU rate is within 15% of the "
                 "stream's");
  app.add_option("--imu-rate", cl.imu_rate,
                 "The IMU stream's rate [Hz], or auto: the median spacing of the first vehicle's first 64 samples "
                 "(held meanwhile, none lost). The model must be trained at it (foreign sources: within 15%). "
                 "Default 500 for rotorguard, auto for px4 and ardupilot")
      ->check([](const std::string& v) -> std::string {
        if (v == "auto") return {};
        try {
          const double r = std::stod(v);
          if (r >= 1.0 && r <= 100000.0) return {};
        } catch (const std::exception&) {
        }
        return "'" + v + "' is neither auto nor a rate in 1..100000 Hz";
      });
  app.add_option("--px4-topic", cl.o.px4_topic,
                 "--source px4: sensor_combined (rt/[<ns>/]fmu/out/sensor_combined) or vehicle_imu "
                 "(rt/[<ns>/]fmu/out/vehicle_imu: delta angle and velocity over their periods; add it to PX4's "
                 "dds_topics.yaml)")
      ->check(CLI::IsMember({"sensor_combined", "vehicle_imu"}))->capture_default_str();
  app.add_option("--namespaces", cl.o.namespaces,
                 "Foreign sources: read these namespaces only, as NS=ID,... (uav_1=1,uav_2=2; =ID for the topic "
                 "without one). Default: every namespace whose writer is discovered, its id the namespace's "
                 "trailing integer (px4_3 is 3), else the next free id (logged)");
  app.add_option("--vehicle-id", cl.o.vehicle_id, "Foreign sources: the vehicle id of the topic without a namespace")
      ->check(CLI::Range(0u, 0xffffffffu))->capture_default_str();
  app.add_option("--ardupilot-frame", cl.o.ardupilot_frame,
                 "--source ardupilot: the body frame of the IMU's values: auto (from header.frame_id: FRD for "
                 "base_link_ned or *_frd, else ROS REP 103's FLU, converted to FRD), flu or frd")
      ->check(CLI::IsMember({"auto", "flu", "frd"}))->capture_default_str();
  app.add_option("--gyro-range", cl.o.engine.max_rate_rad_s,
                 "Gyro range [rad/s]: beyond it a value is dropped as implausible; a clipped sample at the range is "
                 "kept (and counted when flagged)")
      ->check(CLI::Range(0.1, 1000.0))->capture_default_str();
  app.add_option("--accel-range", cl.o.engine.max_force, "Accelerometer range [m/s^2], as --gyro-range")
      ->check(CLI::Range(1.0, 10000.0))->capture_default_str();
  app.add_option("--status-period", cl.o.engine.status_period_ms,
                 "rotorguard/fault_status: between two samples of a vehicle whose state holds [ms of stream time]; "
                 "a change of the debounced state is published at once")
      ->check(CLI::Range(1.0, 1e6))->capture_default_str();
  app.add_option("--stride", cl.o.engine.stride, "Publish every N-th detection of a vehicle (the CNN sees every sample)")
      ->check(CLI::Range(1, 100000))->capture_default_str();
  app.add_option("--max-vehicles", cl.o.engine.max_vehicles, "Vehicles at once (their windows are made at start)")
      ->check(CLI::Range(1, 100000))->capture_default_str();
  app.add_option("--ring", cl.o.ring_capacity, "IMU samples the ring holds between the DDS thread and the CNN")
      ->check(CLI::Range(16, 1 << 24))->capture_default_str();
  app.add_flag("--best-effort", cl.o.imu_best_effort,
               "Subscribe to rotorguard/imu best effort (sensor-data QoS: a late sample is lost, never waited for) "
               "instead of reliable (lossless; what lockstep runs need)");
  app.add_option("--when-full", cl.when_full,
                 "A full ring: drop the newest sample and count it (real time: the DDS thread never waits), or wait "
                 "for room (lossless lockstep runs with a reliable IMU reader: the plant's writer waits in turn)")
      ->check(CLI::IsMember({"drop", "wait"}))->capture_default_str();
  app.add_flag("--imu-batch", cl.o.imu_batch,
               "Subscribe to rotorguard/imu/batch instead: one sample per plant and control step with every "
               "vehicle's IMU samples of that step, this process's --vehicles picked out of it. DDS then carries "
               "one sample per step instead of one per vehicle and IMU tick (the way to serve large simulated "
               "fleets); a step's samples arrive together at its end");
  app.add_option("--gap-factor", cl.o.engine.gap_factor,
                 "A stamp step beyond this many sample periods restarts the window, unless --fill-max covers it")
      ->check(CLI::Range(1.01, 1e6))->capture_default_str();
  app.add_option("--fill-max", cl.o.engine.fill_max,
                 "Up to this many missing samples in a row (lost on the network) are filled in, on the straight line "
                 "between the samples either side, instead of restarting the window (0: every gap beyond "
                 "--gap-factor restarts it). For best-effort links that lose samples: at 10% loss 8 keeps the "
                 "windows classifying (accuracy about 0.8 against 0.99 without loss) where every two losses in a "
                 "row would restart them; off by default, since the filled-in windows are the less accurate ones")
      ->check(CLI::Range(0, 32))->capture_default_str();
  app.add_option("--command-wait", cl.o.engine.command_wait,
                 "A model that reads the motor commands (u1..u4, trained with input.motor_commands) takes them from "
                 "rotorguard/motor_command (--source rotorguard) or each vehicle's rt/[<ns>/]fmu/out/actuator_motors "
                 "(--source px4: add it to PX4's dds_topics.yaml; stamped with timestamp_sample); ArduPilot's AP_DDS "
                 "publishes none. Each IMU sample is classified with the newest command stamped at or before it, "
                 "as training pairs them; this many samples of a vehicle wait for theirs before the oldest goes on "
                 "with the newest command held (counted as commands_late in rotorguard/inference_health); 0: never "
                 "wait")
      ->check(CLI::Range(0, 32))->capture_default_str();
  app.add_option("--restart-after", cl.o.engine.restart_after,
                 "This many samples in a row behind a vehicle's last stamp, each later than the one before, restart "
                 "its window (a restarted plant, or the stream after a sample stamped far ahead); fewer are dropped "
                 "as out of order")
      ->check(CLI::Range(1, 1000000))->capture_default_str();
  app.add_option("--forget-after", cl.o.forget_after_s, "Forget a vehicle silent this long [s]")
      ->check(CLI::Range(0.01, 1e6))->capture_default_str();
  app.add_option("--hold-ms-for", cl.hold_for,
                 "COND=MS: how long a fault label must hold before the debounced state is ALARM (defaults: "
                 "stabilize=2000 abrupt=100 destabilize=100 loss_signal=1000 failure=30, as rotorguard-eval); "
                 "repeatable")
      ->take_all();
  app.add_option("--arm", cl.arm,
                 "When the debounced state may be ALARM: in-air (from --arm-after-takeoff after a take-off until "
                 "the vehicle lands, by its flight phase: rotorguard/vehicle_event's took_off and landed for "
                 "--source rotorguard, PX4's rt/[<ns>/]fmu/out/vehicle_land_detected for px4; AP_DDS publishes no "
                 "land state, so ardupilot vehicles are always armed; a vehicle whose phase was never heard is "
                 "armed) or always. Windows held off are published as GROUNDED, classified, with no alarm")
      ->check(CLI::IsMember({"in-air", "always"}))->capture_default_str();
  app.add_option("--arm-after-takeoff", cl.o.engine.arm_after_takeoff_ms,
                 "--arm in-air: the detector arms this long after a take-off [ms]: the ground's reaction going and "
                 "the climb's first push are what a model of another airframe has seen least of. A fault in "
                 "these first moments is named once they are over")
      ->check(CLI::Range(0.0, 600000.0))->capture_default_str();
  app.add_option("--release-ms", cl.o.engine.release_ms, "Hover this long ends an alarm [ms]")
      ->check(CLI::Range(0.0, 1e7))->capture_default_str();
  app.add_option("--min-fault-probability", cl.o.engine.min_fault_probability,
                 "A fault label below this probability counts as hover (0: argmax); default: the model file's own "
                 "rule (rotorguard-train's decision.min_fault_probability)")
      ->check(CLI::Range(0.0, 0.99));
  app.add_option("--min-fault-probability-for", cl.min_fault_probability_for,
                 "COND=P: condition COND's own threshold (stabilize, abrupt, destabilize, loss_signal, failure), "
                 "over --min-fault-probability's; repeatable; default: the model file's (none with "
                 "--min-fault-probability)")
      ->take_all();
  app.add_option("--weight-for", cl.weight_for,
                 "COND=W: weigh the probability of each of condition COND's labels by W (in [0.001, 1000]; 1: none) "
                 "before the decision, a prior shift (README, \"The decision rule: a condition's weight\"); repeatable; default: the "
                 "model file's (rotorguard-train's decision.weight_for), each COND given replacing its own")
      ->take_all();
  app.add_option("--health-period", cl.o.health_period_s,
                 "Between two rotorguard/inference_health samples [s]; each asserts the health writer's liveliness, "
                 "whose lease is 3 s (config/dds/rotorguard.xml), hence at most 2.5")
      ->check(CLI::Range(0.01, 2.5))->capture_default_str();
  app.add_option("--instance", cl.o.instance_id,
                 "This process's id in rotorguard/inference_health (default: $ROTORGUARD_INSTANCE + 1 under "
                 "rotorguard-launch, else 1)");
  dds::add_vehicle_options(app, cl.share, "it classifies");
  app.add_option("--wait-detection-readers", cl.o.wait_detection_readers,
                 "Subscribe to the IMU only once this many readers of rotorguard/detection are matched (lockstep "
                 "runs with a recorder: no detection is published before it listens)")
      ->check(CLI::Range(0, 32))->capture_default_str();
  app.add_option("--wait-timeout", cl.o.wait_timeout_s, "How long to wait for them [s]")
      ->check(CLI::Range(0.1, 3600.0))->capture_default_str();
  dds::add_dds_options(app, cl.o.dds);
}

InferenceOptions resolve(const CLI::App& app, InferenceCommandLine& cl) {
  InferenceOptions& o = cl.o;
  for (const std::string& kv : cl.hold_for) labels::set_hold(o.engine.hold_ms, kv, "--hold-ms-for");
  for (const std::string& kv : cl.min_fault_probability_for) {
    labels::set_condition_threshold(o.engine.min_fault_probability_for, kv, "--min-fault-probability-for");
  }
  for (const std::string& kv : cl.weight_for) {
    labels::set_condition_weight(o.engine.condition_weight, kv, "--weight-for");
  }
  o.source = parse_source(cl.source);
  o.engine.arm_in_air_only = cl.arm == "in-air";
  const bool foreign = o.source != Source::kRotorguard;
  // Foreign streams lose samples on best-effort links and their timing is
  // the autopilot's: an isolated lost sample is filled in unless told otherwise.
  if (foreign && app.count("--fill-max") == 0) o.engine.fill_max = 2;
  if (cl.imu_rate.empty()) cl.imu_rate = foreign ? "auto" : "500";
  o.imu_rate_auto = cl.imu_rate == "auto";
  if (!o.imu_rate_auto) o.engine.imu_rate_hz = std::stod(cl.imu_rate);
  if (o.model.empty() && !foreign) o.model = "config/models/family-commands-3.rgm";
  if (!o.model.empty()) o.model = util::resolve_shipped(o.model);
  // The shipped models for this source: the choice without --model, and
  // what a refused --model is told to run instead.
  if (foreign) o.shipped = shipped_models(o.source, util::resolve_shipped("config/models"));
  o.wait_when_full = cl.when_full == "wait";  // with --best-effort refused by InferenceNode
  o.vehicles = dds::resolve_vehicles(cl.share);
  if (app.count("--instance") == 0) {
    if (const char* i = std::getenv("ROTORGUARD_INSTANCE"); i && *i) o.instance_id = std::stoul(i) + 1;
  }
  dds::resolve_domain(o.dds);
  o.dds.name = "rotorguard-inference";
  return o;
}

void log_summary(const InferenceStats& s, const InferenceNode& node, const InferenceOptions& o) {
  const auto& c = s.counters;
  spdlog::info("done: {} samples in, {} detections published ({} refused by DDS); dropped: ring full {}, "
               "non-finite {}, implausible {}, duplicate {}, out of order {}, no slot {}; {} window restarts, "
               "{} vehicles forgotten; {} lost upstream, {} filled in, {} clipped; ring high-water {} of {}, {} waits for "
               "room; {} fault statuses; {} flight-phase reports, {} windows grounded",
               s.samples_in, s.published, s.write_failures, s.dropped_ring_full, c.non_finite, c.implausible,
               c.duplicate, c.out_of_order, c.no_slot, c.resets, c.forgotten, c.lost_upstream, c.filled, c.clipped,
               s.ring_high_water, o.ring_capacity, s.ring_full_waits, s.fault_statuses, c.phase_reports, c.grounded);
  if (node.engine() && node.engine()->reads_commands()) {
    spdlog::info("motor commands: {} taken, {} samples classified before theirs came, {} dropped, {} restarts of "
                 "a vehicle's commands gone back in time; {} of those samples at the end of their vehicle's stream",
                 c.commands, c.commands_late, c.commands_stale + s.commands_dropped_full, c.command_restarts,
                 c.commands_flushed);
  }
}

}  // namespace rotorguard::inference
