#include "plant/plant_node.hpp"

#include <spdlog/spdlog.h>

#include <chrono>
#include <cmath>
#include <thread>

#include <unistd.h>

#include "dds/convert.hpp"

namespace rotorguard::plant {
namespace {

const char* event_name(EventKind k) {
  switch (k) {
    case EventKind::kSpawned: return "spawned";
    case EventKind::kTookOff: return "took off";
    case EventKind::kLanded: return "landed";
    case EventKind::kCrashed: return "CRASHED";
    case EventKind::kFinished: return "finished";
    case EventKind::kFailsafe: return "FAILSAFE";
    case EventKind::kCommandsBack: return "commands back";
    case EventKind::kSimFailed: return "SIMULATION FAILED";
  }
  return "?";
}

static_assert(static_cast<int>(EventKind::kSimFailed) == rotorguard::EVENT_SIM_FAILED &&
                  static_cast<int>(EventKind::kCommandsBack) == rotorguard::EVENT_COMMANDS_BACK,
              "plant.hpp's EventKind follows idl/VehicleEvent.idl");

}  // namespace

PlantNode::PlantNode(const PlantConfig& config, const PlantNodeOptions& options)
    : config_(config), options_(options) {
  participant_ = std::make_unique<dds::Participant>(options.dds);
  const char* stream_profile = config.clock == ClockMode::kLockstep ? dds::profile::kStreamWriter
                                                                    : dds::profile::kStreamWriterRealtime;
  imu_writer_ = participant_->writer<rotorguard::ImuSample>(dds::stream::kImu, stream_profile, &imu_readers_);
  imu_batch_writer_ =
      participant_->writer<rotorguard::ImuBatch>(dds::stream::kImuBatch, stream_profile, &imu_batch_readers_);
  state_writer_ = participant_->writer<rotorguard::VehicleState>(dds::stream::kState, stream_profile, &state_readers_);
  truth_writer_ = participant_->writer<rotorguard::GroundTruth>(dds::stream::kGroundTruth, stream_profile, &truth_readers_);
  batch_writer_ = participant_->writer<rotorguard::StateBatch>(dds::stream::kStateBatch, dds::profile::kCommandWriter);
  event_writer_ = participant_->writer<rotorguard::VehicleEvent>(dds::stream::kVehicleEvent, dds::profile::kLatchedWriter);
  // Recorders get the whole step in one sample; keep-all reliable in lockstep, so
  // a slow recorder slows the run down instead of losing samples.
  record_writer_ = participant_->writer<rotorguard::RecordBatch>(dds::stream::kRecordStep, stream_profile, &record_readers_);
  flight_writer_ = participant_->writer<rotorguard::FlightInfo>(dds::stream::kRecordFlight, dds::profile::kLatchedWriter);
  plant_ = std::make_unique<Plant>(config_, *this);
  commands_.emplace(plant_->size());
  failsafe_changes_.reserve(plant_->size());
  // One plant process per id on a domain: its pid, unless told, tells its batches apart.
  plant_id_ = options.plant_id != 0 ? options.plant_id : static_cast<std::uint32_t>(::getpid());
  batch_msg_.plant_id(plant_id_);
  batch_msg_.states().reserve(plant_->size());
  record_msg_.plant_id(plant_id_);
  const std::size_t imu_per_step =
      static_cast<std::size_t>(std::ceil(config.imu_rate_hz / config.control_rate_hz)) + 1;
  record_msg_.imu().reserve(plant_->size() * imu_per_step);
  imu_batch_msg_.plant_id(plant_id_);
  imu_batch_msg_.imu().reserve(plant_->size() * imu_per_step);
  record_msg_.truth().reserve(plant_->size() * imu_per_step);
  record_msg_.states().reserve(plant_->size());
  record_msg_.commands().reserve(plant_->size());
  subscribe_scenario();
  // A content filter on plant_id drops the other plants' commands on arrival
  // (from the key's bytes): the other pairs of a campaign are not decoded.
  command_reader_ = participant_->reader<rotorguard::CommandBatch>(
      dds::stream::kCommandBatch, dds::profile::kCommandReader,
      [this](const rotorguard::CommandBatch& b, const dds::fdds::SampleInfo&) { on_command_batch(b); },
      dds::VehicleSet::parse(std::to_string(plant_id_), "--plant-id"));
}

void PlantNode::subscribe_scenario() {
  auto wind = [this](const rotorguard::WindCommand& c, const dds::fdds::SampleInfo&) { on_wind(c); };
  auto manifest = [this](const rotorguard::ScenarioManifest& m, const dds::fdds::SampleInfo&) { on_manifest(m); };
  auto fault = [this](const rotorguard::FaultCommand& c, const dds::fdds::SampleInfo&) { on_fault(c); };
  // Made at construction, made anew after each slice without the scenario
  // (the inbox drops repeats).
  participant_->renew(wind_reader_, retired_.wind, dds::stream::kWindCommand, dds::profile::kLatchedReader, wind);
  participant_->renew(manifest_reader_, retired_.manifest, dds::stream::kScenario, dds::profile::kLatchedReader,
                      manifest);
  participant_->renew(fault_reader_, retired_.fault, dds::stream::kFaultCommand, dds::profile::kLatchedReader, fault);
}

PlantNode::~PlantNode() {
  // Delete DDS entities (and so the listener thread's use of this object) first.
  participant_.reset();
}

void PlantNode::on_command_batch(const rotorguard::CommandBatch& batch) {
  if (batch.plant_id() != plant_id_) return;  // another plant's answer
  CommandBoard::Batch in(*commands_);
  for (const rotorguard::MotorCommand& cmd : batch.commands()) {
    if (const auto slot = plant_->slot_of(cmd.vehicle_id())) in.put(*slot, cmd.stamp_ns(), cmd.command());
  }
}

void PlantNode::on_fault(const rotorguard::FaultCommand& cmd) {
  scenario_.offer(ScenarioInbox::Fault{cmd.vehicle_id(), cmd.event_id(), dds::from_idl(cmd)},
                  plant_->slot_of(cmd.vehicle_id()).has_value());
}

void PlantNode::on_wind(const rotorguard::WindCommand& cmd) {
  scenario_.offer(ScenarioInbox::Wind{cmd.vehicle_id(), cmd.event_id(), cmd.at_ns(), dds::from_idl(cmd)},
                  plant_->slot_of(cmd.vehicle_id()).has_value());
}

void PlantNode::on_manifest(const rotorguard::ScenarioManifest& m) {
  scenario_.set_manifest({m.name(), m.fault_events(), m.wind_events()});
}

// Wind changes act from the first step that starts at or after their time.
void PlantNode::apply_winds() {
  for (const ScenarioInbox::Wind& w : scenario_.take_due_winds(plant_->now_ns())) {
    plant_->set_wind(*plant_->slot_of(w.vehicle_id), w.wind);
    spdlog::info("t={:.3f}s vehicle {}: wind {:.1f} m/s from {:.0f} deg, turbulence W20 {:.1f} m/s, {} gust(s)",
                 dds::to_s(plant_->now_ns()), w.vehicle_id, w.wind.speed, w.wind.direction * 180 / M_PI,
                 w.wind.turbulence_w20, w.wind.gusts.size());
  }
}

void PlantNode::publish_flights() {
  for (std::size_t i = 0; i < plant_->size(); ++i) {
    const VehicleSpec& v = plant_->spec(i);
    rotorguard::FlightInfo f;
    f.vehicle_id(v.id);
    f.plant_id(plant_id_);
    f.seed(v.seed.value_or(config_.seed));
    f.model(v.params.name);
    f.mass(v.params.mass);
    f.payload(v.payload_kg);
    f.wind_speed(v.wind.speed);
    f.wind_direction(v.wind.direction);
    f.turbulence_w20(v.wind.turbulence_w20);
    f.gusts(static_cast<std::uint32_t>(v.wind.gusts.size()));
    f.start_position({v.start_position.x(), v.start_position.y(), v.start_position.z()});
    f.duration(config_.duration_s);
    f.control_rate(config_.control_rate_hz);
    f.imu_rate(config_.imu_rate_hz);
    f.tag(v.tag);
    f.vehicle(v.vehicle_file_text);
    if (!flight_writer_.write(f)) ++write_failures_;
  }
}

// Between steps, on the plant's thread: the integrator never sees a fault
// change in the middle of a step.
void PlantNode::apply_faults() {
  for (const ScenarioInbox::Fault& c : scenario_.take_faults()) {
    const dynamics::RotorFault& f = c.fault;
    const auto slot = plant_->slot_of(c.vehicle_id);
    if (!slot) continue;
    if (const std::string why = ScenarioInbox::refusal(f); !why.empty()) {
      spdlog::error("vehicle {}: fault event {} refused: {}", c.vehicle_id, c.event_id, why);
      continue;
    }
    const bool on_time = plant_->add_fault(*slot, f);
    spdlog::info("vehicle {}: {} on rotor {} (severity {:.2f}) scheduled at t={:.3f}s{}", c.vehicle_id,
                 dynamics::condition_name(f.condition), f.rotor, f.severity, f.onset_s,
                 on_time ? "" : fmt::format(" (arrived late, acts from t={:.3f}s)", dds::to_s(plant_->now_ns())));
  }
}

void PlantNode::on_states_done(std::uint64_t stamp_ns) {
  batch_msg_.stamp_ns(stamp_ns);
  const auto t0 = std::chrono::steady_clock::now();
  if (!batch_writer_.write(batch_msg_)) ++write_failures_;
  if (imu_batching_ && !imu_batch_msg_.imu().empty()) {
    imu_batch_msg_.step(record_step_);
    if (!imu_batch_writer_.write(imu_batch_msg_)) ++write_failures_;
  }
  if (recording_) {
    record_msg_.step(record_step_);
    record_msg_.stamp_ns(stamp_ns);
    record_msg_.states() = batch_msg_.states();  // capacity reserved: no allocation
    record_msg_.last(finishing_);
    if (record_writer_.write(record_msg_)) {
      ++record_batches_;
    } else {
      ++record_failures_;
    }
  }
  publish_seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  batch_msg_.states().clear();
  begin_record_step();
}

// Decided once per step, so that a recorder gets whole steps only.
void PlantNode::begin_record_step() {
  ++record_step_;
  record_msg_.imu().clear();
  record_msg_.truth().clear();
  record_msg_.states().clear();
  record_msg_.commands().clear();
  imu_batch_msg_.imu().clear();
  recording_ = record_readers_.readers() > 0;  // one atomic load per step
  imu_batching_ = imu_batch_readers_.readers() > 0;
}

// At the start: the listener's count, or the writer's own status (updated
// first, which --wait-recorders polls), so that a recorder waited for gets step 0.
bool PlantNode::recorder_matched() const { return record_readers_.readers() > 0 || record_writer_.matched() > 0; }

void PlantNode::on_imu(std::uint32_t vehicle_id, std::uint64_t stamp_ns, std::uint64_t seq,
                       const dynamics::ImuReading& r, const dynamics::FaultLabel& label) {
  ++imu_published_;
  const bool truth_heard = truth_readers_.readers() > 0;
  if (truth_heard || recording_) {
    truth_msg_.vehicle_id(vehicle_id);
    truth_msg_.stamp_ns(stamp_ns);
    truth_msg_.seq(seq);
    truth_msg_.condition(static_cast<rotorguard::FaultCondition>(static_cast<int>(label.condition)));
    truth_msg_.rotor(static_cast<std::uint8_t>(label.rotor));
    truth_msg_.severity(label.severity);
    for (std::size_t i = 0; i < 4; ++i) {
      truth_msg_.rotor_conditions()[i] = static_cast<rotorguard::FaultCondition>(static_cast<int>(label.conditions[i]));
      truth_msg_.rotor_effectiveness()[i] = label.effectiveness[i];
    }
    if (truth_heard && !truth_writer_.write(truth_msg_)) ++write_failures_;
    if (recording_) record_msg_.truth().push_back(truth_msg_);
  }
  // Nobody subscribed: skip serialisation. A reader that joins later gets the
  // samples from then on, as it would from any volatile writer.
  const bool imu_heard = imu_readers_.readers() > 0;
  if (!imu_heard && !recording_ && !imu_batching_) {
    ++imu_unheard_;
    return;
  }
  imu_msg_.vehicle_id(vehicle_id);
  imu_msg_.stamp_ns(stamp_ns);
  imu_msg_.seq(seq);
  imu_msg_.gyro({r.gyro.x(), r.gyro.y(), r.gyro.z()});
  imu_msg_.specific_force({r.specific_force.x(), r.specific_force.y(), r.specific_force.z()});
  if (recording_) record_msg_.imu().push_back(imu_msg_);
  if (imu_batching_) imu_batch_msg_.imu().push_back(imu_msg_);  // capacity reserved: no allocation
  if (!imu_heard) return;
  const auto t0 = std::chrono::steady_clock::now();
  if (!imu_writer_.write(imu_msg_)) ++write_failures_;
  publish_seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

void PlantNode::on_state(std::uint32_t vehicle_id, std::uint64_t stamp_ns, const dynamics::RigidBodyState& s) {
  state_msg_.vehicle_id(vehicle_id);
  state_msg_.stamp_ns(stamp_ns);
  dds::fill(state_msg_, s);
  batch_msg_.states().push_back(state_msg_);  // capacity reserved: no allocation
  if (state_readers_.readers() == 0) return;
  const auto t0 = std::chrono::steady_clock::now();
  if (!state_writer_.write(state_msg_)) ++write_failures_;
  publish_seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

void PlantNode::on_event(std::uint32_t vehicle_id, std::uint64_t stamp_ns, EventKind kind, double impact_speed,
                         const std::string& detail) {
  rotorguard::VehicleEvent e;
  e.vehicle_id(vehicle_id);
  e.stamp_ns(stamp_ns);
  e.kind(static_cast<rotorguard::VehicleEventKind>(static_cast<int>(kind)));
  e.impact_speed(impact_speed);
  e.detail(detail);
  event_writer_.write(e);
  if (kind == EventKind::kSimFailed) {
    spdlog::error("t={:.3f}s vehicle {} {} (its flight ends here; the plant's other vehicles fly on): {}",
                  dds::to_s(stamp_ns), vehicle_id, event_name(kind), detail);
  } else if (kind == EventKind::kCrashed || kind == EventKind::kFailsafe) {
    spdlog::warn("t={:.3f}s vehicle {} {}: {}", dds::to_s(stamp_ns), vehicle_id, event_name(kind), detail);
  } else if (kind == EventKind::kCommandsBack) {
    spdlog::info("t={:.3f}s vehicle {} {}", dds::to_s(stamp_ns), vehicle_id, detail);
  } else if (kind != EventKind::kSpawned) {
    spdlog::info("t={:.3f}s vehicle {} {}{}", dds::to_s(stamp_ns), vehicle_id, event_name(kind),
                 kind == EventKind::kLanded ? fmt::format(" at {:.2f} m/s", impact_speed) : "");
  }
}

RunStats PlantNode::run(const std::atomic<bool>& stop) {
  RunStats stats;
  if (config_.clock == ClockMode::kLockstep) {
    run_lockstep(stop, stats);
  } else {
    run_realtime(stop, stats);
  }
  finishing_ = true;
  plant_->finish();  // its final (finished) states tell the controller the run is over
  stats.publish_seconds = publish_seconds_;
  stats.sim_seconds = dds::to_s(plant_->now_ns());
  stats.imu_samples = imu_published_;
  stats.imu_unheard = imu_unheard_;
  stats.record_batches = record_batches_;
  stats.record_failures = record_failures_;
  if (record_failures_ > 0) {
    spdlog::error("{} step(s) could not be sent to the recorder(s): the recording of this run is incomplete",
                  record_failures_);
  }
  stats.crashed = plant_->size() - plant_->flying_count() - plant_->failed_count();
  stats.sim_failed = plant_->failed_count();
  stats.failure = failure_;
  if (write_failures_ > 0) spdlog::warn("{} samples could not be written", write_failures_);
  // Give reliable readers a moment to acknowledge the last samples, then drop the
  // stream histories in one go: deleting a writer with a deep history releases
  // samples one at a time while its heartbeat event recomputes the GAPs of every
  // hole left behind, which in Fast DDS 2.9 takes minutes for 10^5 samples.
  // In lockstep the IMU's reliable readers (a lossless inference service) are
  // peers of the run: they get as long as a lockstep peer for the last samples.
  const double imu_wait_s =
      (config_.clock == ClockMode::kLockstep && !stop.load() && failure_.empty()) ? config_.peer_timeout_s : 2.0;
  imu_writer_.wait_for_acknowledgments(eprosima::fastrtps::Duration_t(imu_wait_s));
  imu_batch_writer_.wait_for_acknowledgments(eprosima::fastrtps::Duration_t(imu_wait_s));
  state_writer_.wait_for_acknowledgments(eprosima::fastrtps::Duration_t(2, 0));
  truth_writer_.wait_for_acknowledgments(eprosima::fastrtps::Duration_t(2, 0));
  // A recorder holds the run's data: give it as long as a lockstep peer, unless
  // the run was stopped (a dead recorder would hold the exit up). The events
  // (a flight's end among them) and the flights are the run's facts: the same.
  const double ack_wait_s = stop.load() ? 2.0 : config_.peer_timeout_s;
  if (event_writer_.wait_for_acknowledgments(eprosima::fastrtps::Duration_t(ack_wait_s)) != ReturnCode_t::RETCODE_OK ||
      flight_writer_.wait_for_acknowledgments(eprosima::fastrtps::Duration_t(ack_wait_s)) != ReturnCode_t::RETCODE_OK) {
    spdlog::warn("not every reader acknowledged the last vehicle events and flights within {:.1f} s", ack_wait_s);
  }
  if (record_batches_ > 0 &&
      record_writer_.wait_for_acknowledgments(eprosima::fastrtps::Duration_t(ack_wait_s)) !=
          ReturnCode_t::RETCODE_OK) {
    spdlog::warn("not every recorder acknowledged the last steps within {:.1f} s", ack_wait_s);
  }
  std::size_t removed = 0;
  record_writer_.clear_history(&removed);
  imu_writer_.clear_history(&removed);
  imu_batch_writer_.clear_history(&removed);
  truth_writer_.clear_history(&removed);
  state_writer_.clear_history(&removed);
  return stats;
}

bool PlantNode::wait_for_commands(std::uint64_t stamp_ns, const std::atomic<bool>& stop) {
  const auto r = commands_->wait_for(
      stamp_ns, [&](std::size_t i) { return plant_->flying(i); }, stop,
      std::chrono::duration<double>(config_.peer_timeout_s), &owing_);
  if (r != CommandBoard::Wait::kTimedOut) return r == CommandBoard::Wait::kReady;
  std::string missing;
  for (std::size_t k = 0; k < owing_.size() && k < 8; ++k) {
    missing += (k ? ", " : "") + std::to_string(plant_->id(owing_[k]));
  }
  // The run ends here by the path a signal takes (the final states and
  // events, the recorder's last step), then the plant says why and fails.
  failure_ = fmt::format(
      "lockstep: no motor command for t={:.3f}s from vehicle(s) {}{} within {:.1f} s "
      "(is rotorguard-controller running on DDS domain {}?)",
      dds::to_s(stamp_ns), missing, owing_.size() > 8 ? ", ..." : "", config_.peer_timeout_s, participant_->domain_id());
  return false;
}

void PlantNode::apply_commands(bool failsafe) {
  rotorguard::MotorCommand held;
  held.stamp_ns(plant_->now_ns());
  std::optional<std::chrono::duration<double>> hold;
  if (failsafe) hold = std::chrono::duration<double>(config_.command_hold_s);
  commands_->apply(
      [&](std::size_t i) { return plant_->flying(i); },
      [&](std::size_t i, const dynamics::MotorCommands& u, bool flying) {
        plant_->set_command(i, u);
        if (recording_ && flying) {
          held.vehicle_id(plant_->id(i));
          held.command(u);
          record_msg_.commands().push_back(held);
        }
      },
      hold, CommandBoard::Clock::now(), failsafe_changes_);
  // Only this thread touches failsafe_changes_; rare, so told here.
  for (const CommandBoard::FailsafeChange& f : failsafe_changes_) {
    on_event(plant_->id(f.slot), plant_->now_ns(), f.on ? EventKind::kFailsafe : EventKind::kCommandsBack, 0.0,
             f.on ? fmt::format("no motor command for {:.3f} s (command_hold {:.3f} s): motors off", f.silent_s,
                                config_.command_hold_s)
                  : std::string("motor commands again: flying on them"));
  }
  failsafe_changes_.clear();
}

// Before the first step, in either clock mode: the readers and the scenario
// the options ask for. False when stopped meanwhile; throws on a timeout.
bool PlantNode::wait_for_peers(const std::atomic<bool>& stop) {
  const auto timeout = std::chrono::milliseconds(static_cast<long>(config_.peer_timeout_s * 1000));
  const char* mode = config_.clock == ClockMode::kLockstep ? "lockstep" : "realtime";
  const int imu_readers = options_.wait_imu_readers, state_readers = options_.wait_state_readers,
            truth_readers = options_.wait_truth_readers, recorders = options_.wait_recorders;
  if (!dds::wait_until([&] {
        return imu_writer_.matched() + imu_batch_writer_.matched() >= imu_readers && state_writer_.matched() >= state_readers &&
               truth_writer_.matched() >= truth_readers && record_writer_.matched() >= recorders;
      }, timeout, &stop)) {
    if (stop.load()) return false;
    throw std::runtime_error(fmt::format(
        "{}: expected {} reader(s) of {} or {}, {} of {}, {} of {} and {} of {} on DDS domain {}, found {}, {}, {} "
        "and {} within {:.1f} s",
        mode, imu_readers, participant_->topic_name(dds::stream::kImu), participant_->topic_name(dds::stream::kImuBatch), state_readers, participant_->topic_name(dds::stream::kState),
        truth_readers, participant_->topic_name(dds::stream::kGroundTruth), recorders, participant_->topic_name(dds::stream::kRecordStep),
        participant_->domain_id(), imu_writer_.matched() + imu_batch_writer_.matched(), state_writer_.matched(), truth_writer_.matched(),
        record_writer_.matched(), config_.peer_timeout_s));
  }
  // Each 10 s without the whole scenario, subscribed again (Participant::renew).
  const auto renew = [this] {
    spdlog::warn("subscribing again to {}, {} and {}", participant_->topic_name(dds::stream::kScenario),
                 participant_->topic_name(dds::stream::kFaultCommand), participant_->topic_name(dds::stream::kWindCommand));
    subscribe_scenario();
  };
  if (options_.wait_injector &&
      !dds::wait_saying("the fault injector's scenario", [&] { return scenario_.complete(); }, timeout, stop, renew)) {
    if (stop.load()) return false;
    throw std::runtime_error(fmt::format("{}: {} on {} within {:.1f} s", mode, scenario_.progress(),
                                         participant_->topic_name(dds::stream::kScenario), config_.peer_timeout_s));
  }
  if (options_.start_delay_s > 0) {
    spdlog::info("{}: starting in {:.1f} s (--start-delay)", mode, options_.start_delay_s);
    const auto until = std::chrono::steady_clock::now() +
                       std::chrono::milliseconds(static_cast<long>(options_.start_delay_s * 1000));
    while (!stop.load() && std::chrono::steady_clock::now() < until) std::this_thread::sleep_for(std::chrono::milliseconds(20));
    if (stop.load()) return false;
  }
  return true;
}

void PlantNode::run_lockstep(const std::atomic<bool>& stop, RunStats& stats) {
  // Samples written before the controller matched would be lost: wait for it.
  const auto timeout = std::chrono::milliseconds(static_cast<long>(config_.peer_timeout_s * 1000));
  if (!dds::wait_until([&] { return batch_writer_.matched() > 0 && command_reader_->matched() > 0; }, timeout,
                       &stop)) {
    if (stop.load()) return;
    throw std::runtime_error(fmt::format(
        "lockstep: no controller found on DDS domain {} within {:.1f} s (nothing matched {} and {}); "
        "start rotorguard-controller or raise peer_timeout",
        participant_->domain_id(), config_.peer_timeout_s, participant_->topic_name(dds::stream::kStateBatch),
        participant_->topic_name(dds::stream::kCommandBatch)));
  }
  if (!wait_for_peers(stop)) return;
  apply_faults();
  apply_winds();
  spdlog::info("lockstep: {} vehicle(s), {:.1f} s at {:.0f} Hz control, {:.0f} Hz IMU", plant_->size(),
               config_.duration_s, config_.control_rate_hz, config_.imu_rate_hz);
  using clock = std::chrono::steady_clock;
  const auto wall0 = clock::now();
  publish_flights();
  record_step_ = 0;
  recording_ = recorder_matched();
  plant_->start();
  while (!stop.load() && !plant_->duration_elapsed() && plant_->flying_count() > 0) {
    const auto t0 = clock::now();
    if (!wait_for_commands(plant_->now_ns(), stop)) break;
    const auto t1 = clock::now();
    apply_commands();
    apply_faults();
    apply_winds();
    plant_->step();
    stats.wait_seconds += std::chrono::duration<double>(t1 - t0).count();
    stats.step_seconds += std::chrono::duration<double>(clock::now() - t1).count();
    ++stats.steps;
    log_status();
  }
  stats.wall_seconds = std::chrono::duration<double>(clock::now() - wall0).count();
}

void PlantNode::run_realtime(const std::atomic<bool>& stop, RunStats& stats) {
  spdlog::info("realtime: {} vehicle(s), {} at {:.0f} Hz control, {:.0f} Hz IMU", plant_->size(),
               config_.duration_s > 0 ? fmt::format("{:.1f} s", config_.duration_s) : std::string("until stopped"),
               config_.control_rate_hz, config_.imu_rate_hz);
  using clock = std::chrono::steady_clock;
  if (!wait_for_peers(stop)) return;
  apply_faults();
  apply_winds();
  bool warned = false;
  publish_flights();
  record_step_ = 0;
  recording_ = recorder_matched();
  const auto wall0 = clock::now();  // the clock starts now, not while waiting for peers
  plant_->start();
  while (!stop.load() && !plant_->duration_elapsed() && plant_->flying_count() > 0) {
    const auto t0 = clock::now();
    apply_commands(true);  // the last command received, whatever its stamp, for up to command_hold
    apply_faults();
    apply_winds();
    plant_->step();
    ++stats.steps;
    log_status();
    const auto t1 = clock::now();
    stats.step_seconds += std::chrono::duration<double>(t1 - t0).count();
    const auto due = wall0 + std::chrono::nanoseconds(plant_->now_ns());
    if (t1 > due) ++stats.overruns;
    std::this_thread::sleep_until(due);
    stats.wait_seconds += std::chrono::duration<double>(clock::now() - t1).count();
    stats.wall_seconds = std::chrono::duration<double>(clock::now() - wall0).count();
    if (!warned && dds::to_s(plant_->now_ns()) > config_.peer_timeout_s && command_reader_->matched() == 0) {
      spdlog::warn("realtime: no controller matched {} after {:.1f} s; vehicles stay on the ground",
                   participant_->topic_name(dds::stream::kCommandBatch), config_.peer_timeout_s);
      warned = true;
    }
  }
}

void PlantNode::log_status() {
  if (options_.status_period_s <= 0 || plant_->now_ns() < next_status_ns_) return;
  next_status_ns_ = plant_->now_ns() + static_cast<std::uint64_t>(options_.status_period_s * 1e9);
  const std::size_t n = std::min(options_.status_vehicles, plant_->size());
  for (std::size_t i = 0; i < n; ++i) {
    const dynamics::RigidBodyState& s = plant_->simulator(i).state();
    const double yaw = dynamics::yaw_of(s.attitude);
    spdlog::info("t={:6.2f}s v{} {:8s} N {:7.2f} E {:7.2f} alt {:6.2f} m | speed {:5.2f} m/s | yaw {:6.1f} deg | rotors {:4.0f} {:4.0f} {:4.0f} {:4.0f} rad/s",
                 dds::to_s(plant_->now_ns()), plant_->id(i),
                 s.phase == dynamics::Phase::kLanded ? "landed" : s.phase == dynamics::Phase::kCrashed ? "crashed" : "airborne",
                 s.position.x() + 0.0, s.position.y() + 0.0, 0.0 - s.position.z(), s.velocity.norm(), yaw * 180 / M_PI + 0.0,
                 s.rotor_speed[0], s.rotor_speed[1], s.rotor_speed[2], s.rotor_speed[3]);
  }
  if (plant_->size() > n) spdlog::info("          ... and {} more vehicle(s)", plant_->size() - n);
}

}  // namespace rotorguard::plant
