// rotorguard-fault-injector: plays a fault scenario to the plants and controllers over DDS
// (the scenario: common/scenario; its publication: injector_node.hpp).
#include <chrono>
#include <thread>

#include <unistd.h>

#include "fault_injector/injector_node.hpp"
#include "scenario/campaign.hpp"
#include "util/app.hpp"
#include "config/print_schema.hpp"
#include "scenario/scenario.hpp"
#include "control/gains.hpp"
#include "dynamics/vehicle.hpp"
#include "dynamics/vehicle_family.hpp"

using namespace rotorguard;
namespace rgdds = rotorguard::dds;

int main(int argc, char** argv) {
  CLI::App app{"rotorguard-fault-injector: publishes a scenario's timed rotor faults on rotorguard/fault_command, "
               "its gain switches (the paper's controller faults) on rotorguard/gain_command, its wind changes on "
               "rotorguard/wind_command and a manifest of it on rotorguard/scenario, all reliable and "
               "transient-local (a plant that joins later still gets them), then stays up until stopped. The "
               "scenario is a YAML file (--scenario) or drawn from a campaign spec with a seed (--campaign, --seed)."};
  util::CommonOptions common;
  util::add_common_options(app, common);
  scenario::ScenarioSource source;
  rgdds::ParticipantOptions options;
  auto* scenario_opt = app.add_option("-s,--scenario", source.scenario_path, "Scenario YAML (events, gains, winds)");
  auto* campaign_opt = app.add_option("--campaign", source.campaign_path,
                                      "Campaign spec YAML (e.g. config/campaigns/paper.yaml): draw the scenario from it");
  app.add_option("--seed", source.seed, "Seed of the draw from --campaign")->capture_default_str()->needs(campaign_opt);
  app.add_option("--shard", source.shard, "With --campaign: play shard I/N's flights only (every N-th from the I-th, as "
                                   "rotorguard-campaign --shard flies them)")
      ->capture_default_str()->needs(campaign_opt);
  app.add_option("--vehicle", source.vehicle,
                 "With --campaign: every flight on this vehicle file instead of the spec's vehicle or family, the "
                 "fault forces and payloads scaled to it (as rotorguard-campaign --vehicle flies them)")
      ->check(CLI::ExistingFile)
      ->needs(campaign_opt);
  app.add_option("--flights", source.flights,
                 "With --campaign: this many flights instead of the spec's (as rotorguard-campaign --flights draws them)")
      ->check(CLI::Range(1, 1000000))
      ->needs(campaign_opt);
  app.add_option("--fault-reaction", source.fault_reaction,
                 "With --campaign: the spec's fault_reaction.flights overridden (off, on, paired: a paired campaign's "
                 "twins get the same faults), as rotorguard-campaign --fault-reaction flies them")
      ->check(CLI::IsMember({"off", "on", "paired"}))
      ->needs(campaign_opt);
  scenario_opt->excludes(campaign_opt);
  rotorguard::dds::add_dds_options(app, options);
  rotorguard::config::add_print_schema(app, "rotorguard-fault-injector", {rotorguard::scenario::scenario_file_schema(), rotorguard::scenario::campaign_file_schema(), rotorguard::control::gains_file_schema(), rotorguard::dynamics::vehicle_file_schema(), rotorguard::dynamics::vehicle_family_file_schema()});
  return util::run_main(app, argc, argv, [&] {
    util::init_logging("fault-injector", common.log_level);
    if (source.scenario_path.empty() == source.campaign_path.empty()) {
      throw CLI::RequiredError("--scenario or --campaign");
    }
    auto& stop = util::install_stop_signals();
    rgdds::resolve_domain(options);
    options.name = "rotorguard-fault-injector";
    fault_injector::FaultInjectorNode node(options, scenario::load_or_draw(source),
                                           static_cast<std::uint32_t>(::getpid()));
    node.publish();
    while (!stop.load()) std::this_thread::sleep_for(std::chrono::milliseconds(50));
    return 0;
  });
}
