#include "controller/controller_node.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <thread>

#include "dds/convert.hpp"
#include "util/app.hpp"

namespace rotorguard::controller {

using config::Schema;

Schema controller_schema() {
  Schema per_vehicle = Schema::Map("a mission for one vehicle")
                           .required("id", Schema::Integer(0, 4294967295LL, "vehicle id"))
                           .required("mission", Schema::Any("mission (see control/mission.hpp)"))
                           .optional("vehicle", Schema::Path(true, "this vehicle's own vehicle YAML (a campaign's "
                                                                   "drawn vehicle), over the top-level one"));
  Schema missions =
      Schema::Map("missions by vehicle")
          .optional("default", Schema::Any("mission of every vehicle not listed"))
          .optional("waypoints_relative_to_start", Schema::Bool("shift waypoints by each vehicle's start"),
                    YAML::Node(true))
          .optional("vehicles", Schema::List(per_vehicle, 0, 4096, "per-vehicle missions"));
  return Schema::Map("controller service")
      .optional("vehicle", Schema::Path(true, "vehicle YAML the controller assumes (default: the shipped Iris)"))
      .optional("gains", Schema::Path(true, "gains YAML (default: the shipped paper Table 1 set)"))
      .optional("control_rate", Schema::Number("Hz", 10, 10000, "nominal control rate"), YAML::Node(250.0))
      .optional("peer_timeout", Schema::Number("s", 0, 86400, "longest wait for a plant (0: forever)"),
                YAML::Node(30.0))
      .optional("missions", missions, YAML::Node(YAML::NodeType::Map));
}

ControllerConfig load_controller_config(const std::string& path) {
  config::Document doc = config::load(path, controller_schema());
  const YAML::Node& r = doc.root;
  ControllerConfig c;
  // Absent files default to the shipped ones, wherever this YAML lives.
  c.vehicle = dynamics::load_vehicle(r["vehicle"] ? r["vehicle"].as<std::string>()
                                                  : util::resolve_shipped("config/vehicles/iris.yaml"));
  c.gains = control::load_gains(r["gains"] ? r["gains"].as<std::string>()
                                           : util::resolve_shipped("config/gains/paper_table1.yaml"));
  c.control_rate_hz = r["control_rate"].as<double>();
  c.peer_timeout_s = r["peer_timeout"].as<double>();
  const YAML::Node m = r["missions"];
  c.waypoints_relative_to_start = m["waypoints_relative_to_start"].as<bool>();
  if (m["default"]) c.default_mission = control::parse_mission(m["default"], doc.file, "missions.default");
  if (m["vehicles"]) {
    for (std::size_t i = 0; i < m["vehicles"].size(); ++i) {
      const YAML::Node v = m["vehicles"][i];
      const auto id = v["id"].as<std::uint32_t>();
      const std::string key = "missions.vehicles[" + std::to_string(i) + "]";
      if (c.missions.count(id)) throw doc.error_at(v["id"], key + ".id", "vehicle " + std::to_string(id) + " listed twice");
      c.missions[id] = control::parse_mission(v["mission"], doc.file, key + ".mission");
      if (v["vehicle"]) c.vehicles[id] = dynamics::load_vehicle(v["vehicle"].as<std::string>());
    }
  }
  return c;
}


ControllerNode::Vehicle::Vehicle(const ControllerConfig& cfg, const dynamics::VehicleParams& model,
                                 const control::MissionConfig& mission, const Eigen::Vector3d& start, double yaw,
                                 double ground_z, std::uint64_t t0)
    : controller(model, cfg.gains),
      planner(mission, start, yaw, ground_z),
      t0_ns(t0),
      last_stamp_ns(t0) {}

ControllerNode::ControllerNode(const ControllerConfig& config, const ControllerOptions& options)
    : config_(config), options_(options) {
  participant_ = std::make_unique<dds::Participant>(options.dds);
  command_writer_ = participant_->writer<rotorguard::MotorCommand>(dds::stream::kMotorCommand,
                                                                   dds::profile::kCommandWriter, &command_readers_);
  batch_writer_ = participant_->writer<rotorguard::CommandBatch>(dds::stream::kCommandBatch, dds::profile::kCommandWriter);
  setpoint_writer_ = participant_->writer<rotorguard::Setpoint>(dds::stream::kSetpoint, dds::profile::kLatchedWriter);
  mission_writer_ = participant_->writer<rotorguard::Mission>(dds::stream::kMission, dds::profile::kLatchedWriter);
  gain_reader_ = participant_->reader<rotorguard::GainCommand>(
      dds::stream::kGainCommand, dds::profile::kLatchedReader,
      [this](const rotorguard::GainCommand& c, const dds::fdds::SampleInfo&) { on_gains(c); });
  manifest_reader_ = participant_->reader<rotorguard::ScenarioManifest>(
      dds::stream::kScenario, dds::profile::kLatchedReader,
      [this](const rotorguard::ScenarioManifest& m, const dds::fdds::SampleInfo&) {
        std::lock_guard<std::mutex> lock(mu_);
        manifest_ = m;
      });
  if (!options_.wait_injector && options_.wait_command_readers == 0) subscribe_states();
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
  std::lock_guard<std::mutex> lock(mu_);
  return manifest_ && seen_gains_.size() >= manifest_->gain_events();
}

ControllerNode::~ControllerNode() { participant_.reset(); }

ControllerNode::Vehicle& ControllerNode::vehicle_for(const rotorguard::VehicleState& s) {
  auto it = vehicles_.find(s.vehicle_id());
  if (it != vehicles_.end()) return *it->second;
  // First sight of a vehicle: its mission starts where and when it is now.
  auto found = config_.missions.find(s.vehicle_id());
  control::MissionConfig mission = found != config_.missions.end() ? found->second : config_.default_mission;
  const Eigen::Vector3d start(s.position()[0], s.position()[1], s.position()[2]);
  if (config_.waypoints_relative_to_start && mission.type == control::MissionType::kWaypoints) {
    for (auto& w : mission.waypoints) w.position += Eigen::Vector3d(start.x(), start.y(), 0.0);
  }
  const double yaw = dynamics::yaw_of(Eigen::Quaterniond(s.attitude()[0], s.attitude()[1], s.attitude()[2], s.attitude()[3]));
  // Already in the air after the run's start (this controller took over from
  // one that stopped): the mission's altitudes count from the ground below,
  // not from here. A vehicle the plant spawns in the air (a campaign's
  // start_altitude) is first seen at stamp 0: its mission starts where it is.
  const bool taken_over = s.phase() == rotorguard::PHASE_AIRBORNE && s.stamp_ns() > 0;
  const double ground_z = taken_over ? 0.0 : start.z();
  const auto own = config_.vehicles.find(s.vehicle_id());
  const dynamics::VehicleParams& model = own != config_.vehicles.end() ? own->second : config_.vehicle;
  auto v = std::make_unique<Vehicle>(config_, model, mission, start, yaw, ground_z, s.stamp_ns());
  Vehicle& ref = *v;
  if (auto early = early_gains_.find(s.vehicle_id()); early != early_gains_.end()) {
    ref.gain_switches = std::move(early->second);
    early_gains_.erase(early);
  }
  vehicles_.emplace(s.vehicle_id(), std::move(v));
  ++stats_.vehicles;
  publish_mission(s.vehicle_id(), ref);
  spdlog::info("vehicle {}: new, mission with {} target(s) from N {:.2f} E {:.2f}", s.vehicle_id(),
               ref.planner.targets().size(), start.x(), start.y());
  return ref;
}

std::optional<dynamics::MotorCommands> ControllerNode::control(const rotorguard::VehicleState& s) {
  std::lock_guard<std::mutex> lock(mu_);
  if (s.phase() == rotorguard::PHASE_FINISHED || s.phase() == rotorguard::PHASE_CRASHED) {
    auto it = vehicles_.find(s.vehicle_id());
    if (it != vehicles_.end() && !it->second->done) {
      it->second->done = true;
      ++stats_.finished;
    }
    return std::nullopt;
  }
  Vehicle& v = vehicle_for(s);
  if (v.done) return std::nullopt;
  while (!v.gain_switches.empty() && v.gain_switches.front().first <= s.stamp_ns()) {
    v.controller.set_gains(v.gain_switches.front().second);
    spdlog::info("vehicle {}: t={:.3f}s switched to gains '{}'", s.vehicle_id(), s.stamp_ns() * 1e-9,
                 v.gain_switches.front().second.name);
    v.gain_switches.erase(v.gain_switches.begin());
  }
  const double dt = s.stamp_ns() > v.last_stamp_ns ? static_cast<double>(s.stamp_ns() - v.last_stamp_ns) * 1e-9
                                                   : 1.0 / config_.control_rate_hz;
  v.last_stamp_ns = s.stamp_ns();
  const double t = static_cast<double>(s.stamp_ns() - v.t0_ns) * 1e-9;
  const control::Setpoint sp = v.planner.setpoint(t);
  const std::size_t index = v.planner.waypoint_index(t);
  if (index != v.waypoint) {
    v.waypoint = index;
    publish_setpoint(s.vehicle_id(), s.stamp_ns(), sp, index);
  }
  ++stats_.states;
  return v.controller.update(dds::from_idl(s), sp, dt);
}

void ControllerNode::on_gains(const rotorguard::GainCommand& cmd) {
  {
    // Counted whether or not it is valid: a refused switch is part of the scenario.
    std::lock_guard<std::mutex> lock(mu_);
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
  std::lock_guard<std::mutex> lock(mu_);
  auto it = vehicles_.find(cmd.vehicle_id());
  auto& list = it != vehicles_.end() ? it->second->gain_switches : early_gains_[cmd.vehicle_id()];
  list.emplace_back(cmd.at_ns(), gains);
  std::sort(list.begin(), list.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  spdlog::info("vehicle {}: gains '{}' at t={:.3f}s", cmd.vehicle_id(), gains.name, cmd.at_ns() * 1e-9);
}

void ControllerNode::on_batch(const rotorguard::StateBatch& batch) {
  if (options_.plant_id != 0 && batch.plant_id() != options_.plant_id) return;  // another controller's plant
  batch_msg_.plant_id(batch.plant_id());
  batch_msg_.stamp_ns(batch.stamp_ns());
  batch_msg_.commands().clear();
  const bool per_vehicle = command_readers_.readers() > 0;
  for (const rotorguard::VehicleState& s : batch.states()) {
    const auto u = control(s);
    if (!u) continue;
    command_msg_.vehicle_id(s.vehicle_id());
    command_msg_.stamp_ns(s.stamp_ns());
    command_msg_.command(*u);
    batch_msg_.commands().push_back(command_msg_);
    if (per_vehicle && !command_writer_.write(command_msg_)) {
      std::lock_guard<std::mutex> lock(mu_);
      ++stats_.commands_failed;
    }
  }
  if (batch_msg_.commands().empty()) return;  // nothing flies: the plant waits for nobody
  if (!batch_writer_.write(batch_msg_)) {
    std::lock_guard<std::mutex> lock(mu_);
    ++stats_.commands_failed;
  }
}

void ControllerNode::publish_mission(std::uint32_t id, const Vehicle& v) {
  rotorguard::Mission m;
  m.vehicle_id(id);
  m.stamp_ns(v.t0_ns);
  m.cruise_speed(config_.default_mission.cruise_speed);
  std::vector<rotorguard::Waypoint> wps;
  for (const auto& w : v.planner.targets()) {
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

ControllerStats ControllerNode::run(const std::atomic<bool>& stop) {
  const auto timeout = std::chrono::milliseconds(
      config_.peer_timeout_s > 0 ? static_cast<long>(config_.peer_timeout_s * 1000) : 86400000L);
  if (options_.wait_injector) {
    if (!dds::wait_until([&] { return scenario_complete(); }, timeout, &stop)) {
      if (stop.load()) return stats_;
      std::lock_guard<std::mutex> lock(mu_);
      throw std::runtime_error(
          manifest_ ? fmt::format("scenario '{}' incomplete: {} of {} gain switches within {:.1f} s", manifest_->name(),
                                  seen_gains_.size(), manifest_->gain_events(), config_.peer_timeout_s)
                    : fmt::format("no fault injector's manifest on {} within {:.1f} s",
                                  participant_->topic_name(dds::stream::kScenario), config_.peer_timeout_s));
    }
  }
  if (options_.wait_command_readers > 0) {
    // The plant's states only once the readers of the per-vehicle commands
    // matched: the plant waits for this reader, so no step's command is
    // written before they hear it.
    if (!dds::wait_until([&] { return command_readers_.readers() >= options_.wait_command_readers; }, timeout, &stop)) {
      if (stop.load()) return stats_;
      throw std::runtime_error(fmt::format("expected {} reader(s) of {} on DDS domain {}, found {} within {:.1f} s",
                                           options_.wait_command_readers, participant_->topic_name(dds::stream::kMotorCommand),
                                           participant_->domain_id(), command_readers_.readers(),
                                           config_.peer_timeout_s));
    }
  }
  if (options_.wait_injector || options_.wait_command_readers > 0) subscribe_states();
  if (config_.peer_timeout_s > 0) {
    if (!dds::wait_until([&] { return state_reader_->matched() > 0; }, timeout, &stop) && !stop.load()) {
      throw std::runtime_error(fmt::format("no plant found on DDS domain {} within {:.1f} s (nothing publishes {}); "
                                           "start rotorguard-plant or raise peer_timeout",
                                           participant_->domain_id(), config_.peer_timeout_s,
                                           participant_->topic_name(dds::stream::kStateBatch)));
    }
  }
  while (!stop.load()) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  std::lock_guard<std::mutex> lock(mu_);
  return stats_;
}

config::FileSchema controller_file_schema() {
  return {"controller file", "config/controller/*.yaml", controller_schema};
}

}  // namespace rotorguard::controller
