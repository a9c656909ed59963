// Declarative schemas for rotorguard's YAML files.
//
// Every YAML file a binary reads is validated against a Schema before anything
// uses it: each key has a kind, a unit, a range and either a default or "required".
// An unknown key, a wrong type, a value out of range or a missing required key
// stops start-up with a ConfigError whose what() reads
//     "<file>:<line>: <key.path>: <what is wrong>"
// (line 1-based, as an editor shows it). Exceptions are for start-up only.
#pragma once

#include <yaml-cpp/yaml.h>

#include <cstddef>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace rotorguard::config {

class ConfigError : public std::runtime_error {
 public:
  // line <= 0 means "no line" (e.g. a file that cannot be opened): "<file>: <key>: ..."
  ConfigError(std::string file, int line, std::string key, const std::string& what);
  const std::string& file() const noexcept { return file_; }
  int line() const noexcept { return line_; }
  const std::string& key() const noexcept { return key_; }
  const std::string& reason() const noexcept { return reason_; }

 private:
  std::string file_;
  int line_;
  std::string key_;
  std::string reason_;
};

enum class Kind { kBool, kInteger, kNumber, kString, kEnum, kVector, kPath, kMap, kList, kAny };

// Describes one YAML node. Build with the static constructors; maps add fields with
// required()/optional(). Copyable value type.
class Schema {
 public:
  static constexpr double kInf = std::numeric_limits<double>::infinity();

  static Schema Bool(std::string doc = {});
  static Schema Integer(long long min, long long max, std::string doc = {});
  // A real number in [min, max] with a unit ("kg", "m/s", "rad", "1" for none).
  static Schema Number(std::string unit, double min, double max, std::string doc = {});
  static Schema String(std::string doc = {});
  static Schema Enum(std::vector<std::string> choices, std::string doc = {});
  // A fixed-length list of n numbers, each in [min, max].
  static Schema Vector(std::size_t n, std::string unit, double min, double max, std::string doc = {});
  // [lo, hi] in [min, max], a range something is drawn from uniformly; with
  // range_default(lo, hi) as its default. (lo <= hi is the loader's check,
  // where the error names the key.)
  static Schema Range(std::string unit, double min, double max, const std::string& doc = {});
  static YAML::Node range_default(double lo, double hi);
  // A string naming a file, resolved relative to the directory of the YAML file that
  // contains it; load() replaces it with the resolved path. must_exist checks it.
  static Schema Path(bool must_exist = true, std::string doc = {});
  static Schema Map(std::string doc = {});
  static Schema List(Schema element, std::size_t min_size = 0,
                     std::size_t max_size = std::numeric_limits<std::size_t>::max(),
                     std::string doc = {});
  // Accepts anything (for a sub-document validated later by another schema).
  static Schema Any(std::string doc = {});

  // Map fields. A required key must be present; an optional one takes its default
  // (validated against the field's schema when the schema is built) or, without a
  // default, stays absent. Return *this for chaining.
  Schema& required(const std::string& key, Schema field);
  Schema& optional(const std::string& key, Schema field, const YAML::Node& default_value);
  Schema& optional(const std::string& key, Schema field);

  Kind kind() const noexcept;
  // A human-readable table of the schema: key, kind, unit, range, default, doc.
  std::string describe() const;

  struct Impl;

 private:
  explicit Schema(std::shared_ptr<Impl> impl);
  std::shared_ptr<Impl> impl_;
  friend class Validator;
};

// A validated document: the root with defaults filled in and paths resolved, plus
// the file it came from (for errors found after validation).
struct Document {
  YAML::Node root;
  std::string file;

  // A ConfigError located at node (its line), for checks that span several keys.
  ConfigError error_at(const YAML::Node& node, const std::string& key,
                       const std::string& what) const;
};

// Reads and validates path; throws ConfigError on a missing/unreadable file, a YAML
// syntax error (with its line) or any schema violation.
Document load(const std::string& path, const Schema& schema);
// Validates an in-memory node (e.g. a sub-document of kind Any) as if it came
// from file; base_dir resolves Path fields.
// (Implementation note: Path fields resolve against the directory of `file`. The
// check works in place, like load(): defaults are added to and paths rewritten in
// `node` itself, and the returned node is `node` — so yaml-cpp's line marks stay
// valid for Document::error_at(). It is idempotent.)
YAML::Node validate(const YAML::Node& node, const Schema& schema, const std::string& file,
                    const std::string& key_prefix = {});

}  // namespace rotorguard::config
