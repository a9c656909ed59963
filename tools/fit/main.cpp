// rotorguard-fit REC.sqlite|LOG --out VEHICLE.yaml: a vehicle file identified
// from one nominal flight of a recording or a flight log (fit.hpp says what
// and how).
#include <spdlog/spdlog.h>

#include <filesystem>
#include <fstream>

#include <unistd.h>

#include "dynamics/vehicle.hpp"
#include "dynamics/vehicle_family.hpp"
#include "fit/fit.hpp"
#include "import/import.hpp"
#include "util/app.hpp"
#include "config/print_schema.hpp"

namespace {

constexpr const char* kFooter = R"(
Fly the vehicle in the air for a minute or more, hovering and moving (the
inertia needs turns), without faults. The input is a recording, or a PX4 ULog
(.ulg) or ArduPilot DataFlash log (.bin), imported as rotorguard-import does:
  rotorguard-fit flight.ulg --vehicle config/vehicles/iris.yaml --mass 1.6 --out mine.yaml
Then a campaign and a model of that vehicle are one command each:
  rotorguard-campaign --preset SPEC.yaml --out mine.sqlite   (SPEC: the default campaign with vehicle: mine.yaml)
  rotorguard-train --data mine.sqlite --preset default --out mine.rgm
The base file (--vehicle; default: the vehicle the recording says its flight
flew, else the Iris) gives what a flight cannot: geometry, top rotor speed,
moment constant, drag, bias random walks, and the mass unless --mass or the
recording gives it. The report names each value, its residual and what was
not identified; exit status 1 when the flight cannot be fitted.
)";

}  // namespace

int main(int argc, char** argv) {
  namespace util = rotorguard::util;
  namespace rec = rotorguard::recording;
  CLI::App app{"Identifies a vehicle file from a nominal flight: thrust constant and motor lags from the commands and "
               "the specific force, inertia from the turns, IMU noise densities and the propellers' imbalance line "
               "from the hover spectrum.",
               "rotorguard-fit"};
  app.footer(kFooter);
  util::CommonOptions common;
  util::add_common_options(app, common);
  std::string input, out, base_path, report_path;
  long long flight = -1;
  rotorguard::fit::FitOptions o;
  app.add_option("input", input, "Recording (.sqlite) holding the flight, or a PX4 ULog (.ulg) or ArduPilot log (.bin)")
      ->required()->check(CLI::ExistingFile);
  app.add_option("--flight", flight, "Flight to fit (default: the recording's only one)")->check(CLI::NonNegativeNumber);
  app.add_option("--vehicle", base_path, "Base vehicle YAML (default: the flight's recorded vehicle, else the Iris)");
  app.add_option("--mass", o.mass_kg, "Take-off mass [kg] (default: the recording's, else the base file's)")
      ->check(CLI::Range(0.01, 1000.0));
  app.add_option("--settle", o.settle_s, "Seconds after the take-off left out")->check(CLI::Range(0.0, 600.0))->capture_default_str();
  app.add_option("-o,--out", out, "Vehicle YAML to write (an existing file is refused)")->required();
  app.add_option("--report", report_path, "Also write the report to this file");
  rotorguard::config::add_print_schema(app, "rotorguard-fit", {rotorguard::dynamics::vehicle_file_schema()});
  return util::run_main(app, argc, argv, [&] {
    util::init_logging("fit", common.log_level);
    if (std::filesystem::exists(out)) throw std::runtime_error(out + " exists: choose another --out");
    // A PX4 or ArduPilot log is imported first, as rotorguard-import would,
    // into a recording of its own that goes again once read.
    const std::string ext = std::filesystem::path(input).extension().string();
    std::string path = input;
    std::filesystem::path imported;
    if (ext == ".ulg" || ext == ".bin" || ext == ".BIN") {
      std::vector<rotorguard::import::ImportedLog> logs;
      logs.push_back(ext == ".ulg" ? rotorguard::import::from_ulog(input) : rotorguard::import::from_dataflash(input));
      imported = std::filesystem::temp_directory_path() / ("rotorguard-fit-" + std::to_string(::getpid()) + ".sqlite");
      std::filesystem::remove(imported);
      rotorguard::import::write_recording(imported.string(), logs, "rotorguard-fit " + input);
      path = imported.string();
      spdlog::info("{}: {} IMU samples at {:.1f} Hz, {} motor commands", input, logs[0].imu.size(),
                   logs[0].median_rate_hz, logs[0].commands.size());
    }
    struct Remove {
      std::filesystem::path p;
      ~Remove() {
        if (!p.empty()) {
          std::error_code ec;
          for (const char* tail : {"", "-wal", "-shm"}) std::filesystem::remove(p.string() + tail, ec);
        }
      }
    } remove_imported{imported};
    auto db = rec::open_recording(path);
    const std::vector<std::uint32_t> ids = rec::flight_ids(*db);
    if (flight < 0) {
      if (ids.size() != 1) {
        throw std::runtime_error(input + " holds " + std::to_string(ids.size()) + " flights: say which with --flight");
      }
      flight = ids.front();
    }
    const rec::FlightData data = rec::read_flight(*db, static_cast<std::uint32_t>(flight));
    rotorguard::dynamics::VehicleParams base;
    std::string base_origin;
    if (!base_path.empty()) {
      base = rotorguard::dynamics::load_vehicle(util::resolve_shipped(base_path));
      base_origin = base_path;
    } else if (!data.vehicle.empty()) {
      const std::filesystem::path tmp = std::filesystem::temp_directory_path() /
                                        ("rotorguard-fit-base-" + std::to_string(::getpid()) + ".yaml");
      std::ofstream(tmp) << data.vehicle;
      try {
        base = rotorguard::dynamics::load_vehicle(tmp.string());
      } catch (...) {
        std::filesystem::remove(tmp);
        throw;
      }
      std::filesystem::remove(tmp);
      base_origin = "the vehicle flight " + std::to_string(flight) + " flew (the recording's)";
    } else {
      base = rotorguard::dynamics::load_vehicle(util::resolve_shipped("config/vehicles/iris.yaml"));
      base_origin = "config/vehicles/iris.yaml";
    }
    const rotorguard::fit::FitResult r = rotorguard::fit::fit_vehicle(data, base, o);
    const std::string report = "flight " + std::to_string(flight) + " of " + input + ", base: " + base_origin + "\n" + r.report();
    std::fputs(report.c_str(), stdout);
    if (!report_path.empty()) std::ofstream(report_path) << report;
    std::ofstream(out) << rotorguard::dynamics::vehicle_yaml(
        r.params, "", "rotorguard-fit of flight " + std::to_string(flight) + " of " + input + " (base: " + base_origin + ")");
    spdlog::info("wrote {}", out);
    return 0;
  });
}
