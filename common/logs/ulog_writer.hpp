// A writer of PX4's ULog files (version 1, no incompatible flags): the header,
// the flag bits, formats, info, parameters, subscriptions, then data in the
// order it is given (PX4 writes it in time order; so should the caller).
// The counterpart of ulog.hpp's reader, for rotorguard-export --format ulog:
// PX4's own tools (Flight Review, PlotJuggler, pyulog) open what it writes.
#pragma once

#include <cstdint>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

namespace rotorguard::logs {

class UlogWriter {
 public:
  // Opens `path` for writing (std::runtime_error "PATH: cannot write") and
  // writes the header (start_us: when logging started, us since boot) and the
  // flag bits.
  UlogWriter(const std::string& path, std::uint64_t start_us);
  // "name:type field;type[n] field;..." as PX4's message definitions flatten to.
  void format(const std::string& definition);
  void info(const std::string& type_and_key, const std::string& value);  // e.g. "char[10] sys_name"
  void parameter(const std::string& name, std::int32_t value);
  void parameter(const std::string& name, float value);
  // Subscribes message id `id` to format `name` (instance multi_id); returns id.
  std::uint16_t subscribe(const std::string& name, std::uint8_t multi_id = 0);
  // One sample of subscription `id`: its fields packed in the format's order,
  // the first a uint64_t timestamp [us].
  void data(std::uint16_t id, const std::vector<std::uint8_t>& payload);
  void log(std::uint8_t level, std::uint64_t timestamp_us, const std::string& text);
  // Flushes and closes; throws std::runtime_error if the bytes did not reach the file.
  void close();
  std::uint64_t bytes() const noexcept { return bytes_; }

  // Appends v's bytes (little-endian, as on every platform rotorguard builds for).
  template <typename T>
  static void put(std::vector<std::uint8_t>& b, T v) {
    std::uint8_t x[sizeof v];
    std::memcpy(x, &v, sizeof v);
    b.insert(b.end(), x, x + sizeof v);
  }

 private:
  void message(char type, const std::vector<std::uint8_t>& payload);
  std::string path_;
  std::ofstream out_;
  std::uint64_t bytes_ = 0;
  std::uint16_t next_id_ = 0;
};

}  // namespace rotorguard::logs
