// rotorguard-inference: the live fault detector.
#include <spdlog/spdlog.h>

#include "dynamics/holds.hpp"
#include "inference/inference_node.hpp"
#include "util/app.hpp"

using namespace rotorguard;

int main(int argc, char** argv) {
  CLI::App app{
      "rotorguard-inference: subscribes to rotorguard/imu (every vehicle, keyed by vehicle_id; or rotorguard/imu/batch "
      "with --imu-batch), pushes each sample "
      "from the DDS callback into a lock-free ring, and on its own thread runs the CNN sample by sample (each causal "
      "layer computes only its newest output) with one window per vehicle. Publishes rotorguard/detection for every "
      "sample (or every --stride-th): the label of the window ending there, class probabilities, margin, a debounced "
      "state (ALARM once a fault label held for its condition's hold, cleared after --release-ms of hover), and the "
      "sample-to-publish latency; and rotorguard/inference_health about once a second: samples in, drops by reason, "
      "ring high-water mark, latency p50/p99. Non-finite, implausible, duplicate and out-of-order samples are dropped "
      "and counted; a gap in a vehicle's stamps restarts its window; a vehicle silent for --forget-after is "
      "forgotten. Stop it with SIGINT or SIGTERM."};
  util::CommonOptions common;
  util::add_common_options(app, common);
  inference::InferenceOptions o;
  o.model = "config/models/default.rgm";
  std::vector<std::string> hold_for;
  app.add_option("--model", o.model, "Model file (rotorguard-train); it must end its time axis in last_step")
      ->capture_default_str();
  app.add_option("--imu-rate", o.engine.imu_rate_hz, "The IMU stream's rate [Hz]; the model must be trained at it")
      ->check(CLI::Range(1.0, 100000.0))->capture_default_str();
  app.add_option("--stride", o.engine.stride, "Publish every N-th detection of a vehicle (the CNN sees every sample)")
      ->check(CLI::Range(1, 100000))->capture_default_str();
  app.add_option("--max-vehicles", o.engine.max_vehicles, "Vehicles at once (their windows are made at start)")
      ->check(CLI::Range(1, 100000))->capture_default_str();
  app.add_option("--ring", o.ring_capacity, "IMU samples the ring holds between the DDS thread and the CNN")
      ->check(CLI::Range(16, 1 << 24))->capture_default_str();
  app.add_flag("--best-effort", o.imu_best_effort,
               "Subscribe to rotorguard/imu best effort (sensor-data QoS: a late sample is lost, never waited for) "
               "instead of reliable (lossless; what lockstep runs need)");
  std::string when_full = "drop";
  app.add_option("--when-full", when_full,
                 "A full ring: drop the newest sample and count it (real time: the DDS thread never waits), or wait "
                 "for room (lossless lockstep runs with a reliable IMU reader: the plant's writer waits in turn)")
      ->check(CLI::IsMember({"drop", "wait"}))->capture_default_str();
  app.add_flag("--imu-batch", o.imu_batch,
               "Subscribe to rotorguard/imu/batch instead: one sample per plant and control step with every "
               "vehicle's IMU samples of that step, this process's --vehicles picked out of it. DDS then carries "
               "one sample per step instead of one per vehicle and IMU tick (the way to serve large simulated "
               "fleets); a step's samples arrive together at its end");
  app.add_option("--gap-factor", o.engine.gap_factor,
                 "A stamp step beyond this many sample periods restarts the window, unless --fill-max covers it")
      ->check(CLI::Range(1.01, 1e6))->capture_default_str();
  app.add_option("--fill-max", o.engine.fill_max,
                 "Up to this many missing samples in a row (lost on the network) are filled in, on the straight line "
                 "between the samples either side, instead of restarting the window (0: every gap beyond "
                 "--gap-factor restarts it). For best-effort links that lose samples: at 10% loss 8 keeps the "
                 "windows classifying (accuracy about 0.8 against 0.99 without loss) where every two losses in a "
                 "row would restart them; off by default, since the filled-in windows are the less accurate ones")
      ->check(CLI::Range(0, 32))->capture_default_str();
  app.add_option("--restart-after", o.engine.restart_after,
                 "This many samples in a row behind a vehicle's last stamp, each later than the one before, restart "
                 "its window (a restarted plant, or the stream after a sample stamped far ahead); fewer are dropped "
                 "as out of order")
      ->check(CLI::Range(1, 1000000))->capture_default_str();
  app.add_option("--forget-after", o.forget_after_s, "Forget a vehicle silent this long [s]")
      ->check(CLI::Range(0.01, 1e6))->capture_default_str();
  app.add_option("--hold-ms-for", hold_for,
                 "COND=MS: how long a fault label must hold before the debounced state is ALARM (defaults: "
                 "stabilize=2000 abrupt=100 destabilize=100 loss_signal=1000 failure=100, as rotorguard-eval); "
                 "repeatable")
      ->take_all();
  app.add_option("--release-ms", o.engine.release_ms, "Hover this long ends an alarm [ms]")
      ->check(CLI::Range(0.0, 1e7))->capture_default_str();
  app.add_option("--health-period", o.health_period_s,
                 "Between two rotorguard/inference_health samples [s]; each asserts the health writer's liveliness, "
                 "whose lease is 3 s (config/dds/rotorguard.xml), hence at most 2.5")
      ->check(CLI::Range(0.01, 2.5))->capture_default_str();
  app.add_option("--instance", o.instance_id,
                 "This process's id in rotorguard/inference_health (default: $ROTORGUARD_INSTANCE + 1 under "
                 "rotorguard-launch, else 1)");
  rotorguard::dds::VehicleShareOptions share;
  rotorguard::dds::add_vehicle_options(app, share, "it classifies");
  app.add_option("--wait-detection-readers", o.wait_detection_readers,
                 "Subscribe to the IMU only once this many readers of rotorguard/detection are matched (lockstep "
                 "runs with a recorder: no detection is published before it listens)")
      ->check(CLI::Range(0, 32))->capture_default_str();
  app.add_option("--wait-timeout", o.wait_timeout_s, "How long to wait for them [s]")
      ->check(CLI::Range(0.1, 3600.0))->capture_default_str();
  rotorguard::dds::add_dds_options(app, o.dds);
  return util::run_main(app, argc, argv, [&] {
    util::init_logging("inference", common.log_level);
    for (const std::string& kv : hold_for) dynamics::set_hold(o.engine.hold_ms, kv, "--hold-ms-for");
    o.model = util::resolve_shipped(o.model);
    o.wait_when_full = when_full == "wait";  // with --best-effort refused by InferenceNode
    o.vehicles = rotorguard::dds::resolve_vehicles(share);
    if (app.count("--instance") == 0) {
      if (const char* i = std::getenv("ROTORGUARD_INSTANCE"); i && *i) o.instance_id = std::stoul(i) + 1;
    }
    auto& stop = util::install_stop_signals();
    rotorguard::dds::resolve_domain(o.dds);
    o.dds.name = "rotorguard-inference";
    inference::InferenceNode node(o);
    spdlog::info("{}: {} classes, {} network(s), receptive field {} samples, {} multiply-adds per sample; up to {} "
                 "vehicles at once, vehicle ids {} from {}; instance {}",
                 o.model, node.engine().classes(), node.engine().network().members(), node.engine().receptive_field(),
                 node.engine().network().multiply_adds_per_sample(), o.engine.max_vehicles, o.vehicles.text(),
                 rotorguard::dds::topic_name(o.imu_batch ? rotorguard::dds::stream::kImuBatch
                                                         : rotorguard::dds::stream::kImu),
                 o.instance_id);
    const inference::InferenceStats s = node.run(stop);
    const auto& c = s.counters;
    spdlog::info("done: {} samples in, {} detections published ({} refused by DDS); dropped: ring full {}, "
                 "non-finite {}, implausible {}, duplicate {}, out of order {}, no slot {}; {} window restarts, "
                 "{} vehicles forgotten; {} lost upstream, {} filled in; ring high-water {} of {}, {} waits for room",
                 s.samples_in, s.published, s.write_failures, s.dropped_ring_full, c.non_finite, c.implausible,
                 c.duplicate, c.out_of_order, c.no_slot, c.resets, c.forgotten, c.lost_upstream, c.filled, s.ring_high_water, o.ring_capacity,
                 s.ring_full_waits);
    return 0;
  });
}
