// Test helpers: hand-made window predictions and a strict XML well-formedness check.
#pragma once

#include <cctype>
#include <cstdint>
#include <set>
#include <string>
#include <vector>

#include "evaluate/metrics.hpp"

namespace rotorguard::evaluate::testing {

// A window whose argmax is `predicted` with probability `top`; the rest share 1 - top.
inline WindowPrediction window(std::uint32_t flight, double stamp_ms, int truth, int predicted, float top = 0.9f) {
  WindowPrediction w;
  w.flight = flight;
  w.stamp_ns = static_cast<std::uint64_t>(stamp_ms * 1e6 + 0.5);
  w.truth = truth;
  w.probabilities.fill((1.0f - top) / (kLabels - 1));
  w.probabilities[predicted] = top;
  return w;
}

// Windows every `step_ms` over [from_ms, to_ms] with predicted(t) and truth(t).
template <class Truth, class Predicted>
void add_windows(std::vector<WindowPrediction>& out, std::uint32_t flight, double from_ms, double to_ms,
                 double step_ms, Truth truth, Predicted predicted) {
  for (double t = from_ms; t <= to_ms + 1e-9; t += step_ms) out.push_back(window(flight, t, truth(t), predicted(t)));
}

inline FlightSummary fault_flight(std::uint32_t id, int label, double onset_s, double severity, double flown_s,
                                  double w20 = 0) {
  FlightSummary f;
  f.flight = id;
  f.label = label;
  f.onset_s = onset_s;
  f.severity = severity;
  f.flown_s = flown_s;
  f.turbulence_w20 = w20;
  return f;
}

inline FlightSummary nominal_flight(std::uint32_t id, double flown_s, double w20) {
  FlightSummary f;
  f.flight = id;
  f.flown_s = flown_s;
  f.turbulence_w20 = w20;
  return f;
}

// Empty if `doc` is one well-formed XML document (optional declaration, comments,
// one root element, balanced tags, quoted unique attributes, only the five named
// entities and character references, no '<' in text or attribute values), else
// what is wrong and where.
inline std::string xml_error(const std::string& doc) {
  std::size_t i = 0;
  const std::size_t n = doc.size();
  auto fail = [&](const std::string& what) { return what + " at offset " + std::to_string(i); };
  auto name_char = [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == ':' || c == '.' ||
           static_cast<unsigned char>(c) >= 0x80;
  };
  auto skip_ws = [&] {
    while (i < n && std::isspace(static_cast<unsigned char>(doc[i]))) ++i;
  };
  auto read_name = [&] {
    const std::size_t from = i;
    while (i < n && name_char(doc[i])) ++i;
    return doc.substr(from, i - from);
  };
  // An entity or character reference at doc[i] == '&'; advances past it.
  auto reference = [&]() -> bool {
    const std::size_t semi = doc.find(';', i);
    if (semi == std::string::npos || semi - i > 10) return false;
    const std::string ref = doc.substr(i + 1, semi - i - 1);
    static const std::set<std::string> named = {"amp", "lt", "gt", "quot", "apos"};
    bool ok = named.count(ref) > 0;
    if (!ok && ref.size() > 1 && ref[0] == '#') {
      const bool hex = ref[1] == 'x';
      ok = ref.size() > (hex ? 2u : 1u);
      for (std::size_t k = hex ? 2 : 1; k < ref.size(); ++k) {
        ok = ok && (hex ? std::isxdigit(static_cast<unsigned char>(ref[k])) : std::isdigit(static_cast<unsigned char>(ref[k])));
      }
    }
    i = semi + 1;
    return ok;
  };

  std::vector<std::string> open;
  int roots = 0;
  if (doc.compare(0, 5, "<?xml") == 0) {
    const std::size_t end = doc.find("?>");
    if (end == std::string::npos) return fail("unterminated XML declaration");
    i = end + 2;
  }
  while (i < n) {
    if (doc[i] != '<') {
      if (doc[i] == '&') {
        if (!reference()) return fail("bad reference");
        if (open.empty()) return fail("reference outside the root");
        continue;
      }
      if (open.empty() && !std::isspace(static_cast<unsigned char>(doc[i]))) return fail("text outside the root");
      ++i;
      continue;
    }
    if (doc.compare(i, 4, "<!--") == 0) {
      const std::size_t end = doc.find("-->", i + 4);
      if (end == std::string::npos) return fail("unterminated comment");
      i = end + 3;
      continue;
    }
    if (doc.compare(i, 2, "<?") == 0 || doc.compare(i, 2, "<!") == 0) return fail("unexpected markup");
    if (doc.compare(i, 2, "</") == 0) {
      i += 2;
      const std::string name = read_name();
      skip_ws();
      if (i >= n || doc[i] != '>') return fail("bad end tag </" + name);
      ++i;
      if (open.empty() || open.back() != name) {
        return fail("end tag </" + name + "> does not close <" + (open.empty() ? "" : open.back()) + ">");
      }
      open.pop_back();
      continue;
    }
    ++i;
    const std::string name = read_name();
    if (name.empty()) return fail("empty tag name");
    if (open.empty() && ++roots > 1) return fail("second root element <" + name + ">");
    std::set<std::string> attrs;
    bool self_closing = false;
    for (;;) {
      const std::size_t before = i;
      skip_ws();
      if (i >= n) return fail("unterminated tag <" + name);
      if (doc[i] == '>') {
        ++i;
        break;
      }
      if (doc.compare(i, 2, "/>") == 0) {
        i += 2;
        self_closing = true;
        break;
      }
      if (i == before) return fail("no space before an attribute of <" + name + ">");
      const std::string attr = read_name();
      if (attr.empty()) return fail("bad attribute in <" + name + ">");
      if (!attrs.insert(attr).second) return fail("repeated attribute " + attr + " in <" + name + ">");
      skip_ws();
      if (i >= n || doc[i] != '=') return fail("attribute " + attr + " without a value");
      ++i;
      skip_ws();
      if (i >= n || (doc[i] != '"' && doc[i] != '\'')) return fail("unquoted attribute " + attr);
      const char quote = doc[i++];
      while (i < n && doc[i] != quote) {
        if (doc[i] == '<') return fail("'<' in attribute " + attr);
        if (doc[i] == '&') {
          if (!reference()) return fail("bad reference in attribute " + attr);
        } else {
          ++i;
        }
      }
      if (i >= n) return fail("unterminated attribute " + attr);
      ++i;
    }
    if (!self_closing) open.push_back(name);
  }
  if (!open.empty()) return fail("unclosed <" + open.back() + ">");
  if (roots != 1) return fail("no root element");
  return "";
}

}  // namespace rotorguard::evaluate::testing
