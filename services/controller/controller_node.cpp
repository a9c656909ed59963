#include "controller/controller_node.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <thread>

#include "dds/convert.hpp"

namespace rotorguard::controller {

ControllerNode::ControllerNode(const ControllerConfig& config, const ControllerOptions& options)
    : core_(config),
      options_(options),
      reacting_(dds::VehicleSet::parse(config.reaction_vehicles, "fault_reaction.vehicles")),
      peer_timeout_(config.peer_timeout_s > 0 ? std::chrono::milliseconds(std::llround(config.peer_timeout_s * 1000))
                                              : std::chrono::milliseconds(86400000L)),
      lag_ns_(static_cast<std::uint64_t>(std::llround(config.reaction_lag_s * 1e9))) {
  participant_ = std::make_unique<dds::Participant>(options.dds);
  command_writer_ = participant_->writer<rotorguard::MotorCommand>(dds::stream::kMotorCommand,
                                                                   dds::profile::kCommandWriter, &command_readers_);
  batch_writer_ = participant_->writer<rotorguard::CommandBatch>(dds::stream::kCommandBatch, dds::profile::kCommandWriter);
  setpoint_writer_ = participant_->writer<rotorguard::Setpoint>(dds::stream::kSetpoint, dds::profile::kLatchedWriter);
  mission_writer_ = participant_->writer<rotorguard::Mission>(dds::stream::kMission, dds::profile::kLatchedWriter);
  subscribe_scenario();
  if (core_.config().fault_reaction) {
    event_writer_ = participant_->writer<rotorguard::VehicleEvent>(dds::stream::kVehicleEvent,
                                                                   dds::profile::kLatchedWriter);
    // Waiting for each step's detection needs every one of them: reliable (and
    // the states subscribed only once this reader matched: run()). Not
    // content-filtered: Fast DDS 2.9's writer tells a
    // filtered reader of every sample it filters out with a GAP, and
    // processing those took a lockstep campaign's controllers most of their
    // time; the other vehicles' detections are dropped in on_detection.
    detection_reader_ = participant_->reader<rotorguard::Detection>(
        dds::stream::kDetection,
        config.reaction_wait ? dds::profile::kDetectionReaderLockstep : dds::profile::kStreamReaderBestEffort,
        [this](const rotorguard::Detection& d, const dds::fdds::SampleInfo&) { on_detection(d); });
  }
  if (core_.config().fault_reaction && core_.config().reaction_wait) stepper_ = std::thread([this] { stepper_loop(); });
  if (!options_.wait_injector && options_.wait_command_readers == 0 && !waits_for_detections()) subscribe_states();
}

void ControllerNode::subscribe_scenario() {
  auto on_gain = [this](const rotorguard::GainCommand& c, const dds::fdds::SampleInfo&) { on_gains(c); };
  auto on_manifest = [this](const rotorguard::ScenarioManifest& m, const dds::fdds::SampleInfo&) {
    std::lock_guard<std::mutex> lock(inbox_mu_);
    manifest_ = m;
  };
  // Made at construction, made anew (both: what one did not deliver the
  // other may not have either) after each slice without the scenario;
  // seen_gains_ drops the repeats.
  participant_->renew(gain_reader_, retired_gain_readers_, dds::stream::kGainCommand, dds::profile::kLatchedReader,
                      on_gain);
  participant_->renew(manifest_reader_, retired_manifest_readers_, dds::stream::kScenario,
                      dds::profile::kLatchedReader, on_manifest);
}

bool ControllerNode::waits_for_detections() const noexcept {
  return core_.config().fault_reaction && core_.config().reaction_wait;
}

// On the detection reader's thread, per sample: no lock, no allocation.
void ControllerNode::on_detection(const rotorguard::Detection& d) noexcept {
  if (!reacting_.contains(d.vehicle_id())) return;
  control::AlarmSummary a;
  a.state = static_cast<control::AlarmSummary::State>(std::min<int>(int(d.state()), 3));
  a.condition = int(d.alarm_condition());
  a.rotor = int(d.alarm_rotor());
  for (std::size_t i = 0; i < 4; ++i) a.rotor_effectiveness[i] = d.rotor_effectiveness()[i];
  alarms_.post(d.vehicle_id(), d.stamp_ns(), control::pack(a));
}

// Lockstep (fault_reaction.wait_for_detection): the alarm word of the
// vehicle's detection stamped `lag` before this state, once the detections
// got there. The inference service cannot run past this state's IMU before
// the plant steps, and the plant waits for this answer: the word is the same
// in every run. No allocation while it waits; a timeout is told once and the
// run fails (run() throws it).
std::uint64_t ControllerNode::detection_word(std::uint32_t id, std::uint64_t stamp_ns) {
  if (stamp_ns <= lag_ns_) return alarms_.latest(id);
  const std::uint64_t target = stamp_ns - lag_ns_;
  if (!wait_failed_.load(std::memory_order_relaxed)) {
    const auto deadline = std::chrono::steady_clock::now() + peer_timeout_;
    std::uint64_t newest = 0;
    // Sleeps, not a spin: the inference service needs the core.
    for (int spin = 0; !alarms_.newest_stamp(id, newest) || newest < target; ++spin) {
      std::this_thread::sleep_for(std::chrono::microseconds(50));
      if (stopping_.load(std::memory_order_relaxed)) break;
      if ((spin & 255) == 0 && std::chrono::steady_clock::now() > deadline) {
        std::lock_guard<std::mutex> lock(inbox_mu_);
        wait_failure_ = fmt::format(
            "vehicle {}: no detection stamped t={:.3f}s within {:.1f} s (fault_reaction.wait_for_detection: is an "
            "inference service publishing every sample of it, reliably, on DDS domain {}?)",
            id, target * 1e-9, std::chrono::duration<double>(peer_timeout_).count(), participant_->domain_id());
        wait_failed_.store(true, std::memory_order_release);
        break;
      }
    }
  }
  return alarms_.word_at(id, target);
}

// A reaction or a release: once per change, never per sample.
void ControllerNode::publish_reaction(std::uint32_t id, std::uint64_t stamp, const control::Reaction& r) {
  rotorguard::VehicleEvent e;
  e.vehicle_id(id);
  e.stamp_ns(stamp);
  e.impact_speed(0.0);
  if (r.mode == control::ReactionMode::kNone) {
    e.kind(rotorguard::EVENT_REACTION_RELEASED);
    e.detail("released");
    spdlog::warn("vehicle {}: t={:.3f}s alarm released: back to normal", id, stamp * 1e-9);
  } else {
    e.kind(rotorguard::EVENT_REACTION);
    e.detail(r.mode == control::ReactionMode::kReallocate
                 ? fmt::format("{} rotor {} effectiveness {:.2f}", control::reaction_name(r.mode), r.rotor, r.effectiveness)
                 : fmt::format("{} rotor {}", control::reaction_name(r.mode), r.rotor));
    spdlog::warn("vehicle {}: t={:.3f}s reaction: {}{}", id, stamp * 1e-9, e.detail(), r.lands() ? ", landing" : "");
  }
  if (!event_writer_.write(e)) spdlog::error("vehicle {}: cannot publish the reaction event", id);
}

// Subscribing late holds the plant's first step back: it waits for a reader of
// its state batches and for a controller's command batches. (With several
// controllers on a domain another one's writer can satisfy the second; the
// plant's batches still wait in this reader's transient-local history.)
void ControllerNode::subscribe_states() {
  // With --plant-id, a content filter on plant_id drops the other plants'
  // batches on arrival (from the key's bytes): a campaign's pairs do not
  // decode each other's.
  state_reader_ = participant_->reader<rotorguard::StateBatch>(
      dds::stream::kStateBatch, dds::profile::kCommandReader,
      [this](const rotorguard::StateBatch& b, const dds::fdds::SampleInfo&) { on_batch(b); },
      options_.plant_id != 0 ? dds::VehicleSet::parse(std::to_string(options_.plant_id), "--plant-id")
                             : dds::VehicleSet());
}

bool ControllerNode::scenario_complete() {
  std::lock_guard<std::mutex> lock(inbox_mu_);
  return manifest_ && seen_gains_.size() >= manifest_->gain_events();
}

ControllerNode::~ControllerNode() {
  if (stepper_.joinable()) {
    {
      std::lock_guard<std::mutex> lock(pending_mu_);
      stepper_stop_ = true;
    }
    stopping_.store(true, std::memory_order_relaxed);
    pending_cv_.notify_all();
    stepper_.join();
  }
  participant_.reset();
}

// fault_reaction.wait_for_detection: Fast DDS calls every reader's listener
// of a transport on that transport's receive thread, so the state listener
// must not wait for a detection there (the detection would wait behind it).
// It queues the batch for the stepper thread, which waits and answers.
// Lockstep only; a real-time controller steps on the listener, allocating
// nothing.
void ControllerNode::queue_batch(const rotorguard::StateBatch& batch) {
  {
    std::lock_guard<std::mutex> lock(pending_mu_);
    pending_.push_back(batch);
  }
  pending_cv_.notify_one();
}

void ControllerNode::stepper_loop() {
  std::unique_lock<std::mutex> lock(pending_mu_);
  for (;;) {
    pending_cv_.wait(lock, [&] { return stepper_stop_ || !pending_.empty(); });
    if (stepper_stop_) return;
    rotorguard::StateBatch batch = std::move(pending_.front());
    pending_.pop_front();
    lock.unlock();
    step_batch(batch);
    lock.lock();
  }
}

void ControllerNode::on_gains(const rotorguard::GainCommand& cmd) {
  {
    // Counted whether or not it is valid: a refused switch is part of the scenario.
    std::lock_guard<std::mutex> lock(inbox_mu_);
    if (!seen_gains_.insert({cmd.vehicle_id(), cmd.event_id()}).second) return;  // a repeat
  }
  control::ControllerGains gains;
  try {
    gains = control::parse_gains(cmd.gains_yaml(), participant_->topic_name(dds::stream::kGainCommand) + "[" +
                                                       std::to_string(cmd.event_id()) + "]");
  } catch (const std::exception& e) {
    spdlog::error("vehicle {}: gain switch refused: {}", cmd.vehicle_id(), e.what());
    return;
  }
  spdlog::info("vehicle {}: gains '{}' at t={:.3f}s", cmd.vehicle_id(), gains.name, cmd.at_ns() * 1e-9);
  std::lock_guard<std::mutex> lock(inbox_mu_);
  inbox_.push_back({cmd.vehicle_id(), cmd.at_ns(), std::move(gains)});
  inbox_pending_.store(true, std::memory_order_release);
}

// On the state listener, only when a switch came in since its last batch.
void ControllerNode::take_gains() {
  std::vector<PendingGains> arrived;
  {
    std::lock_guard<std::mutex> lock(inbox_mu_);
    arrived.swap(inbox_);
    inbox_pending_.store(false, std::memory_order_relaxed);
  }
  for (PendingGains& g : arrived) core_.schedule_gains(g.vehicle_id, g.at_ns, std::move(g.gains));
}

void ControllerNode::on_batch(const rotorguard::StateBatch& batch) {
  if (options_.plant_id != 0 && batch.plant_id() != options_.plant_id) return;  // another controller's plant
  if (stepper_.joinable()) return queue_batch(batch);
  step_batch(batch);
}

void ControllerNode::step_batch(const rotorguard::StateBatch& batch) {
  if (inbox_pending_.load(std::memory_order_acquire)) take_gains();
  batch_msg_.plant_id(batch.plant_id());
  batch_msg_.stamp_ns(batch.stamp_ns());
  batch_msg_.commands().clear();
  const bool per_vehicle = command_readers_.readers() > 0;
  std::uint64_t failed = 0;
  const bool react = core_.config().fault_reaction;
  for (const rotorguard::VehicleState& s : batch.states()) {
    if (react && reacting_.contains(s.vehicle_id())) {
      core_.alarm_word(s.vehicle_id(), core_.config().reaction_wait ? detection_word(s.vehicle_id(), s.stamp_ns())
                                                                     : alarms_.latest(s.vehicle_id()));
    }
    const auto u = core_.step(s.vehicle_id(), s.stamp_ns(), dds::from_idl(s), events_);
    if (events_.reaction) publish_reaction(s.vehicle_id(), s.stamp_ns(), *events_.reaction);
    // A vehicle's first sight and its switches: once each, not per sample.
    if (events_.new_vehicle) {
      publish_mission(s.vehicle_id());
      spdlog::info("vehicle {}: new, mission with {} target(s) from N {:.2f} E {:.2f}", s.vehicle_id(),
                   core_.mission_of(s.vehicle_id())->targets.size(), s.position()[0], s.position()[1]);
    }
    if (events_.switched) {
      spdlog::info("vehicle {}: t={:.3f}s switched to gains '{}'", s.vehicle_id(), s.stamp_ns() * 1e-9,
                   events_.switched->name);
    }
    if (events_.waypoint) publish_setpoint(s.vehicle_id(), s.stamp_ns(), events_.setpoint, *events_.waypoint);
    if (!u) continue;
    command_msg_.vehicle_id(s.vehicle_id());
    command_msg_.stamp_ns(s.stamp_ns());
    command_msg_.command(*u);
    batch_msg_.commands().push_back(command_msg_);
    if (per_vehicle && !command_writer_.write(command_msg_)) ++failed;
  }
  const ControllerStats& c = core_.stats();
  states_.store(c.states, std::memory_order_relaxed);
  vehicles_.store(c.vehicles, std::memory_order_relaxed);
  finished_.store(c.finished, std::memory_order_relaxed);
  reactions_.store(c.reactions, std::memory_order_relaxed);
  releases_.store(c.releases, std::memory_order_relaxed);
  if (!batch_msg_.commands().empty() && !batch_writer_.write(batch_msg_)) ++failed;  // empty: nothing flies
  if (failed) commands_failed_.fetch_add(failed, std::memory_order_relaxed);
}

void ControllerNode::publish_mission(std::uint32_t id) {
  const auto mission = core_.mission_of(id);
  rotorguard::Mission m;
  m.vehicle_id(id);
  m.stamp_ns(mission->t0_ns);
  m.cruise_speed(core_.config().default_mission.cruise_speed);
  std::vector<rotorguard::Waypoint> wps;
  for (const auto& w : mission->targets) {
    rotorguard::Waypoint x;
    x.position({w.position.x(), w.position.y(), w.position.z()});
    x.yaw(w.yaw);
    x.hold_s(w.hold_s);
    wps.push_back(x);
  }
  m.waypoints(wps);
  mission_writer_.write(m);
}

void ControllerNode::publish_setpoint(std::uint32_t id, std::uint64_t stamp, const control::Setpoint& sp,
                                      std::size_t index) {
  rotorguard::Setpoint m;
  m.vehicle_id(id);
  m.stamp_ns(stamp);
  m.position({sp.position.x(), sp.position.y(), sp.position.z()});
  m.velocity({sp.velocity.x(), sp.velocity.y(), sp.velocity.z()});
  m.acceleration({sp.acceleration.x(), sp.acceleration.y(), sp.acceleration.z()});
  m.yaw(sp.yaw);
  m.waypoint_index(static_cast<std::uint32_t>(index));
  setpoint_writer_.write(m);
}

ControllerStats ControllerNode::stats() const {
  ControllerStats s;
  s.states = states_.load(std::memory_order_relaxed);
  s.commands_failed = commands_failed_.load(std::memory_order_relaxed);
  s.vehicles = vehicles_.load(std::memory_order_relaxed);
  s.finished = finished_.load(std::memory_order_relaxed);
  s.reactions = reactions_.load(std::memory_order_relaxed);
  s.releases = releases_.load(std::memory_order_relaxed);
  return s;
}

ControllerStats ControllerNode::run(const std::atomic<bool>& stop) {
  const double peer_timeout_s = core_.config().peer_timeout_s;
  const auto timeout = peer_timeout_;
  if (options_.wait_injector) {
    // Each 10 s without the whole scenario, subscribed again (Participant::renew).
    const auto renew = [this] {
      spdlog::warn("subscribing again to {} and {}", participant_->topic_name(dds::stream::kScenario),
                   participant_->topic_name(dds::stream::kGainCommand));
      subscribe_scenario();
    };
    if (!dds::wait_saying("the fault injector's scenario", [&] { return scenario_complete(); }, timeout, stop, renew)) {
      if (stop.load()) return stats();
      std::lock_guard<std::mutex> lock(inbox_mu_);
      throw std::runtime_error(
          manifest_ ? fmt::format("scenario '{}' incomplete: {} of {} gain switches within {:.1f} s", manifest_->name(),
                                  seen_gains_.size(), manifest_->gain_events(), peer_timeout_s)
                    : fmt::format("no fault injector's manifest on {} within {:.1f} s",
                                  participant_->topic_name(dds::stream::kScenario), peer_timeout_s));
    }
  }
  if (options_.wait_command_readers > 0) {
    // The plant's states only once the readers of the per-vehicle commands
    // matched: the plant waits for this reader, so no step's command is
    // written before they hear it.
    if (!dds::wait_saying("the readers of the motor commands",
                     [&] { return command_readers_.readers() >= options_.wait_command_readers; }, timeout, stop)) {
      if (stop.load()) return stats();
      throw std::runtime_error(fmt::format("expected {} reader(s) of {} on DDS domain {}, found {} within {:.1f} s",
                                           options_.wait_command_readers,
                                           participant_->topic_name(dds::stream::kMotorCommand),
                                           participant_->domain_id(), command_readers_.readers(), peer_timeout_s));
    }
  }
  if (waits_for_detections()) {
    // The detections are volatile: a detection written before the inference's
    // writer matched this reader would never come, and the lockstep would
    // wait for it. The plant's first step waits for this controller's states
    // reader, so subscribe to them only once the detection reader has matched
    // and discovery has had a second to match it the other way too.
    if (!dds::wait_saying("an inference service's detections", [&] { return detection_reader_->matched() > 0; }, timeout,
                     stop)) {
      if (stop.load()) return stats();
      throw std::runtime_error(fmt::format(
          "fault_reaction.wait_for_detection: no inference service publishes {} on DDS domain {} within {:.1f} s",
          participant_->topic_name(dds::stream::kDetection), participant_->domain_id(), peer_timeout_s));
    }
    const auto settle = std::chrono::steady_clock::now() + std::chrono::seconds(1);
    while (!stop.load() && std::chrono::steady_clock::now() < settle) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  if (options_.wait_injector || options_.wait_command_readers > 0 || waits_for_detections()) subscribe_states();
  if (peer_timeout_s > 0) {
    if (!dds::wait_saying("a plant's states", [&] { return state_reader_->matched() > 0; }, timeout, stop) && !stop.load()) {
      throw std::runtime_error(fmt::format("no plant found on DDS domain {} within {:.1f} s (nothing publishes {}); "
                                           "start rotorguard-plant or raise peer_timeout",
                                           participant_->domain_id(), peer_timeout_s,
                                           participant_->topic_name(dds::stream::kStateBatch)));
    }
  }
  while (!stop.load()) {
    if (wait_failed_.load(std::memory_order_acquire)) {
      std::lock_guard<std::mutex> lock(inbox_mu_);
      throw std::runtime_error(wait_failure_);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return stats();
}

}  // namespace rotorguard::controller
