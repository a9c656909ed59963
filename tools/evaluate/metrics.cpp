// compute_metrics() and metrics.json; the definitions are in metrics.hpp.
#include "evaluate/metrics.hpp"
#include "evaluate/metrics_json.hpp"

#include <boost/math/special_functions/gamma.hpp>

#include <algorithm>
#include <filesystem>
#include <cstdio>
#include <fstream>
#include <map>
#include <set>
#include <numeric>
#include <stdexcept>
#include <nlohmann/json.hpp>

namespace rotorguard::evaluate {
namespace {

using Json = nlohmann::ordered_json;

constexpr double kNsPerMs = 1e6;

double ratio(double num, double den) { return den > 0 ? num / den : kUndefined; }

// Windows of one label set: truth and predicted class per window.
ClassMetrics classify(const std::vector<std::string>& names, const std::vector<int>& truth,
                      const std::vector<int>& predicted) {
  const std::size_t k = names.size();
  ClassMetrics m;
  m.names = names;
  m.confusion.assign(k, std::vector<std::uint64_t>(k, 0));
  for (std::size_t i = 0; i < truth.size(); ++i) ++m.confusion[truth[i]][predicted[i]];

  std::uint64_t correct = 0;
  std::vector<std::uint64_t> predicted_as(k, 0);
  for (std::size_t t = 0; t < k; ++t) {
    correct += m.confusion[t][t];
    for (std::size_t p = 0; p < k; ++p) predicted_as[p] += m.confusion[t][p];
  }
  m.accuracy = ratio(static_cast<double>(correct), static_cast<double>(truth.size()));

  m.per_class.resize(k);
  double sum_p = 0, sum_r = 0, sum_f = 0;
  std::size_t supported = 0;
  for (std::size_t c = 0; c < k; ++c) {
    ClassStats& s = m.per_class[c];
    const double tp = static_cast<double>(m.confusion[c][c]);
    s.support = std::accumulate(m.confusion[c].begin(), m.confusion[c].end(), std::uint64_t{0});
    const double fn = static_cast<double>(s.support) - tp;
    const double fp = static_cast<double>(predicted_as[c]) - tp;
    s.precision = ratio(tp, tp + fp);
    s.recall = ratio(tp, tp + fn);
    s.f1 = ratio(2 * tp, 2 * tp + fp + fn);
    if (s.support > 0) {
      ++supported;
      sum_p += std::isnan(s.precision) ? 0.0 : s.precision;
      sum_r += s.recall;
      sum_f += s.f1;
    }
  }
  if (supported > 0) {
    m.macro_precision = sum_p / supported;
    m.macro_recall = sum_r / supported;
    m.macro_f1 = sum_f / supported;
  }
  return m;
}

struct Roc {
  double auc = kUndefined;
  RocCurve curve;
};

struct Scored {
  double score;
  bool positive;
};

// v is sorted here (it is the caller's buffer, reused across classes). One sort
// gives both: mid-ranks ascending for the Mann-Whitney U, and the ROC corners
// walking the same tie groups from the top score down, keeping only the corners
// the downsampling picks (no per-window arrays besides v).
Roc roc(std::vector<Scored>& v, std::size_t max_points) {
  const std::size_t n = v.size();
  std::size_t n_pos = 0;
  for (Scored& e : v) {
    if (std::isnan(e.score)) e.score = -std::numeric_limits<double>::infinity();  // NaN ranks lowest
    n_pos += e.positive ? 1 : 0;
  }
  const std::size_t n_neg = n - n_pos;
  Roc r;
  if (n_pos == 0 || n_neg == 0) return r;
  std::sort(v.begin(), v.end(), [](const Scored& a, const Scored& b) { return a.score < b.score; });

  double rank_sum_pos = 0;
  std::size_t groups = 0;
  for (std::size_t a = 0; a < n; ++groups) {
    std::size_t b = a, pos = 0;
    while (b < n && v[b].score == v[a].score) pos += v[b++].positive ? 1 : 0;
    const double mid_rank = (static_cast<double>(a + 1) + static_cast<double>(b)) / 2;  // 1-based ranks a+1..b
    rank_sum_pos += mid_rank * static_cast<double>(pos);
    a = b;
  }
  const double np = static_cast<double>(n_pos), nn = static_cast<double>(n_neg);
  r.auc = (rank_sum_pos - np * (np + 1) / 2) / (np * nn);

  // Corner k (k = 0 at (0,0), k = groups at (1,1)) is kept if it is the next of
  // max_points evenly spaced ones; the curve is monotone, so the shape survives.
  const std::size_t corners = groups + 1;
  const std::size_t keep = std::min(corners, std::max<std::size_t>(max_points, 2));
  std::size_t next = 0;  // index among the kept ones
  auto wanted = [&](std::size_t j) { return (j * (corners - 1) + (keep - 1) / 2) / (keep - 1); };
  auto emit = [&](std::size_t k, double fp, double tp) {
    while (next < keep && wanted(next) == k) {
      r.curve.fpr.push_back(fp / nn);
      r.curve.tpr.push_back(tp / np);
      ++next;
    }
  };
  r.curve.fpr.reserve(keep);
  r.curve.tpr.reserve(keep);
  emit(0, 0, 0);
  double tp = 0, fp = 0;
  std::size_t k = 0;
  for (std::size_t b = n; b > 0;) {
    std::size_t a = b;
    while (a > 0 && v[a - 1].score == v[b - 1].score) {
      --a;
      (v[a].positive ? tp : fp) += 1;
    }
    emit(++k, fp, tp);
    b = a;
  }
  return r;
}

// score(c, i): window i's score for class c; one class's scores are held at a time.
template <class Score>
void add_roc(ClassMetrics& m, const std::vector<int>& truth, Score score) {
  const std::size_t k = m.names.size(), n = truth.size();
  m.auc.assign(k, kUndefined);
  m.roc.assign(k, {});
  std::vector<Scored> v(n);
  for (std::size_t c = 0; c < k; ++c) {
    for (std::size_t i = 0; i < n; ++i) v[i] = {score(static_cast<int>(c), i), truth[i] == static_cast<int>(c)};
    Roc r = roc(v, kRocPoints);
    m.auc[c] = r.auc;
    m.roc[c] = std::move(r.curve);
  }
}

Roc roc_of(const std::vector<double>& scores, const std::vector<bool>& positive, std::size_t max_points) {
  std::vector<Scored> v(scores.size());
  for (std::size_t i = 0; i < v.size(); ++i) v[i] = {scores[i], positive[i]};
  return roc(v, max_points);
}

using detail::finish;

// Records one fault flight's outcome (latency or missed) in its condition and bin.
void record(LatencyTable& table, const FlightSummary& f, bool detected, double latency_ms) {
  ConditionLatency& c = table[condition_of(f.label) - 1];
  for (LatencyStats* s : {&c.all, &c.by_severity[severity_bin(f.severity)],
                          f.severity >= kFloorSeverity ? &c.at_least_floor : nullptr}) {
    if (s == nullptr) continue;
    ++s->n;
    if (detected) {
      s->latencies_ms.push_back(latency_ms);
    } else {
      ++s->missed;
    }
  }
}

std::uint64_t to_ns(double s) { return s <= 0 ? 0 : static_cast<std::uint64_t>(std::llround(s * 1e9)); }

// One flight's windows, ordered by stamp.
struct FlightWindows {
  std::vector<std::uint64_t> stamps;
  std::vector<int> truth, predicted;
};

// Latency of a fault flight: first window at or after the onset that is correct and holds.
using Holds = std::array<std::uint64_t, kFaultConditions>;

std::vector<int> conditions_of(const std::vector<int>& labels, std::size_t n) {
  std::vector<int> c(n);
  for (std::size_t i = 0; i < n; ++i) c[i] = condition_of(labels[i]);
  return c;
}

void fault_latency(const FlightSummary& f, const FlightWindows& w, const Holds& holds_ns, std::uint64_t release_ns,
                   Metrics& m) {
  const int condition = condition_of(f.label);
  const std::uint64_t hold_ns = holds_ns[condition - 1];
  const std::uint64_t onset_ns = to_ns(f.onset_s);
  const std::size_t n = w.stamps.size();
  std::vector<bool> label_ok(n), condition_ok(n);
  for (std::size_t i = 0; i < n; ++i) {
    const bool in_fault = w.truth[i] == f.label;
    label_ok[i] = in_fault && w.predicted[i] == f.label;
    condition_ok[i] = in_fault && condition_of(w.predicted[i]) == condition;
  }
  const auto first = std::lower_bound(w.stamps.begin(), w.stamps.end(), onset_ns) - w.stamps.begin();
  // A flight that ended before its onset never had its fault: no latency to count.
  const bool faulted = f.flown_s > f.onset_s;
  if (!faulted) ++m.ended_before_onset;
  for (auto [ok, table] : {std::pair{&label_ok, &m.latency}, std::pair{&condition_ok, &m.detection_latency}}) {
    if (!faulted) continue;
    const std::vector<bool> h = detail::holds(w.stamps, *ok, hold_ns);
    std::size_t i = static_cast<std::size_t>(first);
    while (i < n && !h[i]) ++i;
    const bool detected = i < n;
    record(*table, f, detected, detected ? static_cast<double>(w.stamps[i] - onset_ns) / kNsPerMs : 0.0);
  }

  // Pre-onset false alarms: windows before the onset; the onset cuts the data
  // unless the flight ended (crashed) before it.
  std::vector<std::uint64_t> pre_stamps(w.stamps.begin(), w.stamps.begin() + first);
  const std::vector<int> predicted = conditions_of(w.predicted, static_cast<std::size_t>(first));
  const bool cut = f.flown_s > f.onset_s;
  AlarmRate& pre = m.false_alarms.pre_onset;
  pre.alarms += detail::count_alarms(pre_stamps, predicted, holds_ns, cut ? onset_ns : detail::kNoCut, release_ns);
  pre.hours += std::max(0.0, std::min(f.onset_s, f.flown_s)) / 3600;
  ++pre.flights;
}

void nominal_alarms(const FlightSummary& f, const FlightWindows& w, const Holds& holds_ns, std::uint64_t release_ns,
                    Metrics& m) {
  const std::uint64_t alarms =
      detail::count_alarms(w.stamps, conditions_of(w.predicted, w.predicted.size()), holds_ns, detail::kNoCut, release_ns);
  const double hours = std::max(0.0, f.flown_s) / 3600;
  for (AlarmRate* r : {&m.false_alarms.overall, &m.false_alarms.by_turbulence[turbulence_level(f.turbulence_w20)]}) {
    r->alarms += alarms;
    r->hours += hours;
    ++r->flights;
  }
}

using detail::latency_json;
using detail::number;

Json latency_table_json(const LatencyTable& table) {
  Json j = Json::object();
  for (int c = 1; c <= kFaultConditions; ++c) {
    const ConditionLatency& cl = table[c - 1];
    Json e = latency_json(cl.all);
    Json bins = Json::object();
    for (int b = 0; b < kSeverityBins; ++b) bins[severity_bin_name(b)] = latency_json(cl.by_severity[b]);
    e["by_severity"] = std::move(bins);
    e[severity_floor_key()] = latency_json(cl.at_least_floor);
    j[condition_name(c)] = std::move(e);
  }
  return j;
}

Json rate_json(const AlarmRate& r) {
  return Json{{"per_hour", number(r.per_hour())},
              {"per_hour_95", Json::array({number(r.per_hour_low()), number(r.per_hour_high())})},
              {"alarms", r.alarms},
              {"hours", r.hours},
              {"flights", r.flights}};
}

}  // namespace

// chi2(q; 2k) / 2 is the gamma(k) distribution's q-quantile.
double AlarmRate::per_hour_low() const {
  if (!(hours > 0)) return kUndefined;
  return alarms == 0 ? 0.0 : boost::math::gamma_p_inv(static_cast<double>(alarms), 0.025) / hours;
}

double AlarmRate::per_hour_high() const {
  if (!(hours > 0)) return kUndefined;
  return boost::math::gamma_p_inv(static_cast<double>(alarms) + 1.0, 0.975) / hours;
}

int predicted_label(const std::array<float, kLabels>& p, double min_fault_probability,
                    const labels::ConditionThresholds& for_condition,
                    const labels::ConditionWeights& weight) noexcept {
  return labels::decide_label(p.data(), kLabels, min_fault_probability, for_condition, weight);
}

float margin(const std::array<float, kLabels>& p) noexcept {
  float top = -std::numeric_limits<float>::infinity(), second = top;
  for (float v : p) {
    if (v > top) {
      second = top;
      top = v;
    } else if (v > second) {
      second = v;
    }
  }
  return top - second;
}

std::string severity_floor_key() {
  char buf[48];
  std::snprintf(buf, sizeof buf, "severity_at_least_%.2f", kFloorSeverity);
  return buf;
}

const char* severity_bin_name(int bin) {
  static constexpr const char* kNames[kSeverityBins] = {"0.00-0.25", "0.25-0.50", "0.50-0.75", "0.75-1.00"};
  return bin >= 0 && bin < kSeverityBins ? kNames[bin] : "?";
}

int severity_bin(double s) noexcept {
  if (!(s >= 0.25)) return 0;  // also NaN
  if (s < 0.5) return 1;
  if (s < 0.75) return 2;
  return 3;
}

Turbulence turbulence_level(double w20) noexcept {
  if (!(w20 > 0)) return kTurbulenceNone;  // also NaN
  if (w20 < kLightModerateW20) return kTurbulenceLight;
  if (w20 < kModerateSevereW20) return kTurbulenceModerate;
  return kTurbulenceSevere;
}

const char* turbulence_name(int level) {
  static constexpr const char* kNames[kTurbulenceLevels] = {"none", "light", "moderate", "severe"};
  return level >= 0 && level < kTurbulenceLevels ? kNames[level] : "?";
}

namespace detail {

void finish(LatencyStats& s) {
  std::sort(s.latencies_ms.begin(), s.latencies_ms.end());
  s.median_ms = nearest_rank(s.latencies_ms, 50);
  s.p95_ms = nearest_rank(s.latencies_ms, 95);
}

nlohmann::json number(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

void add_to_metrics_json(const std::string& path, const std::string& key, const nlohmann::json& value) {
  nlohmann::json j;
  {
    std::ifstream in(path);
    if (!in) throw std::runtime_error(path + ": cannot read");
    j = nlohmann::json::parse(in);
  }
  j[key] = value;
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp);
    out << j.dump(2) << "\n";
    if (!out) throw std::runtime_error(tmp + ": cannot write");
  }
  std::filesystem::rename(tmp, path);
}

nlohmann::json latency_json(const LatencyStats& s) {
  return nlohmann::json{{"median", number(s.median_ms)}, {"p95", number(s.p95_ms)}, {"missed", s.missed},
                        {"detected", s.n - s.missed},    {"n", s.n}};
}

double roc_auc(const std::vector<double>& scores, const std::vector<bool>& positive) {
  return roc_of(scores, positive, kRocPoints).auc;
}

RocCurve roc_curve(const std::vector<double>& scores, const std::vector<bool>& positive, std::size_t max_points) {
  return roc_of(scores, positive, max_points).curve;
}

double nearest_rank(const std::vector<double>& sorted, double p) {
  if (sorted.empty()) return kUndefined;
  const double rank = std::ceil(p / 100 * static_cast<double>(sorted.size()));
  const std::size_t r = static_cast<std::size_t>(std::clamp(rank, 1.0, static_cast<double>(sorted.size())));
  return sorted[r - 1];
}

std::vector<bool> holds(const std::vector<std::uint64_t>& stamps, const std::vector<bool>& ok, std::uint64_t hold_ns,
                        std::uint64_t cut_ns) {
  const std::size_t n = stamps.size();
  std::vector<bool> h(n, false);
  std::size_t next_bad = n;  // first j >= i with !ok[j]
  for (std::size_t i = n; i-- > 0;) {
    if (!ok[i]) {
      next_bad = i;
      continue;
    }
    const std::uint64_t until = stamps[i] > kNoCut - hold_ns ? kNoCut : stamps[i] + hold_ns;
    // Unbroken up to `until`, and the data reach it: a run that the flight's
    // end cuts short never held (the live debouncer raises nothing there).
    // (A cut is not an end of data: before_cut decides there.)
    const bool unbroken = next_bad == n ? cut_ns != kNoCut || stamps[n - 1] >= until : stamps[next_bad] > until;
    const bool before_cut = cut_ns == kNoCut || until < cut_ns;
    h[i] = unbroken && before_cut;
  }
  return h;
}

std::uint64_t count_alarms(const std::vector<std::uint64_t>& stamps, const std::vector<int>& conditions,
                           const std::array<std::uint64_t, kFaultConditions>& hold_ns, std::uint64_t cut_ns,
                           std::uint64_t release_ns) {
  const std::size_t n = conditions.size();
  std::vector<bool> fault(n);
  for (std::size_t i = 0; i < n; ++i) fault[i] = conditions[i] != 0;
  // "not hover" holds at i for each distinct hold (at most five passes).
  std::map<std::uint64_t, std::vector<bool>> held;
  for (std::uint64_t h : hold_ns) held.try_emplace(h, holds(stamps, fault, h, cut_ns));
  std::uint64_t alarms = 0;
  bool counted = false;  // an alarm is up (raised and not yet released)
  bool hover_run = false;
  std::uint64_t hover_since = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (!fault[i]) {
      if (!hover_run) hover_since = stamps[i];
      hover_run = true;
      if (stamps[i] - hover_since >= release_ns) counted = false;
      continue;
    }
    hover_run = false;
    if (!counted && held.at(hold_ns[conditions[i] - 1])[i]) {
      ++alarms;
      counted = true;
    }
  }
  return alarms;
}

}  // namespace detail

Metrics compute_metrics(const std::vector<WindowPrediction>& windows, const std::vector<FlightSummary>& flights,
                        const EvalOptions& options) {
  for (int c = 1; c <= kFaultConditions; ++c) {
    const double h = options.hold_for(c);
    if (!std::isfinite(h) || h < 0) {
      throw std::invalid_argument(std::string("hold_ms of ") + condition_name(c) + " must be a finite number >= 0, not " +
                                  std::to_string(h));
    }
  }
  Metrics m;
  m.options = options;
  m.windows = windows.size();
  m.flights = flights.size();

  std::set<std::uint32_t> unlabelled;
  for (const FlightSummary& f : flights)
    if (!f.labelled) unlabelled.insert(f.flight);
  const std::size_t n = windows.size();
  std::vector<int> truth21(n), pred21(n), truth6(n), pred6(n);
  // The windows the class figures count: all but the unlabelled flights'.
  std::vector<std::size_t> kept;
  kept.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    const WindowPrediction& w = windows[i];
    if (!unlabelled.count(w.flight)) kept.push_back(i);
    if (!valid_label(w.truth)) {
      throw std::invalid_argument("window " + std::to_string(i) + " (flight " + std::to_string(w.flight) +
                                  "): truth label " + std::to_string(w.truth) + " is not one of the 21");
    }
    truth21[i] = w.truth;
    pred21[i] = predicted_label(w.probabilities, options.min_fault_probability, options.min_fault_probability_for, options.condition_weight);
    truth6[i] = condition_of(truth21[i]);
    pred6[i] = condition_of(pred21[i]);
  }
  const auto pick = [&](const std::vector<int>& v) {
    std::vector<int> out;
    out.reserve(kept.size());
    for (std::size_t i : kept) out.push_back(v[i]);
    return out;
  };
  const std::vector<int> k_truth21 = pick(truth21), k_pred21 = pick(pred21), k_truth6 = pick(truth6),
                         k_pred6 = pick(pred6);
  m.labels = classify(label_names(), k_truth21, k_pred21);
  m.conditions = classify(condition_names(), k_truth6, k_pred6);
  add_roc(m.labels, k_truth21, [&](int l, std::size_t i) { return double{windows[kept[i]].probabilities[l]}; });
  add_roc(m.conditions, k_truth6, [&](int c, std::size_t i) {
    double sum = 0;
    for (int l = 0; l < kLabels; ++l) sum += condition_of(l) == c ? windows[kept[i]].probabilities[l] : 0.0;
    return sum;
  });

  std::map<std::uint32_t, const FlightSummary*> summaries;
  for (const FlightSummary& f : flights) {
    if (!summaries.emplace(f.flight, &f).second) {
      throw std::invalid_argument("flight " + std::to_string(f.flight) + " has two summaries");
    }
    if (!valid_label(f.label)) {
      throw std::invalid_argument("flight " + std::to_string(f.flight) + ": label " + std::to_string(f.label) +
                                  " is not one of the 21");
    }
    if (f.label != 0 && !std::isfinite(f.onset_s)) {
      throw std::invalid_argument("fault flight " + std::to_string(f.flight) + " has no onset");
    }
  }
  std::map<std::uint32_t, std::vector<std::size_t>> by_flight;
  for (std::size_t i = 0; i < n; ++i) {
    if (summaries.count(windows[i].flight)) by_flight[windows[i].flight].push_back(i);
  }

  Holds hold_ns{};
  for (int c = 1; c <= kFaultConditions; ++c) {
    hold_ns[c - 1] = static_cast<std::uint64_t>(std::llround(options.hold_for(c) * kNsPerMs));
  }
  const auto release_ns = static_cast<std::uint64_t>(std::llround(std::max(0.0, options.release_ms) * kNsPerMs));
  for (const auto& [id, f] : summaries) {
    std::vector<std::size_t>& idx = by_flight[id];
    std::stable_sort(idx.begin(), idx.end(),
                     [&](std::size_t a, std::size_t b) { return windows[a].stamp_ns < windows[b].stamp_ns; });
    FlightWindows w;
    labels::ArmGate gate;
    gate.configure(options.arm_in_air_only, options.arm_after_takeoff_ms);
    std::size_t next_phase = 0;
    for (std::size_t i : idx) {
      const std::uint64_t stamp = windows[i].stamp_ns;
      for (; next_phase < f->phases.size() && f->phases[next_phase].first <= stamp; ++next_phase)
        gate.report(f->phases[next_phase].first, f->phases[next_phase].second);
      const bool armed = gate.armed(stamp);
      if (!armed) ++m.grounded_windows;
      w.stamps.push_back(stamp);
      w.truth.push_back(truth21[i]);
      w.predicted.push_back(armed ? pred21[i] : 0);
    }
    if (!f->labelled) {
      m.unlabelled.alarms +=
          detail::count_alarms(w.stamps, conditions_of(w.predicted, w.predicted.size()), hold_ns, detail::kNoCut, release_ns);
      m.unlabelled.hours += std::max(0.0, f->flown_s) / 3600;
      ++m.unlabelled.flights;
    } else if (f->label == 0) {
      ++m.nominal_flights;
      nominal_alarms(*f, w, hold_ns, release_ns, m);
    } else {
      ++m.fault_flights;
      fault_latency(*f, w, hold_ns, release_ns, m);
    }
  }
  for (LatencyTable* t : {&m.latency, &m.detection_latency}) {
    for (ConditionLatency& c : *t) {
      finish(c.all);
      for (LatencyStats& s : c.by_severity) finish(s);
      finish(c.at_least_floor);
    }
  }
  if (options.six_classes) {  // no rotor: no 21-label figures
    m.labels = ClassMetrics{};
    m.latency = LatencyTable{};
  }
  return m;
}

void write_metrics_json(const Metrics& m, const std::string& path) {
  Json j;
  j["classes"] = m.options.six_classes ? 6 : 21;
  j["accuracy_6"] = number(m.conditions.accuracy);
  j["accuracy_21"] = number(m.labels.accuracy);
  j["windows"] = m.windows;
  j["flights"] = m.flights;
  j["fault_flights"] = m.fault_flights;
  j["fault_flights_ended_before_onset"] = m.ended_before_onset;
  j["nominal_flights"] = m.nominal_flights;
  j["unlabelled_flights"] = rate_json(m.unlabelled);  // their alarms: no truth to call them false or right
  Json holds = Json::object();
  for (int c = 1; c <= kFaultConditions; ++c) holds[condition_name(c)] = m.options.hold_for(c);
  Json own = Json::object();
  for (int c = 1; c <= kFaultConditions; ++c) {
    if (m.options.min_fault_probability_for[c - 1] >= 0.0) own[condition_name(c)] = m.options.min_fault_probability_for[c - 1];
  }
  j["options"] = Json{{"hold_ms", std::move(holds)},
                      {"min_fault_probability", m.options.min_fault_probability},
                      {"min_fault_probability_for", std::move(own)},
                      {"weight_for", [&] {
                         Json w = Json::object();
                         for (int c = 1; c <= kFaultConditions; ++c) {
                           if (m.options.condition_weight[c - 1] != 1.0) w[condition_name(c)] = m.options.condition_weight[c - 1];
                         }
                         return w;
                       }()},
                      {"release_ms", m.options.release_ms},
                      {"arm", m.options.arm_in_air_only ? "in-air" : "always"},
                      {"arm_after_takeoff_ms", m.options.arm_after_takeoff_ms}};
  j["grounded_windows"] = m.grounded_windows;

  Json per_class = Json::object(), macro = Json::object(), auc = Json::object(), curves = Json::object();
  for (const auto& [key, cm] : {std::pair<const char*, const ClassMetrics*>{"6", &m.conditions}, {"21", &m.labels}}) {
    Json pc = Json::object(), a = Json::object(), cv = Json::object();
    for (std::size_t c = 0; c < cm->names.size(); ++c) {
      const ClassStats& s = cm->per_class[c];
      pc[cm->names[c]] = Json{{"precision", number(s.precision)},
                              {"recall", number(s.recall)},
                              {"f1", number(s.f1)},
                              {"support", s.support}};
      a[cm->names[c]] = number(cm->auc[c]);
      if (!cm->roc[c].fpr.empty()) cv[cm->names[c]] = Json{{"fpr", cm->roc[c].fpr}, {"tpr", cm->roc[c].tpr}};
    }
    per_class[key] = std::move(pc);
    macro[key] = Json{{"precision", number(cm->macro_precision)},
                      {"recall", number(cm->macro_recall)},
                      {"f1", number(cm->macro_f1)}};
    auc[key] = std::move(a);
    curves[key] = std::move(cv);
    const std::string suffix = std::string("_") + key;
    j["labels" + suffix] = cm->names;
    j["confusion" + suffix] = cm->confusion;
  }
  j["per_class"] = std::move(per_class);
  j["macro_avg"] = std::move(macro);
  j["roc_auc"] = std::move(auc);
  j["roc_curves"] = std::move(curves);
  j["latency_ms"] = latency_table_json(m.latency);
  j["detection_latency_ms"] = latency_table_json(m.detection_latency);

  const FalseAlarms& fa = m.false_alarms;
  Json by_turbulence = Json::object(), detail = Json::object();
  for (int l = 0; l < kTurbulenceLevels; ++l) {
    by_turbulence[turbulence_name(l)] = number(fa.by_turbulence[l].per_hour());
    detail[turbulence_name(l)] = rate_json(fa.by_turbulence[l]);
  }
  j["false_alarms_per_hour"] = Json{{"overall", number(fa.overall.per_hour())},
                                    {"overall_95", Json::array({number(fa.overall.per_hour_low()),
                                                                number(fa.overall.per_hour_high())})},
                                    {"by_turbulence", std::move(by_turbulence)},
                                    {"alarms", fa.overall.alarms},
                                    {"hours", fa.overall.hours},
                                    {"flights", fa.overall.flights},
                                    {"by_turbulence_detail", std::move(detail)},
                                    {"pre_onset", rate_json(fa.pre_onset)}};

  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw std::runtime_error(path + ": cannot open for writing");
  out << j.dump(2) << '\n';
  out.close();
  if (!out) throw std::runtime_error(path + ": write failed");
}

}  // namespace rotorguard::evaluate
