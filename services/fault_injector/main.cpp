// rotorguard-fault-injector: plays a fault scenario to the plants and controllers over DDS.
#include <spdlog/spdlog.h>

#include <chrono>
#include <cmath>
#include <thread>

#include <unistd.h>

#include "dds/types.hpp"
#include "fault_injector/campaign.hpp"
#include "fault_injector/scenario.hpp"
#include "util/app.hpp"

using namespace rotorguard;
namespace rgdds = rotorguard::dds;

namespace {
std::uint64_t to_ns(double s) { return static_cast<std::uint64_t>(std::llround(s * 1e9)); }
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"rotorguard-fault-injector: publishes a scenario's timed rotor faults on rotorguard/fault_command, "
               "its gain switches (the paper's controller faults) on rotorguard/gain_command, its wind changes on "
               "rotorguard/wind_command and a manifest of it on rotorguard/scenario, all reliable and "
               "transient-local (a plant that joins later still gets them), then stays up until stopped. The "
               "scenario is a YAML file (--scenario) or drawn from a campaign spec with a seed (--campaign, --seed)."};
  util::CommonOptions common;
  util::add_common_options(app, common);
  std::string scenario_path, campaign_path;
  std::uint64_t seed = 1;
  rgdds::ParticipantOptions options;
  auto* scenario_opt = app.add_option("-s,--scenario", scenario_path, "Scenario YAML (events, gains, winds)");
  auto* campaign_opt = app.add_option("--campaign", campaign_path,
                                      "Campaign spec YAML (e.g. config/campaigns/paper.yaml): draw the scenario from it");
  app.add_option("--seed", seed, "Seed of the draw from --campaign")->capture_default_str()->needs(campaign_opt);
  std::string shard = "1/1";
  app.add_option("--shard", shard, "With --campaign: play shard I/N's flights only (every N-th from the I-th, as "
                                   "rotorguard-campaign --shard flies them)")
      ->capture_default_str()->needs(campaign_opt);
  std::string vehicle;
  app.add_option("--vehicle", vehicle,
                 "With --campaign: every flight on this vehicle file instead of the spec's vehicle or family, the "
                 "fault forces and payloads scaled to it (as rotorguard-campaign --vehicle flies them)")
      ->check(CLI::ExistingFile)
      ->needs(campaign_opt);
  int flights = 0;
  app.add_option("--flights", flights,
                 "With --campaign: this many flights instead of the spec's (as rotorguard-campaign --flights draws them)")
      ->check(CLI::Range(1, 1000000))
      ->needs(campaign_opt);
  scenario_opt->excludes(campaign_opt);
  rotorguard::dds::add_dds_options(app, options);
  return util::run_main(app, argc, argv, [&] {
    util::init_logging("fault-injector", common.log_level);
    if (scenario_path.empty() == campaign_path.empty()) throw CLI::RequiredError("--scenario or --campaign");
    auto& stop = util::install_stop_signals();
    fault_injector::Scenario scenario;
    if (!scenario_path.empty()) {
      scenario = fault_injector::load_scenario(util::resolve_shipped(scenario_path));
    } else {
      auto spec = fault_injector::load_campaign(util::resolve_shipped(campaign_path));
      if (flights > 0) spec.flights = flights;
      if (!vehicle.empty()) fault_injector::fly_vehicle(spec, vehicle);
      scenario = fault_injector::scenario_of(
          fault_injector::shard_of(fault_injector::draw_campaign(spec, seed), fault_injector::parse_shard(shard)),
          spec.name, seed);
    }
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
      spdlog::debug("vehicle {}: {} on rotor {} (severity {:.2f}) at t={:.3f}s{}", e.vehicle_id,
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
      spdlog::debug("vehicle {}: gains '{}' at t={:.3f}s", g.vehicle_id, g.name, g.at_s);
    }
    auto wind_writer = participant.writer<rotorguard::WindCommand>(rgdds::stream::kWindCommand,
                                                                   rgdds::profile::kLatchedWriter);
    for (std::uint32_t i = 0; i < scenario.winds.size(); ++i) {
      const auto& w = scenario.winds[i];
      rotorguard::WindCommand c;
      c.vehicle_id(w.vehicle_id);
      c.event_id(i);
      c.at_ns(to_ns(w.at_s));
      c.speed(w.wind.speed);
      c.direction(w.wind.direction);
      c.turbulence_w20(w.wind.turbulence_w20);
      for (const auto& g : w.wind.gusts) {
        rotorguard::Gust x;
        x.onset(g.onset);
        x.duration(g.duration);
        x.amplitude(g.amplitude);
        x.direction(g.direction);
        x.down(g.down);
        c.gusts().push_back(x);
      }
      if (!wind_writer.write(c)) throw std::runtime_error("cannot publish wind change " + std::to_string(i));
      spdlog::debug("vehicle {}: wind {:.1f} m/s at t={:.3f}s", w.vehicle_id, w.wind.speed, w.at_s);
    }
    // The manifest goes last: whoever has it and as many events as it lists has the whole scenario.
    auto manifest_writer = participant.writer<rotorguard::ScenarioManifest>(rgdds::stream::kScenario,
                                                                            rgdds::profile::kLatchedWriter);
    rotorguard::ScenarioManifest m;
    m.injector_id(static_cast<std::uint32_t>(::getpid()));
    m.name(scenario.name);
    m.seed(scenario.seed);
    m.fault_events(count);
    m.gain_events(static_cast<std::uint32_t>(scenario.gains.size()));
    m.wind_events(static_cast<std::uint32_t>(scenario.winds.size()));
    if (!manifest_writer.write(m)) throw std::runtime_error("cannot publish the scenario manifest");
    spdlog::info("scenario '{}': {} fault(s), {} gain switch(es) and {} wind change(s) published; serving late "
                 "joiners until stopped",
                 scenario.name, count, scenario.gains.size(), scenario.winds.size());
    while (!stop.load()) std::this_thread::sleep_for(std::chrono::milliseconds(50));
    return 0;
  });
}
