// rotorguard-monitor: what every vehicle is doing and what the detector says,
// live, as any DDS tool would see it. The bookkeeping is monitor.hpp, its text
// render.hpp, its subscriptions monitor_node.hpp.
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <deque>
#include <fstream>
#include <mutex>
#include <thread>

#include "monitor/monitor.hpp"
#include "monitor/monitor_node.hpp"
#include "monitor/render.hpp"
#include "util/app.hpp"
#include "config/print_schema.hpp"

using rotorguard::monitor::Monitor;
using rotorguard::monitor::Style;

int main(int argc, char** argv) {
  CLI::App app{
      "rotorguard-monitor: subscribes to rotorguard/ground_truth, rotorguard/detection, rotorguard/fault_status, "
      "rotorguard/imu, rotorguard/inference_health and rotorguard/vehicle_event as any other DDS tool would, and shows per vehicle, refreshing "
      "in place: the truth, the detection (label, margin, debounced state, alarm, and every rotor's estimated "
      "remaining effectiveness in percent with its condition's letter when not nominal: '100 58a 100 0f' is rotor 2 "
      "abrupt at 58% and rotor 4 failed; '?' where the model estimates none), the latest fault status's PX4 "
      "motor_failure_mask (PX4 mask: bit i for motor i+1), how long after its onset each fault was caught, "
      "the sample-to-publish latency, IMU and detection rates and lost IMU samples; then each inference instance's "
      "counters and the latest events (faults, alarms, catches, false alarms; a writer whose process died or stopped: "
      "not alive after its 1 s liveliness lease; a vehicle with no new sample on a topic for 0.5 s: deadline; a "
      "flight's end, finished or crashed: after it, that vehicle's silence and lapsed deadlines, and once every "
      "flight has ended the writers that stop with the run, are counted in the summary, not shown as faults). A fault "
      "is caught by the first alarm "
      "that names its condition and rotor; an alarm while the truth is hover is a false alarm. --json prints one "
      "JSON object per event instead. At exit (Ctrl-C, SIGTERM, --seconds) it prints a summary."};
  rotorguard::util::CommonOptions common;
  rotorguard::util::add_common_options(app, common);
  bool json = false, no_imu = false;
  double seconds = 0, refresh_s = 0.5, silence_s = 3.0;
  int max_rows = 40, max_events = 12;
  std::string summary_path;
  rotorguard::dds::ParticipantOptions options;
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
  rotorguard::config::add_print_schema(app, "rotorguard-monitor", {});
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
    Monitor m([&](const nlohmann::json& e) {  // called with mu held
      if (json) {
        std::printf("%s\n", e.dump().c_str());
        std::fflush(stdout);
        return;
      }
      const std::string line = rotorguard::monitor::event_line(e);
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
      rotorguard::monitor::MonitorNode node(options, m, mu, !no_imu);
      auto next = started;
      while (!rotorguard::util::stop_requested() &&
             (seconds <= 0 || std::chrono::steady_clock::now() - started < std::chrono::duration<double>(seconds))) {
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
        if (std::chrono::steady_clock::now() < next) continue;
        next += std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(refresh_s));
        std::lock_guard<std::mutex> l(mu);
        m.tick(rotorguard::monitor::steady_ns());
        if (tty) {
          const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
          const std::string screen = rotorguard::monitor::render(m, events, style, options.domain_id, elapsed, max_rows);
          std::printf("\033[H\033[J%s", screen.c_str());
          std::fflush(stdout);
        }
      }
      node.stop();  // no callback after this
    }
    m.tick(rotorguard::monitor::steady_ns(), true);
    const double elapsed_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    const nlohmann::json s = m.summary();
    if (json) {
      nlohmann::json line = s;
      line["event"] = "summary";
      std::printf("%s\n", line.dump().c_str());
    } else {
      if (tty) std::printf("\033[H\033[J%s", rotorguard::monitor::render(m, events, style, options.domain_id, elapsed_s, max_rows).c_str());
      std::printf("%s", rotorguard::monitor::summary_text(s).c_str());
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
