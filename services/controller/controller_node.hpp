// The controller service: takes each plant's rotorguard/control/state_batch,
// flies each vehicle's mission with the cascaded PID controller (common/control)
// and answers every batch with a command batch of the same stamp, so that a
// lockstep plant can step; the commands also go out per vehicle on
// rotorguard/motor_command when anyone subscribes.
// Publishes the active mission (latched) and the setpoint whenever the target
// waypoint changes. One process controls any number of vehicles (keyed by id).
#pragma once

#include <atomic>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "control/cascade.hpp"
#include "control/mission.hpp"
#include "dds/types.hpp"
#include "config/print_schema.hpp"

namespace rotorguard::controller {

struct ControllerConfig {
  dynamics::VehicleParams vehicle = dynamics::VehicleParams::iris();  // the model the controller assumes
  std::map<std::uint32_t, dynamics::VehicleParams> vehicles;          // per vehicle, over `vehicle` (missions.vehicles[].vehicle)
  control::ControllerGains gains{};
  double control_rate_hz = 250.0;   // dt of the first step of a vehicle
  double peer_timeout_s = 30.0;     // longest wait for a plant to appear (0: forever)
  bool waypoints_relative_to_start = true;  // shift waypoint missions by each vehicle's start
  control::MissionConfig default_mission{};
  std::map<std::uint32_t, control::MissionConfig> missions;  // per-vehicle overrides
};

struct ControllerOptions {
  dds::ParticipantOptions dds;
  // Serve only the plant of this id (rotorguard-plant --plant-id); 0: every plant.
  // Two controllers on one domain must each serve their own plant.
  std::uint32_t plant_id = 0;
  // Lockstep: subscribe to the plant's states only once a fault injector's whole
  // scenario (manifest and every gain switch) has arrived, so that gain switches
  // act on the same step in every run.
  bool wait_injector = false;
  // Lockstep: subscribe to the plant's states only once this many readers of
  // rotorguard/motor_command matched (an inference service whose model reads
  // the commands), so that it hears the first step's commands too.
  int wait_command_readers = 0;
};

config::Schema controller_schema();
config::FileSchema controller_file_schema();
ControllerConfig load_controller_config(const std::string& path);

struct ControllerStats {
  std::uint64_t states = 0;     // states answered
  std::uint64_t commands_failed = 0;
  std::size_t vehicles = 0;
  std::size_t finished = 0;
};

class ControllerNode {
 public:
  ControllerNode(const ControllerConfig& config, const ControllerOptions& options);
  ~ControllerNode();

  // Serves until *stop; throws if no plant appears within peer_timeout.
  ControllerStats run(const std::atomic<bool>& stop);
  // Controls one state (the DDS callback; public for tests): nullopt when the
  // vehicle is not flying (crashed, finished).
  std::optional<dynamics::MotorCommands> control(const rotorguard::VehicleState& state);

 private:
  struct Vehicle {
    Vehicle(const ControllerConfig& cfg, const dynamics::VehicleParams& model, const control::MissionConfig& mission,
            const Eigen::Vector3d& start, double yaw, double ground_z, std::uint64_t t0_ns);
    control::CascadedController controller;
    control::MissionPlanner planner;
    std::uint64_t t0_ns;
    std::uint64_t last_stamp_ns;
    std::size_t waypoint = static_cast<std::size_t>(-1);
    bool done = false;
    // Gain switches not yet due, by time (listener thread only).
    std::vector<std::pair<std::uint64_t, control::ControllerGains>> gain_switches;
  };
  void on_batch(const rotorguard::StateBatch& batch);
  void on_gains(const rotorguard::GainCommand& cmd);
  bool scenario_complete();
  void subscribe_states();
  Vehicle& vehicle_for(const rotorguard::VehicleState& state);
  void publish_mission(std::uint32_t id, const Vehicle& v);
  void publish_setpoint(std::uint32_t id, std::uint64_t stamp, const control::Setpoint& sp, std::size_t index);

  ControllerConfig config_;
  dds::MatchCounter command_readers_;  // must outlive participant_
  std::unique_ptr<dds::Participant> participant_;
  dds::Writer<rotorguard::MotorCommand> command_writer_;
  dds::Writer<rotorguard::CommandBatch> batch_writer_;
  dds::Writer<rotorguard::Setpoint> setpoint_writer_;
  dds::Writer<rotorguard::Mission> mission_writer_;
  std::unique_ptr<dds::Reader<rotorguard::StateBatch>> state_reader_;
  std::unique_ptr<dds::Reader<rotorguard::GainCommand>> gain_reader_;
  std::unique_ptr<dds::Reader<rotorguard::ScenarioManifest>> manifest_reader_;
  ControllerOptions options_;
  std::set<std::pair<std::uint32_t, std::uint32_t>> seen_gains_;  // (vehicle, event), guarded by mu_
  std::optional<rotorguard::ScenarioManifest> manifest_;            // guarded by mu_
  // Switches for vehicles not seen yet (guarded by mu_).
  std::map<std::uint32_t, std::vector<std::pair<std::uint64_t, control::ControllerGains>>> early_gains_;

  std::mutex mu_;  // vehicles_ and stats_: the DDS listener thread vs run()
  std::map<std::uint32_t, std::unique_ptr<Vehicle>> vehicles_;
  ControllerStats stats_;
  rotorguard::MotorCommand command_msg_;
  rotorguard::CommandBatch batch_msg_;  // listener thread only
};

}  // namespace rotorguard::controller
