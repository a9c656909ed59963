// Internals of rotorguard_export_core shared by its sources: where each column's
// value comes from, and the output file that only appears when complete.
#pragma once

#include <cstdint>
#include <cstdio>
#include <string>
#include <string_view>
#include <vector>

#include "export/exporter.hpp"

namespace rotorguard::exporter::detail {

// What a column shows of the joined row (exporter.cpp's Row).
enum class Source : std::uint8_t {
  kFlight, kSeq, kStampNs, kTime,
  kImu,            // index: 0..2 gyro x/y/z, 3..5 accel x/y/z
  kState,          // index: StateIndex
  kStateStamp, kPhase,
  kCommand,        // index: 0..3 = u1..u4
  kCommandStamp,
  kCondition, kRotor, kSeverity, kLabel,
  kWindSpeed, kWindDirection, kTurbulence, kPayload, kGains, kOutcome,
};

// The values kept of a state row: the recorded columns in the order the state
// query selects them, then the derived ones.
enum StateIndex : int {
  kPosN, kPosE, kPosD, kVelN, kVelE, kVelD, kQw, kQx, kQy, kQz, kRateP, kRateQ, kRateR,
  kRotor1, kRotor2, kRotor3, kRotor4, kBatteryVoltage, kBatteryCurrent, kWindN, kWindE, kWindD,
  kRecordedStateValues,
  kPhi = kRecordedStateValues, kTheta, kPsi, kBodyU, kBodyV, kBodyW, kSpeed, kAltitude,
  kStateValues
};

struct ColumnDef {
  Column column;
  Source source;
  int index = 0;
};

std::vector<ColumnDef> column_defs(Schema s);

inline constexpr const char* kPhases[] = {"landed", "airborne", "crashed", "finished"};
inline constexpr const char* kOutcomes[] = {"unknown", "crashed", "finished"};

// The output: written to path + ".tmp" through a large buffer, renamed to path by
// commit(); destroyed without commit() it removes the .tmp.
class OutputFile {
 public:
  explicit OutputFile(std::string path);
  ~OutputFile();
  OutputFile(const OutputFile&) = delete;
  OutputFile& operator=(const OutputFile&) = delete;

  std::string& buffer() noexcept { return buf_; }
  // Writes the buffer out once it is large; call after each row.
  void maybe_flush() {
    if (buf_.size() >= kFlushAt) flush();
  }
  void commit();

 private:
  static constexpr std::size_t kFlushAt = 1 << 20;
  void flush();
  [[noreturn]] void fail(const std::string& what);

  std::string path_, tmp_;
  std::FILE* file_ = nullptr;
  std::string buf_;
};

// Appends v's shortest round-trip text (to_chars) to out.
void append_number(std::string& out, double v);
void append_integer(std::string& out, std::int64_t v);
void append_csv_field(std::string& out, std::string_view s);
void append_arff_quoted(std::string& out, std::string_view s);

}  // namespace rotorguard::exporter::detail
