#include "monitor/render.hpp"

#include <cstdio>

namespace rotorguard::monitor {

const char* state_text(int state) {
  switch (state) {
    case 0: return "warming up";
    case 1: return "nominal";
    case 2: return "ALARM";
    case 3: return "grounded";
  }
  return "?";
}


// One event as a line for the table's event list.
std::string event_line(const nlohmann::json& e) {
  const std::string kind = e.value("event", "");
  auto veh = [&] { return "vehicle " + std::to_string(e.value("vehicle", 0u)); };
  char buf[256];
  if (kind == "fault") {
    std::snprintf(buf, sizeof buf, "%s: fault %s (severity %.0f%%) at %.3f s", veh().c_str(),
                  e.value("label", "").c_str(), 100 * e.value("severity", 0.0), e.value("stamp_s", 0.0));
  } else if (kind == "caught") {
    std::snprintf(buf, sizeof buf, "%s: CAUGHT %s, %.0f ms after its onset", veh().c_str(), e.value("label", "").c_str(),
                  e.value("latency_ms", 0.0));
  } else if (kind == "alarm") {
    std::snprintf(buf, sizeof buf, "%s: alarm %s at %.3f s", veh().c_str(), e.value("label", "").c_str(),
                  e.value("stamp_s", 0.0));
  } else if (kind == "clear") {
    std::snprintf(buf, sizeof buf, "%s: alarm %s cleared at %.3f s", veh().c_str(), e.value("label", "").c_str(),
                  e.value("stamp_s", 0.0));
  } else if (kind == "false_alarm") {
    std::snprintf(buf, sizeof buf, "%s: FALSE ALARM %s at %.3f s (truth: hover)", veh().c_str(),
                  e.value("label", "").c_str(), e.value("stamp_s", 0.0));
  } else if (kind == "misnamed") {
    std::snprintf(buf, sizeof buf, "%s: alarm %s during %s (misnamed)", veh().c_str(), e.value("label", "").c_str(),
                  e.value("truth", "").c_str());
  } else if (kind == "fault_end") {
    std::snprintf(buf, sizeof buf, "%s: %s over at %.3f s", veh().c_str(), e.value("label", "").c_str(),
                  e.value("stamp_s", 0.0));
  } else if (kind == "silent") {
    std::snprintf(buf, sizeof buf, "%s: silent", veh().c_str());
  } else if (kind == "not_alive") {
    std::snprintf(buf, sizeof buf, "%s on %s: NOT ALIVE (liveliness lease missed; %d alive, %d not)",
                  e.value("writer", "?").c_str(), e.value("topic", "").c_str(), e.value("alive", 0),
                  e.value("not_alive", 0));
  } else if (kind == "alive_again") {
    std::snprintf(buf, sizeof buf, "%s on %s: alive again", e.value("writer", "?").c_str(),
                  e.value("topic", "").c_str());
  } else if (kind == "deadline") {
    std::snprintf(buf, sizeof buf, "%s: no %s for its deadline (stalled)", veh().c_str(), e.value("topic", "").c_str());
  } else if (kind == "resumed") {
    std::snprintf(buf, sizeof buf, "%s: %s again", veh().c_str(), e.value("topic", "").c_str());
  } else if (kind == "reaction") {
    std::snprintf(buf, sizeof buf, "%s: REACTION at %.3f s: %s", veh().c_str(), e.value("stamp_s", 0.0),
                  e.value("detail", "").c_str());
  } else if (kind == "landed_after_reaction") {
    std::snprintf(buf, sizeof buf, "%s: landed under control at %.3f s", veh().c_str(), e.value("stamp_s", 0.0));
  } else if (kind == "reaction_released") {
    std::snprintf(buf, sizeof buf, "%s: reaction released at %.3f s, back to normal", veh().c_str(),
                  e.value("stamp_s", 0.0));
  } else if (kind == "ended") {
    std::snprintf(buf, sizeof buf, "%s: flight %s at %.3f s", veh().c_str(), e.value("how", "ended").c_str(),
                  e.value("stamp_s", 0.0));
  } else if (kind == "run_ended") {
    std::snprintf(buf, sizeof buf, "run ended: all %zu vehicle(s) finished or crashed", e.value("vehicles", std::size_t(0)));
  } else if (kind == "vehicle") {
    std::snprintf(buf, sizeof buf, "%s: new", veh().c_str());
  } else {
    return "";
  }
  return buf;
}

std::string render(const Monitor& m, const std::deque<std::string>& events, const Style& st,
                   int domain, double elapsed_s, int max_rows) {
  std::string out;
  char buf[512];
  std::snprintf(buf, sizeof buf, "%srotorguard-monitor%s  domain %d  %.0f s  %zu vehicle(s)\n", st.bold(), st.off(),
                domain, elapsed_s, m.vehicles().size());
  out += buf;
  std::snprintf(buf, sizeof buf, "%s%7s  %-24s %-22s %6s  %-10s %-22s %-19s %-8s %10s %8s %7s %7s %6s%s\n", st.dim(),
                "vehicle", "truth", "detection", "margin", "state", "alarm", "rotors % (1-4)", "PX4 mask", "caught",
                "lat ms", "imu Hz", "det Hz", "lost", st.off());
  out += buf;
  int rows = 0;
  for (const auto& [id, v] : m.vehicles()) {
    if (++rows > max_rows) {
      std::snprintf(buf, sizeof buf, "%s... %zu more%s\n", st.dim(), m.vehicles().size() - std::size_t(max_rows),
                    st.off());
      out += buf;
      break;
    }
    std::string truth = "?";
    if (!v.truth_changes.empty()) {
      const auto& t = v.truth_changes.back();
      truth = label_text(t.condition, t.rotor);
      if (t.condition != 0) truth += " " + std::to_string(int(t.severity * 100 + 0.5)) + "%";
    }
    const std::string det = v.any_detection ? label_text(v.last.condition, v.last.rotor) : "-";
    const std::string alarm = v.in_alarm ? label_text(v.alarm_condition, v.alarm_rotor) : "-";
    const std::string rotors =
        v.any_detection && v.last.state != 0 ? rotors_text(v.last.rotor_conditions, v.last.rotor_effectiveness) : "-";
    char mask[8] = "-";
    if (v.any_fault_status) std::snprintf(mask, sizeof mask, "0x%x", unsigned(v.px4_mask));
    std::string caught = "-";
    if (!v.faults.empty()) {
      const auto& f = v.faults.back();
      if (f.caught) {
        std::snprintf(buf, sizeof buf, "+%.0f ms", f.latency_ms());
        caught = buf;
      } else {
        caught = "not yet";
      }
    }
    const char* color = v.silent ? st.dim() : v.in_alarm ? st.red() : "";
    std::snprintf(buf, sizeof buf, "%s%7u  %-24s %-22s %6.2f  %-10s %-22s %-19s %-8s %s%10s%s%s %8.2f %7.0f %7.0f %6llu%s\n",
                  color, id, truth.c_str(), det.c_str(), v.any_detection ? v.last.margin : 0.0f,
                  v.any_detection ? state_text(v.last.state) : "-", alarm.c_str(), rotors.c_str(), mask,
                  caught[0] == '+' ? st.green() : "", caught.c_str(), caught[0] == '+' ? st.off() : "", color,
                  v.any_detection ? 1e-6 * double(v.last.latency_ns) : 0.0, v.imu_hz, v.detection_hz,
                  static_cast<unsigned long long>(v.imu_lost), st.off());
    out += buf;
  }
  for (const auto& [id, h] : m.health()) {
    std::snprintf(buf, sizeof buf,
                  "inference %u: %llu samples in, %llu detections, %zu vehicles; dropped %llu (ring full %llu, "
                  "non-finite %llu, implausible %llu, duplicate %llu, out of order %llu, no slot %llu), %llu window "
                  "restarts, %llu lost upstream; ring %u of %u; latency p50 %.0f us p99 %.0f us; CNN %.2f us/sample\n",
                  id, static_cast<unsigned long long>(h.samples_in), static_cast<unsigned long long>(h.detections),
                  std::size_t(h.vehicles), static_cast<unsigned long long>(h.dropped()),
                  static_cast<unsigned long long>(h.dropped_ring_full),
                  static_cast<unsigned long long>(h.dropped_non_finite),
                  static_cast<unsigned long long>(h.dropped_implausible),
                  static_cast<unsigned long long>(h.dropped_duplicate),
                  static_cast<unsigned long long>(h.dropped_out_of_order),
                  static_cast<unsigned long long>(h.dropped_no_slot), static_cast<unsigned long long>(h.window_resets),
                  static_cast<unsigned long long>(h.lost_upstream),
                  h.ring_high_water, h.ring_capacity, h.latency_p50_us, h.latency_p99_us, h.cnn_us_per_sample);
    out += buf;
  }
  if (m.health().empty()) out += std::string(st.dim()) + "no rotorguard-inference heard yet" + st.off() + "\n";
  out += std::string(st.dim()) + "events:" + st.off() + "\n";
  for (const auto& e : events) out += "  " + e + "\n";
  return out;
}

std::string summary_text(const nlohmann::json& s) {
  std::string out;
  char buf[256];
  std::snprintf(buf, sizeof buf, "summary: %zu vehicle(s), %llu detections, %zu fault(s): %zu caught, %zu missed; "
                "%llu false alarm(s), %llu misnamed alarm(s)\n",
                s["vehicles"].get<std::size_t>(), s["detections"].get<unsigned long long>(), s["faults"].size(),
                s["faults_caught"].get<std::size_t>(), s["faults_missed"].get<std::size_t>(),
                s["false_alarms"].get<unsigned long long>(), s["misnamed_alarms"].get<unsigned long long>());
  out += buf;
  for (const auto& f : s["faults"]) {
    if (f["caught"].get<bool>()) {
      std::snprintf(buf, sizeof buf, "  vehicle %u %-22s (%3.0f%%) at %7.3f s: caught in %.0f ms\n",
                    f["vehicle"].get<unsigned>(), f["label"].get<std::string>().c_str(),
                    100 * f["severity"].get<double>(), f["onset_s"].get<double>(), f["latency_ms"].get<double>());
    } else {
      std::snprintf(buf, sizeof buf, "  vehicle %u %-22s (%3.0f%%) at %7.3f s: not caught\n",
                    f["vehicle"].get<unsigned>(), f["label"].get<std::string>().c_str(),
                    100 * f["severity"].get<double>(), f["onset_s"].get<double>());
    }
    out += buf;
  }
  for (const auto& e : s["misnamed"]) {
    std::snprintf(buf, sizeof buf, "  vehicle %u: alarm %s at %.3f s during %s (%s)\n", e["vehicle"].get<unsigned>(),
                  e["label"].get<std::string>().c_str(), e["stamp_s"].get<double>(),
                  e["truth"].get<std::string>().c_str(), e["same_rotor"].get<bool>() ? "right rotor" : "WRONG ROTOR");
    out += buf;
  }
  std::snprintf(buf, sizeof buf, "  sample-to-publish latency: mean %.2f ms, max %.2f ms; IMU samples seen %llu, lost %llu\n",
                s["publish_latency_ms"]["mean"].get<double>(), s["publish_latency_ms"]["max"].get<double>(),
                s["imu_samples"].get<unsigned long long>(), s["imu_lost"].get<unsigned long long>());
  out += buf;
  const auto& q = s["qos"];
  std::snprintf(buf, sizeof buf, "  QoS: %llu writer(s) turned not alive, %llu alive again; %llu deadline(s) missed, "
                "%zu stream(s) still stalled\n",
                q["not_alive"].get<unsigned long long>(), q["alive_again"].get<unsigned long long>(),
                q["deadlines_missed"].get<unsigned long long>(), q["stalled_now"].get<std::size_t>());
  out += buf;
  const auto& ended = s["ended"];
  const std::size_t failed = ended.value("sim_failed", std::size_t(0));
  if (ended["finished"].get<std::size_t>() + ended["crashed"].get<std::size_t>() + failed > 0) {
    const auto& after = q["after_end"];
    const std::string failures = failed ? ", " + std::to_string(failed) + " lost to a simulation failure" : "";
    std::snprintf(buf, sizeof buf, "  flights ended: %zu finished, %zu crashed%s%s; after their end (not faults): "
                  "%llu writer(s) gone, %llu deadline(s) lapsed, %llu vehicle(s) gone quiet\n",
                  ended["finished"].get<std::size_t>(), ended["crashed"].get<std::size_t>(), failures.c_str(),
                  ended["run_ended"].get<bool>() ? " (the run ended)" : "",
                  after["writers_gone"].get<unsigned long long>(), after["deadlines"].get<unsigned long long>(),
                  after["silent"].get<unsigned long long>());
    out += buf;
  }
  if (s.contains("reactions") && !s["reactions"].empty()) {
    std::size_t entered = 0;
    for (const auto& r : s["reactions"]) entered += r.value("released", false) ? 0 : 1;
    std::snprintf(buf, sizeof buf, "  fault reactions: %zu entered, %zu released; %zu vehicle(s) landed after one; "
                  "%llu alarm(s) after a landing reaction (not judged: the vehicle flies on three rotors or damaged)\n",
                  entered, s["reactions"].size() - entered, s.value("landed_after_reaction", std::size_t(0)),
                  s.value("alarms_after_landing_reaction", 0ull));
    out += buf;
  }
  return out;
}

}  // namespace rotorguard::monitor
