#include "evaluate/survival_read.hpp"

#include <SQLiteCpp/SQLiteCpp.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <map>
#include <stdexcept>

#include "dynamics/rotor_fault.hpp"
#include "dynamics/vehicle.hpp"
#include "recording/streams.hpp"

namespace rotorguard::evaluate {
namespace {

// "key=value" out of a tag "mission=hover; label=...; reaction=on".
std::string tag_value(const std::string& tag, const std::string& key) {
  const std::string k = key + "=";
  for (std::size_t at = 0; at < tag.size();) {
    const std::size_t end = std::min(tag.find(';', at), tag.size());
    std::size_t b = at;
    while (b < end && tag[b] == ' ') ++b;
    if (tag.compare(b, k.size(), k) == 0) return tag.substr(b + k.size(), end - b - k.size());
    at = end + 1;
  }
  return {};
}

// Three rotors at full speed over the weight: the recorded vehicle file's
// thrust constant and top rotor speed (an Iris's where a recording predates
// the recorded files and says "iris"), the flight's mass with its payload.
double three_rotor_margin(const std::string& vehicle_yaml, const std::string& model, double mass) {
  double k = kUndefined, w = kUndefined;
  if (!vehicle_yaml.empty()) {
    try {
      const YAML::Node v = YAML::Load(vehicle_yaml);
      if (v["thrust_constant"] && v["max_rotor_speed"]) {
        k = v["thrust_constant"].as<double>();
        w = v["max_rotor_speed"].as<double>();
      }
    } catch (const YAML::Exception&) {
      // Not a vehicle file: the margin stays unknown.
    }
  } else if (model == "iris") {
    const auto iris = dynamics::VehicleParams::iris();
    k = iris.thrust_constant;
    w = iris.max_rotor_speed;
  }
  if (!(mass > 0.0) || !std::isfinite(k) || !std::isfinite(w)) return kUndefined;
  return 3.0 * k * w * w / (mass * dynamics::kGravity);
}

}  // namespace

std::vector<SurvivalFlight> read_survival_flights(const std::string& path) {
  try {
    SQLite::Database db(path, SQLite::OPEN_READONLY);
    std::map<std::uint32_t, SurvivalFlight> flights;
    std::map<std::uint32_t, std::string> vehicle_files;  // meta "flight N vehicle"
    SQLite::Statement vf(db, "SELECT key, value FROM meta WHERE key LIKE 'flight % vehicle'");
    while (vf.executeStep()) {
      const std::string key = vf.getColumn(0).getString();
      try {
        vehicle_files[std::uint32_t(std::stoul(key.substr(7)))] = vf.getColumn(1).getString();
      } catch (const std::exception&) {
        // Some other key of that shape: not a flight's vehicle.
      }
    }
    SQLite::Statement f(db, "SELECT flight, outcome, end_time, impact_speed, COALESCE(tag, ''), COALESCE(model, ''), "
                            "mass FROM flights ORDER BY flight");
    while (f.executeStep()) {
      SurvivalFlight s;
      s.flight = static_cast<std::uint32_t>(f.getColumn(0).getInt64());
      s.crashed = f.getColumn(1).getString() == "crashed";
      s.end_s = f.getColumn(2).isNull() ? kUndefined : f.getColumn(2).getDouble();
      s.impact_speed = f.getColumn(3).isNull() ? 0.0 : f.getColumn(3).getDouble();
      const std::string tag = f.getColumn(4).getString();
      const std::string reaction = tag_value(tag, "reaction");
      s.reaction = reaction == "on" ? 1 : reaction == "off" ? 0 : -1;
      s.hover_mission = tag_value(tag, "mission") == "hover";
      if (const std::string twin = tag_value(tag, "twin_of"); !twin.empty()) s.twin_of = std::uint32_t(std::stoul(twin));
      const auto file = vehicle_files.find(s.flight);
      s.three_rotor_margin = three_rotor_margin(file == vehicle_files.end() ? std::string() : file->second,
                                                f.getColumn(5).getString(),
                                                f.getColumn(6).isNull() ? kUndefined : f.getColumn(6).getDouble());
      flights[s.flight] = s;
    }
    // The first fault of each flight.
    SQLite::Statement q(db, "SELECT flight, condition, rotor, severity, onset FROM faults ORDER BY flight, event_id");
    while (q.executeStep()) {
      const auto it = flights.find(static_cast<std::uint32_t>(q.getColumn(0).getInt64()));
      if (it == flights.end() || std::isfinite(it->second.onset_s)) continue;
      const auto c = dynamics::parse_condition(q.getColumn(1).getString());
      if (!c) continue;
      it->second.condition = static_cast<int>(*c);
      it->second.rotor = q.getColumn(2).getInt();
      it->second.severity = q.getColumn(3).getDouble();
      it->second.onset_s = q.getColumn(4).getDouble();
    }
    const auto after_onset = [](const SurvivalFlight& s, double t) { return !std::isfinite(s.onset_s) || t >= s.onset_s; };
    SQLite::Statement e(db, "SELECT flight, stamp_ns, kind FROM events WHERE kind IN ('reaction', 'landed') "
                            "ORDER BY flight, stamp_ns");
    while (e.executeStep()) {
      const auto it = flights.find(static_cast<std::uint32_t>(e.getColumn(0).getInt64()));
      if (it == flights.end()) continue;
      SurvivalFlight& s = it->second;
      const double t = static_cast<double>(e.getColumn(1).getInt64()) * 1e-9;
      const std::string kind = e.getColumn(2).getString();
      if (kind == "reaction") {
        if (!after_onset(s, t)) s.reaction_before_onset = true;
        else if (!std::isfinite(s.reaction_s)) s.reaction_s = t;
      } else if (kind == "landed" && !std::isfinite(s.touchdown_s)) {
        // A touchdown that ends the fault's flight (a nominal one's: after its reaction).
        const double from = std::isfinite(s.onset_s) ? s.onset_s : s.reaction_s;
        if (std::isfinite(from) && t >= from) {
          s.touchdown_s = t;
          s.landed = !s.crashed;
        }
      }
    }
    SQLite::Statement d(db, "SELECT flight, stamp_ns FROM detections WHERE state = 'alarm' ORDER BY flight, stamp_ns");
    while (d.executeStep()) {
      const auto it = flights.find(static_cast<std::uint32_t>(d.getColumn(0).getInt64()));
      if (it == flights.end()) continue;
      SurvivalFlight& s = it->second;
      const double t = static_cast<double>(d.getColumn(1).getInt64()) * 1e-9;
      if (!after_onset(s, t)) s.alarm_before_onset = true;
      else if (!std::isfinite(s.alarm_s)) s.alarm_s = t;
    }
    // The altitude given up after the onset, where a reaction came.
    for (auto& [id, s] : flights) {
      if (!std::isfinite(s.onset_s) || !std::isfinite(s.reaction_s)) continue;
      const std::vector<recording::StateRow> states = recording::read_states(db, id);
      double at_onset = kUndefined, lowest = kUndefined;
      for (const recording::StateRow& r : states) {
        const double t = static_cast<double>(r.stamp_ns) * 1e-9, alt = -r.v[2];
        if (t < s.onset_s) {
          at_onset = alt;
          continue;
        }
        if (t > s.reaction_s + 1.0) break;
        lowest = std::isfinite(lowest) ? std::min(lowest, alt) : alt;
      }
      if (std::isfinite(at_onset) && std::isfinite(lowest)) s.altitude_lost = std::max(0.0, at_onset - lowest);
    }
    std::vector<SurvivalFlight> out;
    for (auto& [id, s] : flights) out.push_back(s);
    return out;
  } catch (const SQLite::Exception& e) {
    throw std::runtime_error(path + ": " + e.what());
  }
}

}  // namespace rotorguard::evaluate
