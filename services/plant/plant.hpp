// The plant: integrates one or many vehicles together on a shared simulation
// clock, samples their IMUs and reports states and contact events through a
// PlantOutput. No DDS here: the service adapter (plant_node) owns the DDS side and
// tests drive this class directly.
//
// Time is integer nanoseconds so that every service stamps samples identically:
// control step k ends at k * control_period_ns, IMU sample j at j * imu_period_ns.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "config/schema.hpp"
#include "dynamics/imu.hpp"
#include "dynamics/imu_pipeline.hpp"
#include "dynamics/vehicle_sim.hpp"
#include "dynamics/wind.hpp"
#include "dynamics/battery.hpp"
#include "config/print_schema.hpp"

namespace rotorguard::plant {

enum class ClockMode { kLockstep, kRealtime };

struct VehicleSpec {
  std::uint32_t id = 1;
  dynamics::VehicleParams params = dynamics::VehicleParams::iris();
  Eigen::Vector3d start_position{0, 0, 0};  // NED [m], on the ground (z = 0) or above
  double start_yaw = 0.0;                   // [rad]
  std::vector<dynamics::RotorFault> faults; // rotor faults of this flight
  dynamics::WindParams wind{};               // steady wind, turbulence and gusts
  double payload_kg = 0.0;                   // carried at the centre of gravity: adds mass only
  // Seed of this vehicle's random streams (IMU noise, turbulence), each derived
  // from it and the id; none: the plant's seed. Lets a vehicle fly the same in
  // any plant, whatever else that plant flies.
  std::optional<std::uint64_t> seed;
  std::string tag;                           // free text recorded with the flight
  std::string vehicle_file_text;             // the vehicle file as read (recorded with the flight)
};

struct PlantConfig {
  ClockMode clock = ClockMode::kLockstep;
  double duration_s = 30.0;       // simulated time to fly; 0 = until stopped
  std::uint64_t seed = 1;         // IMU noise; each vehicle derives its own stream
  double control_rate_hz = 250.0;
  double imu_rate_hz = 500.0;      // the IMU stream's rate: an IMU pipeline's output_rate
  // Every vehicle's IMU comes through this autopilot pipeline (imu_pipeline:
  // a profile in config/imu/), whatever its vehicle file says; none: each
  // vehicle's own (imu.pipeline), or the truth point-sampled at imu_rate.
  std::optional<dynamics::ImuPipelineParams> imu_pipeline;
  double peer_timeout_s = 10.0;   // lockstep: longest wait for the controller
  // realtime: longest a vehicle flies on its last motor command; then the
  // failsafe cuts its motors (flight termination) until commands come again.
  double command_hold_s = 0.5;
  // The propellers' residual imbalance: in closed form on the IMU (fast), or
  // integrated by CVODE (the reference; dynamics::ImbalanceModel).
  dynamics::ImbalanceModel imbalance = dynamics::ImbalanceModel::kClosedForm;
  std::vector<VehicleSpec> vehicles;
};

config::Schema plant_schema();
config::FileSchema plant_file_schema();
// Loads a plant YAML; throws config::ConfigError.
PlantConfig load_plant_config(const std::string& path);

// As rotorguard::VehicleEventKind (idl/VehicleEvent.idl), in its order.
enum class EventKind { kSpawned, kTookOff, kLanded, kCrashed, kFinished, kFailsafe, kCommandsBack, kSimFailed };

class PlantOutput {
 public:
  virtual ~PlantOutput() = default;
  // One IMU sample and its ground-truth label (the fault active at its stamp).
  virtual void on_imu(std::uint32_t vehicle_id, std::uint64_t stamp_ns, std::uint64_t seq,
                      const dynamics::ImuReading& reading, const dynamics::FaultLabel& label) = 0;
  virtual void on_state(std::uint32_t vehicle_id, std::uint64_t stamp_ns,
                        const dynamics::RigidBodyState& state) = 0;
  virtual void on_event(std::uint32_t vehicle_id, std::uint64_t stamp_ns, EventKind kind,
                        double impact_speed, const std::string& detail) = 0;
  // After start(), every step() and finish(): every state of stamp_ns is out.
  virtual void on_states_done(std::uint64_t /*stamp_ns*/) {}
};

class Plant {
 public:
  Plant(const PlantConfig& config, PlantOutput& out);

  // Emits SPAWNED events and every vehicle's state at t = 0.
  void start();
  // Integrates every flying vehicle over one control period with its held command,
  // emitting IMU samples in time order, contact events, then the states at the new
  // time. Crashed vehicles stay where they fell and emit nothing more. A
  // vehicle the integrator cannot carry any further (CVODE fails on it) ends
  // there alone: a kSimFailed event with the integrator's reason, its last
  // state, and nothing more from it; the others fly on.
  void step();
  // Emits FINISHED events and final states (phase finished) for vehicles still flying.
  void finish();

  std::uint64_t now_ns() const noexcept { return now_ns_; }
  std::uint64_t control_period_ns() const noexcept { return control_period_ns_; }
  bool duration_elapsed() const noexcept;

  std::size_t size() const noexcept { return vehicles_.size(); }
  std::uint32_t id(std::size_t slot) const noexcept { return vehicles_[slot].id; }
  std::optional<std::size_t> slot_of(std::uint32_t vehicle_id) const noexcept;
  // A vehicle that still needs commands (not crashed).
  bool flying(std::size_t slot) const noexcept { return !vehicles_[slot].sim->crashed() && !vehicles_[slot].failed; }
  // Vehicles whose integration failed (kSimFailed).
  std::size_t failed_count() const noexcept;
  std::size_t flying_count() const noexcept;
  void set_command(std::size_t slot, const dynamics::MotorCommands& u) noexcept;
  // Adds a rotor fault to vehicle `slot` (between steps). Returns false if its
  // onset has already passed: it then acts from now on.
  bool add_fault(std::size_t slot, const dynamics::RotorFault& fault);
  // Replaces vehicle `slot`'s wind (steady, turbulence, gusts) from the next step
  // on; the turbulence filters keep their state, so the change has no jump beyond
  // the one asked for.
  void set_wind(std::size_t slot, const dynamics::WindParams& wind);
  const dynamics::VehicleSimulator& simulator(std::size_t slot) const noexcept { return *vehicles_[slot].sim; }
  const VehicleSpec& spec(std::size_t slot) const noexcept { return config_.vehicles[slot]; }
  const PlantConfig& config() const noexcept { return config_; }
  // Ground truth of vehicle `slot` at t_ns: the fault condition active then.
  dynamics::FaultLabel label(std::size_t slot, std::uint64_t t_ns) const noexcept {
    return vehicles_[slot].sim->label(static_cast<double>(t_ns) * 1e-9);
  }

 private:
  struct Vehicle {
    std::uint32_t id;
    std::unique_ptr<dynamics::VehicleSimulator> sim;
    dynamics::ImuModel imu;
    std::unique_ptr<dynamics::ImuPipeline> pipeline;  // null: point sampling at imu_rate
    std::uint64_t imu_seq = 0;
    std::vector<dynamics::RotorFault> faults;
    std::unique_ptr<dynamics::DrydenTurbulence> turbulence;  // steady wind, turbulence, gusts
    dynamics::Battery battery{};
    bool failed = false;  // the integrator gave up on it (kSimFailed)
  };
  void step_vehicle(Vehicle& v, std::uint64_t end);
  // Its state as published: the integrator's, with the battery and the wind.
  static dynamics::RigidBodyState reported_state(const Vehicle& v);
  void emit_contact_events(Vehicle& v);

  PlantConfig config_;
  PlantOutput& out_;
  std::vector<Vehicle> vehicles_;
  std::uint64_t control_period_ns_;
  std::uint64_t imu_period_ns_;
  std::uint64_t now_ns_ = 0;
  std::uint64_t next_imu_ns_;
};

// Seeds for independent per-vehicle random streams (splitmix64 of seed and id).
std::uint64_t derive_seed(std::uint64_t seed, std::uint64_t stream) noexcept;

}  // namespace rotorguard::plant
