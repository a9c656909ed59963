// rotorguard-monitor: what every vehicle is doing and what the detector says,
// live, as any DDS tool would see it.
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <array>
#include <cstring>
#include <deque>
#include <map>
#include <fstream>
#include <mutex>
#include <thread>

#include "dds/types.hpp"
#include "monitor/monitor.hpp"
#include "util/app.hpp"

namespace rgdds = rotorguard::dds;
using rotorguard::monitor::label_text;
using rotorguard::monitor::rotors_text;

namespace {

std::int64_t steady_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

const char* state_text(int state) {
  switch (state) {
    case 0: return "warming up";
    case 1: return "nominal";
    case 2: return "ALARM";
    case 3: return "grounded";
  }
  return "?";
}

struct Style {
  bool color = false;
  const char* red() const { return color ? "\033[1;31m" : ""; }
  const char* green() const { return color ? "\033[32m" : ""; }
  const char* yellow() const { return color ? "\033[33m" : ""; }
  const char* dim() const { return color ? "\033[2m" : ""; }
  const char* bold() const { return color ? "\033[1m" : ""; }
  const char* off() const { return color ? "\033[0m" : ""; }
};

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
  } else if (kind == "vehicle") {
    std::snprintf(buf, sizeof buf, "%s: new", veh().c_str());
  } else {
    return "";
  }
  return buf;
}

std::string render(const rotorguard::monitor::Monitor& m, const std::deque<std::string>& events, const Style& st,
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
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "rotorguard-monitor: subscribes to rotorguard/ground_truth, rotorguard/detection, rotorguard/fault_status, "
      "rotorguard/imu and rotorguard/inference_health as any other DDS tool would, and shows per vehicle, refreshing "
      "in place: the truth, the detection (label, margin, debounced state, alarm, and every rotor's estimated "
      "remaining effectiveness in percent with its condition's letter when not nominal: '100 58a 100 0f' is rotor 2 "
      "abrupt at 58% and rotor 4 failed; '?' where the model estimates none), the latest fault status's PX4 "
      "motor_failure_mask (PX4 mask: bit i for motor i+1), how long after its onset each fault was caught, "
      "the sample-to-publish latency, IMU and detection rates and lost IMU samples; then each inference instance's "
      "counters and the latest events (faults, alarms, catches, false alarms; a writer whose process died or stopped: "
      "not alive after its 1 s liveliness lease; a vehicle with no new sample on a topic for 0.5 s: deadline). A fault "
      "is caught by the first alarm "
      "that names its condition and rotor; an alarm while the truth is hover is a false alarm. --json prints one "
      "JSON object per event instead. At exit (Ctrl-C, SIGTERM, --seconds) it prints a summary."};
  rotorguard::util::CommonOptions common;
  rotorguard::util::add_common_options(app, common);
  bool json = false, no_imu = false;
  double seconds = 0, refresh_s = 0.5, silence_s = 3.0;
  int max_rows = 40, max_events = 12;
  std::string summary_path;
  rgdds::ParticipantOptions options;
  app.add_flag("--json", json, "One JSON object per event on stdout (and the summary as the last one)");
  app.add_option("--seconds", seconds, "Stop after this many wall seconds (0: on Ctrl-C or SIGTERM)")
      ->check(CLI::Range(0.0, 1e7));
  app.add_option("--refresh", refresh_s, "Between two redraws [s]")->check(CLI::Range(0.05, 60.0))->capture_default_str();
  app.add_option("--silence", silence_s, "A vehicle unheard this long is silent [s]")
      ->check(CLI::Range(0.1, 3600.0))->capture_default_str();
  app.add_option("--rows", max_rows, "Vehicles shown at most")->check(CLI::Range(1, 100000))->capture_default_str();
  app.add_option("--events", max_events, "Latest events shown")->check(CLI::Range(0, 1000))->capture_default_str();
  app.add_flag("--no-imu", no_imu, "Do not subscribe to rotorguard/imu (no IMU rate or lost samples)");
  app.add_option("--summary", summary_path, "Also write the summary as JSON to this file at exit");
  rotorguard::dds::add_dds_options(app, options);
  return rotorguard::util::run_main(app, argc, argv, [&] {
    rotorguard::util::init_logging("monitor", common.log_level);
    rotorguard::util::install_stop_signals();
    rotorguard::dds::resolve_domain(options);
    options.name = "rotorguard-monitor";
    const bool tty = !json && isatty(STDOUT_FILENO);
    Style style{tty};
    std::mutex mu;
    std::deque<std::string> events;
    const auto started = std::chrono::steady_clock::now();
    rotorguard::monitor::Monitor m([&](const nlohmann::json& e) {  // called with mu held
      if (json) {
        std::printf("%s\n", e.dump().c_str());
        std::fflush(stdout);
        return;
      }
      const std::string line = event_line(e);
      if (line.empty()) return;
      const std::string k = e.value("event", "");
      const char* c = k == "caught" ? style.green()
                      : k == "false_alarm" || k == "alarm" || k == "not_alive" || k == "deadline" ? style.red()
                      : k == "misnamed" || k == "fault" ? style.yellow() : "";
      events.push_back(c + line + style.off());
      while (events.size() > std::size_t(max_events)) events.pop_front();
      if (!tty) std::printf("%s\n", line.c_str());
    }, silence_s);
    {
      // Liveliness and deadlines of each watched topic: a dead or stopped
      // writer's process, a stalled vehicle (monitor_*_reader profiles). A
      // deadline names an instance by its handle: each topic's data tell
      // which vehicle a handle is (under DDS Security it is a hash of the key).
      using Handles = std::map<std::array<unsigned char, 16>, std::uint32_t>;
      const auto key_of = [](const rgdds::fdds::InstanceHandle_t& h) {
        std::array<unsigned char, 16> k{};
        std::memcpy(k.data(), h.value, k.size());
        return k;
      };
      Handles truth_handles, det_handles, imu_handles, health_handles;  // guarded by mu (health: none needed)
      const auto note = [&key_of](Handles& hs, const rgdds::fdds::SampleInfo& info, std::uint32_t vehicle) {
        if (hs.size() < 100000) hs.emplace(key_of(info.instance_handle), vehicle);
      };
      // The readers outlive the participant (declared first, destroyed last):
      // no callback can reach a destroyed reader, on any path out of here.
      std::unique_ptr<rgdds::Reader<rotorguard::GroundTruth>> truth;
      std::unique_ptr<rgdds::Reader<rotorguard::Detection>> det;
      std::unique_ptr<rgdds::Reader<rotorguard::InferenceHealth>> health;
      std::unique_ptr<rgdds::Reader<rotorguard::FaultStatus>> status;
      std::unique_ptr<rgdds::Reader<rotorguard::ImuSample>> imu;
      rgdds::Participant p(options);
      const auto watch = [&](const char* stream, Handles& handles) {
        const std::string topic = rgdds::topic_name(stream);
        rgdds::ReaderStatus st;
        st.liveliness = [&m, &mu, &p, topic](const rgdds::fdds::LivelinessChangedStatus& s,
                                             const rgdds::fdds::InstanceHandle_t& writer) {
          const std::string name = p.peer_name(writer);
          std::lock_guard<std::mutex> l(mu);
          m.on_liveliness(topic, name, s.alive_count_change, s.not_alive_count_change, s.alive_count,
                          s.not_alive_count);
        };
        st.deadline = [&m, &mu, &handles, key_of, topic](const rgdds::fdds::RequestedDeadlineMissedStatus&,
                                                         const rgdds::fdds::InstanceHandle_t& instance) {
          std::lock_guard<std::mutex> l(mu);
          const auto it = handles.find(key_of(instance));
          m.on_deadline(topic, it == handles.end() ? 0 : it->second);
        };
        return st;
      };
      const std::string truth_topic = rgdds::topic_name(rgdds::stream::kGroundTruth),
                        det_topic = rgdds::topic_name(rgdds::stream::kDetection),
                        imu_topic = rgdds::topic_name(rgdds::stream::kImu);
      truth = p.reader<rotorguard::GroundTruth>(
          rgdds::stream::kGroundTruth, rgdds::profile::kMonitorStreamReader,
          [&](const rotorguard::GroundTruth& g, const rgdds::fdds::SampleInfo& info) {
            rotorguard::monitor::TruthIn t{g.vehicle_id(), g.stamp_ns(), int(g.condition()), int(g.rotor()), g.severity()};
            std::lock_guard<std::mutex> l(mu);
            note(truth_handles, info, g.vehicle_id());
            m.on_sample(truth_topic, g.vehicle_id());
            m.on_truth(t, steady_ns());
          },
          {}, watch(rgdds::stream::kGroundTruth, truth_handles));
      det = p.reader<rotorguard::Detection>(
          rgdds::stream::kDetection, rgdds::profile::kMonitorStreamReader,
          [&](const rotorguard::Detection& d, const rgdds::fdds::SampleInfo& info) {
            rotorguard::monitor::DetectionIn x;
            x.vehicle = d.vehicle_id(), x.stamp_ns = d.stamp_ns(), x.seq = d.seq();
            x.condition = int(d.condition()), x.rotor = int(d.rotor()), x.margin = d.margin();
            x.state = int(d.state()), x.alarm_condition = int(d.alarm_condition()), x.alarm_rotor = int(d.alarm_rotor());
            x.latency_ns = d.latency_ns();
            for (std::size_t r = 0; r < 4; ++r) {
              x.rotor_conditions[r] = int(d.rotor_conditions()[r]);
              x.rotor_effectiveness[r] = d.rotor_effectiveness()[r];
            }
            std::lock_guard<std::mutex> l(mu);
            note(det_handles, info, d.vehicle_id());
            m.on_sample(det_topic, d.vehicle_id());
            m.on_detection(x, steady_ns());
          },
          {}, watch(rgdds::stream::kDetection, det_handles));
      health = p.reader<rotorguard::InferenceHealth>(
          rgdds::stream::kInferenceHealth, rgdds::profile::kMonitorLatchedReader,
          [&](const rotorguard::InferenceHealth& h, const rgdds::fdds::SampleInfo&) {
            rotorguard::monitor::HealthIn x;
            x.instance = h.instance_id(), x.samples_in = h.samples_in(), x.detections = h.detections();
            x.dropped_ring_full = h.dropped_ring_full(), x.dropped_non_finite = h.dropped_non_finite();
            x.dropped_implausible = h.dropped_implausible(), x.dropped_duplicate = h.dropped_duplicate();
            x.dropped_out_of_order = h.dropped_out_of_order(), x.dropped_no_slot = h.dropped_no_slot();
            x.window_resets = h.window_resets(), x.lost_upstream = h.lost_upstream(), x.vehicles = h.vehicles(), x.ring_capacity = h.ring_capacity();
            x.ring_high_water = h.ring_high_water(), x.latency_p50_us = h.latency_p50_us();
            x.latency_p99_us = h.latency_p99_us(), x.cnn_us_per_sample = h.cnn_us_per_sample();
            std::lock_guard<std::mutex> l(mu);
            m.on_health(x);
          },
          {}, watch(rgdds::stream::kInferenceHealth, health_handles));
      // The fault status, for its PX4 mask: the plain latched reader, since
      // its writer (latched_writer) offers no liveliness lease and a reader
      // that requests one (monitor_latched_reader) would not match it.
      status = p.reader<rotorguard::FaultStatus>(
          rgdds::stream::kFaultStatus, rgdds::profile::kLatchedReader,
          [&](const rotorguard::FaultStatus& f, const rgdds::fdds::SampleInfo&) {
            std::lock_guard<std::mutex> l(mu);
            m.on_fault_status(f.vehicle_id(), f.motor_failure_mask(), steady_ns());
          });
      if (!no_imu) {
        imu = p.reader<rotorguard::ImuSample>(rgdds::stream::kImu, rgdds::profile::kMonitorStreamReader,
                                              [&](const rotorguard::ImuSample& s, const rgdds::fdds::SampleInfo& info) {
                                                std::lock_guard<std::mutex> l(mu);
                                                note(imu_handles, info, s.vehicle_id());
                                                m.on_sample(imu_topic, s.vehicle_id());
                                                m.on_imu(s.vehicle_id(), s.seq(), steady_ns());
                                              },
                                              {}, watch(rgdds::stream::kImu, imu_handles));
      }
      auto next = started;
      while (!rotorguard::util::stop_requested() &&
             (seconds <= 0 || std::chrono::steady_clock::now() - started < std::chrono::duration<double>(seconds))) {
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
        if (std::chrono::steady_clock::now() < next) continue;
        next += std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(refresh_s));
        std::lock_guard<std::mutex> l(mu);
        m.tick(steady_ns());
        if (tty) {
          const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
          const std::string screen = render(m, events, style, options.domain_id, elapsed, max_rows);
          std::printf("\033[H\033[J%s", screen.c_str());
          std::fflush(stdout);
        }
      }
      p.raw()->delete_contained_entities();  // no callback after this
    }
    m.tick(steady_ns(), true);
    const double elapsed_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    const nlohmann::json s = m.summary();
    if (json) {
      nlohmann::json line = s;
      line["event"] = "summary";
      std::printf("%s\n", line.dump().c_str());
    } else {
      if (tty) std::printf("\033[H\033[J%s", render(m, events, style, options.domain_id, elapsed_s, max_rows).c_str());
      std::printf("%s", summary_text(s).c_str());
    }
    std::fflush(stdout);
    if (!summary_path.empty()) {
      std::ofstream f(summary_path);
      f << s.dump(2) << "\n";
      if (!f) throw std::runtime_error("cannot write " + summary_path);
    }
    return 0;
  });
}
