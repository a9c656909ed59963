#include "replay/replay.hpp"

namespace rotorguard::replay {

const char* replay_about() {
  return "rotorguard-replay: publishes a recording's or a flight log's IMU on DDS again, in real time (or "
         "--speed times it) or as fast as its readers take it (--fast), on rotorguard/imu or PX4's "
         "sensor_combined topic, so that rotorguard-inference, rotorguard-monitor and any DDS tool run on a "
         "real flight. It waits for its readers, publishes, waits for their acknowledgements and exits.";
}

void add_replay_options(CLI::App& app, ReplayRequest& r) {
  app.add_option("source", r.src, "Recording (.sqlite) or flight log (.ulg, .bin, .csv)")->required()->check(CLI::ExistingFile);
  app.add_option("--format", r.format, "auto (by the file's extension), recording, ulog, dataflash or csv")
      ->check(CLI::IsMember({"auto", "recording", "ulog", "dataflash", "csv"}))
      ->capture_default_str();
  app.add_option("--columns", r.columns, "A CSV's column map, as rotorguard-import --columns");
  app.add_option("--imu-instance", r.instance, "A DataFlash log's IMU instance")->check(CLI::Range(0, 7))->capture_default_str();
  app.add_option("--flights", r.flights, "Only these flights (a recording's ids), e.g. --flights 1,3")->delimiter(',');
  app.add_option("--as", r.as, "rotorguard (rotorguard/imu, reliable) or px4 (rt/[uav_<id>/]fmu/out/sensor_combined, best effort)")
      ->check(CLI::IsMember({"rotorguard", "px4"}))
      ->capture_default_str();
  auto* speed_opt = app.add_option("--speed", r.speed, "Times real time")->check(CLI::Range(0.01, 1000.0))->capture_default_str();
  app.add_flag("--fast", r.fast, "As fast as the readers take it (reliable rotorguard/imu only)")->excludes(speed_opt);
  app.add_option("--wait-readers", r.readers, "Readers to wait for before publishing (0: none)")
      ->check(CLI::Range(0, 1000))->capture_default_str();
  app.add_option("--wait-timeout", r.wait_s, "Longest wait for them [s]")->check(CLI::Range(0.0, 3600.0))->capture_default_str();
  r.po.name = "rotorguard-replay";
  dds::add_dds_options(app, r.po);
}

}  // namespace rotorguard::replay
