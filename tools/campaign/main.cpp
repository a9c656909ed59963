// rotorguard-campaign: one command, one labelled dataset.
#include <spdlog/spdlog.h>

#include <chrono>
#include <cstdio>
#include <filesystem>

#include "campaign/runner.hpp"
#include "scenario/campaign.hpp"
#include "recording/recording.hpp"
#include "util/app.hpp"
#include "config/print_schema.hpp"
#include "dynamics/vehicle_family.hpp"
#include "dynamics/vehicle.hpp"
#include "dynamics/imu_pipeline_params.hpp"
#include "control/gains.hpp"

using namespace rotorguard;

int main(int argc, char** argv) {
  CLI::App app{"rotorguard-campaign: flies N randomised, labelled flights (mission, wind, payload, fault condition, "
               "rotor, severity, onset, seed) from one campaign spec with the real services in lockstep: a fault "
               "injector that draws the scenario from the spec and seed, a recorder, and plant+controller pairs of "
               "many vehicles each, several pairs at once (one per core by default). The result is one SQLite "
               "recording; rotorguard-export turns it into CSV or ARFF. Presets: config/campaigns/paper.yaml (the "
               "paper's 100 flights) and config/campaigns/default.yaml (all 21 labels in balance)."};
  util::CommonOptions common;
  util::add_common_options(app, common);
  campaign::RunnerOptions options;
  std::string preset;
  std::vector<std::string> merge;
  auto* merge_opt = app.add_option("--merge", merge,
                                   "Instead of flying: join the recordings of a campaign's shards (--shard 1/N .. N/N, "
                                   "the same preset and seed) into --out; the merged recording is the whole "
                                   "campaign's (the same data fingerprint)")
                        ->check(CLI::ExistingFile);
  std::string convert;
  auto* convert_opt =
      app.add_option("--convert", convert,
                     "Instead of flying: write this recording again into --out in --encoding (an old rows "
                     "recording made compact, about a thirteenth of its size; or compact made rows for SQL of one's own)")
          ->check(CLI::ExistingFile)
          ->excludes(merge_opt);
  app.add_option("--preset", preset, "paper, default, family (the default campaign, each flight on its own vehicle drawn from config/vehicles/quadx-family.yaml), family-double (family with a second fault on another rotor in half the fault flights), nominal (no faults: false alarms per flight-hour), family-nominal (nominal on the family's vehicles), px4, px4-100, ardupilot (the default campaign through an autopilot's IMU pipeline), px4-nominal (nominal through the px4 pipeline), ardupilot-25 (ArduPilot's logged 25 Hz IMU): any name in config/campaigns; or a campaign spec YAML file")->excludes(merge_opt)->excludes(convert_opt);
  app.add_option("--seed", options.seed, "Seed of the draw: the same spec and seed fly the same flights")
      ->capture_default_str();
  app.add_option("-o,--out", options.out, "Recording to create (.sqlite); an existing file is refused")->required();
  app.add_option("--encoding", options.encoding,
                 "compact (about 0.7 MB per 60 s flight at 500 Hz) or rows (a SQLite row per sample, about 9 MB): "
                 "rotorguard-recorder --encoding")
      ->check(CLI::IsMember({"compact", "rows"}))
      ->capture_default_str()
      ->excludes(merge_opt);
  app.add_option("--vehicle", options.vehicle,
                 "Fly every flight of the preset on this vehicle file (rotorguard-fit's, say) instead of the preset's "
                 "vehicle or family: the same faults, winds and missions for a seed, fault forces and payloads "
                 "scaled to its hover thrust and mass")
      ->check(CLI::ExistingFile)
      ->excludes(merge_opt)
      ->excludes(convert_opt);
  app.add_option("--flights", options.flights,
                 "Fly this many flights instead of the preset's (its label weights balanced over them, every other "
                 "draw as the preset's with that count: the same as a copy of the spec with flights: N)")
      ->check(CLI::Range(1, 1000000))
      ->excludes(merge_opt)
      ->excludes(convert_opt);
  app.add_option("--fault-reaction", options.fault_reaction,
                 "The controllers' fault reaction, switched by a live detector (rotorguard-inference, lockstep on "
                 "its detections): off, on for every flight, or paired: every flight twice, with the reaction and "
                 "(vehicle id + flights) without, the same faults, winds and missions; rotorguard-eval then reports "
                 "survival with and without. Each plant of reacting flights gets a detector of its own, one such "
                 "plant at a time (the others fly beside it). Default: the spec's fault_reaction.flights")
      ->check(CLI::IsMember({"off", "on", "paired"}))
      ->excludes(merge_opt)
      ->excludes(convert_opt);
  app.add_option("--detector-model", options.detector_model,
                 "The detector's model with the reaction on (default: the spec's fault_reaction.model, else "
                 "config/models/default.rgm, the Iris's IMU-only model; the family presets name family-commands-3.rgm); "
                 "its IMU rate must be the campaign's")
      ->check(CLI::ExistingFile)
      ->excludes(merge_opt)
      ->excludes(convert_opt);
  app.add_option("--shard", options.shard,
                 "Fly shard I/N only: every N-th flight from the I-th, each as the whole campaign flies it (its id, "
                 "seed, vehicle, start), so that N hosts fly one campaign and --merge joins their recordings")
      ->capture_default_str()->excludes(merge_opt);
  app.add_option("-j,--jobs", options.jobs, "Plant+controller pairs flying at once (0: the spec's, else one per core)")
      ->check(CLI::Range(0, 256))->capture_default_str();
  app.add_option("--vehicles-per-plant", options.vehicles_per_plant,
                 "Vehicles per plant process (0: the spec's, else the flights spread over the jobs; with the fault reaction "
                 "at most 10, in waves: each reacting vehicle's step waits for its detection)")
      ->check(CLI::Range(0, 4096))->capture_default_str();
  app.add_option("--work-dir", options.work_dir,
                 "Keep the generated plant/controller files and every service's log here (default: a temporary "
                 "directory, removed after a good run, kept after a failed one)");
  app.add_option("--service-log-level", options.log_level, "Log level of the services")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error"}))->capture_default_str();
  app.add_flag("!--no-progress", options.progress, "No progress bar");
  rotorguard::dds::add_dds_options(app, options.dds);
  rotorguard::config::add_print_schema(app, "rotorguard-campaign", {rotorguard::scenario::campaign_file_schema(), rotorguard::dynamics::vehicle_family_file_schema(), rotorguard::dynamics::vehicle_file_schema(), rotorguard::dynamics::imu_pipeline_file_schema(), rotorguard::control::gains_file_schema()});
  return util::run_main(app, argc, argv, [&] {
    util::init_logging("campaign", common.log_level);
    if (!merge.empty()) {
      const std::size_t n = recording::merge_recordings(options.out, merge);
      std::printf("%s: %zu flights from %zu recordings\n", options.out.c_str(), n, merge.size());
      return 0;
    }
    if (!convert.empty()) {
      const auto t0 = std::chrono::steady_clock::now();
      const recording::ConvertStats st =
          recording::convert_recording(convert, options.out, recording::parse_encoding(options.encoding));
      const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      std::printf("%s: %zu flights, %llu IMU samples, %s -> %s (%.1f MB -> %.1f MB) in %.1f s\n", options.out.c_str(),
                  st.flights, static_cast<unsigned long long>(st.imu), recording::encoding_name(st.from),
                  options.encoding.c_str(), static_cast<double>(std::filesystem::file_size(convert)) / 1e6,
                  static_cast<double>(std::filesystem::file_size(options.out)) / 1e6, s);
      return 0;
    }
    if (preset.empty()) throw CLI::RequiredError("--preset (or --merge, --convert)");
    (void)scenario::parse_shard(options.shard);  // a bad one refused before anything starts
    auto& stop = util::install_stop_signals();
    options.spec_path = util::resolve_preset("config/campaigns", preset);
    rotorguard::dds::resolve_domain(options.dds);
    const campaign::CampaignResult r = campaign::run_campaign(options, stop);
    std::fputs(r.report.c_str(), r.exit_code == 0 ? stdout : stderr);
    return r.exit_code;
  });
}
