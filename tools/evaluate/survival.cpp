#include "evaluate/survival.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>

#include "evaluate/labels.hpp"
#include "evaluate/metrics_json.hpp"

namespace rotorguard::evaluate {
namespace {

using Json = nlohmann::json;

TimeStats stats_of(std::vector<double> v) {
  TimeStats s;
  s.n = v.size();
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  s.median = detail::nearest_rank(v, 50);
  s.p95 = detail::nearest_rank(v, 95);
  s.max = v.back();
  return s;
}

void count(SurvivalCell& c, const SurvivalFlight& f) {
  ++c.flights;
  c.crashed += f.crashed ? 1 : 0;
  c.landed += f.landed ? 1 : 0;
}

std::string pct(const SurvivalCell& c) {
  return c.flights ? fmt::format("{:.1f}% ({}/{})", 100 * c.survival(), c.flights - c.crashed, c.flights) : "-";
}
// A bin's name for the report: ">= 1.30" as "&ge; 1.30", as the severity's is.
std::string html_escape(const std::string& t) {
  std::string out;
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (t.compare(i, 2, ">=") == 0) {
      out += "&ge;";
      ++i;
    } else {
      out += t[i] == '<' ? "&lt;" : t[i] == '>' ? "&gt;" : std::string(1, t[i]);
    }
  }
  return out;
}
std::string seconds(double v) { return std::isfinite(v) ? fmt::format("{:.3f}", v) : "-"; }
std::string metres(double v) { return std::isfinite(v) ? fmt::format("{:.2f}", v) : "-"; }
using detail::number;
Json cell_json(const SurvivalCell& c) {
  return Json{{"flights", c.flights}, {"crashed", c.crashed}, {"landed", c.landed}, {"survival", number(c.survival())}};
}
Json time_json(const TimeStats& t) {
  return Json{{"n", t.n}, {"median_s", number(t.median)}, {"p95_s", number(t.p95)}, {"max_s", number(t.max)}};
}

}  // namespace

int margin_bin(double m) {
  if (!std::isfinite(m)) return -1;
  return m < 1.1 ? 0 : m < 1.2 ? 1 : m < 1.3 ? 2 : 3;
}

const char* margin_bin_name(int bin) {
  static const char* const names[kMarginBins] = {"< 1.10", "1.10-1.20", "1.20-1.30", ">= 1.30"};
  return bin >= 0 && bin < kMarginBins ? names[bin] : "unknown";
}

SurvivalMetrics compute_survival(const std::vector<SurvivalFlight>& flights) {
  SurvivalMetrics m;
  bool on = false, off = false;
  std::map<std::uint32_t, const SurvivalFlight*> by_id;
  std::array<std::vector<double>, 6> alarm, reaction, touchdown, lost_m;
  for (const SurvivalFlight& f : flights) {
    if (f.reaction < 0) continue;
    by_id[f.flight] = &f;
    (f.reaction ? on : off) = true;
    const int r = f.reaction;
    const auto c = static_cast<std::size_t>(std::clamp(f.condition, 0, 5));
    if (c != 0 && std::isfinite(f.onset_s) && std::isfinite(f.end_s) && f.end_s < f.onset_s) {
      ++m.ended_before_onset[std::size_t(r)];  // its fault never flew: nothing to survive
      continue;
    }
    count(m.by_condition[r][c], f);
    if (c != 0) count(m.by_severity[r][c][std::size_t(severity_bin(f.severity))], f);
    if (c == 5 && f.hover_mission) count(m.failure_in_hover[r], f);
    if (const int b = margin_bin(f.three_rotor_margin); c == 5 && b >= 0) {
      count(m.failure_by_margin[r][std::size_t(b)], f);
      if (f.hover_mission) count(m.failure_in_hover_by_margin[r][std::size_t(b)], f);
    }
    if (c == 2 && f.severity >= 0.3) count(m.abrupt_from_30[r], f);
    if (!r) continue;
    if (c == 0) {
      ++m.nominal;
      m.nominal_reacted += std::isfinite(f.reaction_s) ? 1 : 0;
      m.nominal_crashed += f.crashed ? 1 : 0;
      continue;
    }
    m.reacted_before_onset += f.reaction_before_onset ? 1 : 0;
    if (std::isfinite(f.alarm_s)) alarm[c].push_back(f.alarm_s - f.onset_s);
    if (std::isfinite(f.reaction_s)) reaction[c].push_back(f.reaction_s - f.onset_s);
    if (std::isfinite(f.touchdown_s)) touchdown[c].push_back(f.touchdown_s - f.onset_s);
    if (std::isfinite(f.altitude_lost)) lost_m[c].push_back(f.altitude_lost);
  }
  if (!on && !off) {
    throw std::invalid_argument("no flight says whether its controller reacted (not a campaign flown with "
                                "rotorguard-campaign --fault-reaction on|paired)");
  }
  m.paired = on && off;
  for (std::size_t c = 0; c < 6; ++c) {
    m.to_alarm[c] = stats_of(alarm[c]);
    m.to_reaction[c] = stats_of(reaction[c]);
    m.to_touchdown[c] = stats_of(touchdown[c]);
    m.altitude_lost[c] = stats_of(lost_m[c]);
  }
  for (const auto& [id, f] : by_id) {
    if (f->reaction != 0 || !f->twin_of) continue;
    const auto it = by_id.find(f->twin_of);
    if (it == by_id.end()) continue;
    const bool before = std::isfinite(f->onset_s) && std::isfinite(f->end_s) && f->end_s < f->onset_s;
    if (before) continue;
    const SurvivalFlight& with = *it->second;
    if (!std::isfinite(with.reaction_s) && !with.reaction_before_onset) {
      m.differ_unreacted += f->crashed != with.crashed ? 1 : 0;
      continue;
    }
    m.saved += f->crashed && !with.crashed ? 1 : 0;
    m.lost += !f->crashed && with.crashed ? 1 : 0;
  }
  return m;
}

std::string survival_text(const SurvivalMetrics& m) {
  std::string s = "survival (no crash) with the fault reaction" + std::string(m.paired ? " | without" : "") + ":\n";
  for (int c = 0; c < 6; ++c) {
    if (!m.by_condition[1][std::size_t(c)].flights && !m.by_condition[0][std::size_t(c)].flights) continue;
    s += fmt::format("  {:12s} {}{}\n", condition_name(c), pct(m.by_condition[1][std::size_t(c)]),
                     m.paired ? " | " + pct(m.by_condition[0][std::size_t(c)]) : "");
  }
  s += fmt::format("  failure in a hover mission {}{}; abrupt >= 0.3 {}{}\n", pct(m.failure_in_hover[1]),
                   m.paired ? " | " + pct(m.failure_in_hover[0]) : "", pct(m.abrupt_from_30[1]),
                   m.paired ? " | " + pct(m.abrupt_from_30[0]) : "");
  for (int b = 0; b < kMarginBins; ++b) {
    const auto j = std::size_t(b);
    if (!m.failure_by_margin[1][j].flights && !m.failure_by_margin[0][j].flights) continue;
    s += fmt::format("  failure, three rotors' thrust / weight {:9s}: {}{}; in a hover mission {}{}\n",
                     margin_bin_name(b), pct(m.failure_by_margin[1][j]),
                     m.paired ? " | " + pct(m.failure_by_margin[0][j]) : "", pct(m.failure_in_hover_by_margin[1][j]),
                     m.paired ? " | " + pct(m.failure_in_hover_by_margin[0][j]) : "");
  }
  for (int c = 1; c < 6; ++c) {
    const auto k = std::size_t(c);
    if (!m.to_reaction[k].n && !m.to_alarm[k].n) continue;
    s += fmt::format("  {:12s} onset to alarm median {} p95 {} s, to reaction {} / {} s, to touchdown {} / {} s ({} "
                     "landed); altitude lost median {} p95 {} max {} m\n",
                     condition_name(c), seconds(m.to_alarm[k].median), seconds(m.to_alarm[k].p95),
                     seconds(m.to_reaction[k].median), seconds(m.to_reaction[k].p95), seconds(m.to_touchdown[k].median),
                     seconds(m.to_touchdown[k].p95), m.to_touchdown[k].n, metres(m.altitude_lost[k].median),
                     metres(m.altitude_lost[k].p95), metres(m.altitude_lost[k].max));
  }
  s += fmt::format("  nominal flights with the reaction: {}, reacted to (false alarms acted on) {}, lost {}; fault "
                   "flights reacted to before their onset {}\n",
                   m.nominal, m.nominal_reacted, m.nominal_crashed, m.reacted_before_onset);
  if (m.ended_before_onset[0] + m.ended_before_onset[1]) {
    s += fmt::format("  fault flights that ended before their fault began (not counted): {} with the reaction, {} without\n",
                     m.ended_before_onset[1], m.ended_before_onset[0]);
  }
  if (m.paired) {
    s += fmt::format("  paired twins: {} saved by the reaction, {} lost by it; {} differ with no reaction (the plants' integrators)\n",
                     m.saved, m.lost, m.differ_unreacted);
  }
  return s;
}

std::string survival_html(const SurvivalMetrics& m) {
  std::string s =
      "<h2>Survival with the fault reaction</h2>\n<p class=\"note\">The controller acted on the live detector's "
      "debounced alarm (rotorguard-campaign --fault-reaction); the plant's touchdown judgement is the referee: a "
      "flight survives unless it hit the ground beyond its vehicle's crash speed or tilt. Landed: touched down under "
      "control after the onset; the others still flew at the end." +
      std::string(m.paired ? " Each flight was flown twice, the same faults, winds and missions: with the reaction "
                             "and without." : "") +
      " Times from the fault's onset, over the flights with the reaction; altitude lost: from the onset to its "
      "lowest within 1 s after the reaction (a landing reaction's 0.7 m/s descent included).</p>\n"
      "<table class=\"num\">\n<tr><th>condition</th><th>severity</th><th>with: flights</th><th>crashed</th>"
      "<th>landed</th><th>survival</th>" +
      std::string(m.paired ? "<th>without: flights</th><th>crashed</th><th>survival</th>" : "") + "</tr>\n";
  const auto row = [&](const std::string& name, const std::string& bin, const SurvivalCell& with,
                       const SurvivalCell& without) {
    std::string r = "<tr><td>" + name + "</td><td>" + bin + "</td><td>" + std::to_string(with.flights) + "</td><td>" +
                    std::to_string(with.crashed) + "</td><td>" + std::to_string(with.landed) + "</td><td>" +
                    (with.flights ? fmt::format("{:.1f}%", 100 * with.survival()) : "-") + "</td>";
    if (m.paired) {
      r += "<td>" + std::to_string(without.flights) + "</td><td>" + std::to_string(without.crashed) + "</td><td>" +
           (without.flights ? fmt::format("{:.1f}%", 100 * without.survival()) : "-") + "</td>";
    }
    return r + "</tr>\n";
  };
  for (int c = 0; c < 6; ++c) {
    const auto k = std::size_t(c);
    if (!m.by_condition[1][k].flights && !m.by_condition[0][k].flights) continue;
    s += row(condition_name(c), "all", m.by_condition[1][k], m.by_condition[0][k]);
    if (c == 0) continue;
    for (int b = 0; b < kSeverityBins; ++b) {
      const auto j = std::size_t(b);
      if (m.by_severity[1][k][j].flights || m.by_severity[0][k][j].flights) {
        s += row("", severity_bin_name(b), m.by_severity[1][k][j], m.by_severity[0][k][j]);
      }
    }
  }
  s += row("failure, hover mission", "1.00", m.failure_in_hover[1], m.failure_in_hover[0]);
  s += row("abrupt", "&ge; 0.30", m.abrupt_from_30[1], m.abrupt_from_30[0]);
  // The bins with flights, the group's name on the first of them.
  using MarginCells = std::array<std::array<SurvivalCell, kMarginBins>, 2>;
  const auto margin_rows = [&](const std::string& name, const MarginCells& cells) {
    bool named = false;
    for (std::size_t j = 0; j < std::size_t(kMarginBins); ++j) {
      if (!cells[1][j].flights && !cells[0][j].flights) continue;
      s += row(named ? "" : name, html_escape(margin_bin_name(int(j))), cells[1][j], cells[0][j]);
      named = true;
    }
  };
  margin_rows("failure, by three rotors' thrust / weight", m.failure_by_margin);
  margin_rows("failure, hover mission, by thrust / weight", m.failure_in_hover_by_margin);
  s += "</table>\n<table class=\"num\">\n<tr><th>condition</th><th>onset to alarm: median</th><th>p95</th>"
       "<th>to reaction: median</th><th>p95</th><th>to touchdown: median</th><th>p95</th><th>landed</th>"
       "<th>altitude lost: median</th><th>p95</th><th>max</th></tr>\n";
  for (int c = 1; c < 6; ++c) {
    const auto k = std::size_t(c);
    if (!m.to_reaction[k].n && !m.to_alarm[k].n) continue;
    s += "<tr><td>" + std::string(condition_name(c)) + "</td><td>" + seconds(m.to_alarm[k].median) + " s</td><td>" +
         seconds(m.to_alarm[k].p95) + " s</td><td>" + seconds(m.to_reaction[k].median) + " s</td><td>" +
         seconds(m.to_reaction[k].p95) + " s</td><td>" + seconds(m.to_touchdown[k].median) + " s</td><td>" +
         seconds(m.to_touchdown[k].p95) + " s</td><td>" + std::to_string(m.to_touchdown[k].n) + "</td><td>" +
         metres(m.altitude_lost[k].median) + " m</td><td>" + metres(m.altitude_lost[k].p95) + " m</td><td>" +
         metres(m.altitude_lost[k].max) + " m</td></tr>\n";
  }
  s += "</table>\n<p>Nominal flights with the reaction: " + std::to_string(m.nominal) + "; a false alarm acted on in " +
       std::to_string(m.nominal_reacted) + ", lost " + std::to_string(m.nominal_crashed) +
       ". Fault flights reacted to before their onset: " + std::to_string(m.reacted_before_onset) +
       ". Fault flights that ended before their fault began (not counted): " +
       std::to_string(m.ended_before_onset[1]) + " with the reaction, " + std::to_string(m.ended_before_onset[0]) +
       " without." +
       (m.paired ? " Twins: " + std::to_string(m.saved) + " flights saved by the reaction, " + std::to_string(m.lost) +
                       " lost by it; " + std::to_string(m.differ_unreacted) +
                       " differ with no reaction (the plants' integrators)."
                 : std::string()) +
       "</p>\n";
  return s;
}

void add_survival_json(const SurvivalMetrics& m, const std::string& path) {
  Json s;
  s["paired"] = m.paired;
  for (int r = 0; r < 2; ++r) {
    const char* side = r ? "with_reaction" : "without_reaction";
    if (!r && !m.paired) continue;
    Json& out = s[side];
    for (int c = 0; c < 6; ++c) {
      const auto k = std::size_t(c);
      if (!m.by_condition[r][k].flights) continue;
      Json cj = cell_json(m.by_condition[r][k]);
      for (int b = 0; b < kSeverityBins && c > 0; ++b) {
        const SurvivalCell& e = m.by_severity[r][k][std::size_t(b)];
        if (e.flights) cj["by_severity"][severity_bin_name(b)] = cell_json(e);
      }
      out["by_condition"][condition_name(c)] = cj;
    }
    out["failure_in_hover"] = cell_json(m.failure_in_hover[r]);
    out["abrupt_from_30"] = cell_json(m.abrupt_from_30[r]);
    for (int b = 0; b < kMarginBins; ++b) {
      const auto j = std::size_t(b);
      if (m.failure_by_margin[r][j].flights) {
        out["failure_by_three_rotor_margin"][margin_bin_name(b)] = cell_json(m.failure_by_margin[r][j]);
      }
      if (m.failure_in_hover_by_margin[r][j].flights) {
        out["failure_in_hover_by_three_rotor_margin"][margin_bin_name(b)] = cell_json(m.failure_in_hover_by_margin[r][j]);
      }
    }
  }
  for (int c = 1; c < 6; ++c) {
    const auto k = std::size_t(c);
    if (!m.to_reaction[k].n && !m.to_alarm[k].n) continue;
    s["times"][condition_name(c)] = Json{{"onset_to_alarm", time_json(m.to_alarm[k])},
                                         {"onset_to_reaction", time_json(m.to_reaction[k])},
                                         {"onset_to_touchdown", time_json(m.to_touchdown[k])},
                                         {"altitude_lost_m", Json{{"n", m.altitude_lost[k].n},
                                                                  {"median", number(m.altitude_lost[k].median)},
                                                                  {"p95", number(m.altitude_lost[k].p95)},
                                                                  {"max", number(m.altitude_lost[k].max)}}}};
  }
  s["nominal"] = Json{{"flights", m.nominal}, {"reacted", m.nominal_reacted}, {"crashed", m.nominal_crashed}};
  s["reacted_before_onset"] = m.reacted_before_onset;
  s["ended_before_onset"] = Json{{"with_reaction", m.ended_before_onset[1]}, {"without_reaction", m.ended_before_onset[0]}};
  if (m.paired) s["twins"] = Json{{"saved", m.saved}, {"lost", m.lost}, {"differ_unreacted", m.differ_unreacted}};
  detail::add_to_metrics_json(path, "survival", s);
}

}  // namespace rotorguard::evaluate
