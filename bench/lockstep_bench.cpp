// rotorguard-bench-lockstep: simulation speed in process (no DDS) and in lockstep
// over DDS (real rotorguard-plant and rotorguard-controller processes), for 1 and
// 16 vehicles, measured in the same run; prints the ratio and the plant's profile
// of where the time went.
#include <CLI/CLI.hpp>
#include <sys/wait.h>
#include <unistd.h>

#include <fcntl.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "inprocess_sim.hpp"
#include "process/process.hpp"
#include "util/app.hpp"
#include "config/print_schema.hpp"

namespace {

using rotorguard::process::spawn_logged;

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

struct LockstepResult {
  double x_realtime = 0, step = 0, write = 0, wait = 0, wall = 0;
};

LockstepResult run_lockstep(const std::string& bin, const std::string& dir, int vehicles, double duration,
                            int domain) {
  const std::string plant_cfg = dir + "/plant.yaml";
  std::ofstream(plant_cfg) << "clock: lockstep\nduration: " << duration << "\nvehicles:\n  - model: "
                           << rotorguard::util::resolve_shipped("config/vehicles/iris.yaml") << "\n    count: " << vehicles
                           << "\n";
  const std::string d = std::to_string(domain);
  const pid_t ctl = spawn_logged({bin + "/rotorguard-controller", "--domain", d, "--log-level", "warn"}, dir + "/controller.log");
  const pid_t plant = spawn_logged({bin + "/rotorguard-plant", "--config", plant_cfg, "--domain", d, "--status-period", "0"},
                            dir + "/plant.log");
  int st = 0;
  waitpid(plant, &st, 0);
  kill(ctl, SIGTERM);
  int cst = 0;
  waitpid(ctl, &cst, 0);
  const std::string log = slurp(dir + "/plant.log");
  if (!WIFEXITED(st) || WEXITSTATUS(st) != 0) throw std::runtime_error("plant failed:\n" + log);
  std::smatch m;
  LockstepResult r;
  if (!std::regex_search(log, m, std::regex(R"(in ([0-9.]+) s wall \(([0-9.]+)x)"))) throw std::runtime_error("no result in:\n" + log);
  r.wall = std::stod(m[1]);
  r.x_realtime = duration / r.wall;
  if (std::regex_search(log, m, std::regex(R"(profile: step ([0-9.]+) s \(DDS write ([0-9.]+) s.*waiting ([0-9.]+) s)"))) {
    r.step = std::stod(m[1]);
    r.write = std::stod(m[2]);
    r.wait = std::stod(m[3]);
  }
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"rotorguard-bench-lockstep: in-process vs lockstep-over-DDS simulation speed (plant + controller, "
               "250 Hz control, 500 Hz IMU, hover mission), as multiples of real time, in one run."};
  std::vector<int> fleet{1, 16};
  double duration = 20.0;
  int repeat = 3;
  int domain = 90;
  app.add_option("--vehicles", fleet, "Fleet sizes to measure")->capture_default_str();
  app.add_option("--duration", duration, "Simulated seconds per run")->capture_default_str();
  app.add_option("--repeat", repeat, "Runs per point; the best is reported")->capture_default_str();
  app.add_option("--domain", domain, "DDS domain for the runs")->capture_default_str();
  rotorguard::config::add_print_schema(app, "rotorguard-bench-lockstep", {});
  CLI11_PARSE(app, argc, argv);

  const std::string bin = rotorguard::util::executable_dir();
  char tmpl[] = "/tmp/rotorguard-bench-XXXXXX";
  const std::string dir = mkdtemp(tmpl);
  std::printf("%-9s %14s %14s %9s   %s\n", "vehicles", "in-process", "lockstep DDS", "fraction",
              "plant profile per step (lockstep): step [of which DDS write] / waiting for commands");
  for (int n : fleet) {
    double best_inproc = 0;
    for (int i = 0; i < repeat; ++i) {
      rotorguard::bench::InProcessSim sim(n, duration);
      best_inproc = std::max(best_inproc, duration / sim.run());
    }
    LockstepResult best;
    for (int i = 0; i < repeat; ++i) {
      const LockstepResult r = run_lockstep(bin, dir, n, duration, domain);
      if (r.x_realtime > best.x_realtime) best = r;
    }
    const double steps = duration * 250.0;
    std::printf("%-9d %13.1fx %13.1fx %8.1f%%   %.0f us [%.0f us] / %.0f us\n", n, best_inproc, best.x_realtime,
                100.0 * best.x_realtime / best_inproc, 1e6 * best.step / steps, 1e6 * best.write / steps,
                1e6 * best.wait / steps);
  }
  std::filesystem::remove_all(dir);
  return 0;
}
