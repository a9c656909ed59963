// rotorguard-fault-injector: plays a fault scenario to the plants over DDS.
#include <spdlog/spdlog.h>

#include <chrono>
#include <cmath>
#include <thread>

#include "dds/types.hpp"
#include "fault_injector/scenario.hpp"
#include "util/app.hpp"

using namespace rotorguard;
namespace rgdds = rotorguard::dds;

namespace {
std::uint64_t to_ns(double s) { return static_cast<std::uint64_t>(std::llround(s * 1e9)); }
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"rotorguard-fault-injector: publishes the timed rotor faults of a scenario YAML on "
               "rotorguard/fault_command (reliable, transient-local: a plant that joins later still gets them), "
               "and its gain switches on rotorguard/gain_command (the paper's controller faults), then stays up until "
               "stopped so that late joiners are served."};
  util::CommonOptions common;
  util::add_common_options(app, common);
  std::string scenario_path;
  rgdds::ParticipantOptions options;
  app.add_option("-s,--scenario", scenario_path, "Scenario YAML (events: vehicle + fault)")->required();
  rotorguard::dds::add_dds_options(app, options);
  return util::run_main(app, argc, argv, [&] {
    util::init_logging("fault-injector", common.log_level);
    auto& stop = util::install_stop_signals();
    const fault_injector::Scenario scenario = fault_injector::load_scenario(util::resolve_shipped(scenario_path));
    rotorguard::dds::resolve_domain(options);
    options.name = "rotorguard-fault-injector";
    rgdds::Participant participant(options);
    auto writer = participant.writer<rotorguard::FaultCommand>(rgdds::stream::kFaultCommand,
                                                               rgdds::profile::kLatchedWriter);
    const auto count = static_cast<std::uint32_t>(scenario.events.size());
    for (std::uint32_t i = 0; i < count; ++i) {
      const auto& e = scenario.events[i];
      rotorguard::FaultCommand c;
      c.vehicle_id(e.vehicle_id);
      c.event_id(i);
      c.event_count(count);
      c.condition(static_cast<rotorguard::FaultCondition>(static_cast<int>(e.fault.condition)));
      c.rotor(static_cast<std::uint8_t>(e.fault.rotor));
      c.severity(e.fault.severity);
      c.onset_ns(to_ns(e.fault.onset_s));
      c.duration_ns(to_ns(e.fault.duration_s));
      c.ramp_s(e.fault.ramp_s);
      c.vibration_force(e.fault.vibration_force);
      c.dropout_mean_s(e.fault.dropout_mean_s);
      c.seed(e.fault.seed);
      if (!writer.write(c)) throw std::runtime_error("cannot publish fault event " + std::to_string(i));
      spdlog::info("vehicle {}: {} on rotor {} (severity {:.2f}) at t={:.3f}s{}", e.vehicle_id,
                   dynamics::condition_name(e.fault.condition), e.fault.rotor, e.fault.severity, e.fault.onset_s,
                   e.fault.duration_s > 0 ? fmt::format(" for {:.3f}s", e.fault.duration_s) : "");
    }
    auto gain_writer = participant.writer<rotorguard::GainCommand>(rgdds::stream::kGainCommand,
                                                                   rgdds::profile::kLatchedWriter);
    for (std::uint32_t i = 0; i < scenario.gains.size(); ++i) {
      const auto& g = scenario.gains[i];
      rotorguard::GainCommand c;
      c.vehicle_id(g.vehicle_id);
      c.event_id(i);
      c.at_ns(to_ns(g.at_s));
      c.name(g.name);
      c.gains_yaml(g.gains_yaml);
      if (!gain_writer.write(c)) throw std::runtime_error("cannot publish gain switch " + std::to_string(i));
      spdlog::info("vehicle {}: gains '{}' at t={:.3f}s", g.vehicle_id, g.name, g.at_s);
    }
    spdlog::info("scenario '{}': {} fault(s) and {} gain switch(es) published; serving late joiners until stopped",
                 scenario.name, count, scenario.gains.size());
    while (!stop.load()) std::this_thread::sleep_for(std::chrono::milliseconds(50));
    return 0;
  });
}
