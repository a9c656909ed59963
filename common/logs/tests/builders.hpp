// Builders of the flight logs other systems write, byte by byte as their
// specifications lay them out: PX4's ULog and ArduPilot's DataFlash. For the
// readers' tests (common/logs) and the importer's (tools/import).
#pragma once

#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "logs/ulog_writer.hpp"

namespace rotorguard::logs::testing {

// Writes a ULog as PX4 does: header, flag bits, definitions, data.
class UlogBuilder {
 public:
  explicit UlogBuilder(std::uint64_t start_us = 1'000'000) {
    const std::uint8_t magic[8] = {0x55, 0x4c, 0x6f, 0x67, 0x01, 0x12, 0x35, 0x01};
    bytes_.assign(magic, magic + 8);
    put(start_us);
    std::vector<std::uint8_t> flags(40, 0);
    message('B', flags);
  }
  void format(const std::string& f) { message('F', text(f)); }
  void info(const std::string& key, const std::string& value) {
    std::vector<std::uint8_t> p{static_cast<std::uint8_t>(key.size())};
    append(p, key);
    append(p, value);
    message('I', p);
  }
  void parameter_int(const std::string& name, std::int32_t v) { param("int32_t " + name, &v, 4); }
  void parameter_float(const std::string& name, float v) { param("float " + name, &v, 4); }
  void subscribe(std::uint8_t multi, std::uint16_t id, const std::string& name) {
    std::vector<std::uint8_t> p{multi};
    put(p, id);
    append(p, name);
    message('A', p);
  }
  void data(std::uint16_t id, const std::vector<std::uint8_t>& payload) {
    std::vector<std::uint8_t> p;
    put(p, id);
    p.insert(p.end(), payload.begin(), payload.end());
    message('D', p);
  }
  void log(char level, std::uint64_t t, const std::string& s) {
    std::vector<std::uint8_t> p{static_cast<std::uint8_t>(level)};
    put(p, t);
    append(p, s);
    message('L', p);
  }
  void dropout(std::uint16_t ms) {
    std::vector<std::uint8_t> p;
    put(p, ms);
    message('O', p);
  }
  void sync() { message('S', {0x2f, 0x73, 0x13, 0x20, 0x25, 0x0c, 0xbb, 0x12}); }
  void raw(const std::vector<std::uint8_t>& b) { bytes_.insert(bytes_.end(), b.begin(), b.end()); }
  void message(char type, const std::vector<std::uint8_t>& payload) {
    put(static_cast<std::uint16_t>(payload.size()));
    bytes_.push_back(static_cast<std::uint8_t>(type));
    bytes_.insert(bytes_.end(), payload.begin(), payload.end());
  }
  const std::vector<std::uint8_t>& bytes() const { return bytes_; }

  template <typename T>
  static void put(std::vector<std::uint8_t>& b, T v) {
    UlogWriter::put(b, v);
  }

 private:
  template <typename T>
  void put(T v) {
    put(bytes_, v);
  }
  static std::vector<std::uint8_t> text(const std::string& s) { return {s.begin(), s.end()}; }
  static void append(std::vector<std::uint8_t>& b, const std::string& s) { b.insert(b.end(), s.begin(), s.end()); }
  void param(const std::string& key, const void* v, std::size_t n) {
    std::vector<std::uint8_t> p{static_cast<std::uint8_t>(key.size())};
    append(p, key);
    const auto* c = static_cast<const std::uint8_t*>(v);
    p.insert(p.end(), c, c + n);
    message('P', p);
  }
  std::vector<std::uint8_t> bytes_;
};

// Writes a DataFlash log as AP_Logger does: FMT messages, then messages.
class DfBuilder {
 public:
  // FMT's own definition first, as AP_Logger writes it.
  DfBuilder() { fmt(128, 89, "FMT", "BBnNZ", "Type,Length,Name,Format,Columns"); }
  void fmt(std::uint8_t type, std::uint8_t length, const std::string& name, const std::string& format,
           const std::string& columns) {
    std::vector<std::uint8_t> b{type, length};
    fixed(b, name, 4);
    fixed(b, format, 16);
    fixed(b, columns, 64);
    message(128, b);
  }
  void message(std::uint8_t type, const std::vector<std::uint8_t>& body) {
    bytes.push_back(0xa3);
    bytes.push_back(0x95);
    bytes.push_back(type);
    bytes.insert(bytes.end(), body.begin(), body.end());
  }
  template <typename T>
  static void put(std::vector<std::uint8_t>& b, T v) {
    std::uint8_t x[sizeof v];
    std::memcpy(x, &v, sizeof v);
    b.insert(b.end(), x, x + sizeof v);
  }
  static void fixed(std::vector<std::uint8_t>& b, const std::string& s, std::size_t n) {
    for (std::size_t i = 0; i < n; ++i) b.push_back(i < s.size() ? static_cast<std::uint8_t>(s[i]) : 0);
  }
  std::vector<std::uint8_t> bytes;
};

}  // namespace rotorguard::logs::testing
