// The evaluation report: a directory with index.html (self-contained: inline CSS,
// no scripts, fonts or links outside the directory) and the SVG plots it shows:
//   confusion_6.svg, confusion_21.svg   heatmaps, counts, colour = row-normalised
//   roc_6.svg                           the 6 conditions, AUC in the legend
//   roc_21.svg                          small multiples: hover, then rotor x condition
//   latency.svg                         median and p95 per condition, missed counts
//   latency_severity.svg                median (bar) and p95 (whisker) per severity bin
//   false_alarms.svg                    per turbulence level, and pre-onset
//   timeline_<n>.svg                    one per Timeline (the paper's Figures 11-12)
// and the figures' numbers as tables.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "evaluate/metrics.hpp"

namespace rotorguard::evaluate {

// One flight for a timeline figure: IMU panels (gyro, specific force), truth and
// predicted label over time, and the prediction margin.
struct Timeline {
  std::uint32_t flight = 0;
  std::string title;                       // e.g. "flight 12: rotor 2 failure, severity 1.0"
  std::vector<double> t_s;                 // IMU sample times [s]
  std::vector<std::array<float, 6>> imu;   // gyro x, y, z [rad/s], specific force x, y, z [m/s^2] (body FRD)
  std::vector<double> window_t_s;          // windows' newest-sample times [s]
  std::vector<int> truth, predicted;       // label 0..20 per window
  std::vector<float> margin;               // top minus second probability per window
  double onset_s = kUndefined;             // NaN: nominal flight, no marker
};

// The report header.
struct ReportInfo {
  std::string title = "rotorguard evaluation";
  std::string model;                       // model name / file
  std::string data;                        // data file
  std::string split;                       // e.g. "test"
  std::string date;                        // empty: now (UTC, ISO 8601)
  std::string command_line;
  std::string rotors_html;                 // the per-rotor section (rotor_metrics_html()); empty: none
  std::string survival_html;               // the fault reaction's survival (survival_html()); empty: none
};

// Creates dir (and parents) and writes index.html and the SVGs into it
// (overwriting). Throws std::runtime_error if something cannot be written.
void write_report(const Metrics& metrics, const std::vector<Timeline>& timelines, const ReportInfo& info,
                  const std::string& dir);

// Colours of the conditions (hover grey), shared by every plot.
const char* condition_colour(int condition);

}  // namespace rotorguard::evaluate
