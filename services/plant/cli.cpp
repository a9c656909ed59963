#include "plant/cli.hpp"

#include <spdlog/spdlog.h>

#include "util/app.hpp"

namespace rotorguard::plant {

const char* plant_about() {
  return "rotorguard-plant: quadrotor plant (CVODE rigid-body and motor dynamics, IMU model) as a DDS "
         "service. Publishes rotorguard/imu, rotorguard/ground_truth (the fault label of every IMU sample), rotorguard/state and rotorguard/vehicle_event, "
         "one rotorguard/record/step per step for recorders, rotorguard/record/flight per vehicle, and "
         "exchanges one rotorguard/control/state_batch and command_batch per step with the controller. In lockstep the run is deterministic for a seed and goes as fast as "
         "the controller answers; in realtime it paces to the wall clock.";
}

void add_plant_options(CLI::App& app, PlantCommandLine& cl) {
  app.add_option("-c,--config", cl.config_path, "Plant YAML (clock, duration, rates, vehicles)")->capture_default_str();
  app.add_option("--clock", cl.clock, "Override the clock mode")->check(CLI::IsMember({"lockstep", "realtime"}));
  app.add_option("--duration", cl.duration, "Override the simulated duration [s]")->check(CLI::Range(0.0, 1e7));
  app.add_option("--seed", cl.seed, "Override the IMU noise seed")->check(CLI::NonNegativeNumber);
  dds::add_dds_options(app, cl.options.dds);
  app.add_option("--plant-id", cl.options.plant_id,
                 "Id of this plant's batches, for rotorguard-controller --plant-id (0: the process id)")
      ->capture_default_str();
  app.add_option("--wait-imu-readers", cl.options.wait_imu_readers,
                 "Before the first step (either clock), wait for this many readers of rotorguard/imu and rotorguard/imu/batch together")
      ->check(CLI::NonNegativeNumber)->capture_default_str();
  app.add_option("--start-delay", cl.options.start_delay_s,
                 "After the readers matched (--wait-*), wait this many wall seconds more before the first step: a "
                 "reader across a lossy link can match the writer seconds after the writer matched it, and a "
                 "best-effort one misses every sample before")
      ->check(CLI::Range(0.0, 3600.0))->capture_default_str();
  app.add_option("--wait-state-readers", cl.options.wait_state_readers,
                 "... and this many readers of rotorguard/state")
      ->check(CLI::NonNegativeNumber)->capture_default_str();
  app.add_option("--wait-truth-readers", cl.options.wait_truth_readers,
                 "... and this many readers of rotorguard/ground_truth")
      ->check(CLI::NonNegativeNumber)->capture_default_str();
  app.add_option("--wait-recorders", cl.options.wait_recorders,
                 "... and this many recorders (readers of rotorguard/record/step)")
      ->check(CLI::NonNegativeNumber)->capture_default_str();
  app.add_flag("--wait-injector", cl.options.wait_injector,
         "Before the first step, wait for a fault injector's complete scenario (its manifest, "
         "fault and wind events; subscribed to again after each 10 s without it)");
  app.add_option("--status-period", cl.options.status_period_s, "Log each vehicle's state every this many simulated seconds (0: off)")
      ->capture_default_str();
}

PlantConfig resolve(PlantCommandLine& cl) {
  PlantConfig config = load_plant_config(util::resolve_shipped(cl.config_path));
  if (!cl.clock.empty()) config.clock = cl.clock == "realtime" ? ClockMode::kRealtime : ClockMode::kLockstep;
  if (cl.duration >= 0) config.duration_s = cl.duration;
  if (cl.seed >= 0) config.seed = static_cast<std::uint64_t>(cl.seed);
  if (config.clock == ClockMode::kLockstep && config.duration_s <= 0) {
    throw std::runtime_error("lockstep needs a finite --duration");
  }
  dds::resolve_domain(cl.options.dds);
  cl.options.dds.name = "rotorguard-plant";
  return config;
}

int report(const RunStats& s) {
  spdlog::info("done: {:.2f} s simulated in {:.2f} s wall ({:.1f}x real time), {} steps, {} IMU samples{}{}{}",
               s.sim_seconds, s.wall_seconds, s.wall_seconds > 0 ? s.sim_seconds / s.wall_seconds : 0.0, s.steps,
               s.imu_samples, s.imu_unheard ? fmt::format(" ({} with no reader)", s.imu_unheard) : "",
               s.crashed ? fmt::format(", {} crashed", s.crashed) : "",
               s.overruns ? fmt::format(", {} overruns", s.overruns) : "");
  spdlog::info("profile: step {:.3f} s (DDS write {:.3f} s, integration+IMU+control-free rest {:.3f} s), "
         "waiting {:.3f} s, other {:.3f} s",
               s.step_seconds, s.publish_seconds, s.step_seconds - s.publish_seconds, s.wait_seconds,
               s.wall_seconds - s.step_seconds - s.wait_seconds);
  if (s.sim_failed > 0) spdlog::warn("{} vehicle(s) lost to a simulation failure (their flights ended early)", s.sim_failed);
  if (!s.failure.empty()) {
    spdlog::error("{}", s.failure);
    return 1;
  }
  return s.record_failures > 0 ? 3 : 0;  // a recorder missed steps: the run's recording is incomplete
}

}  // namespace rotorguard::plant
