#include "logs/dataflash.hpp"

#include <cmath>
#include <cstring>
#include <stdexcept>

#include <fmt/format.h>

namespace rotorguard::logs {
namespace {

constexpr std::uint8_t kHead1 = 0xa3, kHead2 = 0x95;
constexpr std::uint8_t kFmtType = 128;
constexpr std::size_t kFmtLength = 89;  // 3 + B B n(4) N(16) Z(64)
constexpr std::size_t kMaxProblems = 20;

template <typename T>
T get(const std::uint8_t* p) noexcept {
  T v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

// Bytes of one format character; 0 for an unknown one.
std::size_t char_size(char c) noexcept {
  switch (c) {
    case 'b': case 'B': case 'M': return 1;
    case 'h': case 'H': case 'c': case 'C': case 'g': return 2;
    case 'i': case 'I': case 'e': case 'E': case 'L': case 'f': case 'n': return 4;
    case 'q': case 'Q': case 'd': return 8;
    case 'N': return 16;
    case 'Z': case 'a': return 64;
    default: return 0;
  }
}

double half_to_double(std::uint16_t h) noexcept {
  const int sign = (h >> 15) & 1, exp = (h >> 10) & 0x1f, mant = h & 0x3ff;
  double v;
  if (exp == 0) {
    v = std::ldexp(double(mant), -24);
  } else if (exp == 31) {
    v = mant ? std::nan("") : INFINITY;
  } else {
    v = std::ldexp(double(mant | 0x400), exp - 25);
  }
  return sign ? -v : v;
}

double read(const std::uint8_t* p, char c) noexcept {
  switch (c) {
    case 'b': return get<std::int8_t>(p);
    case 'B': case 'M': return get<std::uint8_t>(p);
    case 'h': case 'a': return get<std::int16_t>(p);
    case 'H': return get<std::uint16_t>(p);
    case 'c': return get<std::int16_t>(p) * 0.01;
    case 'C': return get<std::uint16_t>(p) * 0.01;
    case 'i': return get<std::int32_t>(p);
    case 'I': return get<std::uint32_t>(p);
    case 'e': return get<std::int32_t>(p) * 0.01;
    case 'E': return get<std::uint32_t>(p) * 0.01;
    case 'L': return get<std::int32_t>(p) * 1e-7;
    case 'f': return get<float>(p);
    case 'd': return get<double>(p);
    case 'q': return static_cast<double>(get<std::int64_t>(p));
    case 'Q': return static_cast<double>(get<std::uint64_t>(p));
    case 'g': return half_to_double(get<std::uint16_t>(p));
    default: return 0.0;  // strings
  }
}

std::string cstr(const std::uint8_t* p, std::size_t n) {
  std::size_t k = 0;
  while (k < n && p[k] != 0) ++k;
  return std::string(reinterpret_cast<const char*>(p), k);
}

class Parser {
 public:
  Parser(const std::uint8_t* data, std::size_t size, std::string name) : d_(data), n_(size), file_(std::move(name)) {
    DfFormat fmt;  // FMT describes itself; defined before the first so that any writer's order works
    fmt.type = kFmtType;
    fmt.length = kFmtLength;
    fmt.name = "FMT";
    fmt.format = "BBnNZ";
    fmt.columns = {"Type", "Length", "Name", "Format", "Columns"};
    fmt.offsets = {0, 1, 2, 6, 22};
    types_[kFmtType] = fmt;
  }

  Dataflash run() {
    if (!is_dataflash(d_, n_)) {
      throw LogError(file_, 0, n_ < 3 ? fmt::format("not a DataFlash log: {} bytes", n_)
                                      : "not a DataFlash log: no message header (a3 95) at the start");
    }
    log_.size = n_;
    std::size_t pos = 0, skipping_from = 0;
    bool skipping = false;
    while (pos + 3 <= n_) {
      const auto it = d_[pos] == kHead1 && d_[pos + 1] == kHead2 ? types_.find(d_[pos + 2]) : types_.end();
      const bool header = it != types_.end();
      if (header && pos + it->second.length > n_) {
        if (skipping) end_skip(skipping_from, pos, skipping);
        // Logs are written in whole blocks: the last message is cut.
        tail_ = fmt::format("byte {}: the last {} bytes are a partial {} message ({} bytes), left out", pos, n_ - pos,
                            it->second.name, it->second.length);
        pos = n_;
        break;
      }
      // After bytes that were no message, a header counts only when another
      // message (or the end) follows it: A3 95 can occur inside a payload.
      const bool confirmed =
          header && (!skipping || pos + it->second.length + 2 > n_ ||
                     (d_[pos + it->second.length] == kHead1 && d_[pos + it->second.length + 1] == kHead2));
      if (!confirmed) {
        if (!skipping) {
          skipping = true;
          skipping_from = pos;
        }
        ++pos;
        continue;
      }
      if (skipping) end_skip(skipping_from, pos, skipping);
      const DfFormat& f = it->second;
      const std::uint8_t* body = d_ + pos + 3;
      if (f.type == kFmtType) {
        define(pos, body);
      } else {
        if (f.name == "FMTU") units(f, body);
        DfSeries& s = series_for(f);
        s.data.insert(s.data.end(), body, body + (f.length - 3));
        ++decoded_;
        if (f.name == "PARM") parameter(s);
        if (f.name == "MSG") text(s);
      }
      pos += f.length;
    }
    if (skipping) end_skip(skipping_from, pos < n_ ? pos : n_, skipping);
    if (pos < n_ && tail_.empty()) tail_ = fmt::format("byte {}: the last {} bytes are no whole message", pos, n_ - pos);
    if (!tail_.empty()) log_.problems.push_back(tail_);
    if (decoded_ == 0) throw LogError(file_, 0, "no DataFlash data message could be decoded");
    if (log_.skipped_bytes * 2 > n_) {
      throw LogError(file_, first_skip_, fmt::format("{} of {} bytes are no DataFlash messages: not a DataFlash log",
                                                     log_.skipped_bytes, n_));
    }
    if (problems_ > kMaxProblems) log_.problems.push_back(fmt::format("... {} problem(s) in all", problems_));
    // The series point at the formats kept by name.
    for (auto& [name, s] : log_.series) s.format = &log_.formats.at(name);
    return std::move(log_);
  }

 private:
  void problem(std::uint64_t offset, const std::string& what) {
    if (++problems_ <= kMaxProblems) log_.problems.push_back(fmt::format("byte {}: {}", offset, what));
  }

  void end_skip(std::size_t from, std::size_t to, bool& skipping) {
    skipping = false;
    log_.skipped_bytes += to - from;
    if (log_.skipped_bytes == to - from) first_skip_ = from;
    problem(from, fmt::format("{} bytes that are no message, skipped", to - from));
  }

  void define(std::size_t pos, const std::uint8_t* b) {
    DfFormat f;
    f.type = b[0];
    f.length = b[1];
    f.name = cstr(b + 2, 4);
    f.format = cstr(b + 6, 16);
    const std::string labels = cstr(b + 22, 64);
    std::size_t start = 0;
    while (start <= labels.size() && !labels.empty()) {
      const std::size_t comma = labels.find(',', start);
      f.columns.push_back(labels.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
      if (comma == std::string::npos) break;
      start = comma + 1;
    }
    if (f.type == kFmtType) return;  // FMT's own definition: already known
    std::size_t size = 3;
    for (char c : f.format) {
      const std::size_t k = char_size(c);
      if (k == 0) {
        problem(pos, fmt::format("FMT of {} (type {}): unknown format character '{}': its messages are skipped", f.name,
                                 f.type, c));
        return;
      }
      f.offsets.push_back(size - 3);
      size += k;
    }
    if (f.format.empty()) {
      problem(pos, fmt::format("FMT of '{}' (type {}) has no columns: its messages are skipped", f.name, f.type));
      return;
    }
    if (f.name.empty() || size != f.length || f.columns.size() != f.format.size()) {
      problem(pos, fmt::format("FMT of '{}' (type {}): format '{}' is {} bytes with {} columns, it says {} bytes and "
                               "{} columns: its messages are skipped",
                               f.name, f.type, f.format, size, f.format.size(), f.length, f.columns.size()));
      return;
    }
    if (const auto old = types_.find(f.type); old != types_.end() && old->second.name != f.name) {
      problem(pos, fmt::format("type {} defined again, as {} after {}", f.type, f.name, old->second.name));
    }
    if (const auto u = pending_units_.find(f.type); u != pending_units_.end()) {
      f.units = u->second.first;
      f.multipliers = u->second.second;
    }
    types_[f.type] = f;
    log_.formats[f.name] = f;
  }

  DfSeries& series_for(const DfFormat& f) {
    auto it = log_.series.find(f.name);
    if (it == log_.series.end() || it->second.format->length != f.length) {
      if (it != log_.series.end()) {
        problem(0, fmt::format("{} redefined with another length: its earlier messages are left out", f.name));
      }
      DfSeries s;
      log_.formats[f.name] = f;
      s.format = &types_.at(f.type);
      s.time_column = f.column("TimeUS");
      it = log_.series.insert_or_assign(f.name, std::move(s)).first;
    }
    return it->second;
  }

  void units(const DfFormat& f, const std::uint8_t* b) {
    const int type = f.column("FmtType"), u = f.column("UnitIds"), m = f.column("MultIds");
    if (type < 0 || u < 0 || m < 0) return;
    const auto t = static_cast<std::uint8_t>(read(b + f.offsets[std::size_t(type)], f.format[std::size_t(type)]));
    std::string units = cstr(b + f.offsets[std::size_t(u)], 16), mults = cstr(b + f.offsets[std::size_t(m)], 16);
    pending_units_[t] = {units, mults};
    if (auto it = types_.find(t); it != types_.end()) {
      it->second.units = units;
      it->second.multipliers = mults;
      log_.formats[it->second.name].units = units;
      log_.formats[it->second.name].multipliers = mults;
    }
  }

  void parameter(const DfSeries& s) {
    const int name = s.format->column("Name"), value = s.format->column("Value");
    if (name < 0 || value < 0) return;
    const std::size_t i = s.count() - 1;
    const std::string n = s.text(i, name);
    const double v = s.value(i, value);
    const auto it = log_.parameters.find(n);
    if (it == log_.parameters.end()) {
      log_.parameters[n] = v;
      last_[n] = v;
    } else if (last_[n] != v) {
      last_[n] = v;
      log_.parameter_changes.push_back({n, v, s.time_us(i)});
    }
  }

  void text(const DfSeries& s) {
    const int m = s.format->column("Message");
    if (m < 0) return;
    const std::size_t i = s.count() - 1;
    log_.messages.push_back({s.time_us(i), s.text(i, m)});
  }

  const std::uint8_t* d_;
  std::size_t n_;
  std::string file_;
  Dataflash log_;
  std::map<std::uint8_t, DfFormat> types_;
  std::map<std::uint8_t, std::pair<std::string, std::string>> pending_units_;
  std::map<std::string, double> last_;
  std::string tail_;
  std::size_t problems_ = 0, decoded_ = 0, first_skip_ = 0;
};

}  // namespace

int DfFormat::column(const std::string& label) const noexcept {
  for (std::size_t i = 0; i < columns.size(); ++i)
    if (columns[i] == label) return static_cast<int>(i);
  return -1;
}

double DfSeries::value(std::size_t i, int column) const noexcept {
  const std::size_t c = std::size_t(column);
  return read(data.data() + i * (format->length - 3) + format->offsets[c], format->format[c]);
}

double DfSeries::value(std::size_t i, const std::string& column) const {
  const int c = format->column(column);
  if (c < 0) throw std::out_of_range(fmt::format("{} has no column {}", format->name, column));
  return value(i, c);
}

double DfSeries::element(std::size_t i, int column, int k) const noexcept {
  const std::size_t c = std::size_t(column);
  return get<std::int16_t>(data.data() + i * (format->length - 3) + format->offsets[c] + 2 * std::size_t(k));
}

std::string DfSeries::text(std::size_t i, int column) const {
  const std::size_t c = std::size_t(column);
  return cstr(data.data() + i * (format->length - 3) + format->offsets[c], char_size(format->format[c]));
}

std::uint64_t DfSeries::time_us(std::size_t i) const noexcept {
  if (time_column < 0) return 0;
  return get<std::uint64_t>(data.data() + i * (format->length - 3) + format->offsets[std::size_t(time_column)]);
}

const DfSeries* Dataflash::find(const std::string& name) const noexcept {
  const auto it = series.find(name);
  return it == series.end() ? nullptr : &it->second;
}

std::optional<double> Dataflash::parameter(const std::string& name) const {
  const auto it = parameters.find(name);
  if (it == parameters.end()) return std::nullopt;
  return it->second;
}

bool is_dataflash(const std::uint8_t* data, std::size_t size) noexcept {
  return size >= 3 && data[0] == kHead1 && data[1] == kHead2;
}

Dataflash parse_dataflash(const std::uint8_t* data, std::size_t size, const std::string& name) {
  return Parser(data, size, name).run();
}

Dataflash read_dataflash(const std::string& path) {
  const std::vector<std::uint8_t> bytes = read_file(path);
  return parse_dataflash(bytes.data(), bytes.size(), path);
}

}  // namespace rotorguard::logs
