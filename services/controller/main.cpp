// rotorguard-controller: the cascaded PID flight controller as a DDS service.
#include <spdlog/spdlog.h>

#include <optional>

#include "controller/controller_node.hpp"
#include "util/app.hpp"
#include "config/print_schema.hpp"
#include "control/gains.hpp"
#include "dynamics/vehicle.hpp"

using namespace rotorguard;

int main(int argc, char** argv) {
  CLI::App app{"rotorguard-controller: the paper's cascaded PID controller (position and altitude loops, "
               "P attitude loops, PI rate loops, PID yaw loop, quad-X mixer) as a DDS service. Takes each "
               "plant's rotorguard/control/state_batch and answers with a command_batch of the same stamp (also "
               "per vehicle on rotorguard/motor_command), and publishes rotorguard/mission and rotorguard/setpoint."};
  util::CommonOptions common;
  util::add_common_options(app, common);
  std::string config_path = "config/controller/default.yaml";
  std::string gains;
  controller::ControllerOptions options;
  rotorguard::dds::ParticipantOptions& dds_options = options.dds;
  app.add_option("-c,--config", config_path, "Controller YAML (vehicle, gains, missions)")->capture_default_str();
  app.add_option("--gains", gains, "Override the gains YAML (e.g. config/gains/paper_table2.yaml)");
  app.add_option("--plant-id", options.plant_id,
                 "Serve only the plant started with this --plant-id (0: every plant on the domain)")
      ->capture_default_str();
  app.add_flag("--wait-injector", options.wait_injector,
               "Lockstep: serve the plant only once a fault injector's whole scenario (every gain switch) arrived "
               "(subscribed to again after each 10 s without it)");
  std::optional<bool> react;
  app.add_option("--fault-reaction", react,
                 "Fault-tolerant control on (true) or off (false), over the config's fault_reaction.enabled: on, "
                 "the controller reads rotorguard/detection and acts on each vehicle's debounced alarm (a weak "
                 "rotor: re-allocate; a lost rotor: fly on three, yaw given up, and land; a damaged propeller: "
                 "gentler loops and land); a release returns to normal. Writes each reaction and release on "
                 "rotorguard/vehicle_event");
  app.add_option("--wait-command-readers", options.wait_command_readers,
                 "Lockstep: serve the plant only once this many readers of rotorguard/motor_command matched (an "
                 "inference service whose model reads the motor commands), so that they hear every step's command")
      ->check(CLI::Range(0, 64))->capture_default_str();
  rotorguard::dds::add_dds_options(app, dds_options);
  rotorguard::config::add_print_schema(app, "rotorguard-controller", {rotorguard::controller::controller_file_schema(), rotorguard::control::gains_file_schema(), rotorguard::dynamics::vehicle_file_schema()});
  return util::run_main(app, argc, argv, [&] {
    util::init_logging("controller", common.log_level);
    auto& stop = util::install_stop_signals();
    controller::ControllerConfig config = controller::load_controller_config(util::resolve_shipped(config_path));
    if (!gains.empty()) config.gains = control::load_gains(util::resolve_shipped(gains));
    if (react) config.fault_reaction = *react;
    rotorguard::dds::resolve_domain(dds_options);
    dds_options.name = "rotorguard-controller";
    controller::ControllerNode node(config, options);
    spdlog::info("gains '{}', fault reaction {}, serving on DDS domain {}", config.gains.name,
                 config.fault_reaction
                     ? fmt::format("on (vehicles {}{})", config.reaction_vehicles,
                                   config.reaction_wait
                                       ? fmt::format(", lockstep on the detection {:.0f} ms behind", config.reaction_lag_s * 1e3)
                                       : "")
                     : std::string("off"),
                 dds_options.domain_id);
    const controller::ControllerStats s = node.run(stop);
    spdlog::info("done: {} vehicle(s), {} finished, {} states answered{}{}", s.vehicles, s.finished, s.states,
                 s.commands_failed ? fmt::format(", {} commands failed", s.commands_failed) : "",
                 config.fault_reaction ? fmt::format(", {} reaction(s), {} release(s)", s.reactions, s.releases) : "");
    return 0;
  });
}
