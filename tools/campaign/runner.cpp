#include "campaign/runner.hpp"

#include <SQLiteCpp/SQLiteCpp.h>
#include <fmt/format.h>
#include <poll.h>
#include <signal.h>
#include <spdlog/spdlog.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <thread>

#include "campaign/campaign_files.hpp"
#include "model/model_file.hpp"
#include "recording/streams.hpp"
#include "process/process.hpp"
#include "util/app.hpp"
#include "util/progress.hpp"
#include "recording/catalog.hpp"

extern char** environ;

namespace rotorguard::campaign {
namespace fs = std::filesystem;
namespace {

using Clock = std::chrono::steady_clock;

// One service process; its output is copied into <work_dir>/<name>.log.
struct Service {
  std::string name;
  process::SpawnedChild child;
  std::ofstream log;
  bool running = true;
  int status = 0;

  bool exited_ok() const { return !running && WIFEXITED(status) && WEXITSTATUS(status) == 0; }
  std::string outcome() const {
    if (running) return "running";
    if (WIFEXITED(status)) return fmt::format("exit {}", WEXITSTATUS(status));
    return fmt::format("signal {}", WTERMSIG(status));
  }
};

class Supervisor {
 public:
  explicit Supervisor(std::string work_dir) : work_dir_(std::move(work_dir)) {
    for (char** e = environ; *e; ++e) env_.emplace_back(*e);
  }
  ~Supervisor() {
    for (auto& s : services_) {
      if (s->running) ::kill(-s->child.pid, SIGKILL);
    }
    for (auto& s : services_) reap(*s, true);
  }

  Service& start(const std::string& name, const std::string& exec, std::vector<std::string> args) {
    process::SpawnRequest r;
    r.path = process::find_executable(exec, {util::executable_dir()});
    if (r.path.empty()) throw std::runtime_error(exec + ": not found next to rotorguard-campaign nor in PATH");
    r.argv = {r.path};
    r.argv.insert(r.argv.end(), args.begin(), args.end());
    r.env = env_;
    auto s = std::make_unique<Service>();
    s->name = name;
    s->log.open(work_dir_ + "/" + name + ".log");
    {
      std::ofstream cmd(work_dir_ + "/" + name + ".cmd");
      for (const auto& a : r.argv) cmd << a << ' ';
      cmd << '\n';
    }
    s->child = process::spawn_child(r);
    services_.push_back(std::move(s));
    return *services_.back();
  }

  // Copies output and reaps exits; waits up to timeout for output.
  void poll_once(std::chrono::milliseconds timeout) {
    std::vector<pollfd> fds;
    std::vector<Service*> owners;
    for (auto& s : services_) {
      if (s->child.output_fd >= 0) {
        fds.push_back({s->child.output_fd, POLLIN, 0});
        owners.push_back(s.get());
      }
    }
    if (fds.empty()) {
      std::this_thread::sleep_for(timeout);
    } else if (::poll(fds.data(), fds.size(), static_cast<int>(timeout.count())) > 0) {
      char buf[65536];
      for (std::size_t i = 0; i < fds.size(); ++i) {
        if (!(fds[i].revents & (POLLIN | POLLHUP | POLLERR))) continue;
        const ssize_t n = ::read(fds[i].fd, buf, sizeof buf);
        if (n > 0) {
          owners[i]->log.write(buf, n);
          owners[i]->log.flush();
        } else if (n == 0) {
          ::close(owners[i]->child.output_fd);
          owners[i]->child.output_fd = -1;
        }
      }
    }
    for (auto& s : services_) reap(*s, false);
  }

  void signal(Service& s, int sig) {
    if (s.running) ::kill(-s.child.pid, sig);
  }
  bool wait(Service& s, std::chrono::milliseconds timeout) {
    const auto deadline = Clock::now() + timeout;
    while (s.running && Clock::now() < deadline) poll_once(std::chrono::milliseconds(20));
    return !s.running;
  }
  // SIGTERM (or sig), then SIGKILL after timeout.
  void stop(Service& s, int sig, std::chrono::milliseconds timeout) {
    signal(s, sig);
    if (!wait(s, timeout)) {
      spdlog::warn("{} did not stop within {} ms: killed", s.name, timeout.count());
      signal(s, SIGKILL);
      wait(s, std::chrono::seconds(5));
    }
  }
  std::string log_path(const Service& s) const { return work_dir_ + "/" + s.name + ".log"; }

 private:
  void reap(Service& s, bool block) {
    if (!s.running) return;
    int st = 0;
    const pid_t r = ::waitpid(s.child.pid, &st, block ? 0 : WNOHANG);
    if (r == s.child.pid) {
      s.running = false;
      s.status = st;
    }
  }

  std::string work_dir_;
  std::vector<std::string> env_;
  std::vector<std::unique_ptr<Service>> services_;
};

std::string tail(const std::string& path, std::size_t lines) {
  std::ifstream in(path);
  std::vector<std::string> all;
  for (std::string l; std::getline(in, l);) all.push_back(l);
  std::string out;
  for (std::size_t i = all.size() > lines ? all.size() - lines : 0; i < all.size(); ++i) out += "    " + all[i] + "\n";
  return out;
}

// The campaign's progress in simulated vehicle-seconds, from the IMU rows
// the recorder has committed (util::ProgressBar: a line per 10% in a log).
class Progress {
 public:
  Progress(bool enabled, double expected_rows, double rows_per_sim_s)
      : bar_(enabled, 0.1), expected_(expected_rows), per_s_(rows_per_sim_s), t0_(Clock::now()) {}
  void update(std::uint64_t rows, bool final = false) {
    const double wall = std::chrono::duration<double>(Clock::now() - t0_).count();
    const double frac = expected_ > 0 ? std::min(1.0, static_cast<double>(rows) / expected_) : 1.0;
    const double sim = static_cast<double>(rows) / per_s_;
    const double eta = frac > 0.005 ? wall * (1 - frac) / frac : 0;
    bar_.draw(frac, "",
              fmt::format(" {:3d}%  {:.0f} of {:.0f} vehicle-s  {:.1f} vehicle-s/s  elapsed {}  ETA {}",
                          static_cast<int>(frac * 100), sim, expected_ / per_s_, wall > 0 ? sim / wall : 0.0,
                          util::hms(wall), frac > 0.005 ? util::hms(eta) : "?"),
              final);
  }

 private:
  util::ProgressBar bar_;
  double expected_, per_s_;
  Clock::time_point t0_;
};

}  // namespace

CampaignResult run_campaign(const RunnerOptions& o, const std::atomic<bool>& stop) {
  const auto wall0 = Clock::now();
  if (fs::exists(o.out)) throw std::runtime_error(o.out + ": exists; a recording is never overwritten (choose another --out)");
  scenario::CampaignSpec spec = scenario::load_campaign(o.spec_path);
  if (o.flights > 0) spec.flights = o.flights;
  if (!o.vehicle.empty()) scenario::fly_vehicle(spec, fs::absolute(o.vehicle).string());
  if (!o.fault_reaction.empty()) spec.fault_reaction = scenario::parse_reaction(o.fault_reaction, "--fault-reaction");
  if (!o.detector_model.empty()) spec.detector_model_path = fs::absolute(o.detector_model).string();
  if (spec.detector_model_path.empty()) spec.detector_model_path = util::resolve_shipped("config/models/default.rgm");
  if (spec.fault_reaction != scenario::CampaignSpec::Reaction::kOff) {
    // A detector trained at another rate would see every flight's IMU
    // stretched in time: refused before anything flies.
    const double model_hz = model::load(spec.detector_model_path).imu_rate_hz;
    if (std::abs(model_hz - spec.imu_rate_hz) > 1e-6 * spec.imu_rate_hz)
      throw std::runtime_error(fmt::format(
          "{}: the detector's model was trained on a {:g} Hz IMU and the campaign's IMU streams at {:g} Hz: name "
          "a model for this stream (--detector-model, or fault_reaction.model in the spec)",
          spec.detector_model_path, model_hz, spec.imu_rate_hz));
  }
  const scenario::ShardSpec shard = scenario::parse_shard(o.shard);
  const auto flights = scenario::shard_of(scenario::draw_campaign(spec, o.seed), shard);
  if (flights.empty()) throw std::runtime_error("--shard " + o.shard + ": no flight of the campaign's " +
                                                std::to_string(spec.flights) + " is in it");
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const int jobs = o.jobs > 0 ? o.jobs : spec.jobs > 0 ? spec.jobs : cores;
  // With the reaction, every reacting vehicle's step waits for its detection:
  // a plant of 440 of them went at one simulated second per wall minute, ten
  // per plant in waves at some 17 vehicle-s per wall second (2 cores).
  const bool reacts = spec.fault_reaction != scenario::CampaignSpec::Reaction::kOff;
  const int spread = static_cast<int>((flights.size() + static_cast<std::size_t>(jobs) - 1) / static_cast<std::size_t>(jobs));
  const int per_plant = o.vehicles_per_plant > 0 ? o.vehicles_per_plant
                        : spec.vehicles_per_plant > 0 ? spec.vehicles_per_plant
                        : reacts                      ? std::min(spread, 10)
                                                      : spread;
  const auto groups = group_flights(flights, static_cast<std::size_t>(per_plant));
  const std::string reacting = reacting_vehicles(flights);
  std::size_t reacting_count = 0;
  for (const auto& f : flights) reacting_count += f.reacts ? 1 : 0;

  // The work directory: every generated file and every service's log.
  std::string work = o.work_dir;
  const bool temporary = work.empty();
  if (temporary) {
    std::string tmpl = (fs::temp_directory_path() / "rotorguard-campaign-XXXXXX").string();
    if (!::mkdtemp(tmpl.data())) throw std::runtime_error("cannot create a temporary directory");
    work = tmpl;
  } else {
    fs::create_directories(work);
  }
  work = fs::absolute(work).string();
  for (const auto& g : groups) {
    write_vehicle_files(g, work);
    std::ofstream(work + fmt::format("/plant-{}.yaml", g.plant_id)) << plant_yaml(spec, g, o.seed, work);
    std::ofstream(work + fmt::format("/controller-{}.yaml", g.plant_id)) << controller_yaml(spec, g, work);
  }
  const std::string domain = std::to_string(o.dds.domain_id);
  std::vector<std::string> dds_args = {"--domain", domain, "--log-level", o.log_level};
  if (!o.dds.profiles_file.empty()) {
    dds_args.push_back("--dds-profiles");
    dds_args.push_back(o.dds.profiles_file);
  }
  auto with = [&](std::vector<std::string> a) {
    a.insert(a.end(), dds_args.begin(), dds_args.end());
    return a;
  };
  spdlog::info("campaign '{}' seed {}{}{}: {} flights of {:.0f} s, {} plant(s) of up to {} vehicles, {} at once, DDS domain {}",
               spec.name, o.seed, shard.count > 1 ? ", shard " + o.shard : std::string(),
               o.vehicle.empty() ? std::string() : ", on " + o.vehicle, flights.size(),
               spec.duration_s, groups.size(), per_plant, jobs, domain);
  if (!reacting.empty()) {
    spdlog::info("fault reaction {}: {} flight(s) react to the detector ({}), a detector for each plant of them, one "
                 "such plant at a time",
                 scenario::reaction_name(spec.fault_reaction), reacting_count, spec.detector_model_path);
  }
  spdlog::info("work directory {}", work);

  CampaignResult result;
  result.flights = flights.size();
  result.plants = groups.size();
  Supervisor sup(work);
  std::vector<std::string> injector_args{"--campaign", o.spec_path, "--seed", std::to_string(o.seed), "--shard", o.shard};
  if (!o.vehicle.empty()) injector_args.insert(injector_args.end(), {"--vehicle", fs::absolute(o.vehicle).string()});
  if (o.flights > 0) injector_args.insert(injector_args.end(), {"--flights", std::to_string(o.flights)});
  if (!o.fault_reaction.empty()) injector_args.insert(injector_args.end(), {"--fault-reaction", o.fault_reaction});
  Service& injector = sup.start("injector", "rotorguard-fault-injector", with(injector_args));
  // The detector's changes only: every detection of every flight would
  // outweigh the IMU.
  Service& recorder = sup.start("recorder", "rotorguard-recorder",
                                with({"--out", fs::absolute(o.out).string(), "--encoding", o.encoding, "--chunk-hold",
                                      "60", "--detections", "changes"}));
  const double rows_per_vehicle_s = spec.imu_rate_hz;
  Progress progress(o.progress, static_cast<double>(flights.size()) * spec.duration_s * spec.imu_rate_hz,
                    rows_per_vehicle_s);

  // A plant of reacting flights gets a detector of its own: their IMU
  // batches, reliable and lossless (a full ring holds the plant back), a
  // detection per sample; started before its controller and stopped with its
  // plant, one such plant at a time (the plants without reacting flights fly
  // beside it). One detector for the whole campaign made each later
  // controller a late joiner of a writer with millions of detections behind
  // it: Fast DDS 2.9 answered its volatile reader with GAPs over all of them,
  // again and again, and the second wave's plants stood still at their first
  // second. A new writer has nothing behind it.
  struct Pair {
    Service* plant;
    Service* controller;
    Service* inference;  // nullptr: no reacting flight
  };
  std::vector<Pair> running;
  std::vector<bool> started(groups.size(), false);
  std::size_t next = 0;  // the first group not started
  std::string failure;
  auto next_progress = Clock::now();
  // Each group's reacting vehicles (a vehicle set; empty: none) and how many.
  std::vector<std::string> group_reacting;
  std::vector<std::size_t> group_reacting_count;
  for (const auto& g : groups) {
    group_reacting.push_back(reacting_vehicles(g.flights));
    std::size_t count = 0;
    for (const auto& f : g.flights) count += f.reacts ? 1 : 0;
    group_reacting_count.push_back(count);
  }
  while (failure.empty() && (next < groups.size() || !running.empty())) {
    if (stop.load()) {
      failure = "stopped on request";
      break;
    }
    while (running.size() < static_cast<std::size_t>(jobs)) {
      bool detecting = false;
      for (const Pair& r : running) detecting = detecting || r.inference != nullptr;
      std::size_t g = next;
      while (g < groups.size() && (started[g] || (detecting && !group_reacting[g].empty()))) ++g;
      if (g >= groups.size()) break;
      started[g] = true;
      while (next < groups.size() && started[next]) ++next;
      const auto id = std::to_string(groups[g].plant_id);
      Service* inference = nullptr;
      if (!group_reacting[g].empty()) {
        inference = &sup.start("inference-" + id, "rotorguard-inference",
                               with({"--model", spec.detector_model_path, "--imu-rate", fmt::format("{}", spec.imu_rate_hz), "--imu-batch", "--when-full", "wait",
                                     "--vehicles", group_reacting[g], "--max-vehicles",
                                     std::to_string(group_reacting_count[g]), "--stride", "1", "--forget-after", "3600"}));
      }
      Service& c = sup.start("controller-" + id, "rotorguard-controller",
                             with({"--config", work + "/controller-" + id + ".yaml", "--plant-id", id, "--wait-injector"}));
      // A plant of reacting flights steps once its detector reads its IMU.
      Service& p = sup.start("plant-" + id, "rotorguard-plant",
                             with({"--config", work + "/plant-" + id + ".yaml", "--plant-id", id, "--wait-recorders", "1",
                                   "--wait-imu-readers", inference ? "1" : "0", "--wait-injector", "--status-period", "0"}));
      running.push_back({&p, &c, inference});
    }
    sup.poll_once(std::chrono::milliseconds(100));
    for (auto it = running.begin(); it != running.end();) {
      if (it->plant->running && it->controller->running && (!it->inference || it->inference->running)) {
        ++it;
        continue;
      }
      Service& gone = !it->plant->running ? *it->plant : !it->controller->running ? *it->controller : *it->inference;
      if (!gone.exited_ok() || &gone != it->plant) {
        failure = fmt::format("{} ended ({}) before its plant finished:\n{}", gone.name, gone.outcome(),
                              tail(sup.log_path(gone), 15));
        break;
      }
      sup.stop(*it->controller, SIGTERM, std::chrono::seconds(10));
      // Killed, a detector leaves its shared memory behind for the next run to trip on.
      if (it->inference) sup.stop(*it->inference, SIGTERM, std::chrono::seconds(60));
      it = running.erase(it);
    }
    for (Service* s : {&injector, &recorder}) {
      if (failure.empty() && !s->running) {
        failure = fmt::format("{} ended ({}) during the campaign:\n{}", s->name, s->outcome(), tail(sup.log_path(*s), 15));
      }
    }
    if (Clock::now() >= next_progress) {
      progress.update(recording::committed_imu_rows(o.out));
      next_progress = Clock::now() + std::chrono::milliseconds(500);
    }
  }
  for (const Pair& p : running) {
    sup.stop(*p.plant, SIGTERM, std::chrono::seconds(10));
    sup.stop(*p.controller, SIGTERM, std::chrono::seconds(10));
    if (p.inference) sup.stop(*p.inference, SIGTERM, std::chrono::seconds(60));
  }
  // The recorder drains what DDS still holds, commits and closes the file.
  sup.stop(recorder, SIGINT, std::chrono::seconds(120));
  sup.stop(injector, SIGTERM, std::chrono::seconds(10));
  if (failure.empty() && !recorder.exited_ok()) {
    failure = fmt::format("the recorder ended with {}:\n{}", recorder.outcome(), tail(sup.log_path(recorder), 15));
  }
  progress.update(recording::committed_imu_rows(o.out), true);
  result.wall_s = std::chrono::duration<double>(Clock::now() - wall0).count();

  // The summary, from the recording.
  std::string report;
  try {
    SQLite::Database db(o.out, SQLite::OPEN_READONLY);
    result.simulated_s = 0;
    std::size_t crashed = 0;
    for (const recording::FlightRow& f : recording::flight_rows(db)) {
      result.simulated_s += f.end_s.value_or(0.0);
      crashed += f.outcome == "crashed" ? 1 : 0;
    }
    const auto imu = recording::count_samples(db, recording::Stream::kImu);
    report += fmt::format("{}: {} flights, {} IMU samples, {} crashed; {:.0f} vehicle-s simulated in {:.1f} s wall "
                          "({:.1f} vehicle-s per wall second)\n",
                          o.out, flights.size(), imu, crashed, result.simulated_s, result.wall_s,
                          result.simulated_s / std::max(1e-9, result.wall_s));
    report += "  flights by label (crashed):";
    int n = 0;
    for (const auto& [label, count, label_crashed] : recording::flights_by_label(db)) {
      report += fmt::format("{}{} {} ({})", n++ % 4 == 0 ? "\n    " : ", ", label, count, label_crashed);
    }
    report += "\n";
  } catch (const std::exception& e) {
    report += fmt::format("{}: cannot read the recording: {}\n", o.out, e.what());
    if (failure.empty()) failure = "no usable recording";
  }
  if (!failure.empty()) {
    report += "campaign FAILED: " + failure + "\n  logs and generated files kept in " + work + "\n";
    result.exit_code = 1;
  } else if (temporary) {
    fs::remove_all(work);
  } else {
    report += "  logs and generated files in " + work + "\n";
  }
  result.report = report;
  return result;
}

}  // namespace rotorguard::campaign
