#include "plant/plant.hpp"

#include "config/fields.hpp"

#include <cmath>
#include <fstream>
#include <iterator>
#include <random>
#include <set>

#include <fmt/format.h>

namespace rotorguard::plant {

using config::Schema;
using dynamics::RigidBodyState;

namespace {
constexpr double kNsPerS = 1e9;
double to_s(std::uint64_t ns) { return static_cast<double>(ns) / kNsPerS; }
}  // namespace

std::uint64_t derive_seed(std::uint64_t seed, std::uint64_t stream) noexcept {
  std::uint64_t z = seed + 0x9E3779B97F4A7C15ull * (stream + 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

namespace {

// The plant file's keys, bound to PlantConfig's fields (their defaults);
// the vehicle groups and the IMU pipeline file are read by the loader.
config::Fields<PlantConfig> plant_fields(const Schema& group) {
  config::Fields<PlantConfig> f("plant service");
  f.choice<ClockMode>("clock", {{"lockstep", ClockMode::kLockstep}, {"realtime", ClockMode::kRealtime}},
                      "clock mode (docs/architecture.md)", &PlantConfig::clock);
  f.bind("duration", Schema::Number("s", 0, 1e7, "simulated time to fly; 0 = until stopped"), &PlantConfig::duration_s);
  f.bind("seed", Schema::Integer(0, 9007199254740991LL, "IMU noise seed"), &PlantConfig::seed);
  f.bind("control_rate", Schema::Number("Hz", 10, 10000, "controller rate"), &PlantConfig::control_rate_hz);
  f.bind("imu_rate", Schema::Number("Hz", 10, 10000, "IMU stream rate (with an IMU pipeline: its output_rate)"),
         &PlantConfig::imu_rate_hz);
  f.declare("imu_pipeline", Schema::Path(true, "every vehicle's autopilot IMU pipeline (config/imu/*.yaml), "
                                               "instead of its vehicle file's"));
  f.bind("peer_timeout", Schema::Number("s", 0.1, 3600, "lockstep: longest wait for commands"),
         &PlantConfig::peer_timeout_s);
  f.bind("command_hold",
         Schema::Number("s", 0.01, 60, "realtime: longest a vehicle flies on its last motor command; then "
                                       "the failsafe cuts its motors until commands come again"),
         &PlantConfig::command_hold_s);
  f.choice<dynamics::ImbalanceModel>(
      "imbalance", {{"closed_form", dynamics::ImbalanceModel::kClosedForm}, {"resolved", dynamics::ImbalanceModel::kResolved}},
      "the propellers' residual imbalance: its small response added to the IMU in closed form, or integrated by "
      "CVODE (several times slower; the same IMU spectra)",
      &PlantConfig::imbalance);
  f.require("vehicles", Schema::List(group, 1, 1024, "vehicle groups"));
  return f;
}

Schema vehicle_group_schema() {
  YAML::Node origin;
  for (int i = 0; i < 3; ++i) origin.push_back(0.0);
  Schema group =
      Schema::Map("a group of identical vehicles on a grid")
          .required("model", Schema::Path(true, "vehicle YAML"))
          .optional("id", Schema::Integer(0, 4294967295LL, "id of the first vehicle"), YAML::Node(1))
          .optional("count", Schema::Integer(1, 4096, "vehicles in this group"), YAML::Node(1))
          .optional("position", Schema::Vector(3, "m", -1e5, 1e5, "start of the first vehicle, NED; z <= 0 (the ground is z = 0)"), origin)
          .optional("spacing", Schema::Number("m", 0.5, 1000, "grid spacing between vehicles"), YAML::Node(4.0))
          .optional("yaw", Schema::Number("rad", -M_PI, M_PI, "start heading"), YAML::Node(0.0))
          .optional("faults", Schema::List(dynamics::rotor_fault_schema(), 0, 64, "rotor faults of every vehicle in the group"))
          .optional("wind", dynamics::wind_schema())
          .optional("payload", Schema::Number("kg", 0, 100, "payload at the centre of gravity"), YAML::Node(0.0))
          .optional("tag", Schema::String("free text recorded with each flight"), YAML::Node(""))
          .optional("seed", Schema::Integer(0, 9007199254740991LL,
                                            "seed of these vehicles' random streams (default: the plant's seed)"));
  return group;
}

}  // namespace

Schema plant_schema() { return plant_fields(vehicle_group_schema()).schema(); }

PlantConfig load_plant_config(const std::string& path) {
  const config::Fields<PlantConfig> fields = plant_fields(vehicle_group_schema());
  const config::Document doc = config::load(path, fields.schema());
  const YAML::Node& r = doc.root;
  PlantConfig c = fields.load(r);
  if (r["imu_pipeline"]) c.imu_pipeline = dynamics::load_imu_pipeline(r["imu_pipeline"].as<std::string>());
  if (c.clock == ClockMode::kLockstep && c.duration_s == 0) {
    throw doc.error_at(r["duration"], "duration", "lockstep needs a finite duration");
  }
  std::set<std::uint32_t> ids;
  for (const YAML::Node& g : r["vehicles"]) {
    const dynamics::VehicleParams params = dynamics::load_vehicle(g["model"].as<std::string>());
    std::string vehicle_text;
    {
      std::ifstream in(g["model"].as<std::string>());
      vehicle_text.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    }
    const auto first = g["id"].as<std::uint32_t>();
    const int count = g["count"].as<int>();
    const int side = static_cast<int>(std::ceil(std::sqrt(count)));
    const double spacing = g["spacing"].as<double>();
    const Eigen::Vector3d p0(g["position"][0].as<double>(), g["position"][1].as<double>(),
                             g["position"][2].as<double>());
    if (p0.z() > 0) throw doc.error_at(g["position"], "vehicles.position", "z > 0 is below the ground (NED: up is -z)");
    for (int i = 0; i < count; ++i) {
      VehicleSpec v;
      v.id = first + static_cast<std::uint32_t>(i);
      if (!ids.insert(v.id).second) {
        throw doc.error_at(g["id"], "vehicles.id", "vehicle id " + std::to_string(v.id) + " used twice");
      }
      v.params = params;
      v.vehicle_file_text = vehicle_text;
      if (c.imu_pipeline) v.params.imu_pipeline = c.imu_pipeline;
      if (const auto& pipe = v.params.imu_pipeline;
          pipe && std::abs(pipe->output_rate_hz - c.imu_rate_hz) > 1e-9 * c.imu_rate_hz) {
        throw doc.error_at(r["imu_rate"], "imu_rate",
                           fmt::format("{} Hz, but vehicle {}'s IMU pipeline '{}' outputs {} Hz: set imu_rate: {}",
                                       c.imu_rate_hz, v.id, pipe->name, pipe->output_rate_hz, pipe->output_rate_hz));
      }
      v.payload_kg = g["payload"].as<double>();
      v.params.mass += v.payload_kg;
      v.tag = g["tag"].as<std::string>();
      if (g["seed"]) v.seed = g["seed"].as<std::uint64_t>();
      v.start_position = p0 + Eigen::Vector3d((i / side) * spacing, (i % side) * spacing, 0);
      v.start_yaw = g["yaw"].as<double>();
      if (g["wind"]) v.wind = dynamics::wind_from(g["wind"]);
      if (g["faults"]) {
        for (const YAML::Node& f : g["faults"]) v.faults.push_back(dynamics::rotor_fault_from(f));
      }
      c.vehicles.push_back(v);
    }
  }
  return c;
}

Plant::Plant(const PlantConfig& config, PlantOutput& out)
    : config_(config),
      out_(out),
      control_period_ns_(static_cast<std::uint64_t>(std::llround(kNsPerS / config.control_rate_hz))),
      imu_period_ns_(static_cast<std::uint64_t>(std::llround(kNsPerS / config.imu_rate_hz))),
      next_imu_ns_(imu_period_ns_) {
  vehicles_.reserve(config.vehicles.size());
  for (const VehicleSpec& spec : config.vehicles) {
    RigidBodyState s;
    s.position = spec.start_position;
    s.attitude = Eigen::Quaterniond(Eigen::AngleAxisd(spec.start_yaw, Eigen::Vector3d::UnitZ()));
    s.phase = spec.start_position.z() < 0 ? dynamics::Phase::kAirborne : dynamics::Phase::kLanded;
    if (s.phase == dynamics::Phase::kAirborne) {
      // Spawned in the air: rotors already at hover speed, so it does not drop.
      const double w = std::sqrt(spec.params.hover_thrust_per_rotor() / spec.params.thrust_constant);
      s.rotor_speed.fill(w);
    }
    const std::uint64_t seed = spec.seed.value_or(config.seed);
    {
      // Where each propeller stands at the start (its imbalance turns with it).
      std::mt19937_64 props(derive_seed(seed ^ 0x50524F50ull, spec.id));
      for (double& a : s.rotor_angle) a = 2.0 * 3.14159265358979323846 * static_cast<double>(props() >> 11) * 0x1.0p-53;
    }
    vehicles_.push_back({spec.id, std::make_unique<dynamics::VehicleSimulator>(spec.params, s, 0.0, dynamics::IntegratorTolerances{},
                                                                            config.imbalance),
                         dynamics::ImuModel(spec.params.imu, config.imu_rate_hz, derive_seed(seed, spec.id)),
                         spec.params.imu_pipeline ? std::make_unique<dynamics::ImuPipeline>(
                                                        *spec.params.imu_pipeline, spec.params.imu,
                                                        derive_seed(seed, spec.id))
                                                  : nullptr,
                         0,
                         spec.faults,
                         // Always there, even in still air, so that a scenario can change the wind.
                         std::make_unique<dynamics::DrydenTurbulence>(spec.wind, derive_seed(seed ^ 0x57494E44ull, spec.id)),
                         dynamics::Battery{}});
    if (s.phase == dynamics::Phase::kAirborne) {
      const double u = s.rotor_speed[0] / spec.params.max_rotor_speed;
      vehicles_.back().sim->set_command({u, u, u, u});
    }
    if (!spec.faults.empty()) vehicles_.back().sim->set_faults(dynamics::FaultSchedule(spec.faults));
  }
}

std::optional<std::size_t> Plant::slot_of(std::uint32_t vehicle_id) const noexcept {
  // Vehicles are few per plant and ids usually dense: a linear scan beats a map.
  for (std::size_t i = 0; i < vehicles_.size(); ++i) {
    if (vehicles_[i].id == vehicle_id) return i;
  }
  return std::nullopt;
}

std::size_t Plant::flying_count() const noexcept {
  std::size_t n = 0;
  for (std::size_t i = 0; i < vehicles_.size(); ++i) n += flying(i) ? 1 : 0;
  return n;
}

std::size_t Plant::failed_count() const noexcept {
  std::size_t n = 0;
  for (const Vehicle& v : vehicles_) n += v.failed ? 1 : 0;
  return n;
}

bool Plant::duration_elapsed() const noexcept {
  return config_.duration_s > 0 && to_s(now_ns_) >= config_.duration_s - 1e-12;
}

void Plant::set_command(std::size_t slot, const dynamics::MotorCommands& u) noexcept {
  vehicles_[slot].sim->set_command(u, static_cast<double>(control_period_ns_) * 1e-9);
}

bool Plant::add_fault(std::size_t slot, const dynamics::RotorFault& fault) {
  Vehicle& v = vehicles_[slot];
  v.faults.push_back(fault);
  v.sim->set_faults(dynamics::FaultSchedule(v.faults));
  return fault.onset_s >= to_s(now_ns_);
}

void Plant::set_wind(std::size_t slot, const dynamics::WindParams& wind) {
  vehicles_[slot].turbulence->set_params(wind);
}

void Plant::start() {
  for (Vehicle& v : vehicles_) {
    dynamics::RigidBodyState s = v.sim->state();
    // Where it starts, so that a reader of the events knows its flight phase
    // before the first take-off (the detectors' arm gate, labels::ArmGate).
    out_.on_event(v.id, 0, EventKind::kSpawned, 0.0, s.phase == dynamics::Phase::kLanded ? "landed" : "airborne");
    s.battery_voltage = v.battery.open_circuit_voltage();  // nothing drawn yet
    s.battery_current = 0.0;
    s.wind = v.sim->wind();
    out_.on_state(v.id, 0, s);
  }
  out_.on_states_done(0);
}

void Plant::emit_contact_events(Vehicle& v) {
  for (const dynamics::ContactEvent& e : v.sim->take_events()) {
    const auto stamp = static_cast<std::uint64_t>(std::llround(e.t * kNsPerS));
    switch (e.kind) {
      case dynamics::ContactEvent::Kind::kTookOff:
        out_.on_event(v.id, stamp, EventKind::kTookOff, 0.0, "");
        break;
      case dynamics::ContactEvent::Kind::kLanded:
        out_.on_event(v.id, stamp, EventKind::kLanded, e.impact_speed, "");
        break;
      case dynamics::ContactEvent::Kind::kCrashed:
        out_.on_event(v.id, stamp, EventKind::kCrashed, e.impact_speed,
                      "impact " + std::to_string(e.impact_speed) + " m/s, tilt " + std::to_string(e.tilt) + " rad");
        break;
    }
  }
}

void Plant::step() {
  const std::uint64_t end = now_ns_ + control_period_ns_;
  for (Vehicle& v : vehicles_) {
    if (v.sim->crashed() || v.failed) continue;
    try {
      step_vehicle(v, end);
    } catch (const std::exception& e) {
      // This vehicle alone: its flight ends here, the others fly on.
      v.failed = true;
      out_.on_event(v.id, end, EventKind::kSimFailed, 0.0, e.what());
      dynamics::RigidBodyState s = reported_state(v);
      s.phase = dynamics::Phase::kFinished;
      out_.on_state(v.id, end, s);
    }
  }
  while (next_imu_ns_ <= end) next_imu_ns_ += imu_period_ns_;
  now_ns_ = end;
  out_.on_states_done(now_ns_);
}

void Plant::step_vehicle(Vehicle& v, std::uint64_t end) {
  {
    // Wind held over the control step, like the commands.
    const dynamics::RigidBodyState& s = v.sim->state();
    const double airspeed = (s.velocity - v.sim->wind()).norm();
    v.sim->set_wind(v.turbulence->step(to_s(control_period_ns_), -s.position.z(), airspeed));
  }
  v.sim->hold_inputs_until(to_s(end));  // the IMU's samples before it: interpolated, no stop of their own
  if (v.pipeline) {
    // The autopilot's pipeline: the truth at the sensor's raw rate, out at the stream's.
    dynamics::PipelineSample p;
    for (std::uint64_t t = v.pipeline->next_raw_ns(); t <= end && !v.sim->crashed(); t = v.pipeline->next_raw_ns()) {
      v.sim->advance_to(to_s(t));
      if (v.sim->crashed()) break;
      Eigen::Vector3d rates, force;
      v.sim->imu_truth(rates, force);
      if (v.pipeline->push(rates, force, p)) {
        out_.on_imu(v.id, p.stamp_ns, v.imu_seq++, p.reading, v.sim->label(to_s(p.stamp_ns)));
      }
    }
  } else {
    for (std::uint64_t t = next_imu_ns_; t <= end && !v.sim->crashed(); t += imu_period_ns_) {
      v.sim->advance_to(to_s(t));
      if (v.sim->crashed()) break;
      Eigen::Vector3d rates, force;
      v.sim->imu_truth(rates, force);
      const dynamics::ImuReading r = v.imu.sample(rates, force);
      out_.on_imu(v.id, t, v.imu_seq++, r, v.sim->label(to_s(t)));
    }
  }
  v.sim->advance_to(to_s(end));
  emit_contact_events(v);
  // A vehicle that crashed in this step reports its final (crashed) state once.
  v.battery.step(v.sim->rotor_thrusts(), to_s(control_period_ns_));
  out_.on_state(v.id, end, reported_state(v));
}

dynamics::RigidBodyState Plant::reported_state(const Vehicle& v) {
  dynamics::RigidBodyState s = v.sim->state();
  s.battery_voltage = v.battery.voltage();
  s.battery_current = v.battery.current();
  s.wind = v.sim->wind();
  return s;
}

void Plant::finish() {
  for (Vehicle& v : vehicles_) {
    if (v.sim->crashed() || v.failed) continue;
    RigidBodyState s = reported_state(v);
    s.phase = dynamics::Phase::kFinished;
    out_.on_state(v.id, now_ns_, s);
    out_.on_event(v.id, now_ns_, EventKind::kFinished, 0.0, "");
  }
  out_.on_states_done(now_ns_);
}

config::FileSchema plant_file_schema() { return {"plant file", "config/plant/*.yaml", plant_schema}; }

}  // namespace rotorguard::plant
