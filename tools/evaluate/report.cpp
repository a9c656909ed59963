// write_report(): the SVG plots and index.html (report.hpp).
#include "evaluate/report.hpp"

#include <algorithm>
#include <cmath>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <set>
#include <stdexcept>

#include "evaluate/svg.hpp"

namespace rotorguard::evaluate {
namespace {

namespace fs = std::filesystem;
using svg::Axes;
using svg::Document;
using svg::LegendEntry;
using svg::num;

constexpr const char* kWhite = "#ffffff";
constexpr const char* kHeatHigh = "#08306b";
constexpr const char* kPreOnsetColour = "#E69F00";
constexpr const char* kOnsetColour = "#c0392b";
constexpr const char* kXyzColours[3] = {"#0072B2", "#D55E00", "#009E73"};

bool defined(double v) { return std::isfinite(v); }

// Compact counts for small heatmap cells: 987, 12.3k, 1.2M.
std::string compact(std::uint64_t n) {
  if (n < 10000) return std::to_string(n);
  if (n < 1000000) return num(static_cast<double>(n) / 1e3, n < 100000 ? 1 : 0) + "k";
  return num(static_cast<double>(n) / 1e6, 1) + "M";
}

std::string ms_text(double ms) { return defined(ms) ? num(ms, ms < 100 ? 1 : 0) : "–"; }
// A rate with 3 significant digits or so: 0.25, 3.14, 42.1, 720.
std::string rate_text(double v) { return defined(v) ? num(v, v < 10 ? 2 : v < 100 ? 1 : 0) : "–"; }

// ---------------------------------------------------------------- confusion

Document confusion_svg(const ClassMetrics& m, const std::string& title) {
  const std::size_t k = m.names.size();
  const bool small = k > 8;
  const double cell = small ? 40 : 76, left = small ? 160 : 120, top = 56;
  std::size_t longest = 0;
  for (const std::string& n : m.names) longest = std::max(longest, n.size());
  const double label_room = (small ? 7.0 : 8.0) * static_cast<double>(longest) * 0.72 + 20;
  const double legend_w = 90;
  Document doc(left + cell * static_cast<double>(k) + legend_w + 20, top + cell * static_cast<double>(k) + label_room + 40);
  doc.text(left, 28, title, 16, "start", "font-weight=\"bold\"");
  doc.text(left, 46, "rows: truth, columns: predicted; colour: share of the row (recall on the diagonal)", 12, "start",
           "fill=\"#666666\"");

  for (std::size_t t = 0; t < k; ++t) {
    std::uint64_t row = 0;
    for (std::uint64_t c : m.confusion[t]) row += c;
    for (std::size_t p = 0; p < k; ++p) {
      const std::uint64_t c = m.confusion[t][p];
      const double share = row > 0 ? static_cast<double>(c) / static_cast<double>(row) : 0.0;
      const double x = left + cell * static_cast<double>(p), y = top + cell * static_cast<double>(t);
      doc.rect(x, y, cell, cell, svg::mix(kWhite, kHeatHigh, share), "stroke=\"#ffffff\" stroke-width=\"1\"");
      const std::string ink = share > 0.5 ? "#ffffff" : (c == 0 ? "#b0b0b0" : "#222222");
      if (small) {
        doc.text(x + cell / 2, y + cell / 2 + 4, compact(c), 10.5, "middle", "fill=\"" + ink + "\"");
      } else {
        doc.text(x + cell / 2, y + cell / 2 - 1, compact(c), 14, "middle", "fill=\"" + ink + "\"");
        if (row > 0) doc.text(x + cell / 2, y + cell / 2 + 16, num(100 * share, 1) + "%", 11, "middle", "fill=\"" + ink + "\"");
      }
    }
    doc.text(left - 8, top + cell * (static_cast<double>(t) + 0.5) + 4, m.names[t], small ? 11 : 13, "end");
  }
  const double bottom = top + cell * static_cast<double>(k);
  for (std::size_t p = 0; p < k; ++p) {
    const double x = left + cell * (static_cast<double>(p) + 0.5), y = bottom + 10;
    doc.text(x, y, m.names[p], small ? 11 : 13, "end",
             "transform=\"rotate(-50 " + num(x, 1) + " " + num(y, 1) + ")\" dominant-baseline=\"middle\"");
  }
  doc.rect(left, top, cell * static_cast<double>(k), cell * static_cast<double>(k), "none",
           "stroke=\"#333333\" stroke-width=\"1\"");
  doc.vtext(18, top + cell * static_cast<double>(k) / 2, "truth", 13);
  doc.text(left + cell * static_cast<double>(k) / 2, doc.height() - 10, "predicted", 13, "middle");

  // Colour scale.
  const double lx = left + cell * static_cast<double>(k) + 24, lh = std::min(200.0, cell * static_cast<double>(k));
  doc.rect(lx, top, 16, lh, "url(#" + doc.vertical_gradient(kWhite, kHeatHigh) + ")",
           "stroke=\"#333333\" stroke-width=\"1\"");
  for (int i = 0; i <= 4; ++i) {
    doc.text(lx + 22, top + lh - lh * i / 4.0 + 4, std::to_string(25 * i) + "%", 11);
  }
  return doc;
}

// ---------------------------------------------------------------- ROC

std::string auc_text(double auc) { return defined(auc) ? num(auc, 3) : "n/a"; }

// The lowest TPR of any curve at FPR <= fpr_max, for the zoomed panel's range.
double lowest_tpr(const ClassMetrics& m, double fpr_max) {
  double low = 1;
  for (const RocCurve& c : m.roc) {
    for (std::size_t i = 0; i < c.fpr.size() && c.fpr[i] <= fpr_max; ++i) {
      if (c.fpr[i] > 0 || i + 1 == c.fpr.size() || c.fpr[i + 1] > 0) low = std::min(low, c.tpr[i]);
    }
  }
  return low;
}

Document roc6_svg(const ClassMetrics& m) {
  Document doc(1060, 560);
  doc.text(80, 26, "ROC, one condition vs the rest", 16, "start", "font-weight=\"bold\"");
  std::vector<LegendEntry> legend;
  for (std::size_t c = 0; c < m.names.size(); ++c) {
    legend.push_back({m.names[c] + "  (AUC " + auc_text(m.auc[c]) + ")", condition_colour(static_cast<int>(c))});
  }
  // Full range, and the low-FPR corner where good classifiers differ.
  constexpr double kZoomFpr = 0.1;
  const double zoom_low = std::max(0.0, std::floor(lowest_tpr(m, kZoomFpr) * 20 - 1) / 20);
  for (int panel = 0; panel < 2; ++panel) {
    const bool zoom = panel == 1;
    Axes ax(doc, zoom ? 600 : 80, 60, 430, 430, 0, zoom ? kZoomFpr : 1, zoom ? zoom_low : 0, 1);
    ax.frame("false positive rate", zoom ? "" : "true positive rate",
             zoom ? "zoom: false positive rate <= " + num(kZoomFpr, 1) : "full range");
    doc.line(ax.px(0), ax.py(0), ax.px(1), ax.py(1), "#aaaaaa", 1,
             "stroke-dasharray=\"4 4\" clip-path=\"url(#" + ax.clip_id() + ")\"");
    for (std::size_t c = 0; c < m.names.size(); ++c) {
      if (!m.roc[c].fpr.empty()) ax.line(m.roc[c].fpr, m.roc[c].tpr, condition_colour(static_cast<int>(c)), 2);
    }
    if (!zoom) ax.legend(legend, "br", 12);
  }
  return doc;
}

Document roc21_svg(const ClassMetrics& m) {
  const double pw = 170, ph = 140, gap_x = 66, gap_y = 58, left = 76, top = 64;
  const int cols = kFaultConditions, rows = 1 + kRotors;
  Document doc(left + cols * (pw + gap_x), top + rows * (ph + gap_y) + 10);
  doc.text(left, 26, "ROC, one label vs the rest (rows: hover, then rotors 1-4; columns: conditions)", 16, "start",
           "font-weight=\"bold\"");
  for (int l = 0; l < kLabels; ++l) {
    const int row = l == 0 ? 0 : rotor_of(l), col = l == 0 ? 0 : condition_of(l) - 1;
    const double x = left + col * (pw + gap_x), y = top + row * (ph + gap_y);
    Axes ax(doc, x, y, pw, ph, 0, 1, 0, 1);
    ax.frame(row == rows - 1 ? "false positive rate" : "", col == 0 ? "TPR" : "", m.names[l]);
    doc.line(ax.px(0), ax.py(0), ax.px(1), ax.py(1), "#aaaaaa", 1, "stroke-dasharray=\"3 3\"");
    if (!m.roc[l].fpr.empty()) ax.line(m.roc[l].fpr, m.roc[l].tpr, condition_colour(condition_of(l)), 2);
    doc.text(ax.right() - 6, ax.bottom() - 8, "AUC " + auc_text(m.auc[l]), 12, "end", "font-weight=\"bold\"");
  }
  return doc;
}

// ---------------------------------------------------------------- latency

double table_max(const LatencyTable& t, bool by_severity) {
  double top = 0;
  for (const ConditionLatency& c : t) {
    if (defined(c.all.p95_ms)) top = std::max(top, c.all.p95_ms);
    if (by_severity) {
      for (const LatencyStats& s : c.by_severity) {
        if (defined(s.p95_ms)) top = std::max(top, s.p95_ms);
      }
    }
  }
  return top > 0 ? top * 1.15 : 1;
}

std::vector<std::string> condition_categories(const LatencyTable& t) {
  std::vector<std::string> v;
  for (int c = 1; c <= kFaultConditions; ++c) {
    const LatencyStats& s = t[c - 1].all;
    v.push_back(std::string(condition_name(c)) + "\nmissed " + std::to_string(s.missed) + "/" + std::to_string(s.n));
  }
  return v;
}

void bar(Document& doc, const Axes& ax, double x0, double x1, double value, const std::string& colour,
         const std::string& label) {
  if (!defined(value)) return;
  doc.rect(ax.px(x0), ax.py(value), ax.px(x1) - ax.px(x0), ax.py(0) - ax.py(value), colour);
  if (!label.empty()) doc.text((ax.px(x0) + ax.px(x1)) / 2, ax.py(value) - 4, label, 10.5, "middle");
}

void latency_panel(Document& doc, double left, const LatencyTable& t, double y_max, const std::string& title) {
  Axes ax(doc, left, 60, 470, 330, 0, kFaultConditions, 0, y_max);
  ax.frame_x_categories(condition_categories(t), "latency [ms]", title);
  for (int c = 1; c <= kFaultConditions; ++c) {
    const LatencyStats& s = t[c - 1].all;
    const double x = c - 1;
    bar(doc, ax, x + 0.12, x + 0.48, s.median_ms, condition_colour(c), ms_text(s.median_ms));
    bar(doc, ax, x + 0.52, x + 0.88, s.p95_ms, svg::mix(condition_colour(c), kWhite, 0.55), ms_text(s.p95_ms));
    if (s.n > 0 && s.missed == s.n) doc.text(ax.px(x + 0.5), ax.py(0) - 8, "none detected", 11, "middle");
  }
}

Document latency_svg(const Metrics& m) {
  Document doc(1160, 450);
  doc.text(80, 26, "Detection latency per condition (nearest-rank median and p95 of the detected flights)", 16,
           "start", "font-weight=\"bold\"");
  const double y_max = std::max(table_max(m.latency, false), table_max(m.detection_latency, false));
  svg::legend_row(doc, 1130, 26, {{"median", "#555555", false, true}, {"p95 (lighter)", "#bbbbbb", false, true}}, 12,
                  true);
  latency_panel(doc, 80, m.latency, y_max, "label correct (condition and rotor)");
  latency_panel(doc, 660, m.detection_latency, y_max, "condition correct (rotor ignored)");
  return doc;
}

void severity_panel(Document& doc, double left, const LatencyTable& t, double y_max, const std::string& title) {
  Axes ax(doc, left, 84, 470, 310, 0, kFaultConditions, 0, y_max);
  std::vector<std::string> cats;
  for (int c = 1; c <= kFaultConditions; ++c) cats.emplace_back(condition_name(c));
  ax.frame_x_categories(cats, "latency [ms]", title);
  for (int c = 1; c <= kFaultConditions; ++c) {
    for (int b = 0; b < kSeverityBins; ++b) {
      const LatencyStats& s = t[c - 1].by_severity[b];
      const double x0 = c - 1 + 0.1 + 0.2 * b, x1 = x0 + 0.17;
      const std::string colour = svg::mix("#c6dbef", kHeatHigh, b / 3.0);
      if (s.n == 0) continue;
      if (!defined(s.median_ms)) {
        doc.text(ax.px((x0 + x1) / 2), ax.py(0) - 4, "×", 12, "middle", "fill=\"" + std::string(kOnsetColour) + "\"");
        continue;
      }
      bar(doc, ax, x0, x1, s.median_ms, colour, "");
      const double xm = ax.px((x0 + x1) / 2);
      doc.line(xm, ax.py(s.median_ms), xm, ax.py(s.p95_ms), "#333333", 1.2);
      doc.line(xm - 4, ax.py(s.p95_ms), xm + 4, ax.py(s.p95_ms), "#333333", 1.2);
    }
  }
}

Document latency_severity_svg(const Metrics& m) {
  Document doc(1160, 440);
  doc.text(80, 26, "Detection latency per severity (bar: median, whisker: p95, ×: all missed)", 16, "start",
           "font-weight=\"bold\"");
  std::vector<LegendEntry> legend;
  for (int b = 0; b < kSeverityBins; ++b) {
    legend.push_back({std::string("severity ") + severity_bin_name(b), svg::mix("#c6dbef", kHeatHigh, b / 3.0), false,
                      true});
  }
  svg::legend_row(doc, 1130, 50, legend, 12, true);
  const double y_max = std::max(table_max(m.latency, true), table_max(m.detection_latency, true));
  severity_panel(doc, 80, m.latency, y_max, "label correct (condition and rotor)");
  severity_panel(doc, 660, m.detection_latency, y_max, "condition correct (rotor ignored)");
  return doc;
}

// ---------------------------------------------------------------- false alarms

Document false_alarms_svg(const FalseAlarms& fa) {
  std::vector<const AlarmRate*> rates;
  std::vector<std::string> cats;
  const char* ranges[kTurbulenceLevels] = {"W20 = 0", "< 7.7 m/s", "7.7-15.4 m/s", ">= 15.4 m/s"};
  for (int l = 0; l < kTurbulenceLevels; ++l) {
    rates.push_back(&fa.by_turbulence[l]);
    cats.push_back(std::string(turbulence_name(l)) + "\n" + ranges[l]);
  }
  rates.push_back(&fa.overall);
  cats.emplace_back("all nominal\nflights");
  rates.push_back(&fa.pre_onset);
  cats.emplace_back("pre-onset\n(fault flights)");
  double top = 0;
  for (const AlarmRate* r : rates) {
    if (defined(r->per_hour())) top = std::max(top, r->per_hour());
  }
  Document doc(900, 440);
  Axes ax(doc, 90, 60, 780, 310, 0, static_cast<double>(rates.size()), 0, top > 0 ? top * 1.2 : 1);
  ax.frame_x_categories(cats, "false alarms per flight-hour", "False alarms per flight-hour by turbulence");
  for (std::size_t i = 0; i < rates.size(); ++i) {
    const AlarmRate& r = *rates[i];
    const double x = static_cast<double>(i);
    const std::string colour = i + 1 == rates.size() ? kPreOnsetColour
                               : i + 2 == rates.size() ? "#555555"
                                                       : svg::mix("#c6dbef", kHeatHigh, x / 3.0);
    if (!defined(r.per_hour())) {
      doc.text(ax.px(x + 0.5), ax.py(0) - 8, "no flights", 11, "middle", "fill=\"#888888\"");
      continue;
    }
    bar(doc, ax, x + 0.2, x + 0.8, r.per_hour(), colour, rate_text(r.per_hour()) + " /h");
    doc.text(ax.px(x + 0.5), ax.bottom() + 50, std::to_string(r.alarms) + " in " + num(r.hours, 2) + " h", 11,
             "middle", "fill=\"#555555\"");
  }
  return doc;
}

// ---------------------------------------------------------------- timeline

// The label of the windows over [t, ...): index of the last window <= t (or -1).
int label_at(const std::vector<double>& t, const std::vector<int>& labels, double at) {
  const auto it = std::upper_bound(t.begin(), t.end(), at);
  if (it == t.begin()) return -1;
  return labels[static_cast<std::size_t>(it - t.begin() - 1)];
}

// A strip of constant-label runs coloured by condition; runs are drawn as they
// are if there are few, else the label is sampled per pixel column.
void band(Document& doc, const Axes& ax, double y, double h, const std::vector<double>& t, const std::vector<int>& labels,
          double t_end) {
  struct Run {
    double from, to;
    int label;
  };
  std::vector<Run> runs;
  const std::size_t n = std::min(t.size(), labels.size());
  for (std::size_t i = 0; i < n; ++i) {
    const double to = i + 1 < n ? t[i + 1] : t_end;
    if (!runs.empty() && runs.back().label == labels[i]) {
      runs.back().to = to;
    } else {
      runs.push_back({t[i], to, labels[i]});
    }
  }
  const double width = ax.right() - ax.left();
  if (runs.size() > 2000) {
    runs.clear();
    const double t0 = t.front();
    for (int c = 0; c < static_cast<int>(width); ++c) {
      const double a = t0 + (t_end - t0) * c / width, b = t0 + (t_end - t0) * (c + 1) / width;
      const int l = label_at(t, labels, (a + b) / 2);
      if (!runs.empty() && runs.back().label == l) {
        runs.back().to = b;
      } else {
        runs.push_back({a, b, l});
      }
    }
  }
  for (const Run& r : runs) {
    if (r.label < 0) continue;
    const double x0 = std::max(ax.left(), ax.px(r.from)), x1 = std::min(ax.right(), ax.px(r.to));
    if (x1 > x0) doc.rect(x0, y, std::max(0.6, x1 - x0), h, condition_colour(condition_of(r.label)));
  }
  doc.rect(ax.left(), y, width, h, "none", "stroke=\"#333333\" stroke-width=\"0.8\"");
}

Document timeline_svg(const Timeline& tl) {
  const double left = 150, width = 1010;
  double t0 = INFINITY, t1 = -INFINITY;
  for (const std::vector<double>* v : {&tl.t_s, &tl.window_t_s}) {
    if (!v->empty()) {
      t0 = std::min(t0, v->front());
      t1 = std::max(t1, v->back());
    }
  }
  if (!defined(t0)) t0 = 0, t1 = 1;

  // Labels present, bottom to top in index order.
  std::set<int> present(tl.truth.begin(), tl.truth.end());
  present.insert(tl.predicted.begin(), tl.predicted.end());
  std::vector<int> order(present.begin(), present.end());
  auto rank = [&](int l) { return static_cast<double>(std::lower_bound(order.begin(), order.end(), l) - order.begin()); };
  const double label_h = std::max(90.0, 17.0 * static_cast<double>(order.size()));

  const double imu_h = 160, band_h = 16, margin_h = 100, gap = 34;
  const double y_gyro = 58, y_acc = y_gyro + imu_h + gap, y_band = y_acc + imu_h + gap;
  const double y_label = y_band + 2 * band_h + 6 + 30 + 34, y_margin = y_label + label_h + gap;
  Document doc(left + width + 40, y_margin + margin_h + 64);
  doc.text(left, 26, tl.title.empty() ? "flight " + std::to_string(tl.flight) : tl.title, 16, "start",
           "font-weight=\"bold\"");

  const std::size_t n = std::min(tl.t_s.size(), tl.imu.size());
  std::vector<double> t(tl.t_s.begin(), tl.t_s.begin() + static_cast<std::ptrdiff_t>(n));
  const char* axis_names[3] = {"x", "y", "z"};
  for (int panel = 0; panel < 2; ++panel) {
    std::vector<std::vector<double>> ch(3, std::vector<double>(n));
    double lo = INFINITY, hi = -INFINITY;
    for (std::size_t i = 0; i < n; ++i) {
      for (int a = 0; a < 3; ++a) {
        const double v = tl.imu[i][panel * 3 + a];
        ch[a][i] = v;
        if (std::isfinite(v)) lo = std::min(lo, v), hi = std::max(hi, v);
      }
    }
    if (!defined(lo)) lo = -1, hi = 1;
    const double pad = std::max(1e-6, (hi - lo) * 0.05);
    Axes ax(doc, left, panel == 0 ? y_gyro : y_acc, width, imu_h, t0, t1, lo - pad, hi + pad);
    ax.frame("", panel == 0 ? "gyro [rad/s]" : "specific force [m/s²]",
             panel == 0 ? "angular rate (gyro)" : "specific force (accelerometer)", false);
    std::vector<LegendEntry> legend;
    for (int a = 0; a < 3; ++a) {
      ax.line(t, ch[a], kXyzColours[a], 1.2);
      legend.push_back({axis_names[a], kXyzColours[a]});
    }
    ax.vmarker(tl.onset_s, kOnsetColour, panel == 0 ? "onset" : "");
    ax.legend(legend, "above", 12);
  }

  // Condition bands.
  {
    Axes ax(doc, left, y_band, width, 2 * band_h + 6, t0, t1, 0, 1);
    doc.text(left, y_band - 8, "truth and predicted label (colour: condition)", 14, "start", "font-weight=\"bold\"");
    band(doc, ax, y_band, band_h, tl.window_t_s, tl.truth, t1);
    band(doc, ax, y_band + band_h + 6, band_h, tl.window_t_s, tl.predicted, t1);
    doc.text(left - 8, y_band + band_h - 4, "truth", 12, "end");
    doc.text(left - 8, y_band + 2 * band_h + 2, "predicted", 12, "end");
    double lx = left;
    const double ly = y_band + 2 * band_h + 24;
    for (int c = 0; c < kConditions; ++c) {
      doc.rect(lx, ly - 10, 12, 12, condition_colour(c));
      doc.text(lx + 16, ly, condition_name(c), 12);
      lx += 30 + 7.5 * static_cast<double>(std::string(condition_name(c)).size());
    }
  }

  // Label steps.
  {
    Axes ax(doc, left, y_label, width, label_h, t0, t1, -0.6, static_cast<double>(order.size()) - 0.4);
    std::vector<double> at;
    std::vector<std::string> names;
    for (int l : order) {
      at.push_back(rank(l));
      names.push_back(label_name(l));
    }
    ax.frame_y_categories(at, names, "", "label", false);
    std::vector<double> truth_y, pred_y;
    for (int l : tl.truth) truth_y.push_back(rank(l));
    for (int l : tl.predicted) pred_y.push_back(rank(l));
    ax.step(tl.window_t_s, truth_y, "#000000", 6, "stroke-opacity=\"0.28\"");
    ax.step(tl.window_t_s, pred_y, "#D55E00", 1.4);
    ax.vmarker(tl.onset_s, kOnsetColour);
    ax.legend({{"truth", "#b8b8b8"}, {"predicted", "#D55E00"}}, "above", 12);
  }

  // Margin.
  {
    Axes ax(doc, left, y_margin, width, margin_h, t0, t1, 0, 1);
    ax.frame("time [s]", "margin", "margin (top minus second probability)");
    std::vector<double> mv(tl.margin.begin(), tl.margin.end());
    ax.line(tl.window_t_s, mv, "#4b4b9b", 1.2);
    ax.vmarker(tl.onset_s, kOnsetColour);
  }
  return doc;
}

// ---------------------------------------------------------------- HTML

std::string h(const std::string& s) { return svg::escape(s); }
std::string ratio_text(double v) { return defined(v) ? num(v, 3) : "–"; }

std::string class_table(const ClassMetrics& m) {
  std::string s = "<table class=\"num\">\n<tr><th>class</th><th>precision</th><th>recall</th><th>F1</th>"
                  "<th>support</th><th>ROC AUC</th></tr>\n";
  for (std::size_t c = 0; c < m.names.size(); ++c) {
    const ClassStats& cs = m.per_class[c];
    s += "<tr><td>" + h(m.names[c]) + "</td><td>" + ratio_text(cs.precision) + "</td><td>" + ratio_text(cs.recall) +
         "</td><td>" + ratio_text(cs.f1) + "</td><td>" + std::to_string(cs.support) + "</td><td>" +
         ratio_text(m.auc[c]) + "</td></tr>\n";
  }
  s += "<tr class=\"total\"><td>macro average</td><td>" + ratio_text(m.macro_precision) + "</td><td>" +
       ratio_text(m.macro_recall) + "</td><td>" + ratio_text(m.macro_f1) + "</td><td></td><td></td></tr>\n</table>\n";
  return s;
}

std::string latency_cells(const LatencyStats& s) {
  return "<td>" + ms_text(s.median_ms) + "</td><td>" + ms_text(s.p95_ms) + "</td><td>" + std::to_string(s.missed) +
         " / " + std::to_string(s.n) + "</td>";
}

std::string latency_table(const Metrics& m) {
  std::string s =
      "<table class=\"num\">\n<tr><th rowspan=\"2\">condition</th><th colspan=\"3\">label correct "
      "(condition and rotor)</th><th colspan=\"3\">condition correct (rotor ignored)</th></tr>\n"
      "<tr><th>median [ms]</th><th>p95 [ms]</th><th>missed / n</th><th>median [ms]</th><th>p95 [ms]</th>"
      "<th>missed / n</th></tr>\n";
  for (int c = 1; c <= kFaultConditions; ++c) {
    s += "<tr><td>" + h(condition_name(c)) + "</td>" + latency_cells(m.latency[c - 1].all) +
         latency_cells(m.detection_latency[c - 1].all) + "</tr>\n";
  }
  s += "</table>\n";
  s += "<table class=\"num\">\n<tr><th rowspan=\"2\">condition</th><th rowspan=\"2\">severity</th><th colspan=\"3\">"
       "label correct</th><th colspan=\"3\">condition correct</th></tr>\n<tr><th>median [ms]</th><th>p95 [ms]</th>"
       "<th>missed / n</th><th>median [ms]</th><th>p95 [ms]</th><th>missed / n</th></tr>\n";
  for (int c = 1; c <= kFaultConditions; ++c) {
    for (int b = 0; b < kSeverityBins; ++b) {
      s += "<tr>";
      if (b == 0) s += "<td rowspan=\"5\">" + h(condition_name(c)) + "</td>";
      s += "<td>" + std::string(severity_bin_name(b)) + "</td>" + latency_cells(m.latency[c - 1].by_severity[b]) +
           latency_cells(m.detection_latency[c - 1].by_severity[b]) + "</tr>\n";
    }
    s += "<tr><td>&ge; " + num(kFloorSeverity, 2) + "</td>" + latency_cells(m.latency[c - 1].at_least_floor) +
         latency_cells(m.detection_latency[c - 1].at_least_floor) + "</tr>\n";
  }
  s += "</table>\n";
  return s;
}

std::string alarm_row(const std::string& name, const AlarmRate& r) {
  return "<tr><td>" + h(name) + "</td><td>" + std::to_string(r.flights) + "</td><td>" + num(r.hours, 3) + "</td><td>" +
         std::to_string(r.alarms) + "</td><td>" + rate_text(r.per_hour()) + "</td><td>" +
         (r.hours > 0 ? num(r.per_hour_low(), 2) + " – " + num(r.per_hour_high(), 2) : std::string("–")) + "</td></tr>\n";
}

std::string now_utc() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

constexpr const char* kCss = R"(
body { font-family: "DejaVu Sans", Helvetica, Arial, sans-serif; color: #222; background: #fafafa;
       max-width: 1240px; margin: 0 auto; padding: 24px 32px 64px; line-height: 1.5; font-size: 15px; }
h1 { font-size: 26px; margin: 8px 0 12px; }
h2 { font-size: 20px; margin: 36px 0 10px; padding-bottom: 4px; border-bottom: 1px solid #ddd; }
h3 { font-size: 16px; margin: 22px 0 8px; }
table { border-collapse: collapse; margin: 8px 0 16px; background: #fff; }
th, td { border: 1px solid #ddd; padding: 4px 10px; }
th { background: #f0f0f0; font-weight: 600; }
table.num td { text-align: right; font-variant-numeric: tabular-nums; }
table.num td:first-child, table.info td, table.info th { text-align: left; }
tr.total td { font-weight: 600; background: #f7f7f7; }
table.info th { width: 140px; }
code { font-family: "DejaVu Sans Mono", Menlo, monospace; font-size: 13px; word-break: break-all; }
figure { margin: 12px 0 24px; }
figure img { max-width: 100%; height: auto; background: #fff; border: 1px solid #e5e5e5; }
figcaption { color: #555; font-size: 13px; }
p.note { color: #555; font-size: 13px; max-width: 1000px; }
.cards { display: flex; flex-wrap: wrap; gap: 12px; margin: 12px 0; }
.card { background: #fff; border: 1px solid #ddd; border-radius: 6px; padding: 10px 16px; min-width: 150px; }
.card .v { font-size: 24px; font-weight: 600; }
.card .k { color: #666; font-size: 13px; }
)";

std::string figure(const std::string& file, const std::string& caption) {
  return "<figure><img src=\"" + h(file) + "\" alt=\"" + h(caption) + "\"><figcaption>" + h(caption) +
         "</figcaption></figure>\n";
}

std::string card(const std::string& value, const std::string& key) {
  return "<div class=\"card\"><div class=\"v\">" + h(value) + "</div><div class=\"k\">" + h(key) + "</div></div>\n";
}

void save_text(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw std::runtime_error(path.string() + ": cannot open for writing");
  out << text;
  out.close();
  if (!out) throw std::runtime_error(path.string() + ": write failed");
}

}  // namespace

const char* condition_colour(int condition) {
  static constexpr const char* kColours[kConditions] = {"#9a9a9a", "#0072B2", "#E69F00",
                                                        "#009E73", "#CC79A7", "#D55E00"};
  return valid_condition(condition) ? kColours[condition] : "#000000";
}

void write_report(const Metrics& m, const std::vector<Timeline>& timelines, const ReportInfo& info,
                  const std::string& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir)) throw std::runtime_error(dir + ": cannot create the report directory");
  const fs::path d(dir);

  confusion_svg(m.conditions, "Confusion matrix, 6 conditions").save((d / "confusion_6.svg").string());
  const bool six = m.options.six_classes;  // a 6-class model: no 21-label figures
  if (!six) confusion_svg(m.labels, "Confusion matrix, 21 labels").save((d / "confusion_21.svg").string());
  roc6_svg(m.conditions).save((d / "roc_6.svg").string());
  if (!six) roc21_svg(m.labels).save((d / "roc_21.svg").string());
  latency_svg(m).save((d / "latency.svg").string());
  latency_severity_svg(m).save((d / "latency_severity.svg").string());
  false_alarms_svg(m.false_alarms).save((d / "false_alarms.svg").string());

  std::string hold;  // "stabilize 2000, abrupt 100, ... ms"
  for (int c = 1; c <= kFaultConditions; ++c) {
    const double v = m.options.hold_for(c);
    hold += std::string(c > 1 ? ", " : "") + condition_name(c) + " " + num(v, v == std::floor(v) ? 0 : 1);
  }
  hold += " ms";
  std::string html = "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>" + h(info.title) +
                     "</title>\n<style>" + kCss + "</style>\n</head>\n<body>\n";
  html += "<h1>" + h(info.title) + "</h1>\n<table class=\"info\">\n";
  const std::pair<const char*, std::string> rows[] = {{"model", info.model},
                                                      {"data", info.data},
                                                      {"split", info.split},
                                                      {"date", info.date.empty() ? now_utc() : info.date}};
  for (const auto& [key, value] : rows) html += "<tr><th>" + std::string(key) + "</th><td>" + h(value) + "</td></tr>\n";
  html += "<tr><th>command line</th><td><code>" + h(info.command_line) + "</code></td></tr>\n";
  html += "<tr><th>windows / flights</th><td>" + std::to_string(m.windows) + " windows; " + std::to_string(m.flights) +
          " flights (" + std::to_string(m.fault_flights) + " with a fault, " +
          (m.ended_before_onset ? std::to_string(m.ended_before_onset) + " of them ended before its onset, " : "") +
          std::to_string(m.nominal_flights) + " nominal)</td></tr>\n";
  if (m.unlabelled.flights > 0) {
    html += "<tr><th>unlabelled flights</th><td>" + std::to_string(m.unlabelled.flights) + " (" +
            num(m.unlabelled.hours, 2) + " h), in no figure below: " + std::to_string(m.unlabelled.alarms) +
            " alarm(s)</td></tr>\n";
  }
  html += "<tr><th>hold</th><td>" + hold + "</td></tr>\n";
  html += "<tr><th>decision</th><td>" +
          (m.options.min_fault_probability > 0.0
               ? "a fault label below probability " + num(m.options.min_fault_probability, 2) + " is hover"
               : std::string("argmax")) +
          [&] {
            std::string own;
            for (int c = 1; c <= kFaultConditions; ++c) {
              const double v = m.options.min_fault_probability_for[c - 1];
              if (v >= 0.0) own += std::string(own.empty() ? "" : ", ") + condition_name(c) + " below " + num(v, 2);
            }
            return own.empty() ? std::string() : "; " + own + " is hover";
          }() +
          [&] {
            std::string w;
            for (int c = 1; c <= kFaultConditions; ++c) {
              const double v = m.options.condition_weight[c - 1];
              if (v != 1.0) w += std::string(w.empty() ? "" : ", ") + condition_name(c) + " x" + num(v, 2);
            }
            return w.empty() ? std::string() : "; probabilities weighted " + w;
          }() +
          "</td></tr>\n</table>\n";

  html += "<div class=\"cards\">\n" + card(ratio_text(m.conditions.accuracy), "accuracy, 6 conditions") +
          (six ? card("6-class", "model: the 21 labels are not scored") : card(ratio_text(m.labels.accuracy), "accuracy, 21 labels")) +
          card(ratio_text(m.conditions.macro_f1), "macro F1, 6 conditions") +
          (six ? std::string() : card(ratio_text(m.labels.macro_f1), "macro F1, 21 labels")) +
          card(rate_text(m.false_alarms.overall.per_hour()), "false alarms per flight-hour") +
          "</div>\n";

  html += "<h2>Confusion matrices</h2>\n" + figure("confusion_6.svg", "Confusion matrix over windows, 6 conditions") +
          (six ? std::string() : figure("confusion_21.svg", "Confusion matrix over windows, 21 labels"));
  html += "<h2>Per-class figures</h2>\n<p class=\"note\">Over windows. Precision is undefined (–) where a class is "
          "never predicted, recall where it has no support; macro averages are over the classes with support, an "
          "undefined precision counting 0. ROC AUC one class against the rest (Mann-Whitney, ties half); the "
          "condition score is the sum of its labels' probabilities.</p>\n<h3>6 conditions</h3>\n" +
          class_table(m.conditions) + (six ? std::string() : "<h3>21 labels</h3>\n" + class_table(m.labels));
  html += "<h2>ROC curves</h2>\n" + figure("roc_6.svg", "ROC curves, 6 conditions") +
          (six ? std::string() : figure("roc_21.svg", "ROC curves, 21 labels"));
  html += "<h2>Detection latency</h2>\n<p class=\"note\">Per fault flight: from the onset to the first window (at or "
          "after the onset) whose prediction is correct and holds: every window within the next hold of its "
          "condition (" + hold + ") is correct too (or the flight's data ends first with all of them correct). Missed: no such window. "
          "A fault flight that ended before its onset had no fault and is not counted. "
          "Median and p95 are nearest-rank (the value at rank ⌈p·n⌉ of the detected flights' latencies).</p>\n" +
          figure("latency.svg", "Latency per condition") + figure("latency_severity.svg", "Latency per severity bin") +
          latency_table(m);
  html += "<h2>False alarms</h2>\n<p class=\"note\">Nominal flights: an alarm is a run of non-hover predictions in "
          "which some window is followed by non-hover ones for the hold of the condition it predicts (" + hold +
          "). Per flight-hour flown. Pre-onset: the same on the part of fault flights before their onset.</p>\n" +
          figure("false_alarms.svg", "False alarms per flight-hour by turbulence level") +
          "<table class=\"num\">\n<tr><th>turbulence</th><th>flights</th><th>hours</th><th>alarms</th>"
          "<th>per hour</th><th>95% interval</th></tr>\n";
  const char* ranges[kTurbulenceLevels] = {" (W20 = 0)", " (W20 < 7.7 m/s)", " (7.7 ≤ W20 < 15.4 m/s)",
                                           " (W20 ≥ 15.4 m/s)"};
  for (int l = 0; l < kTurbulenceLevels; ++l) {
    html += alarm_row(std::string(turbulence_name(l)) + ranges[l], m.false_alarms.by_turbulence[l]);
  }
  html += alarm_row("all nominal flights", m.false_alarms.overall) +
          alarm_row("pre-onset part of fault flights", m.false_alarms.pre_onset) + "</table>\n";
  html += info.rotors_html;
  html += info.survival_html;

  if (!timelines.empty()) {
    html += "<h2>Flight timelines</h2>\n";
    std::set<std::string> used;
    for (std::size_t i = 0; i < timelines.size(); ++i) {
      const Timeline& tl = timelines[i];
      std::string file = "timeline_" + std::to_string(tl.flight) + ".svg";
      for (int k = 2; !used.insert(file).second; ++k) {
        file = "timeline_" + std::to_string(tl.flight) + "_" + std::to_string(k) + ".svg";
      }
      timeline_svg(tl).save((d / file).string());
      html += "<h3>" + h(tl.title.empty() ? "flight " + std::to_string(tl.flight) : tl.title) + "</h3>\n" +
              figure(file, "IMU, truth and predicted label, and margin over time");
    }
  }
  html += "</body>\n</html>\n";
  save_text(d / "index.html", html);
}

}  // namespace rotorguard::evaluate
