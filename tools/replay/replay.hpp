// rotorguard-replay as a library: what to replay (a recording's flights or
// a log's, sources.cpp), when each sample is due (schedule.cpp) and the run
// that publishes them (replay.cpp); main.cpp parses and runs.
#pragma once

#include <CLI/CLI.hpp>

#include <atomic>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "dds/participant.hpp"
#include "import/import.hpp"

namespace rotorguard::replay {

struct ReplayRequest {
  std::string src, format = "auto", as = "rotorguard", columns;
  std::vector<std::uint32_t> flights;  // a recording's ids; empty: all
  double speed = 1.0, wait_s = 30.0;
  bool fast = false;
  int readers = 1, instance = 0;
  dds::ParticipantOptions po;
};

const char* replay_about();
void add_replay_options(CLI::App& app, ReplayRequest& r);

// One flight to replay: its IMU and its flight phase.
struct Flight {
  std::uint32_t id = 0;
  std::vector<import::ImuRow> imu;
  std::vector<std::pair<std::uint64_t, bool>> phases;  // (stamp_ns, airborne), in time order
};
// The source's flights (a recording's, or a log's one, numbered 1); throws
// std::runtime_error naming the file when it has no IMU samples.
std::vector<Flight> load_flights(const ReplayRequest& r);

// One sample to publish: flight index, sample index (or phase report
// index), when (relative to the start) [ns].
struct Due {
  std::uint64_t at_ns;
  std::size_t flight, sample;
  bool phase = false;  // a flight-phase report: fl[flight].phases[sample]
};
// Every flight from its first sample at once; each phase report at its time
// (one before the first sample at the start) and, as PX4 (px4_repeat), the
// state so far again every second. In time order.
std::vector<Due> schedule(const std::vector<Flight>& fl, bool px4_repeat);

// Publishes them; 0 done, 1 no readers in time, 130 stopped.
int run_replay(const ReplayRequest& r, const std::atomic<bool>& stop);

}  // namespace rotorguard::replay
