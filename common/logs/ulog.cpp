#include "logs/ulog.hpp"

#include <algorithm>
#include <cstring>
#include <fstream>
#include <functional>
#include <iterator>
#include <sstream>
#include <unordered_map>

#include <fmt/format.h>

namespace rotorguard::logs {
namespace {

constexpr std::uint8_t kMagic[7] = {0x55, 0x4c, 0x6f, 0x67, 0x01, 0x12, 0x35};
constexpr std::uint8_t kSync[8] = {0x2f, 0x73, 0x13, 0x20, 0x25, 0x0c, 0xbb, 0x12};
constexpr std::size_t kHeader = 16;
constexpr std::size_t kMaxProblems = 20;  // told one by one; the rest only counted
constexpr int kMaxNesting = 8;

template <typename T>
T get(const std::uint8_t* p) noexcept {
  T v;
  std::memcpy(&v, p, sizeof v);  // little-endian host (x86-64, arm64), unaligned
  return v;
}

std::size_t type_size(UlogType t) noexcept {
  switch (t) {
    case UlogType::kInt8:
    case UlogType::kUint8:
    case UlogType::kBool:
    case UlogType::kChar: return 1;
    case UlogType::kInt16:
    case UlogType::kUint16: return 2;
    case UlogType::kInt32:
    case UlogType::kUint32:
    case UlogType::kFloat: return 4;
    default: return 8;
  }
}

std::optional<UlogType> basic_type(const std::string& s) {
  static const std::unordered_map<std::string, UlogType> kTypes = {
      {"int8_t", UlogType::kInt8},     {"uint8_t", UlogType::kUint8},   {"int16_t", UlogType::kInt16},
      {"uint16_t", UlogType::kUint16}, {"int32_t", UlogType::kInt32},   {"uint32_t", UlogType::kUint32},
      {"int64_t", UlogType::kInt64},   {"uint64_t", UlogType::kUint64}, {"float", UlogType::kFloat},
      {"double", UlogType::kDouble},   {"bool", UlogType::kBool},       {"char", UlogType::kChar}};
  const auto it = kTypes.find(s);
  if (it == kTypes.end()) return std::nullopt;
  return it->second;
}

double read_value(const std::uint8_t* p, UlogType t) noexcept {
  switch (t) {
    case UlogType::kInt8: return get<std::int8_t>(p);
    case UlogType::kUint8: return get<std::uint8_t>(p);
    case UlogType::kInt16: return get<std::int16_t>(p);
    case UlogType::kUint16: return get<std::uint16_t>(p);
    case UlogType::kInt32: return get<std::int32_t>(p);
    case UlogType::kUint32: return get<std::uint32_t>(p);
    case UlogType::kInt64: return static_cast<double>(get<std::int64_t>(p));
    case UlogType::kUint64: return static_cast<double>(get<std::uint64_t>(p));
    case UlogType::kFloat: return get<float>(p);
    case UlogType::kDouble: return get<double>(p);
    case UlogType::kBool: return p[0] != 0 ? 1.0 : 0.0;
    case UlogType::kChar: return static_cast<unsigned char>(p[0]);
  }
  return 0.0;
}

// One "type[N] name" of a format string, unresolved.
struct RawField {
  std::string type;
  int count = 1;  // 1 without brackets
  bool array = false;
  std::string name;
};

struct RawFormat {
  std::string name;
  std::vector<RawField> fields;
  std::uint64_t offset = 0;
};

bool valid_name(const std::string& s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '/' ||
           c == '-';
  });
}

class Parser {
 public:
  Parser(const std::uint8_t* data, std::size_t size, std::string name) : d_(data), n_(size), file_(std::move(name)) {}

  Ulog run() {
    if (n_ < kHeader || !is_ulog(d_, n_)) {
      throw LogError(file_, 0, n_ < 7 ? fmt::format("not a ULog file: {} bytes, shorter than the magic", n_)
                                      : "not a ULog file: no ULog magic (55 4c 6f 67 01 12 35) at the start");
    }
    log_.version = d_[7];
    log_.start_us = get<std::uint64_t>(d_ + 8);
    log_.size = n_;
    if (log_.version > 1) problem(7, fmt::format("format version {}, newer than 1: read as version 1", log_.version));
    segments_.push_back(n_);
    std::size_t pos = kHeader;
    std::size_t segment = 0;
    bool first = true;
    while (pos < n_) {
      const std::size_t end = segments_[segment];
      if (pos + 3 > end || pos + 3 + get<std::uint16_t>(d_ + pos) > end) {
        // A message cut by the end of the file or of an appended segment.
        if (end == n_) {
          if (!definitions_done_) {
            throw LogError(file_, pos, fmt::format("the file ends inside its definitions section ({} bytes)", n_));
          }
          problem(pos, fmt::format("the file is cut short: the last {} bytes are a partial message, left out",
                                   n_ - pos));
          break;
        }
        pos = end;
        ++segment;
        continue;
      }
      const std::uint16_t size = get<std::uint16_t>(d_ + pos);
      const char type = static_cast<char>(d_[pos + 2]);
      const std::uint8_t* p = d_ + pos + 3;
      if (first && type == 'B') {
        flags(pos, p, size);
      }
      first = false;
      if (!known(type)) {
        if (!(type >= 'A' && type <= 'Z') && !(type >= 'a' && type <= 'z')) {
          if (!definitions_done_) throw LogError(file_, pos, fmt::format("corrupt definitions: message type 0x{:02x}",
                                                                         static_cast<unsigned>(d_[pos + 2])));
          pos = resync(pos, fmt::format("message type 0x{:02x}", static_cast<unsigned>(d_[pos + 2])));
          continue;
        }
        ++unknown_types_;  // a type of a later version: skipped by its size, as the format requires
      } else {
        message(pos, type, p, size);
      }
      pos += 3 + std::size_t(size);
    }
    finish();
    return std::move(log_);
  }

 private:
  static bool known(char t) { return std::strchr("BFIMPQARDLCSO", t) != nullptr && t != '\0'; }

  void problem(std::uint64_t offset, const std::string& what) {
    ++problems_;
    if (log_.problems.size() < kMaxProblems) log_.problems.push_back(fmt::format("byte {}: {}", offset, what));
  }

  [[noreturn]] void refuse(std::uint64_t offset, const std::string& what) const { throw LogError(file_, offset, what); }

  // After corrupt bytes: on at the next sync marker, or the end.
  std::size_t resync(std::size_t pos, const std::string& why) {
    const std::uint8_t* from = d_ + pos + 1;
    const std::uint8_t* at = std::search(from, d_ + n_, std::begin(kSync), std::end(kSync));
    if (at == d_ + n_) {
      problem(pos, fmt::format("corrupt data ({}) and no sync marker after it: the last {} bytes left out", why,
                               n_ - pos));
      return n_;
    }
    const std::size_t next = std::size_t(at - d_) + sizeof kSync;
    problem(pos, fmt::format("corrupt data ({}): {} bytes skipped to the next sync marker", why, next - pos));
    return next;
  }

  void flags(std::size_t pos, const std::uint8_t* p, std::uint16_t size) {
    if (size < 40) refuse(pos, fmt::format("flag bits message of {} bytes, shorter than 40", size));
    const std::uint8_t* incompat = p + 8;
    if ((incompat[0] & ~0x01u) != 0 || std::any_of(incompat + 1, incompat + 8, [](std::uint8_t b) { return b != 0; })) {
      refuse(pos + 3 + 8, "incompatible flag bits this reader does not know: the file needs a newer reader");
    }
    if (incompat[0] & 0x01u) {
      std::vector<std::size_t> offsets;
      for (int i = 0; i < 3; ++i) {
        const std::uint64_t off = get<std::uint64_t>(p + 16 + 8 * i);
        if (off == 0) break;
        if (off < kHeader || off > n_) {
          problem(pos, fmt::format("appended data offset {} outside the file ({} bytes): ignored", off, n_));
          continue;
        }
        offsets.push_back(std::size_t(off));
      }
      std::sort(offsets.begin(), offsets.end());
      offsets.push_back(n_);
      segments_ = offsets;
    }
  }

  std::string key_value(std::size_t pos, const std::uint8_t* p, std::size_t size, std::string& key,
                        std::string& type) {
    if (size < 1 || std::size_t(p[0]) + 1 > size) refuse(pos, "info or parameter message with a key past its end");
    const std::string k(reinterpret_cast<const char*>(p + 1), p[0]);
    const std::size_t space = k.find(' ');
    if (space == std::string::npos) refuse(pos, fmt::format("key '{}' has no type", k));
    type = k.substr(0, space);
    key = k.substr(space + 1);
    return std::string(reinterpret_cast<const char*>(p + 1 + p[0]), size - 1 - p[0]);
  }

  // A typed value as text (char[N] as its characters, numbers as numbers).
  std::string value_text(std::size_t pos, const std::string& type, const std::string& raw) {
    const std::size_t bracket = type.find('[');
    const std::string base = type.substr(0, bracket);
    const auto t = basic_type(base);
    if (!t) return raw;
    if (*t == UlogType::kChar) return raw.substr(0, raw.find('\0'));
    const std::size_t sz = type_size(*t);
    if (raw.size() < sz) {
      problem(pos, fmt::format("{} value of {} bytes", type, raw.size()));
      return {};
    }
    std::string out;
    for (std::size_t i = 0; i + sz <= raw.size(); i += sz) {
      const double v = read_value(reinterpret_cast<const std::uint8_t*>(raw.data() + i), *t);
      if (!out.empty()) out += ',';
      out += *t == UlogType::kFloat || *t == UlogType::kDouble ? fmt::format("{:g}", v) : fmt::format("{:.0f}", v);
    }
    return out;
  }

  void message(std::size_t pos, char type, const std::uint8_t* p, std::uint16_t size) {
    switch (type) {
      case 'B': break;  // read first; elsewhere ignored
      case 'F': format(pos, p, size); break;
      case 'I': {
        std::string key, t;
        const std::string raw = key_value(pos, p, size, key, t);
        log_.info[key] = value_text(pos, t, raw);
        break;
      }
      case 'M': {
        if (size < 1) refuse(pos, "multi info message without its continued flag");
        std::string key, t;
        const std::string raw = key_value(pos, p + 1, size - 1u, key, t);
        std::string& v = log_.info[key];
        v += (p[0] != 0 || v.empty()) ? value_text(pos, t, raw) : "\n" + value_text(pos, t, raw);
        break;
      }
      case 'P': parameter(pos, p, size); break;
      case 'Q': break;  // default values: not kept
      case 'A': subscribe(pos, p, size); break;
      case 'R':
        if (size >= 2) ids_.erase(get<std::uint16_t>(p));
        break;
      case 'D': data(pos, p, size); break;
      case 'L':
      case 'C': {
        definitions_done_ = true;
        const std::size_t head = type == 'L' ? 9 : 11;
        if (size < head) {
          problem(pos, "logged string shorter than its header");
          break;
        }
        UlogString s;
        s.level = p[0] >= '0' && p[0] <= '7' ? p[0] - '0' : std::min<int>(p[0], 7);
        s.timestamp_us = get<std::uint64_t>(p + head - 8);
        s.text.assign(reinterpret_cast<const char*>(p + head), size - head);
        log_.strings.push_back(std::move(s));
        break;
      }
      case 'S': break;
      case 'O': {
        UlogDropout o;
        o.duration_ms = size >= 2 ? get<std::uint16_t>(p) : 0;
        o.timestamp_us = newest_us_;
        o.offset = pos;
        log_.dropouts.push_back(o);
        break;
      }
      default: break;
    }
  }

  void format(std::size_t pos, const std::uint8_t* p, std::uint16_t size) {
    const std::string s(reinterpret_cast<const char*>(p), size);
    const std::size_t colon = s.find(':');
    if (colon == std::string::npos || !valid_name(s.substr(0, colon))) {
      refuse(pos, fmt::format("format definition without a valid 'name:': '{}'", s.substr(0, 60)));
    }
    RawFormat f;
    f.name = s.substr(0, colon);
    f.offset = pos;
    std::stringstream fields(s.substr(colon + 1));
    std::string item;
    while (std::getline(fields, item, ';')) {
      if (item.empty()) continue;
      const std::size_t space = item.find(' ');
      if (space == std::string::npos) refuse(pos, fmt::format("format {}: field '{}' has no name", f.name, item));
      RawField r;
      r.type = item.substr(0, space);
      r.name = item.substr(space + 1);
      const std::size_t bracket = r.type.find('[');
      if (bracket != std::string::npos) {
        const std::size_t close = r.type.find(']', bracket);
        const std::string n = close == std::string::npos ? "" : r.type.substr(bracket + 1, close - bracket - 1);
        if (n.empty() || n.size() > 5 || !std::all_of(n.begin(), n.end(), [](char c) { return c >= '0' && c <= '9'; }) ||
            close + 1 != r.type.size()) {
          refuse(pos, fmt::format("format {}: field '{}' has a bad array size", f.name, item));
        }
        r.count = std::stoi(n);
        r.array = true;
        r.type = r.type.substr(0, bracket);
      }
      if (!valid_name(r.type) || r.name.empty()) refuse(pos, fmt::format("format {}: bad field '{}'", f.name, item));
      f.fields.push_back(std::move(r));
    }
    raw_[f.name] = std::move(f);
  }

  // Flattens format `name` into out at byte `base`; returns its size.
  std::size_t flatten(const std::string& name, const std::string& prefix, std::size_t base,
                      std::vector<UlogField>& out, int depth, std::uint64_t at) {
    if (depth > kMaxNesting) refuse(at, fmt::format("format {}: nested more than {} deep (a cycle?)", name, kMaxNesting));
    const auto it = raw_.find(name);
    if (it == raw_.end()) refuse(at, fmt::format("format {} is used but never defined", name));
    std::size_t off = 0;
    for (const RawField& r : it->second.fields) {
      const bool padding = r.name.rfind("_padding", 0) == 0;
      for (int i = 0; i < r.count; ++i) {
        // Empty nested formats in arrays of arrays add no bytes but cost time.
        if (++flatten_steps_ > 65536) refuse(at, fmt::format("format {} has more than 65536 fields", name));
        const std::string field = prefix + r.name + (r.array ? fmt::format("[{}]", i) : "");
        if (const auto t = basic_type(r.type)) {
          if (!padding) out.push_back({field, *t, base + off});
          off += type_size(*t);
        } else {
          std::vector<UlogField> ignore;
          off += flatten(r.type, field + ".", base + off, padding ? ignore : out, depth + 1, at);
        }
        if (off > 65535) refuse(at, fmt::format("format {} is larger than a message can be", name));
      }
    }
    return off;
  }

  const UlogFormat* resolve(const std::string& name, std::uint64_t at) {
    if (auto it = log_.formats.find(name); it != log_.formats.end()) return &it->second;
    const auto raw = raw_.find(name);
    if (raw == raw_.end()) return nullptr;
    UlogFormat f;
    f.name = name;
    flatten_steps_ = 0;
    f.size = flatten(name, "", 0, f.fields, 0, raw->second.offset);
    // Trailing top-level padding is not logged.
    for (auto r = raw->second.fields.rbegin(); r != raw->second.fields.rend(); ++r) {
      const auto t = basic_type(r->type);
      if (r->name.rfind("_padding", 0) != 0 || !t) break;
      f.tail_padding += type_size(*t) * std::size_t(r->count);
    }
    return &log_.formats.emplace(name, std::move(f)).first->second;
  }

  void parameter(std::size_t pos, const std::uint8_t* p, std::uint16_t size) {
    std::string key, t;
    const std::string raw = key_value(pos, p, size, key, t);
    double v = 0.0;
    if (t == "int32_t" && raw.size() >= 4) {
      v = get<std::int32_t>(reinterpret_cast<const std::uint8_t*>(raw.data()));
    } else if (t == "float" && raw.size() >= 4) {
      v = get<float>(reinterpret_cast<const std::uint8_t*>(raw.data()));
    } else {
      problem(pos, fmt::format("parameter {} of type {} ({} bytes): left out", key, t, raw.size()));
      return;
    }
    if (!definitions_done_) {
      log_.parameters[key] = v;
    } else {
      log_.parameter_changes.push_back({key, v, newest_us_});
    }
  }

  void subscribe(std::size_t pos, const std::uint8_t* p, std::uint16_t size) {
    definitions_done_ = true;
    if (size < 4) {
      problem(pos, "subscription message shorter than 4 bytes");
      return;
    }
    const int multi = p[0];
    const std::uint16_t id = get<std::uint16_t>(p + 1);
    const std::string name(reinterpret_cast<const char*>(p + 3), size - 3u);
    const UlogFormat* f = resolve(name, pos);
    if (!f) {
      problem(pos, fmt::format("subscription to {} (id {}), a format never defined: its data left out", name, id));
      return;
    }
    const int ts = f->field("timestamp");
    if (ts < 0 || f->fields[std::size_t(ts)].type != UlogType::kUint64) {
      problem(pos, fmt::format("format {} has no uint64_t timestamp: its data left out", name));
      return;
    }
    if (f->size == 0) {
      problem(pos, fmt::format("format {} is empty: its data left out", name));
      return;
    }
    // (name, instance) once: a repeat subscription continues the topic.
    std::size_t index = log_.topics.size();
    for (std::size_t i = 0; i < log_.topics.size(); ++i) {
      if (log_.topics[i].name == name && log_.topics[i].multi_id == multi) index = i;
    }
    if (index == log_.topics.size()) {
      UlogTopic t;
      t.name = name;
      t.multi_id = multi;
      t.format = f;
      t.timestamp_field = std::size_t(ts);
      log_.topics.push_back(std::move(t));
    }
    if (ids_.count(id) != 0 && ids_[id] != index) {
      problem(pos, fmt::format("message id {} subscribed again, now to {}", id, name));
    }
    ids_[id] = index;
  }

  void data(std::size_t pos, const std::uint8_t* p, std::uint16_t size) {
    definitions_done_ = true;
    if (size < 2) {
      problem(pos, "data message shorter than its id");
      return;
    }
    const std::uint16_t id = get<std::uint16_t>(p);
    const auto it = ids_.find(id);
    if (it == ids_.end()) {
      if (unsubscribed_++ == 0) problem(pos, fmt::format("data of message id {}, which nothing subscribed: left out", id));
      return;
    }
    UlogTopic& t = log_.topics[it->second];
    const std::size_t n = size - 2u;
    const std::size_t full = t.format->size;
    if (n > full || n + t.format->tail_padding < full) {
      if (bad_sizes_++ == 0) {
        problem(pos, fmt::format("{} sample of {} bytes, its format has {}: left out", t.name, n, full));
      }
      return;
    }
    const std::size_t at = t.data.size();
    t.data.resize(at + full, 0);
    std::memcpy(t.data.data() + at, p + 2, n);
    const std::uint64_t ts = t.timestamp_us(t.count() - 1);
    if (ts > newest_us_) newest_us_ = ts;
  }

  void finish() {
    if (unknown_types_ > 0) problems_info(fmt::format("{} message(s) of unknown types skipped", unknown_types_));
    if (unsubscribed_ > 1) problems_info(fmt::format("{} data message(s) of unsubscribed ids in all", unsubscribed_));
    if (bad_sizes_ > 1) problems_info(fmt::format("{} data message(s) of a wrong size in all", bad_sizes_));
    if (problems_ > log_.problems.size()) {
      log_.problems.push_back(fmt::format("... {} problem(s) in all", problems_));
    }
  }
  void problems_info(const std::string& s) { log_.problems.push_back(s); }

  const std::uint8_t* d_;
  std::size_t n_;
  std::string file_;
  Ulog log_;
  std::map<std::string, RawFormat> raw_;
  std::map<std::uint16_t, std::size_t> ids_;
  std::vector<std::size_t> segments_;
  std::size_t flatten_steps_ = 0;
  bool definitions_done_ = false;
  std::uint64_t newest_us_ = 0;
  std::size_t problems_ = 0, unknown_types_ = 0, unsubscribed_ = 0, bad_sizes_ = 0;
};

}  // namespace

LogError::LogError(const std::string& file, std::uint64_t offset, const std::string& reason)
    : std::runtime_error(fmt::format("{}: byte {}: {}", file, offset, reason)), offset_(offset) {}

int UlogFormat::field(const std::string& n) const noexcept {
  for (std::size_t i = 0; i < fields.size(); ++i)
    if (fields[i].name == n) return static_cast<int>(i);
  return -1;
}

double UlogTopic::value(std::size_t i, const UlogField& f) const noexcept {
  return read_value(data.data() + i * format->size + f.offset, f.type);
}

double UlogTopic::value(std::size_t i, const std::string& field) const {
  const int k = format->field(field);
  if (k < 0) throw std::out_of_range(fmt::format("topic {} has no field {}", name, field));
  return value(i, format->fields[std::size_t(k)]);
}

std::uint64_t UlogTopic::timestamp_us(std::size_t i) const noexcept {
  return get<std::uint64_t>(data.data() + i * format->size + format->fields[timestamp_field].offset);
}

const UlogTopic* Ulog::topic(const std::string& name, int multi_id) const noexcept {
  for (const UlogTopic& t : topics)
    if (t.name == name && t.multi_id == multi_id) return &t;
  return nullptr;
}

std::optional<double> Ulog::parameter(const std::string& name) const {
  const auto it = parameters.find(name);
  if (it == parameters.end()) return std::nullopt;
  return it->second;
}

bool is_ulog(const std::uint8_t* data, std::size_t size) noexcept {
  return size >= sizeof kMagic && std::equal(std::begin(kMagic), std::end(kMagic), data);
}

Ulog parse_ulog(const std::uint8_t* data, std::size_t size, const std::string& name) {
  return Parser(data, size, name).run();
}

std::vector<std::uint8_t> read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot open");
  return std::vector<std::uint8_t>((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

Ulog read_ulog(const std::string& path) {
  const std::vector<std::uint8_t> bytes = read_file(path);
  return parse_ulog(bytes.data(), bytes.size(), path);
}

}  // namespace rotorguard::logs
