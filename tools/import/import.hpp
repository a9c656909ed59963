// rotorguard-import's core: flight logs rotorguard did not write (PX4 ULog,
// ArduPilot DataFlash, CSV) as flights of a recording in the project's own
// schema (common/recording), so that rotorguard-eval, rotorguard-train and
// rotorguard-export read them as they read a campaign's.
//
// Per log, one flight:
//  - IMU: PX4 sensor_combined (gyro_rad, accelerometer_m_s2), ArduPilot IMU
//    of one instance (GyrX..AccZ) or its batch sampler's ISBH/ISBD, or the
//    CSV's mapped columns; body FRD, SI.
//    Both autopilots log FRD; a CSV in FLU is converted (y, z negated).
//  - Motor commands: PX4 actuator_outputs, ArduPilot RCOU C1..C4: PWM
//    1000-2000 us as 0-1; PX4 actuator_motors control[0..3] as they are (0-1). Both autopilots number a quad-X's motors as
//    rotorguard does (1 front right, 2 rear left, 3 front left, 4 rear right).
//  - Events: the flight phase from PX4's vehicle_land_detected (landed) or
//    ArduPilot's EV (LAND_COMPLETE, NOT_LANDED), arming from PX4's
//    vehicle_status (arming_state) or EV (ARMED, DISARMED), and the logged
//    messages (ULog's logged strings, DataFlash MSG): the flight phase is
//    what the arm gate of rotorguard-eval and rotorguard-replay reads.
//  - Gaps: PX4 dropouts, and any step of the IMU longer than 2.5 of its
//    median periods, as gaps rows ("log dropout" / "log gap").
//  - Meta: firmware, hardware, airframe, the IMU's parameters and its median
//    rate, what the reader survived.
//  - Labels (labels.yaml, by file name): condition, rotor, severity and onset
//    in the log's own clock [s], or nominal; each IMU sample gets its ground
//    truth. Without a label the flight is nominal until told otherwise:
//    imported flights are labelled (import refuses none), and the meta says
//    "labelled: no".
//  - A ULog rotorguard-export wrote: its rotorguard_truth (each sample's
//    ground truth with every rotor's state, and the flight's label from it
//    unless labels.yaml has one; a ULog exported before the rotors' states
//    were: each rotor's from the label)
//    and rotorguard_detection (the detections) come back as they were.
//  - Rates as logged; --resample HZ puts the IMU on a uniform grid (linear
//    interpolation between the logged samples, none across a gap) and says so.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "recording/streams.hpp"
#include "config/print_schema.hpp"

namespace rotorguard::import {

struct ImuRow {
  std::uint64_t stamp_ns = 0;
  std::array<double, 3> gyro{}, force{};
};

struct CommandRow {
  std::uint64_t stamp_ns = 0;
  std::array<double, 4> u{};
};

struct GapRow {
  std::uint64_t before_ns = 0, after_ns = 0;  // the stamps either side
  std::string why;
};

struct Label {
  bool nominal = true;
  int condition = 0;  // 1 stabilize .. 5 failure (labels.hpp order)
  int rotor = 0;      // 1..4
  double severity = 0.0;
  double onset_s = 0.0;  // in the log's clock
};

// A rotorguard ULog's (rotorguard-export --format ulog) per-sample ground
// truth and recorded detections.
struct TruthRow {
  std::uint64_t stamp_ns = 0;
  int condition = 0, rotor = 0;  // 0 hover .. 5 failure; 0-4
  double severity = 0.0;
  // Every rotor's own state when the log has it (a ULog rotorguard-export
  // wrote since it exports them); else from the label.
  bool per_rotor = false;
  std::array<int, 4> conditions{};
  std::array<double, 4> effectiveness{1.0, 1.0, 1.0, 1.0};
};
struct DetectionRow {
  std::uint64_t stamp_ns = 0, seq = 0, latency_ns = 0;
  int condition = 0, rotor = 0, state = 1, alarm_condition = 0, alarm_rotor = 0, classes = 21;
  float margin = 0.0f;
  std::array<float, 21> probabilities{};
};

// A log's own events, for the recording's events table: its flight phase
// (spawned with detail landed or airborne: where the log starts; took_off,
// landed), arming (armed, disarmed) and the autopilot's logged messages
// (message, detail "[level] text").
struct EventRow {
  std::uint64_t stamp_ns = 0;
  std::string kind, detail;
};

struct ImportedLog {
  std::string file, format;  // format: ulog, dataflash, csv
  std::vector<ImuRow> imu;
  std::vector<CommandRow> commands;
  std::vector<GapRow> gaps;
  std::map<std::string, std::string> meta;
  double median_rate_hz = 0.0;
  std::optional<Label> label;
  std::vector<TruthRow> truth;           // rotorguard_truth: one per IMU sample, over `label`
  std::vector<DetectionRow> detections;  // rotorguard_detection
  std::vector<EventRow> events;          // in time order
};

struct CsvMap {
  std::string time = "time";
  std::string time_unit = "s";  // s, ms, us, ns
  std::array<std::string, 3> gyro{"gyro_x", "gyro_y", "gyro_z"};
  std::array<std::string, 3> accel{"accel_x", "accel_y", "accel_z"};
  std::array<std::string, 4> motors{};  // empty: none
  std::string frame = "frd";            // frd or flu
  double motor_min = 1000, motor_max = 2000;
};

ImportedLog from_ulog(const std::string& path);
// batch: the IMU from the batch sampler's ISBH/ISBD (high rate, in bursts)
// instead of the IMU messages.
ImportedLog from_dataflash(const std::string& path, int imu_instance = 0, bool batch = false);
ImportedLog from_csv(const std::string& path, const CsvMap& map);

// "KEY=COLUMN,..." (time, time_unit, gyro_x..z, accel_x..z, motor_1..4, frame,
// motor_min, motor_max) onto the defaults; throws std::runtime_error naming
// the bad item.
CsvMap parse_csv_map(const std::string& spec);

// labels.yaml: {FILE_NAME: nominal | {condition: failure, rotor: 1,
// severity: 1.0, onset: 34.216}}; throws config::ConfigError "file:line: key: what".
// One log's label in a labels file, and the file as --print-schema names it.
config::Schema label_schema();
config::FileSchema labels_file_schema();
std::map<std::string, Label> load_labels(const std::string& path);

// Puts the IMU on a uniform grid at rate_hz from its first sample; returns
// how many samples were made by interpolation.
std::size_t resample(ImportedLog& log, double rate_hz);

// Writes the logs as flights 1..N of a new recording (refuses an existing file).
void write_recording(const std::string& out, const std::vector<ImportedLog>& logs, const std::string& command,
                     recording::Encoding encoding = recording::Encoding::kCompact);

// The median period of the IMU stamps [Hz]; 0 with fewer than two samples.
double median_rate(const std::vector<ImuRow>& imu);

}  // namespace rotorguard::import
