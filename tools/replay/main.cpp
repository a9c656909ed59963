// rotorguard-replay SRC: a recording's or a flight log's IMU published again
// on DDS, in real time (or --speed times it) or as fast as its readers take
// it, so that rotorguard-inference, the monitor and any DDS tool run on a
// real flight.
//  - SRC: a rotorguard recording (.sqlite), or a log rotorguard-import reads
//    (.ulg PX4 ULog, .bin ArduPilot DataFlash, .csv with --columns), through
//    the importer's readers; a log's flights are numbered 1.. as imported.
//  - --as rotorguard: rotorguard/imu (ImuSample, keyed by the flight's id as
//    vehicle id, stamps as recorded), reliable: --fast blocks on the slowest
//    reader, nothing is lost. --as px4: PX4's uXRCE-DDS topic
//    rt/fmu/out/sensor_combined (rt/uav_<id>/fmu/out/... for several flights),
//    px4_msgs::msg::dds_::SensorCombined_, best effort as PX4's client writes
//    it, timestamps in us (a ULog's as logged, a recording's stamp_ns / 1000).
//  - The flight phase beside the IMU (the arm gate of rotorguard-inference
//    reads it): a recording's spawned/took_off/landed/crashed events, a log's
//    land detector (rotorguard-import's events), as rotorguard/vehicle_event
//    (--as rotorguard) or PX4's rt/[uav_<id>/]fmu/out/vehicle_land_detected
//    (--as px4: on each change and once a second, as PX4 publishes it).
//  - Time: every flight starts at once (each from its first sample); sample
//    k of a flight is published at its stamp minus the flight's first,
//    divided by --speed.
// Rather than a service of its own shape, a tool: it reads, publishes, waits
// for its readers' acknowledgements, and exits (replay/replay.hpp).
#include "config/print_schema.hpp"
#include "replay/replay.hpp"
#include "util/app.hpp"

using namespace rotorguard;

int main(int argc, char** argv) {
  CLI::App app{replay::replay_about(), "rotorguard-replay"};
  util::CommonOptions common;
  util::add_common_options(app, common);
  replay::ReplayRequest request;
  replay::add_replay_options(app, request);
  config::add_print_schema(app, "rotorguard-replay", {});
  return util::run_main(app, argc, argv, [&]() -> int {
    util::init_logging("replay", common.log_level);
    return replay::run_replay(request, util::install_stop_signals());
  });
}
