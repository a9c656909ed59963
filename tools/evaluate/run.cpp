#include "evaluate/run.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <set>
#include <thread>

#include "cnn/worker_pool.hpp"
#include "dataset/dataset.hpp"
#include "evaluate/classify.hpp"
#include "evaluate/report.hpp"
#include "evaluate/scores.hpp"
#include "evaluate/survival_read.hpp"
#include "export/rows.hpp"
#include "labels/holds.hpp"
#include "model/model_file.hpp"
#include "model/network_json.hpp"

namespace rotorguard::evaluate {

int run_eval(const EvalRequest& r) {
  EvalOptions options;
  if (r.hold_ms) options = EvalOptions::uniform(*r.hold_ms);
  if (r.min_fault_probability) options.min_fault_probability = *r.min_fault_probability;
  for (const std::string& kv : r.min_fault_probability_for) {
    labels::set_condition_threshold(options.min_fault_probability_for, kv, "--min-fault-probability-for");
  }
  labels::ConditionWeights given_weight{0, 0, 0, 0, 0};  // 0: not given
  for (const std::string& kv : r.weight_for) labels::set_condition_weight(given_weight, kv, "--weight-for");
  for (std::size_t c = 0; c < given_weight.size(); ++c) {
    if (given_weight[c] > 0.0) options.condition_weight[c] = given_weight[c];
  }
  for (const std::string& kv : r.hold_for) labels::set_hold(options.hold_ms, kv, "--hold-ms-for");
  options.release_ms = r.release_ms;
  options.arm_in_air_only = r.arm == "in-air";
  options.arm_after_takeoff_ms = r.arm_after_takeoff_ms;
  if (r.model_path.empty() == r.scores_path.empty()) {
    throw std::runtime_error("give --model (a model to run) or --scores (predictions to score), one of them");
  }
  model::ModelFile m;
  dataset::WindowSpec spec;
  dataset::Recording rec;
  std::vector<WindowPrediction> preds;
  std::vector<RotorWindow> rotor_windows;  // with a model (not --scores): each window's rotors
  bool rotors_estimated = false;
  bool test_only = false;
  std::string own_split = "test", how;
  if (!r.scores_path.empty()) {
    if (r.split == "test" || r.split == "validation") {
      throw std::runtime_error("--flights " + r.split + " names a model's split; --scores scores the flights it has");
    }
    if (r.full_windows) throw std::runtime_error("--full-windows is how a model classifies; --scores brings the predictions");
    spec.window = 1;
    rec = dataset::load(r.data, spec);
    preds = read_scores(r.scores_path, rec);
    how = "read from " + r.scores_path;
  } else {
    m = model::load(r.model_path);
    if (!r.min_fault_probability) options.min_fault_probability = m.min_fault_probability;
    for (std::size_t c = 0; c < m.min_fault_probability_for.size(); ++c) {
      if (options.min_fault_probability_for[c] < 0.0 && !r.min_fault_probability) {
        options.min_fault_probability_for[c] = m.min_fault_probability_for[c];
      }
      if (!(given_weight[c] > 0.0)) options.condition_weight[c] = m.condition_weight[c];
    }
    if (m.class_names != labels::label_names() && m.class_names != labels::condition_names()) {
      throw std::runtime_error(r.model_path + ": " + std::to_string(m.class_names.size()) +
                               " classes; rotorguard-eval scores the 21 labels or the 6 conditions");
    }
    options.six_classes = m.class_names.size() == static_cast<std::size_t>(labels::kConditions);
    const auto nets = model::networks_of(m, r.model_path);  // one, or an ensemble's members
    spec.window = m.window;
    spec.stride = r.stride;
    spec.hover_stride = r.stride;
    spec.rows = m.input_kind == model::kPaperRows;
    if (spec.rows && m.channel_names != exporter::paper_features()) {
      throw std::runtime_error(r.model_path + ": a row model on other columns than the paper schema's features");
    }
    if (!spec.rows) dataset::set_channels_from_names(spec, m.channel_names, r.model_path);
    rec = spec.rows ? exporter::load_paper_rows(r.data) : dataset::load(r.data, spec);
    if (std::abs(rec.imu_rate_hz - m.imu_rate_hz) > 1e-6) {
      throw std::runtime_error(r.data + ": IMU at " + std::to_string(rec.imu_rate_hz) + " Hz, the model was trained at " +
                               std::to_string(m.imu_rate_hz) + " Hz");
    }
    const bool own = m.training.value("data_fingerprint", "") == dataset::fingerprint(rec);
    if ((r.split == "test" || r.split == "validation") && !own) {
      throw std::runtime_error(r.data + ": not the recording " + r.model_path + " was trained on (data fingerprint " +
                               m.training.value("data_fingerprint", "?") + "): its " + r.split + " flights are unknown here");
    }
    own_split = r.split == "validation" ? "validation" : "test";
    test_only = r.split == "test" || r.split == "validation" || (r.split == "auto" && own);
    std::set<std::uint32_t> chosen;
    if (test_only) {
      for (const auto& id : m.training.at("flights").at(own_split)) chosen.insert(id.get<std::uint32_t>());
    }
    for (auto& f : rec.flights) {
      f.split = !test_only || chosen.count(f.id) ? dataset::Split::kTest : dataset::Split::kTrain;
    }
    cnn::WorkerPool pool(static_cast<int>(std::max(1u, std::thread::hardware_concurrency())));
    Classified c = classify(m, nets, rec, spec, options, r.full_windows, r.data, pool);
    how = c.how();
    preds = std::move(c.preds);
    rotor_windows = std::move(c.rotors);
    rotors_estimated = c.rotors_estimated;
  }
  if (options.six_classes) {
    // The 6 conditions' probabilities where compute_metrics reads them
    // (EvalOptions::six_classes): condition c's at rotor 1's label.
    for (auto& p : preds) {
      std::array<float, labels::kConditions> six{};
      std::copy_n(p.probabilities.begin(), labels::kConditions, six.begin());
      p.probabilities.fill(0.0f);
      p.probabilities[0] = six[0];
      for (int c = 1; c < labels::kConditions; ++c) p.probabilities[labels::label_of(1, c)] = six[c];
    }
  }
  if (!r.predictions_csv.empty()) {
    write_predictions(r.predictions_csv, preds, options, rotors_estimated && !rotor_windows.empty() ? &rotor_windows : nullptr);
  }
  std::vector<FlightSummary> flights;
  for (const auto& f : rec.flights) {
    if (f.split != dataset::Split::kTest) continue;
    FlightSummary s;
    s.flight = f.id;
    s.label = f.label;
    s.onset_s = f.label == 0 ? kUndefined : f.onset_s;
    s.severity = f.label == 0 ? 0.0 : f.severity;
    s.turbulence_w20 = f.turbulence_w20;
    s.flown_s = f.flown_s;
    s.crashed = f.crashed;
    s.labelled = f.labelled;
    s.phases = f.phases;
    flights.push_back(s);
  }
  const Metrics metrics = compute_metrics(preds, flights, options);
  std::filesystem::create_directories(r.report);
  write_metrics_json(metrics, r.report + "/metrics.json");
  std::string rotor_text, rotor_html;
  // Only where every evaluated flight has its rotors' truth (a recording;
  // the paper's rows have none).
  const bool rotor_truth = std::all_of(rec.flights.begin(), rec.flights.end(), [](const dataset::Flight& f) {
    return f.split != dataset::Split::kTest || !f.rotors.empty();
  });
  if (!rotor_windows.empty() && rotor_truth) {
    // Without per-rotor heads each window's rotors are its label's (its rotor
    // in its condition, the rest nominal), as rotorguard-inference says them;
    // a 6-condition model names no rotor.
    if (!rotors_estimated) {
      for (std::size_t i = 0; i < preds.size(); ++i) {
        const int label =
            predicted_label(preds[i].probabilities, options.min_fault_probability, options.min_fault_probability_for, options.condition_weight);
        if (!options.six_classes && label != 0) {
          rotor_windows[i].condition[std::size_t(labels::rotor_of(label) - 1)] =
              static_cast<std::uint8_t>(labels::condition_of(label));
        }
      }
    }
    const RotorMetrics rm = compute_rotor_metrics(preds, rotor_windows, options, rotors_estimated);
    add_rotor_metrics_json(rm, r.report + "/metrics.json");
    rotor_text = rotor_metrics_text(rm);
    rotor_html = rotor_metrics_html(rm);
  }

  // A campaign flown with the fault reaction: its survival, every flight's
  // (what the controller did, not what this evaluation classifies).
  std::string survival_text_out, survival_html_out;
  if (!spec.rows) {
    const std::vector<SurvivalFlight> sf = read_survival_flights(r.data);
    if (std::any_of(sf.begin(), sf.end(), [](const SurvivalFlight& f) { return f.reaction >= 0; })) {
      const SurvivalMetrics sm = compute_survival(sf);
      add_survival_json(sm, r.report + "/metrics.json");
      survival_text_out = survival_text(sm);
      survival_html_out = survival_html(sm);
    }
  }

  // Timelines: the first evaluated flight of each condition, then more in order.
  // Their IMU: the first six channels of a window model, the paper columns p,
  // q, r and linear_acceleration_x/y/z of a row model.
  std::array<int, 6> imu_index{0, 1, 2, 3, 4, 5};
  if (spec.rows) {
    const char* names[6] = {"p", "q", "r", "linear_acceleration_x", "linear_acceleration_y", "linear_acceleration_z"};
    for (int k = 0; k < 6; ++k) {
      imu_index[k] = static_cast<int>(std::find(m.channel_names.begin(), m.channel_names.end(), names[k]) -
                                      m.channel_names.begin());
    }
  }
  std::vector<Timeline> lines;
  std::set<int> conditions_drawn;
  for (int pass = 0; pass < 2 && static_cast<int>(lines.size()) < r.timelines; ++pass) {
    for (const auto& f : rec.flights) {
      if (static_cast<int>(lines.size()) >= r.timelines) break;
      if (f.split != dataset::Split::kTest) continue;
      const int c = dataset::condition_of(f.label);
      const bool drawn = std::any_of(lines.begin(), lines.end(), [&](const auto& l) { return l.flight == f.id; });
      if (drawn || (pass == 0 && conditions_drawn.count(c))) continue;
      conditions_drawn.insert(c);
      Timeline t;
      t.flight = f.id;
      t.title = "flight " + std::to_string(f.id) + ": " + dataset::label_name(f.label) +
                (f.label ? ", severity " + std::to_string(f.severity).substr(0, 4) : "") + (f.crashed ? ", crashed" : "");
      t.onset_s = f.label == 0 ? kUndefined : f.onset_s;
      const int ch = rec.channels;
      for (std::size_t s = 0; s < f.truth.size(); ++s) {
        t.t_s.push_back(static_cast<double>(f.stamp_ns[s]) * 1e-9);
        std::array<float, 6> v{};
        for (int k = 0; k < 6; ++k) v[k] = f.samples[s * ch + imu_index[k]];
        t.imu.push_back(v);
      }
      for (const auto& p : preds) {
        if (p.flight != f.id) continue;
        t.window_t_s.push_back(static_cast<double>(p.stamp_ns) * 1e-9);
        t.truth.push_back(p.truth);
        t.predicted.push_back(
            predicted_label(p.probabilities, options.min_fault_probability, options.min_fault_probability_for, options.condition_weight));
        t.margin.push_back(margin(p.probabilities));
      }
      lines.push_back(std::move(t));
    }
  }
  ReportInfo info;
  info.model = r.scores_path.empty() ? m.training.value("preset", std::string("model")) + " (" + r.model_path + ")"
                                   : "predictions from " + r.scores_path;
  info.data = r.data;
  info.split = !r.scores_path.empty() ? "the flights " + r.scores_path + " scores (" + std::to_string(flights.size()) +
                                          " of " + std::to_string(rec.flights.size()) + ")"
               : test_only ? "the model's held-out " + own_split + " flights (" + std::to_string(flights.size()) + ")"
                           : "every flight (" + std::to_string(flights.size()) + ")";
  info.command_line = r.command_line;
  info.rotors_html = rotor_html;
  info.survival_html = survival_html_out;
  write_report(metrics, lines, info, r.report);
  spdlog::info("{} windows of {} flights {}", preds.size(), flights.size(), how);
  if (metrics.unlabelled.flights > 0) {
    std::printf("unlabelled flights %zu (%.2f h): %llu alarm(s); in no accuracy, latency or false-alarm figure\n",
                metrics.unlabelled.flights, metrics.unlabelled.hours,
                static_cast<unsigned long long>(metrics.unlabelled.alarms));
  }
  if (options.six_classes) {
    std::printf("accuracy_6 %.4f  (a 6-class model: the 21 labels are not scored)\n", metrics.conditions.accuracy);
  } else {
    std::printf("accuracy_6 %.4f  accuracy_21 %.4f\n", metrics.conditions.accuracy, metrics.labels.accuracy);
  }
  std::fputs(rotor_text.c_str(), stdout);
  std::fputs(survival_text_out.c_str(), stdout);
  std::printf("report: %s/index.html, metrics: %s/metrics.json\n", r.report.c_str(), r.report.c_str());
  return 0;
}

}  // namespace rotorguard::evaluate
