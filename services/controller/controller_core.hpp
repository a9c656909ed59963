// The controller's rules, without DDS: each vehicle's mission (shifted to
// where it starts, taken over in the air when it is first seen airborne), its
// cascaded PID controller and its gain schedule (switches due at a time,
// including those that arrive before the vehicle does). The DDS adapter
// (controller_node.hpp) converts samples to these plain structs, calls step()
// for each state of a batch on one thread and publishes what it returns.
//
// One thread calls step() and schedule_gains(): the core has no lock. Once a
// vehicle is known, step() allocates nothing and logs nothing.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "control/cascade.hpp"
#include "control/effectiveness.hpp"
#include "control/mission.hpp"
#include "control/reaction.hpp"
#include "controller/controller_config.hpp"
#include "dynamics/state.hpp"

namespace rotorguard::controller {

struct ControllerStats {
  std::uint64_t states = 0;     // states answered
  std::uint64_t commands_failed = 0;
  std::uint64_t reactions = 0;  // reactions entered (a change to a mode other than none)
  std::uint64_t releases = 0;   // returns to normal
  std::uint64_t rotor_corrections = 0;  // failure alarms taken for another rotor (at the alarm, or once after it)
  std::size_t vehicles = 0;
  std::size_t finished = 0;
};

// What one step did besides its command, for the adapter to publish or say.
struct StepEvents {
  bool new_vehicle = false;                 // first sight: its mission (mission_of()) is new
  const control::ControllerGains* switched = nullptr;  // the gains it switched to at this step (the last, if several)
  std::optional<std::size_t> waypoint;      // the target changed to this index
  control::Setpoint setpoint;               // the setpoint of this step (when waypoint is set)
  // The reaction changed at this step: to this one (kNone: released).
  std::optional<control::Reaction> reaction;
};

class ControllerCore {
 public:
  explicit ControllerCore(ControllerConfig config);

  // One state of a vehicle at stamp_ns: the motor commands, or nullopt when
  // it does not fly (finished, crashed: that vehicle is done from then on).
  // `events` is reset first.
  std::optional<dynamics::MotorCommands> step(std::uint32_t vehicle_id, std::uint64_t stamp_ns,
                                              const dynamics::RigidBodyState& state, StepEvents& events);

  // A vehicle's latest debounced alarm (rotorguard/detection): with
  // fault_reaction on, the reaction it asks for (control::reaction_for) from
  // the vehicle's next step on. An unknown vehicle's alarm is dropped.
  void alarm(std::uint32_t vehicle_id, const control::AlarmSummary& alarm);
  // The same from a packed word (control::pack; AlarmBoard), acted on only
  // when it differs from the vehicle's last one: cheap to call every step.
  void alarm_word(std::uint32_t vehicle_id, std::uint64_t word);
  // The reaction in force for a known vehicle.
  std::optional<control::Reaction> reaction_of(std::uint32_t vehicle_id) const;
  // The controller's own estimate of a rotor's (1..4) remaining
  // effectiveness (control::EffectivenessEstimator; since the last alarm
  // that named that rotor for a re-allocation, else since take-off): NaN
  // while it has too little data or with fault_reaction off (not made then),
  // nullopt for an unknown vehicle. A
  // re-allocation takes it where the detection gives no estimate of its own,
  // and follows it (steps of 0.1 or more) while the alarm stands; not for a
  // loss of signal (a rotor that drops out now and then has no steady share).
  std::optional<double> own_estimate(std::uint32_t vehicle_id, int rotor) const;

  // Gains for a vehicle from time at_ns on (the first state stamped at or
  // after it); a vehicle not seen yet gets them when it first is.
  void schedule_gains(std::uint32_t vehicle_id, std::uint64_t at_ns, control::ControllerGains gains);

  // A known vehicle's mission: its resolved targets and its start time.
  struct MissionView {
    const std::vector<control::Waypoint>& targets;
    std::uint64_t t0_ns;
  };
  std::optional<MissionView> mission_of(std::uint32_t vehicle_id) const;

  const ControllerConfig& config() const noexcept { return config_; }
  const ControllerStats& stats() const noexcept { return stats_; }

 private:
  using Schedule = std::vector<std::pair<std::uint64_t, control::ControllerGains>>;  // by time
  struct Vehicle {
    Vehicle(const ControllerConfig& cfg, const dynamics::VehicleParams& model, const control::MissionConfig& mission,
            const Eigen::Vector3d& start, double yaw, double ground_z, std::uint64_t t0_ns);
    control::CascadedController controller;
    control::EffectivenessEstimator estimator;  // the controller's own, for a re-allocation
    control::MissionPlanner planner;
    std::uint64_t t0_ns;
    std::uint64_t last_stamp_ns;
    std::size_t waypoint = static_cast<std::size_t>(-1);
    bool done = false;
    Schedule gain_switches;  // not yet due
    control::ControllerGains switched_to;  // the last switch's gains (StepEvents::switched points here)
    std::optional<control::Reaction> pending;  // asked by alarm(), applied at the next step
    std::uint64_t alarm_word = 0;              // the last alarm_word() given
    std::optional<control::AlarmSummary> alarm;  // the last alarm() given
    bool lost_rotor_checked = false;  // the lost rotor's after-check was made (once per failure alarm)
    bool landing = false;       // a reaction that lands is (or was) in force: descend where it began
    bool landing_started = false;
    Eigen::Vector3d land_from{0, 0, 0};
    std::uint64_t land_t0_ns = 0;
  };
  // The controller's own estimate for the alarm's rotor, NaN where it is not used.
  static double own_estimate_for(const Vehicle& v, const control::AlarmSummary& a);
  // The rotor a complete failure's alarm is taken for: `named`, or the one
  // the controller's own recent fit clearly finds lost instead.
  static int isolate_lost_rotor(const Vehicle& v, int named);
  // With a lost rotor given up: the rotor still asked for thrust that gives
  // none of it (the other two healthy), once the estimator's recent fit has
  // data from after the alarm; `given_up` where there is none.
  static int lost_after_the_alarm(const Vehicle& v, int given_up);
  Vehicle& vehicle_for(std::uint32_t id, std::uint64_t stamp_ns, const dynamics::RigidBodyState& s, StepEvents& events);
  static void insert(Schedule& list, std::uint64_t at_ns, control::ControllerGains gains);

  ControllerConfig config_;
  std::map<std::uint32_t, std::unique_ptr<Vehicle>> vehicles_;
  std::map<std::uint32_t, Schedule> early_gains_;  // for vehicles not seen yet
  ControllerStats stats_;
};

}  // namespace rotorguard::controller
