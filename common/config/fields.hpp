// Config declared once: each key of a YAML file bound to the struct field it
// loads into, with its schema (kind, unit, range, meaning). The one
// declaration validates (schema()), documents (--print-schema, describe()),
// loads (load()) and defaults: a key's default is its field's value in a
// default-made T, so the struct's initialiser is the only place a default
// is written. A file whose defaults are not the struct's (a fault in a
// scenario file is 30% severe unless it says; a RotorFault made in code is
// not) gives the file's defaults as a T of its own: Fields<T>(doc, defaults).
//
//   config::Fields<Gains> f("controller gains");
//   f.section("attitude", "outer P loops");
//   f.bind("attitude.roll_p", Schema::Number("1/s", 0, 100, "roll rate per rad of error"), &Gains::roll_p);
//   const Gains g = f.load(config::load(path, f.schema()).root);
//
// A key's place is a dotted path of map keys; a section (a sub-map) that is
// absent from a file takes its keys' defaults. Checks that span keys (lo <
// hi) stay with the loader, after load().
#pragma once

#include <yaml-cpp/yaml.h>

#include <charconv>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "config/schema.hpp"

namespace rotorguard::config {

namespace detail {

template <class V>
constexpr bool kScalar = std::is_arithmetic_v<V> || std::is_same_v<V, std::string>;

template <class V, class = void>
constexpr bool kResizable = false;
template <class V>
constexpr bool kResizable<V, std::void_t<decltype(std::declval<V&>().resize(std::size_t{}))>> = true;

// A field's value as YAML and back: scalars as themselves, vectors (fixed
// size: Eigen::Vector3d, std::array; or std::vector) as sequences.
template <class V>
YAML::Node generic_to_yaml(const V& v) {
  if constexpr (std::is_same_v<V, float>) {
    // The shortest decimal that reads back as this float ("0.001", not 0.00100000005).
    char text[32];
    const auto end = std::to_chars(text, text + sizeof text, v).ptr;
    return YAML::Node(std::string(text, end));
  } else if constexpr (kScalar<V>) {
    return YAML::Node(v);
  } else {
    YAML::Node n(YAML::NodeType::Sequence);
    for (int i = 0; i < static_cast<int>(v.size()); ++i) n.push_back(v[i]);
    return n;
  }
}

template <class V>
void generic_from_yaml(const YAML::Node& n, V& v) {
  if constexpr (kScalar<V>) {
    v = n.as<V>();
  } else {
    using E = std::decay_t<decltype(v[0])>;
    if constexpr (kResizable<V>) v.resize(n.size());  // a list of any length (std::vector)
    for (int i = 0; i < static_cast<int>(v.size()); ++i) v[i] = n[i].template as<E>();
  }
}

}  // namespace detail

// How a field's type is written in YAML: scalars as themselves, vectors as
// sequences; specialise it for another type (a range, a struct of two):
//   template <> struct Codec<Range> { static YAML::Node to(const Range&); static void from(const YAML::Node&, Range&); };
template <class V>
struct Codec {
  static YAML::Node to(const V& v) { return detail::generic_to_yaml(v); }
  static void from(const YAML::Node& n, V& v) { detail::generic_from_yaml(n, v); }
};

// A range [lo, hi] of a struct with members lo and hi, as Schema::Range
// reads it: a Codec<R> can be this one (struct Codec<R> : LoHiCodec<R> {}).
template <class R>
struct LoHiCodec {
  static YAML::Node to(const R& r) { return Schema::range_default(r.lo, r.hi); }
  static void from(const YAML::Node& n, R& r) {
    r.lo = n[0].as<double>();
    r.hi = n[1].as<double>();
  }
};
// The check of such a range (a bound key's check): empty, or what is wrong.
template <class R>
std::string ordered_range(const R& r) {
  return r.lo > r.hi ? "range [lo, hi] has lo > hi" : "";
}

namespace detail {
template <class V>
YAML::Node to_yaml(const V& v) { return Codec<V>::to(v); }
template <class V>
void from_yaml(const YAML::Node& n, V& v) { Codec<V>::from(n, v); }
}  // namespace detail

template <class T>
class Fields {
 public:
  explicit Fields(std::string doc) : Fields(std::move(doc), T{}) {}
  // Every key's default: its field's value in `defaults`.
  Fields(std::string doc, T defaults)
      : root_(std::make_shared<Node>()), defaults_(std::make_shared<const T>(std::move(defaults))) {
    root_->doc = std::move(doc);
  }

  // The sub-map at `path` and what it holds, in the order declared.
  Fields& section(const std::string& path, std::string doc) {
    Node& n = find(path, true);
    n.doc = std::move(doc);
    return *this;
  }

  // The key at `path`, loaded into the field ref(t) of a T; absent, it takes
  // that field's default.
  template <class V, class Ref>
  Fields& bind(const std::string& path, Schema schema, Ref ref) {
    return add<V>(path, std::move(schema), std::move(ref), false);
  }
  // The common case: a member of T.
  template <class V>
  Fields& bind(const std::string& path, Schema schema, V T::*member) {
    return add<V>(path, std::move(schema), [member](T& t) -> V& { return t.*member; }, false);
  }
  // ... with a check of the loaded value beyond its schema's (an empty
  // string: fine; else what is wrong, reported at the key's line by
  // load(Document)).
  template <class V>
  Fields& bind(const std::string& path, Schema schema, V T::*member, std::function<std::string(const V&)> check) {
    add<V>(path, std::move(schema), [member](T& t) -> V& { return t.*member; }, false);
    Node& field = *find(split(path).first, false).children.back();
    field.check = [member, check](const T& t) { return check(t.*member); };
    return *this;
  }
  template <class V, class Ref>
  Fields& bind(const std::string& path, Schema schema, Ref ref, std::function<std::string(const V&)> check) {
    add<V>(path, std::move(schema), ref, false);
    Node& field = *find(split(path).first, false).children.back();
    field.check = [ref, check](const T& t) { return check(ref(const_cast<T&>(t))); };
    return *this;
  }
  // The same for a key every file must give (no default).
  template <class V, class Ref>
  Fields& bind_required(const std::string& path, Schema schema, Ref ref) {
    return add<V>(path, std::move(schema), std::move(ref), true);
  }
  template <class V>
  Fields& bind_required(const std::string& path, Schema schema, V T::*member) {
    return add<V>(path, std::move(schema), [member](T& t) -> V& { return t.*member; }, true);
  }

  // A choice among names (Schema::Enum), loaded as the value paired with the
  // name; its default: the name of the field's value in the defaults.
  template <class E>
  Fields& choice(const std::string& path, std::vector<std::pair<std::string, E>> names, std::string doc,
                 E T::*member) {
    return add_choice(path, std::move(names), std::move(doc), member, false);
  }
  // The same for a choice every file must make.
  template <class E>
  Fields& choice_required(const std::string& path, std::vector<std::pair<std::string, E>> names, std::string doc,
                          E T::*member) {
    return add_choice(path, std::move(names), std::move(doc), member, true);
  }

  // A key validated and documented here but read by the caller (a list of
  // groups, a sub-document, a file to load): optional without a default,
  // optional with `default_value`, or required.
  Fields& declare(const std::string& path, Schema schema) { return declared(path, std::move(schema), nullptr, false); }
  Fields& declare(const std::string& path, Schema schema, YAML::Node default_value) {
    return declared(path, std::move(schema), [default_value] { return default_value; }, false);
  }
  Fields& require(const std::string& path, Schema schema) { return declared(path, std::move(schema), nullptr, true); }

  // The file's schema: every bound key optional with its field's default.
  Schema schema() const { return build(*root_); }

  // Every bound key of a validated document (defaults filled in) into `out`.
  void load(const YAML::Node& validated_root, T& out) const { load(*root_, validated_root, out); }
  T load(const YAML::Node& validated_root) const {
    T t = *defaults_;
    load(validated_root, t);
    return t;
  }
  // The same from a validated document, then every bound check: a value it
  // refuses is a ConfigError "file:line: key: what".
  T load(const Document& doc) const {
    T t = load(doc.root);
    check(*root_, doc, doc.root, "", t);
    return t;
  }

 private:
  struct Node {
    std::string key, doc;
    std::shared_ptr<Schema> schema;              // a field's; null for a section
    std::function<YAML::Node()> default_value;   // a field's; null: none
    std::function<void(const YAML::Node&, T&)> load;  // null: read by the caller
    std::function<std::string(const T&)> check;       // null: none beyond the schema
    bool required = false;
    std::vector<std::shared_ptr<Node>> children;  // a section's
  };

  template <class V, class Ref>
  Fields& add(const std::string& path, Schema schema, Ref ref, bool required) {
    static_assert(std::is_invocable_r_v<V&, Ref, T&>, "ref(T&) must name a field of type V");
    const auto [parent, key] = split(path);
    auto field = std::make_shared<Node>();
    field->key = key;
    field->schema = std::make_shared<Schema>(std::move(schema));
    field->required = required;
    if (!required) {
      field->default_value = [ref, defaults = defaults_] {
        T copy = *defaults;  // ref takes a T&
        return detail::to_yaml<V>(ref(copy));
      };
    }
    field->load = [ref](const YAML::Node& n, T& t) { detail::from_yaml<V>(n, ref(t)); };
    find(parent, true).children.push_back(std::move(field));
    return *this;
  }

  template <class E>
  Fields& add_choice(const std::string& path, std::vector<std::pair<std::string, E>> names, std::string doc,
                     E T::*member, bool required) {
    std::vector<std::string> choices;
    for (const auto& [name, value] : names) choices.push_back(name);
    const auto [parent, key] = split(path);
    auto field = std::make_shared<Node>();
    field->key = key;
    field->schema = std::make_shared<Schema>(Schema::Enum(choices, std::move(doc)));
    field->required = required;
    if (!required) {
      field->default_value = [names, member, defaults = defaults_] {
        for (const auto& [name, value] : names) {
          if (value == (*defaults).*member) return YAML::Node(name);
        }
        throw std::logic_error("config::Fields: the default of a choice has no name");
      };
    }
    field->load = [names, member](const YAML::Node& n, T& t) {
      const std::string given = n.as<std::string>();
      for (const auto& [name, value] : names) {
        if (name == given) t.*member = value;
      }
    };
    find(parent, true).children.push_back(std::move(field));
    return *this;
  }

  Fields& declared(const std::string& path, Schema schema, std::function<YAML::Node()> default_value, bool required) {
    const auto [parent, key] = split(path);
    auto field = std::make_shared<Node>();
    field->key = key;
    field->schema = std::make_shared<Schema>(std::move(schema));
    field->default_value = std::move(default_value);
    field->required = required;
    find(parent, true).children.push_back(std::move(field));
    return *this;
  }

  static std::pair<std::string, std::string> split(const std::string& path) {
    const auto dot = path.rfind('.');
    if (dot == std::string::npos) return {"", path};
    return {path.substr(0, dot), path.substr(dot + 1)};
  }

  Node& find(const std::string& path, bool create) {
    Node* n = root_.get();
    std::size_t from = 0;
    while (from < path.size()) {
      const std::size_t dot = path.find('.', from);
      const std::string key = path.substr(from, dot == std::string::npos ? std::string::npos : dot - from);
      Node* next = nullptr;
      for (auto& c : n->children) {
        if (c->key == key && !c->schema) next = c.get();
      }
      if (!next) {
        if (!create) throw std::logic_error("config::Fields: no section '" + path + "'");
        auto s = std::make_shared<Node>();
        s->key = key;
        n->children.push_back(s);
        next = s.get();
      }
      n = next;
      if (dot == std::string::npos) break;
      from = dot + 1;
    }
    return *n;
  }

  static Schema build(const Node& section) {
    Schema s = Schema::Map(section.doc);
    for (const auto& c : section.children) {
      if (c->schema && c->required) {
        s.required(c->key, *c->schema);
      } else if (c->schema && c->default_value) {
        s.optional(c->key, *c->schema, c->default_value());
      } else if (c->schema) {
        s.optional(c->key, *c->schema);
      } else {
        s.optional(c->key, build(*c), YAML::Node(YAML::NodeType::Map));
      }
    }
    return s;
  }

  static void load(const Node& section, const YAML::Node& map, T& out) {
    for (const auto& c : section.children) {
      const YAML::Node n = map && map.IsMap() ? map[c->key] : YAML::Node();
      if (c->schema) {
        if (n && c->load) c->load(n, out);  // validated: present, or its default filled in
      } else {
        load(*c, n, out);
      }
    }
  }

  static void check(const Node& section, const Document& doc, const YAML::Node& map, const std::string& prefix,
                    const T& t) {
    for (const auto& c : section.children) {
      const YAML::Node n = map && map.IsMap() ? map[c->key] : YAML::Node();
      const std::string key = prefix.empty() ? c->key : prefix + "." + c->key;
      if (!c->schema) {
        check(*c, doc, n, key, t);
      } else if (c->check) {
        if (const std::string what = c->check(t); !what.empty()) throw doc.error_at(n ? n : map, key, what);
      }
    }
  }

  std::shared_ptr<Node> root_;
  std::shared_ptr<const T> defaults_;
};

}  // namespace rotorguard::config
