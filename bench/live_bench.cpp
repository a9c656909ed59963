// rotorguard-bench-live: the live inference service measured as it runs, a
// real rotorguard-inference process over Fast DDS fed by this one.
//
//   capacity  K inference processes (--instances, default 1), each pinned to
//             its core (taskset; --inference-cpus), splitting the vehicles by
//             --vehicles 1-V --share i/K; V vehicles at R Hz each written by
//             this process (pinned to --bench-cpu) in real time, the CNN at
//             every sample, detections published every --stride-th sample and
//             read here, after --warmup seconds of the same, not measured
//             (a fleet's first samples make its DDS instances). Per V:
//             samples offered and taken in, drops by reason,
//             ring high-water mark, detections published and received, the
//             inference processes' CPU use and their worst latency p50/p99. The
//             largest V with zero drops is the capacity. With --imu-batch,
//             each tick's samples go out as one ImuBatch (as a plant's step);
//             --inference-nice starts the services at a nice value (the
//             shipped unit's -5). Also this process's own CPU (bench %).
//   discovery N processes (this binary, `discovery-peer`), each with a writer
//             and a reader of one topic, started at once; the time from the
//             start to the moment every one has matched the N-1 others'
//             writers and readers. Plain (multicast, one-host.xml) and through a
//             Fast DDS Discovery Server on this host (fast-discovery-server,
//             the participants its clients by ROS_DISCOVERY_SERVER).
//   latency   IMU write -> detection read, per sample, on this process's
//             clock, against a plain DDS round trip of the same types, QoS and
//             load: an echo process (this binary, `echo`) that answers each
//             ImuSample with a Detection from its DDS callback. p50/p99 of
//             both and their ratio. With --security DIR the second path is
//             the same service with DDS Security instead (on the next
//             domain), in alternating segments: Security's cost.
//
// Not a CI test: a bench (README, "Live inference").
#include <fcntl.h>
#include <sched.h>
#include <sys/wait.h>
#include <unistd.h>

#include <CLI/CLI.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <map>
#include <mutex>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "dds/participant.hpp"
#include "dds/types.hpp"
#include "process/process.hpp"
#include "util/app.hpp"
#include "config/print_schema.hpp"

namespace rgdds = rotorguard::dds;
using Clock = std::chrono::steady_clock;

namespace {

std::int64_t now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch()).count();
}

void pin_self(int cpu) {
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(cpu, &set);
  if (sched_setaffinity(0, sizeof set, &set) != 0) std::perror("sched_setaffinity");
}

using rotorguard::process::spawn_logged;

int stop(pid_t pid) {
  kill(pid, SIGINT);
  int st = 0;
  for (int i = 0; i < 200; ++i) {
    if (waitpid(pid, &st, WNOHANG) == pid) return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  kill(pid, SIGKILL);
  waitpid(pid, &st, 0);
  return -1;
}

// utime + stime of a process [s] (/proc/PID/stat fields 14 and 15).
// This process's CPU time, all its threads (the writer, Fast DDS's).
double own_cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
}

double cpu_seconds(pid_t pid) {
  std::ifstream f("/proc/" + std::to_string(pid) + "/stat");
  std::string s((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  const auto close = s.rfind(')');
  if (close == std::string::npos) return 0;
  std::istringstream in(s.substr(close + 2));
  std::string field;
  double ut = 0, st = 0;
  for (int i = 3; i <= 15 && in >> field; ++i) {
    if (i == 14) ut = std::stod(field);
    if (i == 15) st = std::stod(field);
  }
  return (ut + st) / double(sysconf(_SC_CLK_TCK));
}

// Latencies [us], exact percentiles from the kept values.
struct Latencies {
  std::vector<double> us;
  double q(double p) {
    if (us.empty()) return 0;
    std::sort(us.begin(), us.end());
    return us[std::min(us.size() - 1, static_cast<std::size_t>(p * double(us.size())))];
  }
};

// Writes V vehicles' IMU samples at `rate` Hz each for `seconds`, paced to
// the clock (absolute sleeps); on_write(i, t) just before each write, i =
// seq * vehicles + (vehicle - first_id). With a batch writer, as a plant's
// control steps: every `ticks_per_batch` ticks one ImuBatch with those ticks'
// samples of every vehicle, each vehicle's together (the plant integrates one
// vehicle's step, then the next's), written at the end of the step.
struct Offered {
  std::uint64_t sent = 0, late_ticks = 0;
  double seconds = 0;
};
template <class OnWrite>
Offered publish(rgdds::Writer<rotorguard::ImuSample>& w, int vehicles, double rate, double seconds,
                std::uint32_t first_id, OnWrite&& on_write, std::int64_t first_tick = 0,
                rgdds::Writer<rotorguard::ImuBatch>* batch_writer = nullptr, int ticks_per_batch = 1) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> noise(0.0, 1.0);
  rotorguard::ImuSample s;
  rotorguard::ImuBatch batch;
  batch.plant_id(1);
  const int group = batch_writer ? std::max(1, ticks_per_batch) : 1;
  batch.imu().reserve(std::size_t(vehicles) * std::size_t(group));
  const std::int64_t period = static_cast<std::int64_t>(1e9 / rate);
  const auto ticks = static_cast<std::int64_t>(seconds * rate) / group * group;
  Offered o;
  timespec next{};
  clock_gettime(CLOCK_MONOTONIC, &next);
  const std::int64_t t0 = now_ns();
  for (std::int64_t k0 = first_tick; k0 < first_tick + ticks; k0 += group) {
    batch.imu().clear();
    for (int v = 0; v < vehicles; ++v) {
      for (std::int64_t k = k0; k < k0 + group; ++k) {
        s.vehicle_id(first_id + std::uint32_t(v));
        s.seq(static_cast<std::uint64_t>(k));  // per vehicle, as the plant numbers them
        s.stamp_ns(static_cast<std::uint64_t>(k) * static_cast<std::uint64_t>(period));
        s.gyro({0.02 * noise(rng), 0.02 * noise(rng), 0.01 * noise(rng)});
        s.specific_force({0.3 * noise(rng), 0.3 * noise(rng), -9.81 + 0.3 * noise(rng)});
        on_write(static_cast<std::uint64_t>(k) * static_cast<std::uint64_t>(vehicles) + std::uint64_t(v), now_ns());
        if (batch_writer) {
          batch.imu().push_back(s);
        } else if (w.write(s)) {
          ++o.sent;
        }
      }
    }
    if (batch_writer) {
      batch.step(static_cast<std::uint64_t>(k0 / group) + 1);
      if (batch_writer->write(batch)) o.sent += batch.imu().size();
    }
    next.tv_nsec += period * group;
    while (next.tv_nsec >= 1'000'000'000) next.tv_nsec -= 1'000'000'000, ++next.tv_sec;
    timespec now{};
    clock_gettime(CLOCK_MONOTONIC, &now);
    if (now.tv_sec > next.tv_sec || (now.tv_sec == next.tv_sec && now.tv_nsec > next.tv_nsec)) ++o.late_ticks;
    clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, nullptr);
  }
  o.seconds = 1e-9 * double(now_ns() - t0);
  return o;
}

struct Common {
  std::string model = "config/models/default.rgm";
  int domain = 70;
  double rate = 500, seconds = 10;
  double warmup = 2;  // capacity: written first and not measured [s]
  int inference_cpu = 1, bench_cpu = 0;
  std::vector<int> inference_cpus;  // capacity with --instances K: one CPU per instance (default all inference_cpu)
  std::string logs = "/tmp";
  bool best_effort = false;
  bool imu_batch = false;  // capacity: ImuBatch samples (rotorguard-inference --imu-batch)
  int ticks_per_batch = 2;  // IMU ticks per batch: a plant's IMU rate over its control rate
  int inference_nice = 0;   // capacity: the services' nice value (negative: before this process's threads)
  std::string security;     // latency: the second path is the service with DDS Security from this directory
};

// argv behind `taskset -c CPU` when the service's CPU is given (>= 0).
std::vector<std::string> pinned(const Common& c, std::vector<std::string> argv) {
  if (c.inference_cpu >= 0) argv.insert(argv.begin(), {"/usr/bin/taskset", "-c", std::to_string(c.inference_cpu)});
  if (c.inference_nice != 0) argv.insert(argv.begin(), {"/usr/bin/nice", "-n", std::to_string(c.inference_nice)});
  return argv;
}

std::vector<std::string> inference_argv(const Common& c, int vehicles, int stride, int domain) {
  std::vector<std::string> a{rotorguard::util::executable_dir() + "/rotorguard-inference", "--model", c.model,
                             "--domain", std::to_string(domain), "--max-vehicles",
                             std::to_string(std::max(16, vehicles * 2)), "--stride", std::to_string(stride),
                             "--health-period", "0.5", "--ring", "262144", "--log-level", "info"};
  if (c.best_effort) a.push_back("--best-effort");
  if (c.imu_batch) a.push_back("--imu-batch");
  return pinned(c, a);
}

constexpr double kKeepingUpUs = 20'000;

int capacity(const Common& c, const std::vector<int>& fleet, int stride, int instances) {
  if (c.inference_cpu < 0) throw std::runtime_error("capacity: the service is measured on one core (--inference-cpu)");
  std::vector<int> cpus = c.inference_cpus;
  if (cpus.empty()) cpus.assign(std::size_t(instances), c.inference_cpu);
  if (static_cast<int>(cpus.size()) != instances) throw std::runtime_error("capacity: one --inference-cpus per instance");
  if (c.bench_cpu >= 0) pin_self(c.bench_cpu);
  std::string where;
  for (int i = 0; i < instances; ++i) where += (i ? ", " : "") + std::to_string(cpus[std::size_t(i)]);
  std::printf("# %d rotorguard-inference process(es) on CPU %s (taskset), this writer on CPU %d; %g Hz per vehicle for "
              "%g s (%s); CNN at every sample, detections published every %d-th and read here\n",
              instances, where.c_str(), c.bench_cpu, c.rate, c.seconds,
              c.imu_batch ? ("one rotorguard/imu/batch sample per " + std::to_string(c.ticks_per_batch) + " ticks").c_str()
                          : "one rotorguard/imu sample per vehicle and tick",
              stride);
  std::printf("%8s %10s %10s %10s %8s %8s %8s %10s %10s %7s %9s %9s %9s %6s %7s\n", "vehicles", "offered/s", "sent",
              "taken in", "lost", "dropped", "ring hw", "published", "received", "cpu %", "p50 us", "p99 us", "max us",
              "late", "bench %");
  int best = 0;
  for (const int v : fleet) {
    const int domain = c.domain;
    const std::string log = c.logs + "/bench-live-inference-" + std::to_string(v) + ".log";
    std::vector<pid_t> infs;
    for (int i = 0; i < instances; ++i) {
      Common ci = c;
      ci.inference_cpu = cpus[std::size_t(i)];
      std::vector<std::string> argv = inference_argv(ci, v, stride, domain);
      if (instances > 1) {
        argv.insert(argv.end(), {"--vehicles", "1-" + std::to_string(v), "--share",
                                 std::to_string(i) + "/" + std::to_string(instances), "--instance", std::to_string(i + 1)});
      }
      infs.push_back(spawn_logged(argv, instances > 1 ? log + "." + std::to_string(i) : log));
    }
    std::atomic<std::uint64_t> received{0};
    Latencies latencies;  // of every detection received after the warm-up (one listener thread writes it)
    std::atomic<std::uint64_t> measured_from_ns{~0ull};  // stamp of the first measured tick
    latencies.us.reserve(std::size_t(c.seconds * c.rate * v / stride) + 1024);
    std::map<std::uint32_t, rotorguard::InferenceHealth> healths;  // by instance
    std::atomic<bool> have{false};
    std::mutex mu;
    Offered o;
    std::uint64_t sent_total = 0;  // warm-up included
    double cpu = 0, self_cpu = 0;  // the services', this process's (writer and detection reader)
    {
      rgdds::ParticipantOptions po;
      po.domain_id = domain;
      po.name = "bench-live";
      rgdds::Participant p(po);
      auto w = p.writer<rotorguard::ImuSample>(rgdds::stream::kImu, rgdds::profile::kStreamWriterRealtime);
      auto wb = p.writer<rotorguard::ImuBatch>(rgdds::stream::kImuBatch, rgdds::profile::kStreamWriterRealtime);
      // With --best-effort the detections are read best effort too, as a
      // monitor does: no acknowledgements into the services' writers.
      const char* det_profile =
          c.best_effort ? rgdds::profile::kStreamReaderBestEffort : rgdds::profile::kStreamReaderReliable;
      auto det = p.reader<rotorguard::Detection>(rgdds::stream::kDetection, det_profile,
                                                 [&](const rotorguard::Detection& d, const rgdds::fdds::SampleInfo&) {
                                                   received.fetch_add(1, std::memory_order_relaxed);
                                                   if (d.stamp_ns() >= measured_from_ns.load(std::memory_order_relaxed))
                                                     latencies.us.push_back(1e-3 * double(d.latency_ns()));
                                                 });
      auto health = p.reader<rotorguard::InferenceHealth>(
          rgdds::stream::kInferenceHealth, rgdds::profile::kLatchedReader,
          [&](const rotorguard::InferenceHealth& h, const rgdds::fdds::SampleInfo&) {
            std::lock_guard<std::mutex> l(mu);
            healths[h.instance_id()] = h;
            have = static_cast<int>(healths.size()) >= instances;
          });
      if (!rgdds::wait_until([&] { return (c.imu_batch ? wb.matched() : w.matched()) >= instances &&
                                          det->matched() >= instances; },
                             std::chrono::seconds(30))) {
        for (pid_t inf : infs) stop(inf);
        throw std::runtime_error("rotorguard-inference did not match within 30 s (log: " + log + ")");
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(300));
      const auto all_cpu = [&] {
        double t = 0;
        for (pid_t inf : infs) t += cpu_seconds(inf);
        return t;
      };
      const auto taken_in = [&] {
        std::uint64_t n = 0;
        for (const auto& [id, h] : healths) n += h.samples_in();
        return n;
      };
      // Warm-up, not measured: every vehicle's first detections make its
      // DDS instances on both sides, a one-off cost of a fleet's start.
      const Offered warm = publish(w, v, c.rate, c.warmup, 1, [](std::uint64_t, std::int64_t) {}, 0,
                                   c.imu_batch ? &wb : nullptr, c.ticks_per_batch);
      const std::int64_t group = c.imu_batch ? c.ticks_per_batch : 1;
      const std::int64_t warm_ticks = static_cast<std::int64_t>(c.warmup * c.rate) / group * group;
      measured_from_ns.store(std::uint64_t(warm_ticks) * std::uint64_t(1e9 / c.rate));
      const double cpu0 = all_cpu(), self0 = own_cpu_seconds();
      const auto t0 = Clock::now();
      o = publish(w, v, c.rate, c.seconds, 1, [](std::uint64_t, std::int64_t) {}, warm_ticks,
                  c.imu_batch ? &wb : nullptr, c.ticks_per_batch);
      sent_total = warm.sent + o.sent;
      // Until the service has taken in everything sent (or stopped moving).
      std::uint64_t seen = 0;
      for (int i = 0; i < 40; ++i) {
        std::this_thread::sleep_for(std::chrono::milliseconds(250));
        std::lock_guard<std::mutex> l(mu);
        if (have && (taken_in() >= sent_total || taken_in() == seen)) break;
        seen = have ? taken_in() : 0;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(600));  // one more health period
      const double wall = std::chrono::duration<double>(Clock::now() - t0).count();
      cpu = (all_cpu() - cpu0) / wall;
      self_cpu = (own_cpu_seconds() - self0) / wall;
      p.raw()->delete_contained_entities();
    }
    for (pid_t inf : infs) stop(inf);
    std::lock_guard<std::mutex> l(mu);
    // The instances' counters summed.
    rotorguard::InferenceHealth last{};
    for (const auto& [id, h] : healths) {
      last.samples_in(last.samples_in() + h.samples_in());
      last.detections(last.detections() + h.detections());
      last.dropped_ring_full(last.dropped_ring_full() + h.dropped_ring_full());
      last.dropped_non_finite(last.dropped_non_finite() + h.dropped_non_finite());
      last.dropped_implausible(last.dropped_implausible() + h.dropped_implausible());
      last.dropped_duplicate(last.dropped_duplicate() + h.dropped_duplicate());
      last.dropped_out_of_order(last.dropped_out_of_order() + h.dropped_out_of_order());
      last.dropped_no_slot(last.dropped_no_slot() + h.dropped_no_slot());
      last.lost_upstream(last.lost_upstream() + h.lost_upstream());
      last.ring_high_water(std::max(last.ring_high_water(), h.ring_high_water()));
    }
    const std::uint64_t dropped = last.dropped_ring_full() + last.dropped_non_finite() + last.dropped_implausible() +
                                  last.dropped_duplicate() + last.dropped_out_of_order() + last.dropped_no_slot();
    // Latency over the whole run, from every detection read here (the
    // services' health covers its last second only).
    // Where it fell behind, if it did: the first detection later than
    // kKeepingUpUs, as a fraction of the run (detections arrive in order).
    const auto first_late = std::find_if(latencies.us.begin(), latencies.us.end(),
                                         [](double us) { return us >= kKeepingUpUs; });
    const double behind_from = latencies.us.empty() || first_late == latencies.us.end()
                                   ? -1.0
                                   : double(first_late - latencies.us.begin()) / double(latencies.us.size());
    const double p50 = latencies.q(0.5), p99 = latencies.q(0.99), worst = latencies.q(1.0);
    // Clean: nothing lost or dropped, and keeping up (p99 of the run under
    // kKeepingUpUs, not a backlog that a larger ring would only hide).
    // And the fleet was really offered: this writer kept its pace (within 2%),
    // not a slower stream that the services could follow.
    const bool paced = double(o.sent) / o.seconds >= 0.98 * v * c.rate;
    const bool clean = have && dropped == 0 && last.lost_upstream() == 0 && last.samples_in() == sent_total &&
                       p99 < kKeepingUpUs && paced;
    if (clean) best = std::max(best, v);
    std::printf("%8d %10.0f %10llu %10llu %8llu %8llu %8u %10llu %10llu %7.1f %9.0f %9.0f %9.0f %6llu %7.1f%s\n", v,
                double(o.sent) / o.seconds, static_cast<unsigned long long>(sent_total),
                static_cast<unsigned long long>(last.samples_in()), static_cast<unsigned long long>(last.lost_upstream()),
                static_cast<unsigned long long>(dropped),
                last.ring_high_water(), static_cast<unsigned long long>(last.detections()),
                static_cast<unsigned long long>(received.load()), 100 * cpu, p50, p99, worst,
                static_cast<unsigned long long>(o.late_ticks), 100 * self_cpu,
                clean ? "" : paced ? "  <- not clean" : "  <- not clean: the writer fell behind its pace");
    if (behind_from >= 0) std::printf("         (the first detection over %.0f ms came %.0f%% into the run)\n",
                                      1e-3 * kKeepingUpUs, 100 * behind_from);
    std::fflush(stdout);
  }
  std::printf("capacity: %d vehicles at %g Hz (%g samples/s) with nothing lost or dropped and latency p99 under %.0f ms, "
              "%d inference process(es), one core each, detections every %d-th sample\n",
              best, c.rate, best * c.rate, 1e-3 * kKeepingUpUs, instances, stride);
  return 0;
}

// The echo side of the plain round trip: each ImuSample answered from the DDS
// callback with a Detection carrying its vehicle, stamp and seq.
int echo(int domain, bool best_effort) {
  rgdds::ParticipantOptions po;
  po.domain_id = domain;
  po.name = "bench-live-echo";
  auto& stop_flag = rotorguard::util::install_stop_signals();
  rgdds::Participant p(po);
  auto w = p.writer<rotorguard::Detection>("bench/pong", rgdds::profile::kDetectionWriter);
  rotorguard::Detection d;
  auto r = p.reader<rotorguard::ImuSample>("bench/ping", best_effort ? rgdds::profile::kStreamReaderBestEffort
                                                                     : rgdds::profile::kStreamReaderReliable,
                                           [&](const rotorguard::ImuSample& s, const rgdds::fdds::SampleInfo&) {
                                             d.vehicle_id(s.vehicle_id());
                                             d.stamp_ns(s.stamp_ns());
                                             d.seq(s.seq());
                                             w.write(d);
                                           });
  while (!stop_flag.load()) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  p.raw()->delete_contained_entities();
  return 0;
}

// Both paths at once, alternating: `rounds` times a segment to the service
// (rotorguard/imu -> rotorguard/detection) and one to the echo (bench/ping ->
// bench/pong), so that a change in the machine's load falls on both alike.
// Latency per sample on this process's clock, the first second of each path
// left out.
int latency(const Common& c, int vehicles, int rounds) {
  if (c.bench_cpu >= 0) pin_self(c.bench_cpu);
  const std::string where = c.inference_cpu >= 0 ? "on CPU " + std::to_string(c.inference_cpu) : "unpinned";
  std::printf("# IMU write -> detection read on this process's clock; %d vehicles at %g Hz, %d alternating segments "
              "of %g s per path (the first second left out); the service and the echo %s\n",
              vehicles, c.rate, rounds, c.seconds / rounds, where.c_str());
  std::vector<std::string> echo_argv{rotorguard::util::executable_dir() + "/rotorguard-bench-live", "echo", "--domain",
                                     std::to_string(c.domain)};
  if (c.best_effort) echo_argv.push_back("--best-effort");
  // With --security the second path is the same service with DDS Security,
  // on the next domain (its own participants: the secure and the plain never
  // meet); else the echo.
  const bool secure = !c.security.empty();
  std::vector<std::string> secure_argv = inference_argv(c, vehicles, 1, c.domain + 1);
  secure_argv.insert(secure_argv.end(), {"--security", c.security});
  const pid_t inf_pid = spawn_logged(inference_argv(c, vehicles, 1, c.domain), c.logs + "/bench-live-latency-inference.log");
  const pid_t echo_pid = secure ? spawn_logged(secure_argv, c.logs + "/bench-live-latency-inference-secure.log")
                                : spawn_logged(pinned(c, echo_argv), c.logs + "/bench-live-latency-echo.log");
  const auto per_segment = static_cast<std::int64_t>(c.seconds / rounds * c.rate);
  const auto n = static_cast<std::size_t>(per_segment * rounds * vehicles) + 16;
  struct Path {
    std::vector<std::int64_t> written, latency;
    std::uint64_t sent = 0;
  };
  Path paths[2];
  for (auto& p : paths) p.written.assign(n, 0), p.latency.assign(n, -1);
  auto on_answer = [&](Path& path, const rotorguard::Detection& d) {
    const std::int64_t t = now_ns();
    const std::uint64_t i = d.seq() * std::uint64_t(vehicles) + (d.vehicle_id() - 1);
    if (i < n && path.latency[i] < 0) path.latency[i] = t - path.written[i];
  };
  {
    rgdds::ParticipantOptions po;
    po.domain_id = c.domain;
    po.name = "bench-live";
    rgdds::Participant p(po);
    // The secure path's participant: the plant's identity (it may write the
    // IMU and read the detections).
    rgdds::ParticipantOptions spo = po;
    spo.domain_id = c.domain + 1;
    spo.security_dir = c.security;
    spo.identity = "plant";
    std::unique_ptr<rgdds::Participant> sp = secure ? std::make_unique<rgdds::Participant>(spo) : nullptr;
    rgdds::Participant& p1 = secure ? *sp : p;
    const char* ping = secure ? rgdds::stream::kImu : "bench/ping";
    const char* pong = secure ? rgdds::stream::kDetection : "bench/pong";
    rgdds::Writer<rotorguard::ImuSample> w[2] = {
        p.writer<rotorguard::ImuSample>(rgdds::stream::kImu, rgdds::profile::kStreamWriterRealtime),
        p1.writer<rotorguard::ImuSample>(ping, rgdds::profile::kStreamWriterRealtime)};
    auto r0 = p.reader<rotorguard::Detection>(rgdds::stream::kDetection, rgdds::profile::kStreamReaderReliable,
                                              [&](const rotorguard::Detection& d, const rgdds::fdds::SampleInfo&) {
                                                on_answer(paths[0], d);
                                              });
    auto r1 = p1.reader<rotorguard::Detection>(pong, rgdds::profile::kStreamReaderReliable,
                                               [&](const rotorguard::Detection& d, const rgdds::fdds::SampleInfo&) {
                                                 on_answer(paths[1], d);
                                               });
    if (!rgdds::wait_until([&] { return w[0].matched() >= 1 && w[1].matched() >= 1 && r0->matched() >= 1 &&
                                        r1->matched() >= 1; },
                           std::chrono::seconds(30))) {
      stop(inf_pid), stop(echo_pid);
      throw std::runtime_error("the service or the echo did not match within 30 s (logs in " + c.logs + ")");
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    for (int r = 0; r < rounds; ++r) {
      for (int k = 0; k < 2; ++k) {
        Path& path = paths[k];
        const Offered o = publish(w[k], vehicles, c.rate, c.seconds / rounds, 1,
                                  [&](std::uint64_t i, std::int64_t t) {
                                    if (i < n) path.written[i] = t;
                                  },
                                  per_segment * r);
        path.sent += o.sent;
        std::this_thread::sleep_for(std::chrono::milliseconds(100));  // the last answers of this segment
      }
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    p.raw()->delete_contained_entities();
    if (sp) sp->raw()->delete_contained_entities();
  }
  stop(inf_pid);
  stop(echo_pid);
  Latencies l[2];
  const auto skip = static_cast<std::size_t>(c.rate * vehicles);
  for (int k = 0; k < 2; ++k)
    for (std::size_t i = skip; i < std::min<std::size_t>(n, paths[k].sent); ++i)
      if (paths[k].latency[i] >= 0) l[k].us.push_back(1e-3 * double(paths[k].latency[i]));
  const char* names[2] = {"IMU -> rotorguard-inference -> det",
                          secure ? "the same with DDS Security" : "IMU -> echo (DDS callback) -> det"};
  std::printf("%-34s %10s %10s %10s %10s %10s\n", "path", "samples", "answered", "p50 us", "p99 us", "max us");
  double q50[2], q99[2];
  for (int k = 0; k < 2; ++k) {
    q50[k] = l[k].q(0.5), q99[k] = l[k].q(0.99);
    std::printf("%-34s %10llu %10zu %10.0f %10.0f %10.0f\n", names[k], static_cast<unsigned long long>(paths[k].sent),
                l[k].us.size(), q50[k], q99[k], l[k].q(1.0));
  }
  if (secure) {
    std::printf("DDS Security adds: p50 %+.0f us (%.2fx), p99 %+.0f us (%.2fx)\n", q50[1] - q50[0], q50[1] / q50[0],
                q99[1] - q99[0], q99[1] / q99[0]);
  } else {
    std::printf("ratio inference / plain round trip: p50 %.2f, p99 %.2f\n", q50[0] / q50[1], q99[0] / q99[1]);
  }
  return 0;
}

// One peer of `discovery`: its writer and reader matched by the n-1 others,
// then it prints the time since t0 (CLOCK_MONOTONIC ns, from the parent) and
// stays until SIGINT/SIGTERM, so that the others can match it.
int discovery_peer(int domain, int n, std::int64_t t0) {
  rgdds::ParticipantOptions po;
  po.domain_id = domain;
  po.name = "bench-discovery";
  rgdds::Participant p(po);
  auto w = p.writer<rotorguard::ImuSample>("bench/discovery", rgdds::profile::kCommandWriter);
  auto r = p.reader<rotorguard::ImuSample>("bench/discovery", rgdds::profile::kCommandReader,
                                           [](const rotorguard::ImuSample&, const rgdds::fdds::SampleInfo&) {});
  // Its own writer and reader match each other too: n of each.
  const bool all = rgdds::wait_until([&] { return w.matched() >= n && r->matched() >= n; }, std::chrono::seconds(120));
  std::printf("matched %d %.3f\n", all ? 1 : 0, 1e-6 * double(now_ns() - t0));
  std::fflush(stdout);
  static std::atomic<bool> done{false};
  std::signal(SIGINT, [](int) { done = true; });
  std::signal(SIGTERM, [](int) { done = true; });
  while (!done) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  return 0;
}

// The slowest peer's time to full discovery [ms], in one run of n peers.
double discovery_run(const Common& c, int n, const std::string& tag) {
  const std::int64_t t0 = now_ns();
  std::vector<pid_t> peers;
  std::vector<std::string> logs;
  for (int i = 0; i < n; ++i) {
    logs.push_back(c.logs + "/bench-discovery-" + tag + "-" + std::to_string(i) + ".log");
    peers.push_back(spawn_logged({rotorguard::util::executable_dir() + "/rotorguard-bench-live", "discovery-peer", "--domain",
                           std::to_string(c.domain), "--peers", std::to_string(n), "--t0", std::to_string(t0)},
                          logs.back()));
  }
  double worst = 0;
  for (int i = 0; i < n; ++i) {
    double ms = -1;
    for (int k = 0; k < 1300 && ms < 0; ++k) {
      std::ifstream f(logs[std::size_t(i)]);
      std::string word;
      int ok = 0;
      double t = 0;
      while (f >> word) {
        if (word == "matched" && f >> ok >> t) ms = ok ? t : 1e9;
      }
      if (ms < 0) std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    worst = std::max(worst, ms < 0 ? 1e9 : ms);
  }
  for (pid_t pid : peers) stop(pid);
  return worst;
}

int discovery(Common c, int n, int runs) {
  std::printf("# %d processes, each a participant with a writer and a reader of one topic, all started at once; time "
              "until the slowest has matched every writer and reader [ms], %d runs each\n", n, runs);
  for (const bool server : {false, true}) {
    pid_t ds = -1;
    if (server) {
      ds = spawn_logged({"/usr/bin/fast-discovery-server", "-i", "0", "-l", "127.0.0.1", "-p", "11811"},
                 c.logs + "/bench-discovery-server.log");
      setenv("ROS_DISCOVERY_SERVER", "127.0.0.1:11811", 1);
      std::this_thread::sleep_for(std::chrono::milliseconds(500));
    }
    std::vector<double> t;
    for (int i = 0; i < runs; ++i) {
      t.push_back(discovery_run(c, n, server ? "server" : "simple"));
      std::this_thread::sleep_for(std::chrono::milliseconds(300));
    }
    if (server) {
      unsetenv("ROS_DISCOVERY_SERVER");
      stop(ds);
    }
    std::sort(t.begin(), t.end());
    std::printf("%-36s median %8.0f ms   min %8.0f   max %8.0f\n",
                server ? "discovery server (fast-discovery-server)" : "simple discovery (multicast)",
                t[t.size() / 2], t.front(), t.back());
    std::fflush(stdout);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"rotorguard-bench-live: capacity and latency of a real rotorguard-inference process over Fast DDS "
               "(see the file comment). Run from the repository root (the model path is relative)."};
  Common c;
  app.require_subcommand(1);
  auto add_common = [&](CLI::App* s) {
    s->add_option("--model", c.model, "Model file")->capture_default_str();
    s->add_option("--domain", c.domain, "DDS domain")->capture_default_str();
    s->add_option("--rate", c.rate, "IMU rate per vehicle [Hz]")->capture_default_str();
    s->add_option("--seconds", c.seconds, "Writing time per measurement [s]")->capture_default_str();
    s->add_option("--warmup", c.warmup, "capacity: writing time before each measurement, not measured [s]")
        ->check(CLI::Range(0.0, 600.0))->capture_default_str();
    s->add_option("--inference-cpu", c.inference_cpu, "CPU the service (and the echo) are pinned to (-1: not pinned)")
        ->capture_default_str();
    s->add_option("--bench-cpu", c.bench_cpu, "CPU this process is pinned to (-1: not pinned)")->capture_default_str();
    s->add_option("--logs", c.logs, "Directory of the services' logs")->capture_default_str();
    s->add_flag("--best-effort", c.best_effort, "rotorguard-inference --best-effort (and a best-effort echo reader)");
  };
  std::vector<int> fleet{50, 100, 150, 200};
  int stride = 10, vehicles = 10, instances = 1;
  auto* cap = app.add_subcommand("capacity", "vehicles x rate K inference processes serve, one core each, with zero drops");
  add_common(cap);
  cap->add_option("--instances", instances, "Inference processes sharing the vehicles (--share i/K)")
      ->check(CLI::Range(1, 64))->capture_default_str();
  cap->add_option("--inference-cpus", c.inference_cpus, "CPU of each instance (default: all on --inference-cpu)")
      ->delimiter(',');
  cap->add_option("--vehicles", fleet, "Fleet sizes to try")->delimiter(',')->capture_default_str();
  cap->add_option("--stride", stride, "Detections published every N-th sample")->capture_default_str();
  cap->add_flag("--imu-batch", c.imu_batch,
                "Write rotorguard/imu/batch samples as a plant's steps (every --ticks-per-batch IMU ticks, every "
                "vehicle's samples of them), read by rotorguard-inference --imu-batch, instead of one "
                "rotorguard/imu sample per vehicle and tick");
  cap->add_option("--ticks-per-batch", c.ticks_per_batch,
                  "With --imu-batch: IMU ticks per batch (a plant's IMU rate over its control rate: 500 / 250 Hz)")
      ->check(CLI::Range(1, 1000))->capture_default_str();
  cap->add_option("--inference-nice", c.inference_nice,
                  "Start the services at this nice value (nice -n; negative: their threads before this process's "
                  "writer and reader on a shared core)")
      ->check(CLI::Range(-20, 19))->capture_default_str();
  auto* lat = app.add_subcommand("latency", "IMU write -> detection read against a plain DDS round trip");
  add_common(lat);
  lat->add_option("--vehicles", vehicles, "Vehicles")->capture_default_str();
  int rounds = 10;
  lat->add_option("--rounds", rounds, "Alternating segments per path")->check(CLI::Range(1, 1000))->capture_default_str();
  lat->add_option("--security", c.security,
                  "Measure DDS Security's cost instead of the plain round trip: the second path is the same service "
                  "with --security DIR (deploy/security/make_pki.sh), on --domain + 1");
  int echo_domain = 70;
  auto* ech = app.add_subcommand("echo", "the plain round trip's other end (started by `latency`)");
  ech->add_option("--domain", echo_domain, "DDS domain")->capture_default_str();
  bool echo_best_effort = false;
  ech->add_flag("--best-effort", echo_best_effort, "Read the pings best effort");
  int peers = 10, runs = 5;
  std::int64_t t0 = 0;
  auto* disc = app.add_subcommand("discovery", "time until N processes have all discovered each other, without and "
                                               "with a Discovery Server");
  disc->add_option("--domain", c.domain, "DDS domain")->capture_default_str();
  disc->add_option("--peers", peers, "Processes")->check(CLI::Range(2, 200))->capture_default_str();
  disc->add_option("--runs", runs, "Runs of each kind")->check(CLI::Range(1, 100))->capture_default_str();
  disc->add_option("--logs", c.logs, "Directory of the peers' logs")->capture_default_str();
  auto* peer = app.add_subcommand("discovery-peer", "one process of `discovery`");
  peer->add_option("--domain", c.domain)->required();
  peer->add_option("--peers", peers)->required();
  peer->add_option("--t0", t0)->required();
  rotorguard::config::add_print_schema(app, "rotorguard-bench-live", {});
  CLI11_PARSE(app, argc, argv);
  try {
    if (*disc) return discovery(c, peers, runs);
    if (*peer) return discovery_peer(c.domain, peers, t0);
    if (*cap) return capacity(c, fleet, stride, instances);
    if (*lat) return latency(c, vehicles, rounds);
    return echo(echo_domain, echo_best_effort);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "rotorguard-bench-live: %s\n", e.what());
    return 1;
  }
}
