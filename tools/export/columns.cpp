// The two column sets: names, ARFF types, units, meanings and where each value
// comes from. The one place that defines them; --help is generated from here.
#include <algorithm>
#include <stdexcept>

#include "labels/labels.hpp"
#include "dynamics/rotor_fault.hpp"
#include "export/detail.hpp"

namespace rotorguard::exporter {
namespace {

using detail::ColumnDef;
using detail::Source;
namespace d = detail;

ColumnDef num(std::string name, std::string unit, std::string meaning, Source src, int index = 0) {
  return {{std::move(name), ColumnType::kNumeric, {}, std::move(unit), std::move(meaning)}, src, index};
}

ColumnDef nominal(std::string name, std::vector<std::string> values, std::string meaning, Source src) {
  return {{std::move(name), ColumnType::kNominal, std::move(values), "", std::move(meaning)}, src, 0};
}

template <std::size_t N>
std::vector<std::string> strings(const char* const (&values)[N]) {
  return {values, values + N};
}

std::vector<std::string> condition_names() {
  std::vector<std::string> v;
  for (int c = 0; c <= static_cast<int>(dynamics::FaultCondition::kFailure); ++c) {
    v.emplace_back(dynamics::condition_name(static_cast<dynamics::FaultCondition>(c)));
  }
  return v;
}

// Marks the columns taken from the latest state (describe_columns() explains).
const char* const kState = " (latest state)";

std::vector<ColumnDef> paper() {
  const std::string st = kState;
  return {
      num("flight", "", "vehicle id (flights.flight)", Source::kFlight),
      num("time", "s", "IMU sample time, imu.stamp_ns / 1e9", Source::kTime),
      num("wind_speed", "m/s", "steady wind setting in force: flights.wind_speed, replaced by a "
                               "wind_changes row from the first control step starting at or after its `at` "
                               "(as the plant applies it)", Source::kWindSpeed),
      num("wind_angle", "rad", "direction the wind blows from, clockwise from north, of that setting",
          Source::kWindDirection),
      num("battery_voltage", "V", "pack voltage under load" + st, Source::kState, d::kBatteryVoltage),
      num("battery_current", "A", "pack current" + st, Source::kState, d::kBatteryCurrent),
      num("position_x", "m", "north, NED (state.position_n)" + st, Source::kState, d::kPosN),
      num("position_y", "m", "east, NED (state.position_e)" + st, Source::kState, d::kPosE),
      num("position_z", "m", "down, NED (state.position_d; the ground is 0, airborne < 0)" + st, Source::kState,
          d::kPosD),
      num("phi", "rad", "roll, ZYX Euler angle of the body FRD -> world NED attitude, (-pi, pi]" + st,
          Source::kState, d::kPhi),
      num("theta", "rad", "pitch, ZYX Euler, [-pi/2, pi/2], nose up > 0" + st, Source::kState, d::kTheta),
      num("psi", "rad", "yaw, ZYX Euler, (-pi, pi], clockwise from north seen from above" + st, Source::kState,
          d::kPsi),
      num("orientation_w", "", "scalar part qw of the attitude quaternion (w, x, y, z)" + st, Source::kState, d::kQw),
      num("u", "m/s", "velocity along body x (forward): R^T v_NED, R the attitude's rotation" + st, Source::kState,
          d::kBodyU),
      num("v", "m/s", "velocity along body y (right)" + st, Source::kState, d::kBodyV),
      num("w", "m/s", "velocity along body z (down)" + st, Source::kState, d::kBodyW),
      num("p", "rad/s", "gyro, body x (imu.gyro_x)", Source::kImu, 0),
      num("q", "rad/s", "gyro, body y (imu.gyro_y)", Source::kImu, 1),
      num("r", "rad/s", "gyro, body z (imu.gyro_z)", Source::kImu, 2),
      num("linear_acceleration_x", "m/s^2", "accelerometer specific force (a - g), body x (imu.accel_x)",
          Source::kImu, 3),
      num("linear_acceleration_y", "m/s^2", "specific force, body y (imu.accel_y)", Source::kImu, 4),
      num("linear_acceleration_z", "m/s^2", "specific force, body z (imu.accel_z); -9.81 at rest", Source::kImu, 5),
      num("speed", "m/s", "norm of the NED velocity" + st, Source::kState, d::kSpeed),
      num("payload", "kg", "flights.payload", Source::kPayload),
      num("altitude", "m", "-position_d: height above the ground (z = 0)" + st, Source::kState, d::kAltitude),
      nominal("rotors_condition", all_labels(), "the sample's ground-truth label (ground_truth, same flight and seq): "
                                                "one of the 21 labels below", Source::kLabel),
  };
}

std::vector<ColumnDef> full() {
  const std::string st = kState;
  std::vector<ColumnDef> c = {
      num("flight", "", "vehicle id (flights.flight)", Source::kFlight),
      num("seq", "", "imu.seq, the vehicle's IMU sample counter", Source::kSeq),
      num("stamp_ns", "ns", "imu.stamp_ns, simulation time", Source::kStampNs),
      num("time", "s", "stamp_ns / 1e9", Source::kTime),
      num("gyro_x", "rad/s", "angular rate, body FRD", Source::kImu, 0),
      num("gyro_y", "rad/s", "", Source::kImu, 1),
      num("gyro_z", "rad/s", "", Source::kImu, 2),
      num("accel_x", "m/s^2", "specific force (a - g), body FRD; accel_z -9.81 at rest", Source::kImu, 3),
      num("accel_y", "m/s^2", "", Source::kImu, 4),
      num("accel_z", "m/s^2", "", Source::kImu, 5),
      num("state_stamp_ns", "ns", "stamp of the latest state of the flight with stamp_ns <= the sample's; the "
                                  "state columns below are that row's", Source::kStateStamp),
  };
  const char* state_names[] = {"position_n", "position_e", "position_d", "velocity_n", "velocity_e", "velocity_d",
                               "qw", "qx", "qy", "qz", "rate_p", "rate_q", "rate_r",
                               "rotor_speed_1", "rotor_speed_2", "rotor_speed_3", "rotor_speed_4"};
  const char* state_units[] = {"m", "m", "m", "m/s", "m/s", "m/s", "", "", "", "", "rad/s", "rad/s", "rad/s",
                               "rad/s", "rad/s", "rad/s", "rad/s"};
  for (int i = 0; i <= d::kRotor4; ++i) {
    std::string meaning;
    if (i == d::kPosN) meaning = "position, NED" + st;
    if (i == d::kVelN) meaning = "velocity, NED" + st;
    if (i == d::kQw) meaning = "attitude quaternion w, x, y, z, body FRD -> world NED" + st;
    if (i == d::kRateP) meaning = "angular velocity, body FRD (state p, q, r)" + st;
    if (i == d::kRotor1) meaning = "rotor speeds, PX4 quad-X order" + st;
    c.push_back(num(state_names[i], state_units[i], meaning, Source::kState, i));
  }
  c.push_back(nominal("phase", strings(d::kPhases), "flight phase" + st, Source::kPhase));
  c.push_back(num("battery_voltage", "V", "pack voltage under load" + st, Source::kState, d::kBatteryVoltage));
  c.push_back(num("battery_current", "A", "pack current" + st, Source::kState, d::kBatteryCurrent));
  c.push_back(num("wind_n", "m/s", "air velocity at the vehicle (steady + turbulence + gusts), NED" + st,
                  Source::kState, d::kWindN));
  c.push_back(num("wind_e", "m/s", "", Source::kState, d::kWindE));
  c.push_back(num("wind_d", "m/s", "", Source::kState, d::kWindD));
  c.push_back(num("command_stamp_ns", "ns", "stamp of the latest motor_command with stamp_ns <= the sample's; "
                                            "missing before the first", Source::kCommandStamp));
  for (int i = 0; i < 4; ++i) {
    c.push_back(num("u" + std::to_string(i + 1), "", i == 0 ? "normalised motor commands 0..1, rotors 1..4" : "",
                    Source::kCommand, i));
  }
  c.push_back(nominal("condition", condition_names(), "ground_truth.condition of the sample", Source::kCondition));
  c.push_back(num("rotor", "", "ground_truth.rotor: 1..4, 0 for hover", Source::kRotor));
  c.push_back(num("severity", "", "ground_truth.severity, 0..1 (meaning per condition)", Source::kSeverity));
  c.push_back(nominal("label", all_labels(), "the 21-label name, as the paper's rotors_condition", Source::kLabel));
  c.push_back(num("wind_speed", "m/s", "steady wind setting in force (flights, then wind_changes from the step at or "
                  "after their `at`)",
                  Source::kWindSpeed));
  c.push_back(num("wind_direction", "rad", "blowing from, clockwise from north, of that setting",
                  Source::kWindDirection));
  c.push_back(num("turbulence_w20", "m/s", "Dryden intensity (wind at 20 ft) of that setting; 0 = none",
                  Source::kTurbulence));
  c.push_back(num("payload", "kg", "flights.payload", Source::kPayload));
  c.push_back({{"gains", ColumnType::kString, {}, "",
                "name of the gain set switched to (gain_switches), from the step the controller "
                "switched at (the first state at or after `at`); missing before the first switch"},
               Source::kGains, 0});
  c.push_back(nominal("outcome", strings(d::kOutcomes), "flights.outcome: how the flight ended", Source::kOutcome));
  return c;
}

// Appends text wrapped at 100 columns: it starts at column `col`, continuation
// lines are indented by `indent`.
void append_wrapped(std::string& out, const std::string& text, std::size_t col, std::size_t indent) {
  constexpr std::size_t kWidth = 100;
  bool first = true;
  for (std::size_t i = 0; i < text.size();) {
    const std::size_t end = std::min(text.find(' ', i), text.size());
    const std::size_t len = end - i;
    if (!first && col + 1 + len > kWidth) {
      out += "\n" + std::string(indent, ' ');
      col = indent;
    } else if (!first) {
      out += ' ';
      ++col;
    }
    out.append(text, i, len);
    col += len;
    first = false;
    i = end + 1;
  }
  out += '\n';
}

}  // namespace

Format parse_format(const std::string& name) {
  if (name == "csv") return Format::kCsv;
  if (name == "arff") return Format::kArff;
  throw std::invalid_argument("unknown format '" + name + "' (csv, arff)");
}

Schema parse_schema(const std::string& name) {
  if (name == "paper") return Schema::kPaper;
  if (name == "full") return Schema::kFull;
  throw std::invalid_argument("unknown schema '" + name + "' (paper, full)");
}

const char* schema_name(Schema s) noexcept { return s == Schema::kPaper ? "paper" : "full"; }

const std::vector<std::string>& all_labels() { return labels::label_names(); }

std::vector<ColumnDef> detail::column_defs(Schema s) { return s == Schema::kPaper ? paper() : full(); }

std::vector<Column> columns(Schema s) {
  std::vector<Column> out;
  for (ColumnDef& d : detail::column_defs(s)) out.push_back(std::move(d.column));
  return out;
}

std::vector<std::string> column_names(Schema s) {
  std::vector<std::string> out;
  for (const Column& c : columns(s)) out.push_back(c.name);
  return out;
}

std::string describe_columns() {
  std::string out;
  append_wrapped(out,
                 "Columns (one row per IMU sample, ordered by flight then seq; SI units, angles in radians; world "
                 "frame NED, body frame FRD; [unit] after the name). \"(latest state)\": from the latest state row "
                 "of the flight with stamp_ns <= the sample's (states come at the control rate, e.g. 250 Hz, IMU "
                 "samples at e.g. 500 Hz); missing before the flight's first state. Missing values: an empty CSV "
                 "field, ? in ARFF.",
                 0, 0);
  constexpr std::size_t kName = 32;
  for (Schema s : {Schema::kPaper, Schema::kFull}) {
    const std::vector<Column> cols = columns(s);
    out += s == Schema::kPaper
               ? "\n--schema paper (" + std::to_string(cols.size()) + " columns, the paper's dataset, docs/architecture.md):\n"
               : "\n--schema full (" + std::to_string(cols.size()) + " columns, everything recorded, for our tools):\n";
    for (const Column& c : cols) {
      std::string name = "  " + (c.unit.empty() ? c.name : c.name + " [" + c.unit + "]");
      if (!c.meaning.empty()) name += name.size() < kName ? std::string(kName - name.size(), ' ') : " ";
      out += name;
      append_wrapped(out, c.meaning, name.size(), kName);
    }
  }
  out += "\n";
  std::string labels = "Labels (rotors_condition, label):";
  for (std::size_t i = 0; i < all_labels().size(); ++i) labels += (i ? ", " : " ") + all_labels()[i];
  append_wrapped(out, labels + ".", 0, 2);
  return out;
}

}  // namespace rotorguard::exporter
