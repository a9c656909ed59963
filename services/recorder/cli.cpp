#include "recorder/cli.hpp"

#include <spdlog/spdlog.h>

namespace rotorguard::recorder {

const char* recorder_about() {
  return "rotorguard-recorder: subscribes to a run's rotorguard/record/step (every IMU sample, ground-truth "
         "label, state and motor command, one sample per plant and step), rotorguard/record/flight, "
         "rotorguard/vehicle_event, the fault injector's topics and rotorguard-inference's rotorguard/detection, and writes them into one SQLite file (WAL, "
         "batched transactions): a flights table and one table per stream. In lockstep it loses nothing: when "
         "it falls behind, the run waits. Stop it with SIGINT or SIGTERM; it then drains, commits and closes. "
         "Killed harder, the file keeps every committed batch. Exit status: 0 done, 1 error (the file keeps what was "
         "committed), 3 done but steps were missing: marked gaps of a resumed recording, between batches (a real-time stream the recorder could not keep "
         "up with) or at the end (a plant that never sent its final step).";
}

void add_recorder_options(CLI::App& app, RecorderCommandLine& cl) {
  app.add_option("-o,--out", cl.options.out, "Recording to create (.sqlite); an existing file is refused unless --resume")
      ->required();
  app.add_flag("--resume", cl.options.resume,
         "Append to --out if it exists (a recorder restarted after a crash, started with the same --out): every "
         "committed row stays, and each flight's samples missed meanwhile are marked in its gaps table");
  app.add_option("--encoding", cl.encoding,
                 "How a new recording holds the sample streams: compact (chunks of column-encoded samples, about 1/13 "
                 "the size; read with rotorguard's tools or rotorguard-export) or rows (a SQLite row per sample, "
                 "float64, for SQL of one's own); a resumed recording keeps its own")
      ->check(CLI::IsMember({"compact", "rows"}))
      ->capture_default_str();
  app.add_option("--chunk-hold", cl.options.chunk_hold_s,
                 "Compact: the longest a flight's samples wait (wall time) to fill a chunk of 1024 before a commit "
                 "writes them anyway; killed, the recorder loses at most that much of each flight (marked as a gap "
                 "on --resume), stopped it loses nothing")
      ->check(CLI::Range(0.0, 3600.0))
      ->capture_default_str();
  app.add_option("--commit-interval", cl.options.commit_interval_s, "Wall time between commits [s]")
      ->check(CLI::Range(0.001, 3600.0))->capture_default_str();
  app.add_option("--detections", cl.detections,
                 "rotorguard/detection: all (every sample), changes (a vehicle's sample only when its debounced "
                 "state or alarm changes: a campaign's detections of hundreds of flights at 500 Hz would outweigh its "
                 "IMU) or none")
      ->check(CLI::IsMember({"all", "changes", "none"}))
      ->capture_default_str();
  app.add_option("--max-queue", cl.options.max_queue, "Samples queued for the writer before DDS is held back")
      ->check(CLI::Range(1, 1000000))->capture_default_str();
  dds::add_vehicle_options(app, cl.share, "it records");
  dds::add_dds_options(app, cl.options.dds);
}

RecorderOptions resolve(RecorderCommandLine& cl) {
  dds::resolve_domain(cl.options.dds);
  cl.options.dds.name = "rotorguard-recorder";
  cl.options.encoding = recording::parse_encoding(cl.encoding);
  cl.options.detections = cl.detections == "none"      ? RecorderOptions::Detections::kNone
                          : cl.detections == "changes" ? RecorderOptions::Detections::kChanges
                                                       : RecorderOptions::Detections::kAll;
  cl.options.vehicles = dds::resolve_vehicles(cl.share);
  return cl.options;
}

int report(const RecorderStats& s) {
  spdlog::info("done: {} step batches of {} plant(s) ({} steps missing, {} plant(s) without their final step), {} IMU, "
         "{} ground-truth, {} state, {} motor-command, {} detection rows in {} commits; queue peaked at {}, DDS held back {:.2f} s",
               s.batches, s.plants, s.step_gaps, s.unfinished_plants, s.rows.imu, s.rows.ground_truth, s.rows.state,
               s.rows.motor_command, s.rows.detections, s.commits, s.max_queue, s.blocked_s);
  if (s.resumed && s.gaps > 0) {
    spdlog::warn("resumed recording: {} flight(s) lost samples while no recorder ran (the gaps table says which)",
                 s.gaps);
  }
  if (s.unfinished_plants > 0) {
    spdlog::warn("{} plant(s) sent no final step: stopped before their end, or their last steps were lost",
                 s.unfinished_plants);
  }
  return s.step_gaps == 0 && s.unfinished_plants == 0 && s.gaps == 0 ? 0 : 3;
}

}  // namespace rotorguard::recorder
