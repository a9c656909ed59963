// The plant service's DDS side: publishes IMU, state and vehicle events, takes
// motor commands, fault and wind events into the rules of inputs.hpp, and runs
// the clock — lockstep (step k+1 only after every flying vehicle's command for
// step k arrived) or realtime (paced to the wall clock, holding the last
// command, with the failsafe).
#pragma once

#include <atomic>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "dds/types.hpp"
#include "plant/inputs.hpp"
#include "plant/plant.hpp"

namespace rotorguard::plant {

struct PlantNodeOptions {
  dds::ParticipantOptions dds;
  // Tells this plant's batches apart from other plants' on the domain; 0: the pid.
  std::uint32_t plant_id = 0;
  double status_period_s = 1.0;   // log a line per vehicle every this much sim time (0: off)
  std::size_t status_vehicles = 4;  // at most this many vehicles in the status log
  // Before the first step (either clock) also wait for this many readers of imu
  // and of state, so that observers such as recorders see the whole run.
  int wait_imu_readers = 0;
  // Wall seconds more before the first step, once the readers matched: a
  // reader on a lossy link can match the writer seconds after the writer
  // matched it (its discovery data lost and resent), and a best-effort one
  // misses every sample before.
  double start_delay_s = 0.0;
  int wait_state_readers = 0;
  int wait_truth_readers = 0;
  // Lockstep: ... and this many recorders (readers of rotorguard/record/step).
  int wait_recorders = 0;
  // Before the first step, wait until a fault injector's whole scenario
  // (its manifest and every fault and wind event of it) has arrived, so that a
  // run with faults is deterministic.
  bool wait_injector = false;
};

struct RunStats {
  std::uint64_t steps = 0;
  double sim_seconds = 0;
  double wall_seconds = 0;
  std::uint64_t imu_samples = 0;
  std::uint64_t imu_unheard = 0;  // IMU samples not serialised: no reader was matched
  std::uint64_t record_batches = 0;  // RecordBatch samples written (0: no recorder)
  std::uint64_t record_failures = 0;  // RecordBatch samples DDS refused (a recorder held it back too long)
  std::uint64_t overruns = 0;  // realtime: steps that finished after their wall deadline
  std::size_t crashed = 0;
  std::size_t sim_failed = 0;  // vehicles the integrator gave up on (EVENT_SIM_FAILED)
  // Why the run ended early though it ended cleanly (a lockstep peer that
  // stopped answering); empty when it ran to its end or was stopped.
  std::string failure;
  // Where the wall time of the stepping loop went (the stepping profile):
  double step_seconds = 0;     // plant step: integration, IMU model and publishing
  double publish_seconds = 0;  // of which inside DDS write() (serialisation, transport)
  double wait_seconds = 0;     // waiting for the controller's commands (lockstep) or the clock (realtime)
};

class PlantNode : public PlantOutput {
 public:
  PlantNode(const PlantConfig& config, const PlantNodeOptions& options);
  ~PlantNode() override;

  // Runs until the duration elapses or *stop becomes true. Throws on a lockstep
  // peer that does not answer within peer_timeout.
  RunStats run(const std::atomic<bool>& stop);

  void on_imu(std::uint32_t vehicle_id, std::uint64_t stamp_ns, std::uint64_t seq,
              const dynamics::ImuReading& reading, const dynamics::FaultLabel& label) override;
  void on_state(std::uint32_t vehicle_id, std::uint64_t stamp_ns, const dynamics::RigidBodyState& state) override;
  void on_event(std::uint32_t vehicle_id, std::uint64_t stamp_ns, EventKind kind, double impact_speed,
                const std::string& detail) override;

 private:
  void on_command_batch(const rotorguard::CommandBatch& batch);
  void on_fault(const rotorguard::FaultCommand& cmd);
  void on_wind(const rotorguard::WindCommand& cmd);
  void on_manifest(const rotorguard::ScenarioManifest& m);
  // The fault, wind and manifest readers; called again, a new one of each
  // (a late joiner anew: Participant::renew).
  void subscribe_scenario();
  void apply_faults();
  void apply_winds();
  void publish_flights();
  void begin_record_step();
  bool recorder_matched() const;
  // Sends the step's StateBatch: every state of a step goes out as one sample.
  void on_states_done(std::uint64_t stamp_ns) override;
  void run_lockstep(const std::atomic<bool>& stop, RunStats& stats);
  void run_realtime(const std::atomic<bool>& stop, RunStats& stats);
  bool wait_for_peers(const std::atomic<bool>& stop);
  bool wait_for_commands(std::uint64_t stamp_ns, const std::atomic<bool>& stop);
  // Sets every vehicle's motor command from the newest received. In realtime
  // (failsafe true) a command older than config command_hold is replaced by
  // motors off, once per silence, and said so (log, VehicleEvent).
  void apply_commands(bool failsafe = false);
  void log_status();

  PlantConfig config_;
  PlantNodeOptions options_;
  dds::MatchCounter imu_readers_, imu_batch_readers_, state_readers_, truth_readers_, record_readers_;  // must outlive participant_
  std::unique_ptr<dds::Participant> participant_;
  dds::Writer<rotorguard::ImuSample> imu_writer_;
  dds::Writer<rotorguard::ImuBatch> imu_batch_writer_;
  dds::Writer<rotorguard::VehicleState> state_writer_;
  dds::Writer<rotorguard::GroundTruth> truth_writer_;
  dds::Writer<rotorguard::VehicleEvent> event_writer_;
  dds::Writer<rotorguard::StateBatch> batch_writer_;
  dds::Writer<rotorguard::RecordBatch> record_writer_;
  dds::Writer<rotorguard::FlightInfo> flight_writer_;
  std::unique_ptr<dds::Reader<rotorguard::CommandBatch>> command_reader_;
  std::unique_ptr<dds::Reader<rotorguard::FaultCommand>> fault_reader_;
  std::unique_ptr<dds::Reader<rotorguard::WindCommand>> wind_reader_;
  std::unique_ptr<dds::Reader<rotorguard::ScenarioManifest>> manifest_reader_;
  struct {  // readers replaced by subscribe_scenario() (still their DataReaders' listeners)
    std::vector<std::unique_ptr<dds::Reader<rotorguard::WindCommand>>> wind;
    std::vector<std::unique_ptr<dds::Reader<rotorguard::ScenarioManifest>>> manifest;
    std::vector<std::unique_ptr<dds::Reader<rotorguard::FaultCommand>>> fault;
  } retired_;
  std::unique_ptr<Plant> plant_;

  // The rules of what comes in (inputs.hpp): commands, faults, winds, the manifest.
  std::optional<CommandBoard> commands_;  // made with the plant (one slot per vehicle)
  ScenarioInbox scenario_;
  std::vector<CommandBoard::FailsafeChange> failsafe_changes_;  // the plant thread's, reserved
  std::vector<std::size_t> owing_;                              // a lockstep timeout's vehicles

  rotorguard::ImuSample imu_msg_;
  rotorguard::ImuBatch imu_batch_msg_;  // every vehicle's IMU samples of the current step
  bool imu_batching_ = false;          // a reader of rotorguard/imu/batch is matched: fill it this step
  rotorguard::VehicleState state_msg_;
  rotorguard::GroundTruth truth_msg_;
  rotorguard::StateBatch batch_msg_;  // states of the current step, sent as one sample
  rotorguard::RecordBatch record_msg_;  // everything of the current step, for recorders
  bool recording_ = false;              // a recorder is matched: fill record_msg_ this step
  std::uint64_t record_step_ = 0;
  std::uint64_t record_batches_ = 0;
  std::uint64_t record_failures_ = 0;
  bool finishing_ = false;              // finish(): the next batch is the last
  std::string failure_;                 // why the run ended early (RunStats::failure)
  std::uint32_t plant_id_;
  std::uint64_t imu_published_ = 0;
  std::uint64_t imu_unheard_ = 0;
  std::uint64_t next_status_ns_ = 0;
  std::uint64_t write_failures_ = 0;
  double publish_seconds_ = 0;
};

}  // namespace rotorguard::plant
