// rotorguard-import --format ulog|dataflash|csv FILE... --out REC.sqlite: flight
// logs rotorguard did not write as flights of a recording (import.hpp).
#include <spdlog/spdlog.h>

#include <filesystem>

#include "import/import.hpp"
#include "util/app.hpp"
#include "config/print_schema.hpp"

namespace {

constexpr const char* kFooter = R"(
One flight per log, numbered from 1 in the order given. What is read:
  ulog       PX4: sensor_combined (gyro_rad, accelerometer_m_s2; body FRD) at its
             logged rate, actuator_outputs output[0..3] as motor commands,
             dropouts as gaps, ver_sw/ver_hw and SYS_AUTOSTART, IMU_INTEG_RATE,
             IMU_GYRO_CUTOFF in the meta.
  dataflash  ArduPilot: IMU of --imu-instance (GyrX..AccZ; body FRD), RCOU C1..C4
             as motor commands, the firmware (first MSG) and INS_* filters.
  csv        a header row and one IMU sample per row; --columns maps them.
Both autopilots number a quad-X's motors as rotorguard does: 1 front right,
2 rear left, 3 front left, 4 rear right. PWM 1000-2000 us is written as 0-1.

Labels (--labels): YAML, keyed by the log's file name:
  TestCase_1_1000000000.ulg: {condition: failure, rotor: 1, onset: 34.216}
  real_hover_good_1.bin: nominal
condition stabilize|abrupt|destabilize|loss_signal|failure, rotor 1-4,
severity 0-1 (default 1), onset in the log's own clock [s] (PX4: since boot;
ArduPilot: TimeUS). A log without a label is imported as hover throughout and
its meta says "labelled: no": rotorguard-eval then counts every alarm on it.

Gaps: a logger dropout, or a step of more than 2.5 median IMU periods, is a
gaps row. Rates stay as logged unless --resample HZ puts the IMU on that grid
(linear interpolation, none across a gap; the meta says what it did):
rotorguard-eval refuses a recording whose rate is not its model's.

Refused, with the file and the byte offset (or file:line), exit status 1: a file
that is not of --format, a broken ULog definitions section, a DataFlash file of
no messages, a CSV without the mapped columns or with a value that is no number,
a label file that does not validate. The partial message at the end of a log is
left out and noted. The output is never overwritten; on an error it is removed.
)";

}  // namespace

int main(int argc, char** argv) {
  namespace util = rotorguard::util;
  namespace im = rotorguard::import;
  CLI::App app{"Imports flight logs (PX4 ULog, ArduPilot DataFlash, CSV) as flights of a rotorguard recording, so "
               "that rotorguard-eval, rotorguard-train and rotorguard-export read them.",
               "rotorguard-import"};
  app.footer(kFooter);
  util::CommonOptions common;
  util::add_common_options(app, common);
  std::string format, out, labels_path, columns;
  std::vector<std::string> files;
  double resample_hz = 0.0;
  int instance = 0;
  app.add_option("--format", format, "ulog, dataflash or csv")->required()->check(CLI::IsMember({"ulog", "dataflash", "csv"}));
  app.add_option("files", files, "Log files, one flight each")->required()->check(CLI::ExistingFile);
  app.add_option("-o,--out", out, "Recording to write (.sqlite); must not exist")->required();
  std::string encoding = "compact";
  app.add_option("--encoding", encoding, "compact or rows: as rotorguard-recorder --encoding")
      ->check(CLI::IsMember({"compact", "rows"}))
      ->capture_default_str();
  app.add_option("--labels", labels_path, "Labels YAML (below)")->check(CLI::ExistingFile);
  app.add_option("--resample", resample_hz, "Put the IMU on a uniform grid at this rate [Hz]")->check(CLI::Range(1.0, 100000.0));
  app.add_option("--imu-instance", instance, "DataFlash: the IMU instance to read")->check(CLI::Range(0, 7))->capture_default_str();
  std::string df_imu = "messages";
  app.add_option("--dataflash-imu", df_imu,
                 "DataFlash: the IMU from its IMU messages, or from the batch sampler's ISBH/ISBD (high rate, in "
                 "bursts; logged with INS_LOG_BAT_MASK)")
      ->check(CLI::IsMember({"messages", "batch"}))
      ->capture_default_str();
  app.add_option("--columns", columns,
                 "CSV: KEY=COLUMN,... for time, gyro_x..z, accel_x..z, motor_1..4 (header names), and time_unit "
                 "(s, ms, us, ns), frame (frd, flu), motor_min, motor_max; default time=time,time_unit=s,"
                 "gyro_x=gyro_x,..,accel_z=accel_z,frame=frd");
  std::string command;
  for (int i = 0; i < argc; ++i) command += (i ? " " : "") + std::string(argv[i]);
  rotorguard::config::add_print_schema(app, "rotorguard-import", {rotorguard::import::labels_file_schema()});
  return util::run_main(app, argc, argv, [&] {
    util::init_logging("import", common.log_level);
    if (std::filesystem::exists(out)) throw std::runtime_error(out + ": exists; a recording is never overwritten");
    if (!columns.empty() && format != "csv") throw std::runtime_error("--columns maps a CSV's columns; --format is " + format);
    const std::map<std::string, im::Label> labels = labels_path.empty() ? std::map<std::string, im::Label>{}
                                                                        : im::load_labels(labels_path);
    const im::CsvMap map = im::parse_csv_map(columns);
    std::vector<im::ImportedLog> logs;
    for (const std::string& f : files) {
      im::ImportedLog log = format == "ulog" ? im::from_ulog(f) : format == "dataflash" ? im::from_dataflash(f, instance, df_imu == "batch")
                                                                                        : im::from_csv(f, map);
      if (const auto it = labels.find(log.file); it != labels.end()) {
        log.label = it->second;
        log.truth.clear();  // the labels file over a rotorguard ULog's own truth
      }
      if (resample_hz > 0) im::resample(log, resample_hz);
      spdlog::info("{}: {} IMU samples at a median {:.2f} Hz over {:.1f} s, {} motor commands, {} gap(s); {}", f,
                   log.imu.size(), log.median_rate_hz,
                   1e-9 * double(log.imu.back().stamp_ns - log.imu.front().stamp_ns), log.commands.size(),
                   log.gaps.size(),
                   !log.label ? "unlabelled (hover throughout)"
                   : log.label->nominal ? "nominal"
                                        : "labelled");
      for (const auto& [k, v] : log.meta)
        if (k.rfind("reader_note_", 0) == 0) spdlog::warn("{}: {}", f, v);
      logs.push_back(std::move(log));
    }
    for (const auto& label : labels) {
      const std::string& name = label.first;
      if (std::none_of(logs.begin(), logs.end(), [&](const im::ImportedLog& g) { return g.file == name; })) {
        spdlog::warn("{}: a label for {}, which is not among the files", labels_path, name);
      }
    }
    if (std::filesystem::exists(out)) throw std::runtime_error(out + ": exists; a recording is never overwritten");
    try {
      im::write_recording(out, logs, command, rotorguard::recording::parse_encoding(encoding));
    } catch (...) {
      // What this run created, and only that: no half recording is left.
      std::error_code ec;
      for (const char* ext : {"", "-wal", "-shm", "-journal"}) std::filesystem::remove(out + ext, ec);
      throw;
    }
    spdlog::info("{}: {} flight(s)", out, logs.size());
    return 0;
  });
}
