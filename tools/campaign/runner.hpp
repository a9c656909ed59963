// Flies a campaign with the real services: one fault injector that draws the
// scenario from the spec and seed, one recorder, and plant+controller pairs
// (--plant-id) of many vehicles each, at most `jobs` pairs at once, all in
// lockstep on one DDS domain. With the fault reaction on, one inference
// service classifies the reacting flights' IMU (reliable, lossless) and their
// controllers act on its detections, each step on the one stamped a control
// period before it (fault_reaction.wait_for_detection): the same run on any
// machine. Progress is read from the recording itself (the
// IMU rows committed against the rows expected), so the bar shows what is safely
// on disk.
#pragma once

#include <atomic>
#include <cstdint>
#include <string>

#include "dds/participant.hpp"

namespace rotorguard::campaign {

struct RunnerOptions {
  std::string spec_path;        // resolved campaign spec
  std::uint64_t seed = 1;
  std::string out;              // the recording to create
  int jobs = 0;                 // 0: the spec's, else one pair per core
  int vehicles_per_plant = 0;   // 0: the spec's, else the flights spread over the jobs
  std::string work_dir;         // empty: a temporary directory, removed after a good run
  dds::ParticipantOptions dds;
  std::string log_level = "warn";  // of the services
  bool progress = true;
  std::string encoding = "compact";  // the recording's (rotorguard-recorder --encoding)
  std::string shard = "1/1";    // fly shard I/N of the campaign's flights (scenario::shard_of)
  std::string vehicle;          // every flight on this vehicle file (scenario::fly_vehicle); empty: the spec's
  int flights = 0;              // > 0: this many flights instead of the spec's `flights`
  std::string fault_reaction;   // off, on, paired; empty: the spec's (CampaignSpec::fault_reaction)
  std::string detector_model;   // empty: the spec's, else config/models/default.rgm
};

struct CampaignResult {
  int exit_code = 0;            // 0 all good; 1 a service failed or the run was stopped
  std::size_t flights = 0, plants = 0;
  double wall_s = 0;
  double simulated_s = 0;       // sum over flights of their flown time
  std::string report;           // the summary printed at the end
};

CampaignResult run_campaign(const RunnerOptions& options, const std::atomic<bool>& stop);

}  // namespace rotorguard::campaign
