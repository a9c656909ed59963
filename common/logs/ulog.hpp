// A reader of PX4's ULog files (.ulg, PX4's "ULog file format", version 1
// and the later additions it signals by flag bits: appended data, default
// parameters, multi-part info).
//
// Written here rather than taken from a library: Debian 12 packages none
// (pyulog is Python and not in Debian; PX4's own C++ ulog_cpp is not
// packaged), and the importer needs byte offsets in every refusal and
// bounded memory on hostile input, which this reader owns.
//
// What it keeps: the header's start time, info ('I', 'M') as text, the
// parameters ('P' initial values and later changes), every subscribed topic's
// samples (its fields flattened: "gyro_rad[0]", "current.lat"), logged
// strings ('L', 'C'), dropouts ('O'). What it refuses (LogError, naming the
// byte offset and why): a file that is not a ULog, a definitions section it
// cannot read, incompatible flag bits it does not know. What it survives and
// reports in Ulog::problems: a file cut short inside its data (crash dumps
// end mid-message; the whole messages before the cut are kept), data that is
// implausible (resynchronised at the next sync marker), data of a message id
// nobody subscribed, and unknown message types (skipped by their size, as the
// format requires).
#pragma once

#include <cstddef>
#include <cstdint>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace rotorguard::logs {

// A refusal: "FILE: byte OFFSET: reason".
class LogError : public std::runtime_error {
 public:
  LogError(const std::string& file, std::uint64_t offset, const std::string& reason);
  std::uint64_t offset() const noexcept { return offset_; }

 private:
  std::uint64_t offset_;
};

// A whole file's bytes; throws std::runtime_error "PATH: cannot open".
std::vector<std::uint8_t> read_file(const std::string& path);

enum class UlogType : std::uint8_t { kInt8, kUint8, kInt16, kUint16, kInt32, kUint32, kInt64, kUint64, kFloat, kDouble, kBool, kChar };

// One basic value of a flattened format: "accelerometer_m_s2[2]" at byte 36.
struct UlogField {
  std::string name;
  UlogType type = UlogType::kUint8;
  std::size_t offset = 0;
};

struct UlogFormat {
  std::string name;
  std::vector<UlogField> fields;  // flattened, padding left out
  std::size_t size = 0;           // bytes, padding included
  std::size_t tail_padding = 0;   // trailing top-level padding, which PX4 does not log
  // Index into fields of a name, or -1.
  int field(const std::string& name) const noexcept;
};

// One subscription (topic, instance) and its samples.
struct UlogTopic {
  std::string name;
  int multi_id = 0;
  const UlogFormat* format = nullptr;
  std::vector<std::uint8_t> data;  // count() records of format->size bytes (missing tail padding zeroed)
  std::size_t timestamp_field = 0;
  std::size_t count() const noexcept { return format && format->size ? data.size() / format->size : 0; }
  // Sample i's value of a field (as double; chars as their code).
  double value(std::size_t i, const UlogField& f) const noexcept;
  double value(std::size_t i, const std::string& field) const;  // throws std::out_of_range on an unknown name
  std::uint64_t timestamp_us(std::size_t i) const noexcept;
};

struct UlogParameterChange {
  std::string name;
  double value = 0.0;
  std::uint64_t timestamp_us = 0;  // the newest data timestamp before it (0 before any data)
};

struct UlogString {
  int level = 6;  // syslog level, 0 emergency .. 7 debug
  std::uint64_t timestamp_us = 0;
  std::string text;
};

struct UlogDropout {
  std::uint64_t timestamp_us = 0;  // the newest data timestamp before it
  std::uint32_t duration_ms = 0;
  std::uint64_t offset = 0;
};

struct Ulog {
  int version = 0;
  std::uint64_t start_us = 0;  // when logging started [us since boot]
  std::map<std::string, std::string> info;         // 'I' and joined 'M' values as text
  std::map<std::string, double> parameters;        // initial values
  std::vector<UlogParameterChange> parameter_changes;
  std::map<std::string, UlogFormat> formats;
  std::vector<UlogTopic> topics;
  std::vector<UlogString> strings;
  std::vector<UlogDropout> dropouts;
  std::vector<std::string> problems;  // "byte N: what": survived, not fatal
  std::uint64_t size = 0;             // bytes read

  // The topic (name, instance), or nullptr.
  const UlogTopic* topic(const std::string& name, int multi_id = 0) const noexcept;
  std::optional<double> parameter(const std::string& name) const;
};

// Reads a whole file; throws LogError (a refusal) or std::runtime_error (unreadable).
Ulog read_ulog(const std::string& path);
// The same on bytes in memory; name is what errors call the file.
Ulog parse_ulog(const std::uint8_t* data, std::size_t size, const std::string& name);

// True when the bytes start with ULog's magic.
bool is_ulog(const std::uint8_t* data, std::size_t size) noexcept;

}  // namespace rotorguard::logs
