// libFuzzer target: every YAML configuration loader on arbitrary text. The
// first byte picks the loader (plant, controller gains, vehicle model, campaign,
// launch file, IMU pipeline profile), the rest is the file. A bad file must end in an exception
// (ConfigError names file:line:key); anything else (a crash, a sanitizer
// report, a hang) is a finding.
#include <cstdint>
#include <exception>

#include "control/gains.hpp"
#include "dynamics/imu_pipeline_params.hpp"
#include "dynamics/vehicle.hpp"
#include "scenario/campaign.hpp"
#include "fuzz_input.hpp"
#include "launch/launch_config.hpp"
#include "plant/plant.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static rotorguard::fuzz::InputFile file("config.yaml");
  if (size < 1) return 0;
  const std::string& path = file.write(data + 1, size - 1);
  try {
    switch (data[0] % 6) {
      case 0: rotorguard::plant::load_plant_config(path); break;
      case 1: rotorguard::control::load_gains(path); break;
      case 2: rotorguard::dynamics::load_vehicle(path); break;
      case 3: rotorguard::scenario::load_campaign(path); break;
      case 4: rotorguard::launch::load_launch_config(path); break;
      default: rotorguard::dynamics::load_imu_pipeline(path); break;
    }
  } catch (const std::exception&) {
    // refused with a message: what a bad file must get
  }
  return 0;
}
