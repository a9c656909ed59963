// Schema validation for rotorguard's YAML files; see schema.hpp for the contract.
//
// Validation works in place on the tree yaml-cpp parsed, because yaml-cpp keeps
// source marks (lines) only on parsed nodes: YAML::Clone() resets them. Keeping the
// parsed nodes lets Document::error_at() report the right line after validation.
// Defaults are deep-copied into fresh nodes (no mark, so errors at them carry the
// line of the map they were filled into, or no line).
#include "config/schema.hpp"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <climits>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <optional>
#include <sstream>
#include <utility>

namespace rotorguard::config {

namespace fs = std::filesystem;

namespace {

std::string format_message(const std::string& file, int line, const std::string& key,
                           const std::string& what) {
  std::string msg = file;
  if (line > 0) msg += ":" + std::to_string(line);
  msg += ": ";
  if (!key.empty()) msg += key + ": ";
  return msg + what;
}

std::string join(const std::vector<std::string>& items, const char* sep = ", ") {
  std::string out;
  for (std::size_t i = 0; i < items.size(); ++i) {
    if (i > 0) out += sep;
    out += items[i];
  }
  return out;
}

std::string fmt_number(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

std::string fmt_integer(long long v) {
  if (v == LLONG_MIN) return "-inf";
  if (v == LLONG_MAX) return "inf";
  return std::to_string(v);
}

std::string with_unit(const std::string& text, const std::string& unit) {
  return (unit.empty() || unit == "1") ? text : text + " " + unit;
}

std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      const bool same = std::tolower(static_cast<unsigned char>(a[i - 1])) ==
                        std::tolower(static_cast<unsigned char>(b[j - 1]));
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (same ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

// The choice a typo most likely meant, if any is close enough: a few edits, scaled
// with the length so that short keys do not match everything.
std::optional<std::string> closest(const std::string& word, const std::vector<std::string>& choices) {
  const std::size_t limit = word.size() <= 3 ? 1 : word.size() <= 6 ? 2 : 3;
  std::optional<std::string> best;
  std::size_t best_distance = limit + 1;
  for (const auto& c : choices) {
    std::size_t d = edit_distance(word, c);
    const bool prefix = word.size() >= 3 && (c.rfind(word, 0) == 0 || word.rfind(c, 0) == 0);
    if (prefix) d = std::min<std::size_t>(d, 1);
    if (d < best_distance && d < word.size()) {  // replacing every letter is no typo
      best_distance = d;
      best = c;
    }
  }
  return best;
}

// What a node is, for "expected X, got Y".
std::string describe_got(const YAML::Node& n) {
  switch (n.Type()) {
    case YAML::NodeType::Null:
    case YAML::NodeType::Undefined:
      return "null (no value)";
    case YAML::NodeType::Sequence:
      return "a list";
    case YAML::NodeType::Map:
      return "a map";
    case YAML::NodeType::Scalar:
      break;
  }
  if (n.Tag() == "!") return "the quoted string '" + n.Scalar() + "'";
  return "'" + n.Scalar() + "'";
}

// 1-based line of a parsed node; 0 for a node built in code (no mark).
int line_of(const YAML::Node& n) {
  const YAML::Mark m = n.Mark();
  return m.is_null() ? 0 : m.line + 1;
}

std::string child_key(const std::string& prefix, const std::string& key) {
  return prefix.empty() ? key : prefix + "." + key;
}

std::string index_key(const std::string& prefix, std::size_t i) {
  return prefix + "[" + std::to_string(i) + "]";
}

// A deep copy made of fresh nodes, so that a default filled into two documents (or
// twice into one) never aliases the schema's node or each other.
YAML::Node deep_copy(const YAML::Node& n) {
  switch (n.Type()) {
    case YAML::NodeType::Scalar:
      return YAML::Node(n.Scalar());
    case YAML::NodeType::Sequence: {
      YAML::Node out(YAML::NodeType::Sequence);
      for (const auto& e : n) out.push_back(deep_copy(e));
      return out;
    }
    case YAML::NodeType::Map: {
      YAML::Node out(YAML::NodeType::Map);
      for (auto it = n.begin(); it != n.end(); ++it) out[deep_copy(it->first)] = deep_copy(it->second);
      return out;
    }
    default:
      return YAML::Node(YAML::NodeType::Null);
  }
}

bool is_plain_scalar(const YAML::Node& n) { return n.IsScalar() && n.Tag() != "!"; }

// A whole-string conversion: "1.5" is a double, "1.5x" is not. YAML 1.2's .inf/.nan
// spellings are accepted so that they can be rejected with a clear message.
std::optional<double> parse_double(const std::string& s) {
  static const std::map<std::string, double> special = {
      {".inf", HUGE_VAL},  {".Inf", HUGE_VAL},   {".INF", HUGE_VAL},  {"+.inf", HUGE_VAL},
      {"+.Inf", HUGE_VAL}, {"+.INF", HUGE_VAL},  {"-.inf", -HUGE_VAL}, {"-.Inf", -HUGE_VAL},
      {"-.INF", -HUGE_VAL}, {".nan", NAN},       {".NaN", NAN},       {".NAN", NAN}};
  if (auto it = special.find(s); it != special.end()) return it->second;
  if (s.empty() || std::isspace(static_cast<unsigned char>(s[0]))) return std::nullopt;
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(s.c_str(), &end);
  if (end != s.c_str() + s.size()) return std::nullopt;
  return v;  // ERANGE overflow gives +-HUGE_VAL, which the range check rejects
}

std::optional<long long> parse_integer(const std::string& s, bool& overflow) {
  overflow = false;
  if (s.empty() || std::isspace(static_cast<unsigned char>(s[0]))) return std::nullopt;
  char* end = nullptr;
  errno = 0;
  const long long v = std::strtoll(s.c_str(), &end, 10);
  if (end != s.c_str() + s.size()) return std::nullopt;
  overflow = errno == ERANGE;
  return v;
}

}  // namespace

// ---------------------------------------------------------------------------------
ConfigError::ConfigError(std::string file, int line, std::string key, const std::string& what)
    : std::runtime_error(format_message(file, line, key, what)),
      file_(std::move(file)),
      line_(line),
      key_(std::move(key)),
      reason_(what) {}

struct Schema::Impl {
  struct Field {
    std::string key;
    Schema schema;
    bool required = false;
    std::optional<YAML::Node> default_value;
  };

  Kind kind = Kind::kAny;
  std::string doc;
  std::string unit;                                   // kNumber, kVector
  double min = -kInf, max = kInf;                     // kNumber, kVector elements
  long long imin = LLONG_MIN, imax = LLONG_MAX;       // kInteger
  std::vector<std::string> choices;                   // kEnum
  std::size_t length = 0;                             // kVector
  bool must_exist = false;                            // kPath
  std::size_t min_size = 0;                           // kList
  std::size_t max_size = std::numeric_limits<std::size_t>::max();
  std::vector<Schema> element;                        // kList: exactly one
  std::vector<Field> fields;                          // kMap, in declaration order

  // "a number in [0.01, 100] kg": what a valid value looks like, for messages.
  std::string expected() const {
    switch (kind) {
      case Kind::kBool: return "true or false";
      case Kind::kInteger: return "an integer in " + int_range();
      case Kind::kNumber: return with_unit("a number in " + range(), unit);
      case Kind::kString: return "a string";
      case Kind::kEnum: return "one of [" + join(choices) + "]";
      case Kind::kVector:
        return with_unit("a list of " + std::to_string(length) + " numbers in " + range(), unit);
      case Kind::kPath: return must_exist ? "a path to an existing file" : "a path";
      case Kind::kMap: return "a map";
      case Kind::kList: return "a list";
      case Kind::kAny: return "any value";
    }
    return "?";
  }
  std::string range() const { return "[" + fmt_number(min) + ", " + fmt_number(max) + "]"; }
  std::string int_range() const { return "[" + fmt_integer(imin) + ", " + fmt_integer(imax) + "]"; }
  std::vector<std::string> keys() const {
    std::vector<std::string> out;
    for (const auto& f : fields) out.push_back(f.key);
    return out;
  }
};

// Walks a node and its schema together, failing at the first violation. Works in
// place: fills defaults and rewrites Path values in the node it is given.
class Validator {
 public:
  Validator(std::string file, bool resolve_paths)
      : file_(std::move(file)), resolve_paths_(resolve_paths) {
    base_dir_ = fs::path(file_).parent_path();
    if (base_dir_.empty()) base_dir_ = ".";
  }

  // line: where this node is introduced (a map value's key line, a list element's own
  // line); 0 if unknown.
  void check(YAML::Node node, const Schema& schema, const std::string& key, int line) {
    const Schema::Impl& s = *schema.impl_;
    switch (s.kind) {
      case Kind::kBool: return check_bool(node, s, key, line);
      case Kind::kInteger: return check_integer(node, s, key, line);
      case Kind::kNumber: return check_number(node, s, key, line);
      case Kind::kString: return check_scalar(node, s, key, line);
      case Kind::kEnum: return check_enum(node, s, key, line);
      case Kind::kVector: return check_vector(node, s, key, line);
      case Kind::kPath: return check_path(node, s, key, line);
      case Kind::kMap: return check_map(node, s, key, line);
      case Kind::kList: return check_list(node, s, key, line);
      case Kind::kAny: return;
    }
  }

 private:
  [[noreturn]] void fail(int line, const std::string& key, const std::string& what) const {
    throw ConfigError(file_, line, key, what);
  }
  [[noreturn]] void wrong_type(const YAML::Node& node, const Schema::Impl& s, const std::string& key,
                               int line) const {
    fail(line, key, "expected " + s.expected() + ", got " + describe_got(node));
  }

  void check_bool(const YAML::Node& node, const Schema::Impl& s, const std::string& key, int line) {
    static const std::vector<std::string> spellings = {"true", "false", "True", "False", "TRUE", "FALSE"};
    if (!is_plain_scalar(node) ||
        std::find(spellings.begin(), spellings.end(), node.Scalar()) == spellings.end()) {
      wrong_type(node, s, key, line);
    }
  }

  void check_integer(const YAML::Node& node, const Schema::Impl& s, const std::string& key, int line) {
    bool overflow = false;
    const auto v = is_plain_scalar(node) ? parse_integer(node.Scalar(), overflow) : std::nullopt;
    if (!v) wrong_type(node, s, key, line);
    if (overflow || *v < s.imin || *v > s.imax) {
      fail(line, key, node.Scalar() + " is out of range " + s.int_range());
    }
  }

  void check_number(const YAML::Node& node, const Schema::Impl& s, const std::string& key, int line) {
    const auto v = is_plain_scalar(node) ? parse_double(node.Scalar()) : std::nullopt;
    if (!v) wrong_type(node, s, key, line);
    if (std::isnan(*v)) fail(line, key, "NaN is not allowed, expected " + s.expected());
    // An infinite value passes only where the range is open on that side.
    if (*v < s.min || *v > s.max) {
      fail(line, key, with_unit(node.Scalar() + " is out of range " + s.range(), s.unit));
    }
  }

  void check_scalar(const YAML::Node& node, const Schema::Impl& s, const std::string& key, int line) {
    if (!node.IsScalar()) wrong_type(node, s, key, line);
  }

  void check_enum(const YAML::Node& node, const Schema::Impl& s, const std::string& key, int line) {
    if (!node.IsScalar()) wrong_type(node, s, key, line);
    if (std::find(s.choices.begin(), s.choices.end(), node.Scalar()) != s.choices.end()) return;
    std::string what = "expected " + s.expected() + ", got " + describe_got(node);
    if (auto guess = closest(node.Scalar(), s.choices)) what += " (did you mean '" + *guess + "'?)";
    fail(line, key, what);
  }

  void check_vector(const YAML::Node& node, const Schema::Impl& s, const std::string& key, int line) {
    if (!node.IsSequence()) wrong_type(node, s, key, line);
    if (node.size() != s.length) {
      fail(line, key, "expected " + s.expected() + ", got a list of " + std::to_string(node.size()));
    }
    Schema::Impl element = s;
    element.kind = Kind::kNumber;
    for (std::size_t i = 0; i < node.size(); ++i) {
      const YAML::Node e = node[i];
      check_number(e, element, index_key(key, i), line_or(e, line));
    }
  }

  void check_path(YAML::Node node, const Schema::Impl& s, const std::string& key, int line) {
    if (!node.IsScalar() || node.Scalar().empty()) wrong_type(node, s, key, line);
    if (!resolve_paths_) return;
    const fs::path given = node.Scalar();
    const fs::path resolved =
        given.is_absolute() ? given.lexically_normal() : fs::absolute(base_dir_ / given).lexically_normal();
    std::error_code ec;
    if (s.must_exist && !fs::exists(resolved, ec)) {
      fail(line, key,
           "file '" + given.string() + "' does not exist (resolved relative to the YAML file: '" +
               resolved.string() + "')");
    }
    node = resolved.string();
  }

  void check_list(YAML::Node node, const Schema::Impl& s, const std::string& key, int line) {
    if (node.IsNull()) node = YAML::Node(YAML::NodeType::Sequence);  // "key:" with no value
    if (!node.IsSequence()) wrong_type(node, s, key, line);
    const std::size_t n = node.size();
    if (n < s.min_size || n > s.max_size) fail(line, key, size_message(s, n));
    for (std::size_t i = 0; i < n; ++i) {
      YAML::Node e = node[i];
      check(e, s.element.front(), index_key(key, i), line_or(e, line));
    }
  }

  static std::string size_message(const Schema::Impl& s, std::size_t n) {
    const bool unbounded = s.max_size == std::numeric_limits<std::size_t>::max();
    std::string want;
    std::size_t last = s.max_size;  // decides "entry" or "entries"
    if (s.min_size == s.max_size) want = "exactly " + std::to_string(s.min_size);
    else if (unbounded) want = "at least " + std::to_string(last = s.min_size);
    else if (s.min_size == 0) want = "at most " + std::to_string(s.max_size);
    else want = "between " + std::to_string(s.min_size) + " and " + std::to_string(s.max_size);
    return "expected a list of " + want + (last == 1 ? " entry" : " entries") + ", got " + std::to_string(n);
  }

  void check_map(YAML::Node node, const Schema::Impl& s, const std::string& key, int line) {
    if (node.IsNull()) node = YAML::Node(YAML::NodeType::Map);  // "key:" or an empty file
    if (!node.IsMap()) wrong_type(node, s, key, line);
    const std::map<std::string, int> present = check_keys(node, s, key, line);
    for (const auto& field : s.fields) {
      const std::string path = child_key(key, field.key);
      if (auto it = present.find(field.key); it != present.end()) {
        check(node[field.key], field.schema, path, it->second);
      } else if (field.required) {
        fail(line, path, "missing required key (expected " + field.schema.impl_->expected() + ")");
      } else if (field.default_value) {
        YAML::Node value = deep_copy(*field.default_value);
        check(value, field.schema, path, line);
        node[field.key] = value;
      }
    }
  }

  // Rejects unknown and duplicate keys; returns each key's line.
  std::map<std::string, int> check_keys(const YAML::Node& node, const Schema::Impl& s,
                                        const std::string& key, int line) const {
    std::map<std::string, int> present;
    for (auto it = node.begin(); it != node.end(); ++it) {
      const int key_line = line_or(it->first, line);
      if (!it->first.IsScalar()) fail(key_line, key, "a map key must be a string, got " + describe_got(it->first));
      const std::string& name = it->first.Scalar();
      const std::string path = child_key(key, name);
      const auto known = std::find_if(s.fields.begin(), s.fields.end(),
                                      [&](const auto& f) { return f.key == name; });
      if (known == s.fields.end()) fail(key_line, path, unknown_key_message(name, s));
      if (auto dup = present.find(name); dup != present.end()) {
        fail(key_line, path, "duplicate key (first given at line " + std::to_string(dup->second) + ")");
      }
      present.emplace(name, key_line);
    }
    return present;
  }

  static std::string unknown_key_message(const std::string& name, const Schema::Impl& s) {
    const auto keys = s.keys();
    if (keys.empty()) return "unknown key; this map takes no keys";
    std::string what = "unknown key";
    if (auto guess = closest(name, keys)) what += " (did you mean '" + *guess + "'?)";
    return what + "; allowed keys: " + join(keys);
  }

  static int line_or(const YAML::Node& n, int fallback) {
    const int l = line_of(n);
    return l > 0 ? l : fallback;
  }

  std::string file_;
  fs::path base_dir_;
  bool resolve_paths_;
};

// ---------------------------------------------------------------------------------
Schema::Schema(std::shared_ptr<Impl> impl) : impl_(std::move(impl)) {}

namespace {
std::shared_ptr<Schema::Impl> make_impl(Kind kind, std::string doc) {
  auto impl = std::make_shared<Schema::Impl>();
  impl->kind = kind;
  impl->doc = std::move(doc);
  return impl;
}
void check_range(double min, double max) {
  if (std::isnan(min) || std::isnan(max) || min > max) {
    throw std::invalid_argument("schema: invalid range [" + fmt_number(min) + ", " + fmt_number(max) + "]");
  }
}
}  // namespace

Schema Schema::Bool(std::string doc) { return Schema(make_impl(Kind::kBool, std::move(doc))); }

Schema Schema::Integer(long long min, long long max, std::string doc) {
  if (min > max) throw std::invalid_argument("schema: invalid integer range");
  auto impl = make_impl(Kind::kInteger, std::move(doc));
  impl->imin = min;
  impl->imax = max;
  return Schema(std::move(impl));
}

Schema Schema::Number(std::string unit, double min, double max, std::string doc) {
  check_range(min, max);
  auto impl = make_impl(Kind::kNumber, std::move(doc));
  impl->unit = std::move(unit);
  impl->min = min;
  impl->max = max;
  return Schema(std::move(impl));
}

Schema Schema::String(std::string doc) { return Schema(make_impl(Kind::kString, std::move(doc))); }

Schema Schema::Enum(std::vector<std::string> choices, std::string doc) {
  if (choices.empty()) throw std::invalid_argument("schema: an Enum needs at least one choice");
  auto impl = make_impl(Kind::kEnum, std::move(doc));
  impl->choices = std::move(choices);
  return Schema(std::move(impl));
}

Schema Schema::Vector(std::size_t n, std::string unit, double min, double max, std::string doc) {
  check_range(min, max);
  auto impl = make_impl(Kind::kVector, std::move(doc));
  impl->length = n;
  impl->unit = std::move(unit);
  impl->min = min;
  impl->max = max;
  return Schema(std::move(impl));
}

Schema Schema::Range(std::string unit, double min, double max, const std::string& doc) {
  return Vector(2, std::move(unit), min, max, doc + " [lo, hi], drawn uniformly");
}

YAML::Node Schema::range_default(double lo, double hi) {
  YAML::Node n(YAML::NodeType::Sequence);
  n.push_back(lo);
  n.push_back(hi);
  return n;
}

Schema Schema::Path(bool must_exist, std::string doc) {
  auto impl = make_impl(Kind::kPath, std::move(doc));
  impl->must_exist = must_exist;
  return Schema(std::move(impl));
}

Schema Schema::Map(std::string doc) { return Schema(make_impl(Kind::kMap, std::move(doc))); }

Schema Schema::List(Schema element, std::size_t min_size, std::size_t max_size, std::string doc) {
  if (min_size > max_size) throw std::invalid_argument("schema: invalid list size range");
  auto impl = make_impl(Kind::kList, std::move(doc));
  impl->element.push_back(std::move(element));
  impl->min_size = min_size;
  impl->max_size = max_size;
  return Schema(std::move(impl));
}

Schema Schema::Any(std::string doc) { return Schema(make_impl(Kind::kAny, std::move(doc))); }

namespace {
// Copy-on-write: Schema is a value type, so adding a field to one copy must not
// change another that shares the same Impl.
void add_field(std::shared_ptr<Schema::Impl>& impl, Schema::Impl::Field field) {
  if (impl->kind != Kind::kMap) throw std::logic_error("schema: key '" + field.key + "' added to a non-map");
  for (const auto& f : impl->fields) {
    if (f.key == field.key) throw std::logic_error("schema: key '" + field.key + "' declared twice");
  }
  if (impl.use_count() > 1) impl = std::make_shared<Schema::Impl>(*impl);
  impl->fields.push_back(std::move(field));
}
}  // namespace

Schema& Schema::required(const std::string& key, Schema field) {
  add_field(impl_, {key, std::move(field), true, std::nullopt});
  return *this;
}

Schema& Schema::optional(const std::string& key, Schema field, const YAML::Node& default_value) {
  // The default must itself be valid (paths are only resolved at load, against the
  // file the default is filled into).
  YAML::Node copy = deep_copy(default_value);
  try {
    Validator("<schema default>", false).check(copy, field, key, 0);
  } catch (const ConfigError& e) {
    throw std::invalid_argument("schema: invalid default for '" + key + "': " + e.reason());
  }
  add_field(impl_, {key, std::move(field), false, deep_copy(default_value)});
  return *this;
}

Schema& Schema::optional(const std::string& key, Schema field) {
  add_field(impl_, {key, std::move(field), false, std::nullopt});
  return *this;
}

Kind Schema::kind() const noexcept { return impl_->kind; }

// ---------------------------------------------------------------------------------
namespace {

const char* kind_name(Kind k) {
  switch (k) {
    case Kind::kBool: return "bool";
    case Kind::kInteger: return "integer";
    case Kind::kNumber: return "number";
    case Kind::kString: return "string";
    case Kind::kEnum: return "enum";
    case Kind::kVector: return "vector";
    case Kind::kPath: return "path";
    case Kind::kMap: return "map";
    case Kind::kList: return "list";
    case Kind::kAny: return "any";
  }
  return "?";
}

std::string flow(const YAML::Node& n) {
  YAML::Emitter out;
  out << YAML::Flow << n;
  return out.c_str();
}

using Row = std::vector<std::string>;  // key, kind, unit, range, default, doc

std::string range_text(const Schema::Impl& s) {
  switch (s.kind) {
    case Kind::kInteger: return s.int_range();
    case Kind::kNumber: return s.range();
    case Kind::kEnum: return join(s.choices, "|");
    case Kind::kVector: return std::to_string(s.length) + " x " + s.range();
    case Kind::kPath: return s.must_exist ? "must exist" : "";
    case Kind::kList: {
      const bool unbounded = s.max_size == std::numeric_limits<std::size_t>::max();
      return std::to_string(s.min_size) + ".." + (unbounded ? "inf" : std::to_string(s.max_size)) + " entries";
    }
    default: return "";
  }
}

std::string default_text(const Schema::Impl::Field& f) {
  if (f.required) return "required";
  if (!f.default_value) return "-";
  if (f.schema.kind() == Kind::kNumber) {
    if (auto v = parse_double(f.default_value->Scalar())) return fmt_number(*v);
  }
  return flow(*f.default_value);
}

}  // namespace

std::string Schema::describe() const {
  std::vector<Row> rows;
  rows.push_back({"key", "kind", "unit", "range", "default", "doc"});
  // Depth-first over maps and list elements: "services[].name".
  std::function<void(const Schema&, const std::string&)> walk = [&](const Schema& schema,
                                                                   const std::string& prefix) {
    const Impl& s = *schema.impl_;
    if (s.kind == Kind::kList) {
      const Schema& e = s.element.front();
      if (e.kind() == Kind::kMap || e.kind() == Kind::kList) {
        walk(e, prefix + "[]");
      } else {
        rows.push_back({prefix + "[]", kind_name(e.kind()), e.impl_->unit, range_text(*e.impl_), "", e.impl_->doc});
      }
      return;
    }
    for (const auto& f : s.fields) {
      const Impl& fi = *f.schema.impl_;
      const std::string path = child_key(prefix, f.key);
      rows.push_back({path, kind_name(fi.kind), fi.unit, range_text(fi), default_text(f), fi.doc});
      if (fi.kind == Kind::kMap || fi.kind == Kind::kList) walk(f.schema, path);
    }
  };
  if (impl_->kind == Kind::kMap || impl_->kind == Kind::kList) {
    walk(*this, "");
  } else {
    rows.push_back({"(document)", kind_name(impl_->kind), impl_->unit, range_text(*impl_), "", impl_->doc});
  }
  if (!impl_->doc.empty() && (impl_->kind == Kind::kMap || impl_->kind == Kind::kList)) {
    rows.insert(rows.begin(), Row{impl_->doc});
  }

  std::vector<std::size_t> width(5, 0);
  for (const auto& r : rows) {
    if (r.size() < 6) continue;
    for (std::size_t c = 0; c < 5; ++c) width[c] = std::max(width[c], r[c].size());
  }
  std::ostringstream out;
  for (const auto& r : rows) {
    if (r.size() < 6) {
      out << r[0] << "\n";
      continue;
    }
    std::string line;
    for (std::size_t c = 0; c < 5; ++c) line += r[c] + std::string(width[c] - r[c].size() + 2, ' ');
    line += r[5];
    while (!line.empty() && line.back() == ' ') line.pop_back();
    out << line << "\n";
  }
  return out.str();
}

// ---------------------------------------------------------------------------------
ConfigError Document::error_at(const YAML::Node& node, const std::string& key,
                               const std::string& what) const {
  return ConfigError(file, node.IsDefined() ? line_of(node) : 0, key, what);
}

Document load(const std::string& path, const Schema& schema) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) throw ConfigError(path, 0, "", std::string("cannot open: ") + std::strerror(EISDIR));
  std::ifstream in(path);
  if (!in) throw ConfigError(path, 0, "", std::string("cannot open: ") + std::strerror(errno));
  std::stringstream text;
  text << in.rdbuf();
  if (in.bad()) throw ConfigError(path, 0, "", std::string("cannot read: ") + std::strerror(errno));

  Document doc;
  doc.file = path;
  try {
    doc.root = YAML::Load(text.str());
    // An empty file parses to a handle without a node behind it; give it one so that
    // filling defaults into it (in place) reaches doc.root.
    if (doc.root.IsNull()) doc.root = YAML::Node(YAML::NodeType::Null);
  } catch (const YAML::ParserException& e) {
    throw ConfigError(path, e.mark.is_null() ? 0 : e.mark.line + 1, "", "YAML syntax error: " + e.msg);
  } catch (const YAML::Exception& e) {
    throw ConfigError(path, 0, "", std::string("YAML error: ") + e.what());
  }
  // The root of an empty file has no mark: errors about it name no line.
  const int root_line = line_of(doc.root);
  Validator(path, true).check(doc.root, schema, "", root_line);
  return doc;
}

YAML::Node validate(const YAML::Node& node, const Schema& schema, const std::string& file,
                    const std::string& key_prefix) {
  // In place (see the file comment): the returned node is node itself.
  YAML::Node target = node;
  Validator(file, true).check(target, schema, key_prefix, line_of(target));
  return target;
}

}  // namespace rotorguard::config
