// rotorguard-eval: a trained model on a recording's flights: metrics.json and an HTML report.
#include <spdlog/spdlog.h>

#include <algorithm>
#include <atomic>
#include <memory>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <optional>
#include <set>
#include <thread>

#include "cnn/loss.hpp"
#include "cnn/streaming.hpp"
#include "dataset/dataset.hpp"
#include "dynamics/holds.hpp"
#include "dynamics/rotor_fault.hpp"
#include "export/rows.hpp"
#include "evaluate/metrics.hpp"
#include "evaluate/report.hpp"
#include "model/model_file.hpp"
#include "model/network_json.hpp"
#include "util/app.hpp"

using namespace rotorguard;

namespace {

void write_predictions(const std::string& path, const std::vector<evaluate::WindowPrediction>& preds) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream f(tmp, std::ios::trunc);
    f << "flight,stamp_ns,truth,predicted,margin";
    for (int l = 0; l < dataset::kLabels; ++l) f << ",p_" << dataset::label_name(l);
    f << '\n';
    for (const auto& p : preds) {
      f << p.flight << ',' << p.stamp_ns << ",\"" << dataset::label_name(p.truth) << "\",\""
        << dataset::label_name(evaluate::predicted_label(p.probabilities)) << "\"," << evaluate::margin(p.probabilities);
      for (float v : p.probabilities) f << ',' << v;
      f << '\n';
    }
    if (!f.flush()) throw std::runtime_error(path + ": cannot write");
  }
  std::filesystem::rename(tmp, path);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"rotorguard-eval: classifies every IMU window of a recording's flights with a trained model and "
               "writes DIR/metrics.json (accuracy on the 6 conditions and the 21 labels, per-class precision, recall "
               "and F1, confusion matrices, one-vs-rest ROC AUC, detection latency per condition and severity, false "
               "alarms per nominal flight-hour per turbulence level) and DIR/index.html with its plots. On the "
               "recording the model was trained on (same data fingerprint) it evaluates the model's held-out test "
               "flights; on another recording every flight."};
  util::CommonOptions common;
  util::add_common_options(app, common);
  std::string model_path, data, report;
  std::string split = "auto";
  int stride = 4, timelines = 6;
  std::optional<double> hold_ms;
  std::vector<std::string> hold_for;
  app.add_option("--model", model_path, "Model file (rotorguard-train)")->required()->check(CLI::ExistingFile);
  app.add_option("--data", data, "Recording (.sqlite)")->required()->check(CLI::ExistingFile);
  app.add_option("--report", report, "Directory for metrics.json and index.html")->required();
  app.add_option("--flights", split,
                 "auto (the model's test flights on its own recording, else all), test, validation (the flights "
                 "that chose its epoch and decision rule), or all")
      ->check(CLI::IsMember({"auto", "test", "validation", "all"}))->capture_default_str();
  app.add_option("--stride", stride, "Samples between evaluated windows")->check(CLI::Range(1, 100000))->capture_default_str();
  app.add_option("--hold-ms", hold_ms,
                 "A detection counts when it holds this long (and an alarm likewise), for every condition "
                 "(default: 100 ms, 1000 ms for loss_signal, 2000 ms for stabilize)")
      ->check(CLI::Range(0.0, 1e6));
  app.add_option("--hold-ms-for", hold_for, "COND=MS: the hold of one condition (stabilize, abrupt, destabilize, "
                                            "loss_signal, failure), after --hold-ms; repeatable")
      ->take_all();
  app.add_option("--timelines", timelines, "Flights drawn as timelines (one per condition first)")
      ->check(CLI::Range(0, 1000))->capture_default_str();
  bool full_windows = false;
  app.add_flag("--full-windows", full_windows,
               "Classify one full window per evaluated sample even when the network streams (it then runs sample "
               "by sample, as rotorguard-inference runs it: the same within 1e-5, tens of times faster)");
  std::string predictions_csv;
  app.add_option("--predictions", predictions_csv,
                 "Also write every window's prediction as CSV: flight, stamp_ns, truth, predicted (label names), "
                 "margin, then p_<label> for each of the 21 labels");
  std::string command;
  for (int i = 0; i < argc; ++i) command += (i ? " " : "") + std::string(argv[i]);
  return util::run_main(app, argc, argv, [&] {
    util::init_logging("eval", common.log_level);
    evaluate::EvalOptions options;
    if (hold_ms) options = evaluate::EvalOptions::uniform(*hold_ms);
    for (const std::string& kv : hold_for) dynamics::set_hold(options.hold_ms, kv, "--hold-ms-for");
    const model::ModelFile m = model::load(model_path);
    if (m.class_names.size() != dataset::kLabels) {
      throw std::runtime_error(model_path + ": " + std::to_string(m.class_names.size()) +
                               " classes; rotorguard-eval scores the 21 labels");
    }
    const auto nets = model::networks_of(m, model_path);  // one, or an ensemble's members
    dataset::WindowSpec spec;
    spec.window = m.window;
    spec.stride = stride;
    spec.hover_stride = stride;
    spec.rows = m.input_kind == model::kPaperRows;
    if (spec.rows && m.channel_names != exporter::paper_features()) {
      throw std::runtime_error(model_path + ": a row model on other columns than the paper schema's features");
    }
    if (!spec.rows) dataset::set_channels_from_names(spec, m.channel_names, model_path);
    dataset::Recording rec = spec.rows ? exporter::load_paper_rows(data) : dataset::load(data, spec);
    if (std::abs(rec.imu_rate_hz - m.imu_rate_hz) > 1e-6) {
      throw std::runtime_error(data + ": IMU at " + std::to_string(rec.imu_rate_hz) + " Hz, the model was trained at " +
                               std::to_string(m.imu_rate_hz) + " Hz");
    }
    const bool own = m.training.value("data_fingerprint", "") == dataset::fingerprint(rec);
    if ((split == "test" || split == "validation") && !own) {
      throw std::runtime_error(data + ": not the recording " + model_path + " was trained on (data fingerprint " +
                               m.training.value("data_fingerprint", "?") + "): its " + split + " flights are unknown here");
    }
    const std::string own_split = split == "validation" ? "validation" : "test";
    const bool test_only = split == "test" || split == "validation" || (split == "auto" && own);
    std::set<std::uint32_t> chosen;
    if (test_only) {
      for (const auto& id : m.training.at("flights").at(own_split)) chosen.insert(id.get<std::uint32_t>());
    }
    for (auto& f : rec.flights) {
      f.split = !test_only || chosen.count(f.id) ? dataset::Split::kTest : dataset::Split::kTrain;
    }
    const dataset::Normalisation norm{m.mean, m.stddev};
    // Classify on every core, one flight at a time (a flight's windows only ever
    // exist one at a time: the test split of the default campaign at stride 4 is
    // tens of GB of windows). A network that streams exactly runs sample by
    // sample as rotorguard-inference runs it (within 1e-5 of the full window,
    // cnn/streaming.hpp); any other, one full window per evaluated sample.
    const std::vector<dataset::WindowEnd> ends = dataset::window_ends(rec, dataset::Split::kTest, spec);
    if (ends.empty()) throw std::runtime_error(data + ": no windows to evaluate");
    std::vector<std::pair<std::size_t, std::size_t>> ranges;  // [first, last) of each flight's windows in ends
    for (std::size_t i = 0; i < ends.size(); ++i) {
      if (i == 0 || ends[i].flight != ends[i - 1].flight) ranges.emplace_back(i, i);
      ranges.back().second = i + 1;
    }
    std::unique_ptr<cnn::StreamingNetwork> stream;
    if (!spec.rows && !full_windows) {
      try {
        stream = std::make_unique<cnn::StreamingNetwork>(model::pointers(nets));
      } catch (const std::invalid_argument&) {
      }
    }
    std::vector<evaluate::WindowPrediction> preds(ends.size());
    const unsigned threads = std::max(1u, std::thread::hardware_concurrency());
    const auto t0 = std::chrono::steady_clock::now();
    {
      std::atomic<std::size_t> next{0};
      const int c = rec.channels;
      std::vector<std::thread> pool;
      for (unsigned t = 0; t < threads; ++t) {
        pool.emplace_back([&] {
          std::vector<cnn::Network> local;
          for (const auto& n : nets) local.push_back(*n);
          std::vector<float> z(dataset::kLabels), zm(dataset::kLabels);
          cnn::StreamingNetwork::State state = stream ? stream->make_state() : cnn::StreamingNetwork::State{};
          std::vector<float> x(static_cast<std::size_t>(c) * (spec.rows ? 1 : spec.window));
          std::array<float, dataset::kLabels> p{};
          for (std::size_t r = next++; r < ranges.size(); r = next++) {
            const auto [first, last] = ranges[r];
            const dataset::Flight& f = rec.flights[ends[first].flight];
            for (std::size_t i = first; i < last; ++i) {
              preds[i].flight = f.id;
              preds[i].stamp_ns = f.stamp_ns[ends[i].sample];
              preds[i].truth = f.truth[ends[i].sample];
            }
            if (stream) {
              stream->reset(state);
              std::size_t i = first;
              for (std::size_t s = 0; s <= ends[last - 1].sample; ++s) {
                for (int k = 0; k < c; ++k) x[k] = (f.samples[s * c + k] - norm.mean[k]) / norm.stddev[k];
                stream->push(state, x.data(), p.data());
                if (s == ends[i].sample) preds[i++].probabilities = p;
              }
              continue;
            }
            for (std::size_t i = first; i < last; ++i) {
              const std::size_t s = ends[i].sample;
              if (spec.rows) {
                for (int k = 0; k < c; ++k) {
                  const float v = f.samples[s * c + k];
                  x[k] = std::isfinite(v) ? (v - norm.mean[k]) / norm.stddev[k] : 0.0f;
                }
              } else {
                dataset::window_at(rec, f, s, spec.window, norm, x.data());
              }
              if (local.size() == 1) {
                local.front().predict(x.data(), preds[i].probabilities.data());
                continue;
              }
              // An ensemble: the softmax of the members' mean logits, as it streams.
              std::fill(z.begin(), z.end(), 0.0f);
              for (auto& n : local) {
                n.predict_logits(x.data(), zm.data());
                for (int k = 0; k < dataset::kLabels; ++k) z[k] += zm[k] / static_cast<float>(local.size());
              }
              cnn::softmax(z.data(), dataset::kLabels, preds[i].probabilities.data());
            }
          }
        });
      }
      for (auto& th : pool) th.join();
    }
    const double infer_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (!predictions_csv.empty()) write_predictions(predictions_csv, preds);
    std::vector<evaluate::FlightSummary> flights;
    for (const auto& f : rec.flights) {
      if (f.split != dataset::Split::kTest) continue;
      evaluate::FlightSummary s;
      s.flight = f.id;
      s.label = f.label;
      s.onset_s = f.label == 0 ? evaluate::kUndefined : f.onset_s;
      s.severity = f.label == 0 ? 0.0 : f.severity;
      s.turbulence_w20 = f.turbulence_w20;
      s.flown_s = f.flown_s;
      s.crashed = f.crashed;
      flights.push_back(s);
    }
    const evaluate::Metrics metrics = evaluate::compute_metrics(preds, flights, options);
    std::filesystem::create_directories(report);
    evaluate::write_metrics_json(metrics, report + "/metrics.json");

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
    std::vector<evaluate::Timeline> lines;
    std::set<int> conditions_drawn;
    for (int pass = 0; pass < 2 && static_cast<int>(lines.size()) < timelines; ++pass) {
      for (const auto& f : rec.flights) {
        if (static_cast<int>(lines.size()) >= timelines) break;
        if (f.split != dataset::Split::kTest) continue;
        const int c = dataset::condition_of(f.label);
        const bool drawn = std::any_of(lines.begin(), lines.end(), [&](const auto& l) { return l.flight == f.id; });
        if (drawn || (pass == 0 && conditions_drawn.count(c))) continue;
        conditions_drawn.insert(c);
        evaluate::Timeline t;
        t.flight = f.id;
        t.title = "flight " + std::to_string(f.id) + ": " + dataset::label_name(f.label) +
                  (f.label ? ", severity " + std::to_string(f.severity).substr(0, 4) : "") + (f.crashed ? ", crashed" : "");
        t.onset_s = f.label == 0 ? evaluate::kUndefined : f.onset_s;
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
          t.predicted.push_back(evaluate::predicted_label(p.probabilities));
          t.margin.push_back(evaluate::margin(p.probabilities));
        }
        lines.push_back(std::move(t));
      }
    }
    evaluate::ReportInfo info;
    info.model = m.training.value("preset", std::string("model")) + " (" + model_path + ")";
    info.data = data;
    info.split = test_only ? "the model's held-out " + own_split + " flights (" + std::to_string(flights.size()) + ")"
                           : "every flight (" + std::to_string(flights.size()) + ")";
    info.command_line = command;
    evaluate::write_report(metrics, lines, info, report);
    spdlog::info("{} windows of {} flights classified in {:.1f} s ({:.0f} windows/s on {} threads, {})", preds.size(),
                 flights.size(), infer_s, preds.size() / std::max(infer_s, 1e-9), threads,
                 stream ? "streaming: one column per sample" : "one full window per evaluated sample");
    std::printf("accuracy_6 %.4f  accuracy_21 %.4f\n", metrics.conditions.accuracy, metrics.labels.accuracy);
    std::printf("report: %s/index.html, metrics: %s/metrics.json\n", report.c_str(), report.c_str());
    return 0;
  });
}
