// compute_rotor_metrics() and its JSON and text; the definitions are in rotors.hpp.
#include "evaluate/rotors.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <cmath>
#include <map>
#include <numeric>
#include <stdexcept>

#include "evaluate/metrics_json.hpp"

namespace rotorguard::evaluate {
namespace {

using Json = nlohmann::json;
using detail::finish;
using detail::latency_json;
using detail::number;

// Collects absolute and signed errors; finish() fills a SeverityError.
struct ErrorSum {
  std::vector<double> abs;
  double signed_sum = 0;
  void add(double estimate, double truth) {
    abs.push_back(std::abs(estimate - truth));
    signed_sum += estimate - truth;
  }
  SeverityError finish() {
    SeverityError e;
    e.n = abs.size();
    if (abs.empty()) return e;
    e.mae = std::accumulate(abs.begin(), abs.end(), 0.0) / double(abs.size());
    e.bias = signed_sum / double(abs.size());
    std::sort(abs.begin(), abs.end());
    e.p95 = detail::nearest_rank(abs, 95);
    return e;
  }
};

int faulty_rotors(const RotorWindow& w) noexcept {
  int n = 0;
  for (std::uint8_t c : w.truth_condition) n += c != 0;
  return n;
}

bool all_right(const RotorWindow& w) noexcept { return w.condition == w.truth_condition; }

bool faulty_named(const RotorWindow& w) noexcept {
  for (std::size_t r = 0; r < 4; ++r)
    if (w.truth_condition[r] != 0 && w.condition[r] == 0) return false;
  return true;
}

Json error_json(const SeverityError& e) {
  return Json{{"n", e.n}, {"mae", number(e.mae)}, {"bias", number(e.bias)}, {"p95", number(e.p95)}};
}

// A rotor's condition 0 is its nominal state.
std::string rotor_condition_name(int c) { return c == 0 ? "nominal" : condition_names()[std::size_t(c)]; }

std::string text(double v, const char* spec = "{:.4f}") { return std::isfinite(v) ? fmt::format(fmt::runtime(spec), v) : "-"; }

}  // namespace

RotorMetrics compute_rotor_metrics(const std::vector<WindowPrediction>& windows, const std::vector<RotorWindow>& rotors,
                                   const EvalOptions& options, bool estimated) {
  if (windows.size() != rotors.size()) {
    throw std::invalid_argument("rotor metrics: " + std::to_string(rotors.size()) + " rotor states for " +
                                std::to_string(windows.size()) + " windows");
  }
  RotorMetrics m;
  m.estimated = estimated;
  ErrorSum all, faulty;
  std::array<ErrorSum, kConditions> by_condition;
  std::array<std::array<ErrorSum, kSeverityBins>, kConditions> by_bin;
  std::uint64_t right = 0, faulty_n = 0, faulty_right = 0;
  for (const RotorWindow& w : rotors) {
    for (std::size_t r = 0; r < 4; ++r) {
      const int c = w.truth_condition[r];
      if (c >= kConditions || w.condition[r] >= kConditions) throw std::invalid_argument("rotor metrics: a condition outside 0..5");
      ++m.rotor_windows;
      right += w.condition[r] == c;
      if (c != 0) ++faulty_n, faulty_right += w.condition[r] == c;
      if (!estimated || !std::isfinite(w.effectiveness[r])) continue;
      const double e = w.effectiveness[r], t = w.truth_effectiveness[r];
      all.add(e, t);
      if (c != 0) faulty.add(e, t);
      by_condition[std::size_t(c)].add(e, t);
      by_bin[std::size_t(c)][std::size_t(severity_bin(1.0 - t))].add(e, t);
    }
  }
  if (m.rotor_windows > 0) m.condition_accuracy = double(right) / double(m.rotor_windows);
  if (faulty_n > 0) m.faulty_condition_accuracy = double(faulty_right) / double(faulty_n);
  m.all = all.finish();
  m.faulty = faulty.finish();
  for (int c = 0; c < kConditions; ++c) {
    m.by_condition[std::size_t(c)] = by_condition[std::size_t(c)].finish();
    for (int b = 0; b < kSeverityBins; ++b) m.by_condition_and_loss[std::size_t(c)][std::size_t(b)] = by_bin[std::size_t(c)][std::size_t(b)].finish();
  }

  // Double faults, flight by flight in time order.
  std::map<std::uint32_t, std::vector<std::size_t>> by_flight;
  for (std::size_t i = 0; i < windows.size(); ++i) by_flight[windows[i].flight].push_back(i);
  DoubleFaults& d = m.double_faults;
  std::uint64_t windows_right = 0;
  for (auto& [flight, idx] : by_flight) {
    std::stable_sort(idx.begin(), idx.end(), [&](std::size_t a, std::size_t b) { return windows[a].stamp_ns < windows[b].stamp_ns; });
    std::size_t first = idx.size();
    for (std::size_t k = 0; k < idx.size(); ++k) {
      if (faulty_rotors(rotors[idx[k]]) < 2) continue;
      if (first == idx.size()) first = k;
      ++d.windows;
      windows_right += all_right(rotors[idx[k]]);
    }
    if (first == idx.size()) continue;
    ++d.flights;
    // The hold: the condition's of the fault that made it double (the longer
    // of the two when both began together).
    const RotorWindow& at = rotors[idx[first]];
    double hold_ms = 0;
    for (std::size_t r = 0; r < 4; ++r) {
      const int c = at.truth_condition[r];
      const bool new_here = first == 0 || rotors[idx[first - 1]].truth_condition[r] == 0;
      if (c != 0 && new_here) hold_ms = std::max(hold_ms, options.hold_for(c));
    }
    const auto hold_ns = static_cast<std::uint64_t>(std::llround(hold_ms * 1e6));
    std::vector<std::uint64_t> stamps;
    std::vector<bool> said, named;
    for (std::size_t k = first; k < idx.size(); ++k) {
      stamps.push_back(windows[idx[k]].stamp_ns);
      const RotorWindow& w = rotors[idx[k]];
      const bool two = faulty_rotors(w) >= 2;
      said.push_back(two && all_right(w));
      named.push_back(two && faulty_named(w));
    }
    const std::uint64_t t0 = stamps.front();
    for (auto [ok, stats] : {std::pair{&said, &d.said}, std::pair{&named, &d.named}}) {
      ++stats->n;
      const std::vector<bool> h = detail::holds(stamps, *ok, hold_ns);
      const auto it = std::find(h.begin(), h.end(), true);
      if (it == h.end()) {
        ++stats->missed;
      } else {
        stats->latencies_ms.push_back(double(stamps[std::size_t(it - h.begin())] - t0) * 1e-6);
      }
    }
  }
  finish(d.said);
  finish(d.named);
  if (d.windows > 0) d.windows_right = double(windows_right) / double(d.windows);
  return m;
}

namespace {

Json rotor_json(const RotorMetrics& m) {
  Json conditions = Json::object();
  for (int c = 0; c < kConditions; ++c) {
    Json bins = Json::object();
    for (int b = 0; b < kSeverityBins; ++b) bins[severity_bin_name(b)] = error_json(m.by_condition_and_loss[std::size_t(c)][std::size_t(b)]);
    Json e = error_json(m.by_condition[std::size_t(c)]);
    e["by_loss"] = bins;
    conditions[rotor_condition_name(c)] = e;
  }
  const DoubleFaults& d = m.double_faults;
  Json j{{"estimated", m.estimated},
         {"rotor_windows", m.rotor_windows},
         {"condition_accuracy", number(m.condition_accuracy)},
         {"faulty_condition_accuracy", number(m.faulty_condition_accuracy)},
         {"effectiveness_error", {{"all", error_json(m.all)}, {"faulty", error_json(m.faulty)}, {"by_condition", conditions}}},
         {"double_faults",
          {{"flights", d.flights},
           {"said", latency_json(d.said)},
           {"named", latency_json(d.named)},
           {"windows", d.windows},
           {"windows_right", number(d.windows_right)}}}};
  return j;
}

}  // namespace

std::string rotor_metrics_json(const RotorMetrics& m) { return rotor_json(m).dump(2); }

void add_rotor_metrics_json(const RotorMetrics& m, const std::string& path) {
  detail::add_to_metrics_json(path, "rotors", rotor_json(m));
}

std::string rotor_metrics_html(const RotorMetrics& m) {
  const auto cells = [](const SeverityError& e) {
    return "<td>" + std::to_string(e.n) + "</td><td>" + text(e.mae) + "</td><td>" + text(e.p95) + "</td><td>" +
           text(e.bias) + "</td>";
  };
  std::string s = "<h2>Each rotor</h2>\n<p class=\"note\">Per rotor of every window: its predicted condition against "
                  "the truth's, and its estimated remaining effectiveness e (the share of nominal thrust) against the "
                  "true one; error |estimated - true|, bias its mean signed value. Loss bins by the true 1 - e. "
                  "Conditions right on " + text(m.condition_accuracy) + " of the rotor-windows, " +
                  text(m.faulty_condition_accuracy) + " of the faulty rotors'.</p>\n";
  if (m.estimated) {
    s += "<table class=\"num\">\n<tr><th>rotor condition</th><th>loss</th><th>rotor-windows</th><th>MAE</th>"
         "<th>p95</th><th>bias</th></tr>\n<tr><td colspan=\"2\">faulty rotors</td>" + cells(m.faulty) +
         "</tr>\n<tr><td colspan=\"2\">every rotor</td>" + cells(m.all) + "</tr>\n";
    for (int c = 0; c < kConditions; ++c) {
      s += "<tr><td>" + rotor_condition_name(c) + "</td><td>all</td>" +
           cells(m.by_condition[std::size_t(c)]) + "</tr>\n";
      for (int b = 0; b < kSeverityBins; ++b) {
        const SeverityError& e = m.by_condition_and_loss[std::size_t(c)][std::size_t(b)];
        if (e.n > 0) s += "<tr><td></td><td>" + std::string(severity_bin_name(b)) + "</td>" + cells(e) + "</tr>\n";
      }
    }
    s += "</table>\n";
  } else {
    s += "<p>The model has no per-rotor heads: it estimates no effectiveness, and each window's rotors are its "
         "label's (its rotor in its condition, the others nominal).</p>\n";
  }
  const DoubleFaults& d = m.double_faults;
  if (d.flights > 0) {
    s += "<h3>Double faults</h3>\n<p class=\"note\">Flights with two faulty rotors at once, from the first window "
         "with both: said at the first window whose four rotor conditions are right and stay so for the hold of the "
         "fault that made it double; named when both faulty rotors are called faulty for that long.</p>\n"
         "<table class=\"num\">\n<tr><th></th><th>flights</th><th>found</th><th>median [ms]</th><th>p95 [ms]</th></tr>\n";
    for (auto [name, l] : {std::pair{"said", &d.said}, std::pair{"named", &d.named}}) {
      s += "<tr><td>" + std::string(name) + "</td><td>" + std::to_string(l->n) + "</td><td>" +
           std::to_string(l->n - l->missed) + "</td><td>" + text(l->median_ms, "{:.0f}") + "</td><td>" +
           text(l->p95_ms, "{:.0f}") + "</td></tr>\n";
    }
    s += "</table>\n<p>" + std::to_string(d.windows) + " windows with two faulty rotors; all four rotor conditions "
         "right on " + text(d.windows_right) + " of them.</p>\n";
  }
  return s;
}

std::string rotor_metrics_text(const RotorMetrics& m) {
  std::string s = fmt::format("rotor conditions right on {} of rotor-windows ({} of faulty rotors)\n",
                              text(m.condition_accuracy), text(m.faulty_condition_accuracy));
  if (m.estimated) {
    s += fmt::format("effectiveness error: faulty rotors MAE {} (p95 {}, bias {:+.4f}), all rotors MAE {}\n",
                     text(m.faulty.mae), text(m.faulty.p95), std::isfinite(m.faulty.bias) ? m.faulty.bias : 0.0,
                     text(m.all.mae));
    for (int c = 1; c < kConditions; ++c) {
      const SeverityError& e = m.by_condition[std::size_t(c)];
      if (e.n == 0) continue;
      s += fmt::format("  {:<12} MAE {}  p95 {}  ({} rotor-windows)\n", rotor_condition_name(c), text(e.mae),
                       text(e.p95), e.n);
    }
  } else {
    s += "effectiveness: not estimated (the model has no per-rotor heads)\n";
  }
  const DoubleFaults& d = m.double_faults;
  if (d.flights > 0) {
    s += fmt::format("double faults: {} flights; said (every rotor's condition) in {} of them, median / p95 {} / {} ms; "
                     "both rotors named in {}, {} / {} ms; {} of {} two-fault windows fully right\n",
                     d.flights, d.said.n - d.said.missed, text(d.said.median_ms, "{:.0f}"), text(d.said.p95_ms, "{:.0f}"),
                     d.named.n - d.named.missed, text(d.named.median_ms, "{:.0f}"), text(d.named.p95_ms, "{:.0f}"),
                     text(d.windows_right), d.windows);
  }
  return s;
}

}  // namespace rotorguard::evaluate
