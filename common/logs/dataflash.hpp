// A reader of ArduPilot's DataFlash logs (.bin, as AP_Logger writes them to
// an SD card or a companion computer).
//
// Written here for the same reasons as the ULog reader (logs/ulog.hpp):
// Debian packages no C++ reader (pymavlink's DFReader is Python and not in
// Debian 12), and the importer needs byte offsets in every refusal and
// bounded work on hostile input.
//
// A DataFlash log has no header: every message is A3 95 <type> <body>, its
// length that of its type's FMT message, which may come anywhere before the
// first message of the type. Message ids differ between builds and layouts
// between versions, so everything is looked up by the file's own FMT names
// and column labels. What it refuses (LogError, with the byte offset): a file
// that does not start with a DataFlash message, one in which nothing could be
// decoded or most bytes are no messages. What it survives and reports in
// problems: the partial message every log ends with (logs are written in
// whole blocks), bytes that are no message (skipped to the next header that is
// followed by another), FMT messages that contradict themselves.
#pragma once

#include <cstddef>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "logs/ulog.hpp"  // LogError

namespace rotorguard::logs {

struct DfFormat {
  std::uint8_t type = 0;
  std::size_t length = 0;  // bytes, the 3 header bytes included
  std::string name;        // "IMU", "RCOU", "PARM"
  std::string format;      // one character per column ("QBffffffIIfBBHH")
  std::vector<std::string> columns;
  std::vector<std::size_t> offsets;  // of each column in the body
  std::string units, multipliers;    // FMTU's unit and multiplier ids per column, where logged
  // Index of a column, or -1.
  int column(const std::string& label) const noexcept;
};

// The messages of one type, in file order.
struct DfSeries {
  const DfFormat* format = nullptr;
  std::vector<std::uint8_t> data;  // count() bodies of length - 3 bytes
  std::size_t count() const noexcept { return format && format->length > 3 ? data.size() / (format->length - 3) : 0; }
  // A numeric column's value, with its format character's scale (c, C, e, E:
  // x0.01; L: x1e-7); 0 for a string column. Arrays (a): element 0.
  double value(std::size_t i, int column) const noexcept;
  double value(std::size_t i, const std::string& column) const;  // throws std::out_of_range on an unknown label
  // Element k (0-31) of an int16[32] array column (a).
  double element(std::size_t i, int column, int k) const noexcept;
  // A string column (n, N, Z) up to its first NUL.
  std::string text(std::size_t i, int column) const;
  // TimeUS of message i, or 0 where the type has none.
  std::uint64_t time_us(std::size_t i) const noexcept;
  int time_column = -1;
};

struct DfParameterChange {
  std::string name;
  double value = 0.0;
  std::uint64_t time_us = 0;
};

struct DfText {
  std::uint64_t time_us = 0;
  std::string text;
};

struct Dataflash {
  std::map<std::string, DfFormat> formats;  // by name
  std::map<std::string, DfSeries> series;   // by name: the types that have messages
  std::map<std::string, double> parameters;          // each parameter's first logged value
  std::vector<DfParameterChange> parameter_changes;  // later values that differ from the one before
  std::vector<DfText> messages;                      // MSG
  std::vector<std::string> problems;                 // "byte N: what": survived, not fatal
  std::uint64_t size = 0, skipped_bytes = 0;

  const DfSeries* find(const std::string& name) const noexcept;
  std::optional<double> parameter(const std::string& name) const;
};

Dataflash read_dataflash(const std::string& path);
Dataflash parse_dataflash(const std::uint8_t* data, std::size_t size, const std::string& name);
// True when the bytes start with a DataFlash message header (A3 95).
bool is_dataflash(const std::uint8_t* data, std::size_t size) noexcept;

}  // namespace rotorguard::logs
