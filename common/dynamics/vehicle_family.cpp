#include "dynamics/vehicle_family.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <sstream>

#include "config/fields.hpp"
#include "util/draw.hpp"

namespace rotorguard::dynamics {

using config::Schema;

namespace {

double unit(std::mt19937_64& rng) { return util::uniform01(rng); }
double draw(std::mt19937_64& rng, const FamilyRange& r) { return util::uniform(rng, r.lo, r.hi); }
double draw_log(std::mt19937_64& rng, const FamilyRange& r) {
  return std::exp(util::uniform(rng, std::log(r.lo), std::log(r.hi)));
}

}  // namespace

}  // namespace rotorguard::dynamics

namespace rotorguard::config {
// A range in a family file: [lo, hi].
template <>
struct Codec<dynamics::FamilyRange> : LoHiCodec<dynamics::FamilyRange> {};
}  // namespace rotorguard::config

namespace rotorguard::dynamics {
namespace {

std::string ordered(const FamilyRange& r) { return config::ordered_range(r); }
std::string positive(const FamilyRange& r) {
  if (r.lo > r.hi) return ordered(r);
  return r.lo > 0 ? "" : "must be > 0";
}

// The family file's keys, bound to VehicleFamily's fields (their defaults:
// its initialisers), each range checked; the base vehicle and the IMU
// pipelines are read by the loader.
const config::Fields<VehicleFamily>& family_fields() {
  static const config::Fields<VehicleFamily> fields = [] {
    using F = VehicleFamily;
    config::Fields<F> f("a family of quad-X vehicles around a base vehicle (vehicle_family.hpp)");
    const auto range = [&f](const std::string& key, const std::string& unit, double min, double max,
                            const std::string& doc, FamilyRange F::*member, bool must_be_positive) {
      f.bind<FamilyRange>(key, Schema::Range(unit, min, max, doc), member,
                          must_be_positive ? std::function<std::string(const FamilyRange&)>(positive)
                                           : std::function<std::string(const FamilyRange&)>(ordered));
    };
    f.bind_required("name", Schema::String("family name"), &F::name);
    f.bind("description", Schema::String("what it spans"), &F::description);
    f.bind_required("base", Schema::Path(true, "the vehicle file the family is drawn around (config/vehicles/)"),
                    &F::base_path);
    range("mass", "kg", 0.05, 100, "total mass", &F::mass, true);
    f.bind("size_exponent", Schema::Number("", 0, 2, "arm length scales as (mass / base mass)^this"), &F::size_exponent);
    range("size_jitter", "", 0.1, 10, "arm length factor", &F::size_jitter, true);
    range("inertia_jitter", "", 0.1, 10, "factor per inertia axis", &F::inertia_jitter, true);
    f.bind("speed_exponent", Schema::Number("", -3, 3, "max rotor speed scales as size^this"), &F::speed_exponent);
    range("speed_jitter", "", 0.1, 10, "max rotor speed factor", &F::speed_jitter, true);
    range("thrust_to_weight", "", 1.05, 20, "all rotors at max speed over the weight", &F::thrust_to_weight, true);
    range("moment_constant", "m", 0, 1, "drag torque = km thrust", &F::moment_constant, false);
    range("motor_tau_up", "s", 1e-4, 1, "motor time constant speeding up, at the base's size", &F::motor_tau_up, true);
    range("tau_down_ratio", "", 0.1, 10, "slowing down over speeding up", &F::tau_down_ratio, true);
    range("imbalance_fraction", "", 0, 1, "each rotor's residual imbalance over its hover thrust",
          &F::imbalance_fraction, false);
    range("drag_jitter", "", 0, 100, "linear drag factor", &F::drag_jitter, false);
    range("gyro_noise_scale", "", 0.01, 100, "gyro noise density and random walk factor, log-uniform",
          &F::gyro_noise_scale, true);
    range("accel_noise_scale", "", 0.01, 100, "accelerometer noise factor, log-uniform", &F::accel_noise_scale, true);
    f.declare("imu_pipelines", Schema::List(Schema::Path(true, "an IMU pipeline profile (config/imu/)"), 0, 64,
                                            "drawn from, one per vehicle; empty: the base vehicle's"));
    return f;
  }();
  return fields;
}

}  // namespace

Schema vehicle_family_schema() { return family_fields().schema(); }

VehicleFamily load_vehicle_family(const std::string& path) {
  const config::Document doc = config::load(path, vehicle_family_schema());
  const YAML::Node& r = doc.root;
  VehicleFamily f = family_fields().load(doc);
  f.base = load_vehicle(f.base_path);
  if (r["imu_pipelines"]) {
    for (const YAML::Node& p : r["imu_pipelines"]) f.imu_pipelines.push_back(p.as<std::string>());
  }
  if (f.imu_pipelines.empty()) {
    // The base's own, by its path (the vehicle file names it relative to itself).
    const config::Document base = config::load(f.base_path, vehicle_schema());
    if (base.root["imu"] && base.root["imu"]["pipeline"]) f.imu_pipelines.push_back(base.root["imu"]["pipeline"].as<std::string>());
  }
  return f;
}

DrawnVehicle draw_vehicle(const VehicleFamily& f, std::uint64_t seed, std::uint32_t id) {
  // Its own stream: seed and id mixed (splitmix64), so a vehicle's draw does
  // not depend on the other flights'.
  std::uint64_t z = seed ^ (0x9e3779b97f4a7c15ull * (std::uint64_t{id} + 1));
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  std::mt19937_64 rng(z ^ (z >> 31));
  const VehicleParams& b = f.base;
  DrawnVehicle out;
  VehicleParams& p = out.params;
  p = b;
  p.mass = draw(rng, f.mass);
  const double m_ratio = p.mass / b.mass;
  const double s = std::pow(m_ratio, f.size_exponent) * draw(rng, f.size_jitter);
  for (int i = 0; i < 3; ++i) p.inertia[i] = b.inertia[i] * m_ratio * s * s * draw(rng, f.inertia_jitter);
  for (int i = 0; i < kRotors; ++i) p.rotors[std::size_t(i)].position = b.rotors[std::size_t(i)].position * s;
  p.max_rotor_speed = b.max_rotor_speed * std::pow(s, f.speed_exponent) * draw(rng, f.speed_jitter);
  const double ratio = draw(rng, f.thrust_to_weight);
  p.thrust_constant = ratio * p.mass * kGravity / (kRotors * p.max_rotor_speed * p.max_rotor_speed);
  p.moment_constant = draw(rng, f.moment_constant);
  p.motor_tau_up = draw(rng, f.motor_tau_up) * s;
  p.motor_tau_down = p.motor_tau_up * draw(rng, f.tau_down_ratio);
  for (int i = 0; i < kRotors; ++i) p.rotors[std::size_t(i)].imbalance = draw(rng, f.imbalance_fraction) * p.hover_thrust_per_rotor();
  const double drag_jitter = draw(rng, f.drag_jitter);
  p.linear_drag = b.linear_drag * s * s * drag_jitter;
  // Yaw damping with the mass: the spin a lost rotor's drag torque (about
  // km m g) runs up to is then the base's at every size (some 25 rad/s).
  p.angular_drag = b.angular_drag * (p.mass / b.mass) * drag_jitter;
  const double g = draw_log(rng, f.gyro_noise_scale), a = draw_log(rng, f.accel_noise_scale);
  p.imu.gyro_noise_density = b.imu.gyro_noise_density * g;
  p.imu.gyro_random_walk = b.imu.gyro_random_walk * g;
  p.imu.accel_noise_density = b.imu.accel_noise_density * a;
  p.imu.accel_random_walk = b.imu.accel_random_walk * a;
  if (!f.imu_pipelines.empty()) {
    const auto k = static_cast<std::size_t>(unit(rng) * double(f.imu_pipelines.size()));
    out.pipeline_path = f.imu_pipelines[std::min(k, f.imu_pipelines.size() - 1)];
  }
  std::ostringstream name;
  name.precision(3);
  name << f.name << " #" << id << " (" << p.mass << " kg)";
  p.name = name.str();
  return out;
}

std::string vehicle_yaml(const VehicleParams& p, const std::string& pipeline_path, const std::string& comment) {
  YAML::Emitter e;
  e.SetDoublePrecision(17);
  if (!comment.empty()) e << YAML::Comment(comment) << YAML::Newline;
  const auto vec = [&](const Eigen::Vector3d& v) {
    e << YAML::Flow << YAML::BeginSeq << v[0] << v[1] << v[2] << YAML::EndSeq;
  };
  e << YAML::BeginMap;
  e << YAML::Key << "name" << YAML::Value << p.name;
  e << YAML::Key << "mass" << YAML::Value << p.mass;
  e << YAML::Key << "inertia" << YAML::Value;
  vec(p.inertia);
  e << YAML::Key << "rotors" << YAML::Value << YAML::BeginSeq;
  for (const Rotor& r : p.rotors) {
    e << YAML::Flow << YAML::BeginMap << YAML::Key << "position" << YAML::Value;
    vec(r.position);
    e << YAML::Key << "direction" << YAML::Value << (r.direction > 0 ? "ccw" : "cw");
    e << YAML::Key << "imbalance" << YAML::Value << r.imbalance << YAML::EndMap;
  }
  e << YAML::EndSeq;
  e << YAML::Key << "thrust_constant" << YAML::Value << p.thrust_constant;
  e << YAML::Key << "moment_constant" << YAML::Value << p.moment_constant;
  e << YAML::Key << "motor_tau_up" << YAML::Value << p.motor_tau_up;
  e << YAML::Key << "motor_tau_down" << YAML::Value << p.motor_tau_down;
  e << YAML::Key << "max_rotor_speed" << YAML::Value << p.max_rotor_speed;
  e << YAML::Key << "linear_drag" << YAML::Value;
  vec(p.linear_drag);
  e << YAML::Key << "angular_drag" << YAML::Value;
  vec(p.angular_drag);
  e << YAML::Key << "crash_speed" << YAML::Value << p.crash_speed;
  e << YAML::Key << "crash_tilt" << YAML::Value << p.crash_tilt;
  e << YAML::Key << "imu" << YAML::Value << YAML::BeginMap;
  e << YAML::Key << "gyro_noise_density" << YAML::Value << p.imu.gyro_noise_density;
  e << YAML::Key << "gyro_random_walk" << YAML::Value << p.imu.gyro_random_walk;
  e << YAML::Key << "accel_noise_density" << YAML::Value << p.imu.accel_noise_density;
  e << YAML::Key << "accel_random_walk" << YAML::Value << p.imu.accel_random_walk;
  e << YAML::Key << "gyro_range" << YAML::Value << p.imu.gyro_range;
  e << YAML::Key << "accel_range" << YAML::Value << p.imu.accel_range;
  if (!pipeline_path.empty()) e << YAML::Key << "pipeline" << YAML::Value << pipeline_path;
  e << YAML::EndMap << YAML::EndMap;
  return std::string(e.c_str()) + "\n";
}

config::FileSchema vehicle_family_file_schema() {
  return {"vehicle family", "config/vehicles/quadx-family.yaml", vehicle_family_schema};
}

}  // namespace rotorguard::dynamics
