// The controller service's DDS adapter: takes each plant's
// rotorguard/control/state_batch, hands each state to the controller's core
// (controller_core.hpp: missions, PID, gain schedule) and answers every batch
// with a command batch of the same stamp, so that a lockstep plant can step;
// the commands also go out per vehicle on rotorguard/motor_command when anyone
// subscribes. Publishes each vehicle's mission (latched) and the setpoint
// whenever the target waypoint changes. One process controls any number of
// vehicles (keyed by id).
//
// The state listener is the core's only caller. Gain switches arrive on
// another reader: they are parsed there and wait in an inbox that the state
// listener empties before its next batch; it looks at the inbox through an
// atomic flag, so that it takes no lock and allocates nothing per sample.
// With fault_reaction on, the detection reader packs each detection's
// debounced alarm into its vehicle's slot of an AlarmBoard (lock-free, no
// allocation per sample) and the state listener hands the core each change
// before the vehicle's step; a reaction or a release it makes is written on
// rotorguard/vehicle_event. In lockstep (fault_reaction.wait_for_detection)
// a thread of the node's own (not the state listener: Fast DDS delivers the
// detections on the same receive thread) waits, before each reacting
// vehicle's step, for the detection stamped fault_reaction.lag before the state (AlarmBoard keeps the
// recent ones by stamp), so that a run acts on the same detection at the same
// step however loaded the machine is.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <thread>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "controller/alarm_board.hpp"
#include "controller/controller_core.hpp"
#include "dds/participant.hpp"
#include "dds/types.hpp"
#include "dds/vehicle_set.hpp"

namespace rotorguard::controller {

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

class ControllerNode {
 public:
  ControllerNode(const ControllerConfig& config, const ControllerOptions& options);
  ~ControllerNode();

  // Serves until *stop; throws if no plant appears within peer_timeout.
  ControllerStats run(const std::atomic<bool>& stop);

 private:
  struct PendingGains {
    std::uint32_t vehicle_id;
    std::uint64_t at_ns;
    control::ControllerGains gains;
  };
  void on_batch(const rotorguard::StateBatch& batch);
  void step_batch(const rotorguard::StateBatch& batch);
  void queue_batch(const rotorguard::StateBatch& batch);
  void stepper_loop();
  void on_gains(const rotorguard::GainCommand& cmd);
  void take_gains();
  bool scenario_complete();
  void subscribe_states();
  ControllerStats stats() const;
  void publish_mission(std::uint32_t id);
  void publish_setpoint(std::uint32_t id, std::uint64_t stamp, const control::Setpoint& sp, std::size_t index);
  void on_detection(const rotorguard::Detection& d) noexcept;
  void publish_reaction(std::uint32_t id, std::uint64_t stamp, const control::Reaction& r);
  std::uint64_t detection_word(std::uint32_t id, std::uint64_t stamp_ns);
  bool waits_for_detections() const noexcept;
  // The gain switch and manifest readers; called again, a new one of each
  // (a late joiner anew: Participant::renew).
  void subscribe_scenario();

  ControllerCore core_;  // the state listener's alone
  ControllerOptions options_;
  dds::MatchCounter command_readers_;  // must outlive participant_
  std::unique_ptr<dds::Participant> participant_;
  dds::Writer<rotorguard::MotorCommand> command_writer_;
  dds::Writer<rotorguard::CommandBatch> batch_writer_;
  dds::Writer<rotorguard::Setpoint> setpoint_writer_;
  dds::Writer<rotorguard::Mission> mission_writer_;
  std::unique_ptr<dds::Reader<rotorguard::StateBatch>> state_reader_;
  std::unique_ptr<dds::Reader<rotorguard::GainCommand>> gain_reader_;
  std::unique_ptr<dds::Reader<rotorguard::ScenarioManifest>> manifest_reader_;
  // Readers replaced by subscribe_scenario() (still their DataReaders' listeners).
  std::vector<std::unique_ptr<dds::Reader<rotorguard::GainCommand>>> retired_gain_readers_;
  std::vector<std::unique_ptr<dds::Reader<rotorguard::ScenarioManifest>>> retired_manifest_readers_;
  std::unique_ptr<dds::Reader<rotorguard::Detection>> detection_reader_;  // fault_reaction only
  dds::Writer<rotorguard::VehicleEvent> event_writer_;                    // fault_reaction only
  AlarmBoard alarms_;
  dds::VehicleSet reacting_;  // fault_reaction.vehicles
  std::chrono::milliseconds peer_timeout_;  // peer_timeout (0: a day): for a plant, and for a detection
  std::uint64_t lag_ns_;      // fault_reaction.lag
  std::atomic<bool> wait_failed_{false};
  std::string wait_failure_;  // under inbox_mu_
  // wait_for_detection: the batches the stepper thread answers, in order.
  std::mutex pending_mu_;
  std::condition_variable pending_cv_;
  std::deque<rotorguard::StateBatch> pending_;
  bool stepper_stop_ = false;
  std::atomic<bool> stopping_{false};  // the destructor's word to a stepper that waits for a detection
  std::thread stepper_;

  // The gain and manifest readers' side, and run()'s.
  std::mutex inbox_mu_;
  std::set<std::pair<std::uint32_t, std::uint32_t>> seen_gains_;  // (vehicle, event), valid or not
  std::optional<rotorguard::ScenarioManifest> manifest_;
  std::vector<PendingGains> inbox_;       // parsed, not yet in the core
  std::atomic<bool> inbox_pending_{false};

  // The core's counters as of the last batch, for run()'s thread.
  std::atomic<std::uint64_t> states_{0}, commands_failed_{0}, reactions_{0}, releases_{0};
  std::atomic<std::size_t> vehicles_{0}, finished_{0};
  // The state listener's reused samples.
  rotorguard::MotorCommand command_msg_;
  rotorguard::CommandBatch batch_msg_;
  StepEvents events_;
};

}  // namespace rotorguard::controller
