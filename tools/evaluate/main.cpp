// rotorguard-eval: a trained model (or another classifier's predictions) on a
// recording's flights: metrics.json and an HTML report.
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <unordered_map>
#include <atomic>
#include <memory>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <optional>
#include <set>
#include <thread>

#include "cnn/loss.hpp"
#include "cnn/streaming.hpp"
#include "dataset/dataset.hpp"
#include "labels/holds.hpp"
#include "dynamics/rotor_fault.hpp"
#include "export/rows.hpp"
#include "evaluate/metrics.hpp"
#include "evaluate/rotors.hpp"
#include "evaluate/report.hpp"
#include "model/model_file.hpp"
#include "model/network_json.hpp"
#include "util/app.hpp"
#include "config/print_schema.hpp"

using namespace rotorguard;

namespace {

// A 6-class model's (six): truth and predicted are conditions, and one p_
// column per condition.
// A model with per-rotor heads (rotors not null): then each rotor's predicted
// condition and remaining effectiveness (condition_rotor_1 .. 4,
// effectiveness_rotor_1 .. 4).
void write_predictions(const std::string& path, const std::vector<evaluate::WindowPrediction>& preds,
                       const evaluate::EvalOptions& options, const std::vector<evaluate::RotorWindow>* rotors) {
  const bool six = options.six_classes;
  const std::string tmp = path + ".tmp";
  {
    std::ofstream f(tmp, std::ios::trunc);
    f << std::setprecision(9);  // a float's probabilities read back exactly (rotorguard-eval --scores)
    f << "flight,stamp_ns,truth,predicted,margin";
    if (six) {
      for (int c = 0; c < labels::kConditions; ++c) f << ",p_" << labels::condition_name(c);
    } else {
      for (int l = 0; l < dataset::kLabels; ++l) f << ",p_" << dataset::label_name(l);
    }
    if (rotors) {
      for (int r = 1; r <= 4; ++r) f << ",condition_rotor_" << r;
      for (int r = 1; r <= 4; ++r) f << ",effectiveness_rotor_" << r;
    }
    f << '\n';
    for (std::size_t i = 0; i < preds.size(); ++i) {
      const auto& p = preds[i];
      const int predicted =
          evaluate::predicted_label(p.probabilities, options.min_fault_probability, options.min_fault_probability_for, options.condition_weight);
      if (six) {
        f << p.flight << ',' << p.stamp_ns << ",\"" << labels::condition_name(labels::condition_of(p.truth)) << "\",\""
          << labels::condition_name(labels::condition_of(predicted)) << "\"," << evaluate::margin(p.probabilities);
        f << ',' << p.probabilities[0];
        for (int c = 1; c < labels::kConditions; ++c) f << ',' << p.probabilities[labels::label_of(1, c)];
      } else {
        f << p.flight << ',' << p.stamp_ns << ",\"" << dataset::label_name(p.truth) << "\",\""
          << dataset::label_name(predicted) << "\"," << evaluate::margin(p.probabilities);
        for (float v : p.probabilities) f << ',' << v;
      }
      if (rotors) {
        const evaluate::RotorWindow& w = (*rotors)[i];
        for (std::uint8_t c : w.condition) f << ",\"" << labels::condition_name(c) << '"';
        for (float e : w.effectiveness) f << ',' << e;
      }
      f << '\n';
    }
    if (!f.flush()) throw std::runtime_error(path + ": cannot write");
  }
  std::filesystem::rename(tmp, path);
}

// One CSV line's cells; double quotes group a cell and are dropped (an escaped
// "" inside one is dropped too: the cells read here are numbers and names).
std::vector<std::string> csv_cells(const std::string& line) {
  std::vector<std::string> out(1);
  bool quoted = false;
  for (const char ch : line) {
    if (ch == '"') {
      quoted = !quoted;
    } else if (ch == ',' && !quoted) {
      out.emplace_back();
    } else if (ch != '\r') {
      out.back() += ch;
    }
  }
  return out;
}

// --scores: another classifier's window predictions, keyed by flight and the
// stamp of an IMU sample of that flight; the truth is the recording's at that
// sample. The flights the file names become the evaluated ones (kTest).
std::vector<evaluate::WindowPrediction> read_scores(const std::string& path, dataset::Recording& rec) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot read");
  std::string line;
  if (!std::getline(in, line)) throw std::runtime_error(path + ":1: empty; expected a header flight,stamp_ns,p_<label>,..");
  if (line.rfind("\xEF\xBB\xBF", 0) == 0) line.erase(0, 3);  // a UTF-8 byte order mark (spreadsheets write one)
  const std::vector<std::string> header = csv_cells(line);
  for (std::size_t i = 0; i < header.size(); ++i) {
    for (std::size_t k = 0; k < i; ++k) {
      if (header[k] == header[i]) throw std::runtime_error(path + ":1: column '" + header[i] + "' twice");
    }
  }
  int flight_col = -1, stamp_col = -1;
  std::array<int, dataset::kLabels> p_col;
  p_col.fill(-1);
  for (int i = 0; i < static_cast<int>(header.size()); ++i) {
    const std::string& h = header[i];
    if (h == "flight") flight_col = i;
    if (h == "stamp_ns") stamp_col = i;
    if (h.rfind("p_", 0) != 0) continue;
    int label = -1;
    for (int l = 0; l < dataset::kLabels; ++l) {
      if (h.substr(2) == dataset::label_name(l)) label = l;
    }
    if (label < 0) throw std::runtime_error(path + ":1: column '" + h + "': no such label");
    p_col[label] = i;
  }
  if (flight_col < 0 || stamp_col < 0) throw std::runtime_error(path + ":1: the header needs columns flight and stamp_ns");
  for (int l = 0; l < dataset::kLabels; ++l) {
    if (p_col[l] < 0) throw std::runtime_error(path + ":1: no column 'p_" + std::string(dataset::label_name(l)) + "'");
  }
  std::unordered_map<std::uint32_t, std::size_t> index;
  for (std::size_t i = 0; i < rec.flights.size(); ++i) index[rec.flights[i].id] = i;
  std::vector<bool> named(rec.flights.size(), false);
  std::vector<evaluate::WindowPrediction> preds;
  for (std::size_t n = 2; std::getline(in, line); ++n) {
    if (line.empty() || line == "\r") continue;
    const std::string where = path + ":" + std::to_string(n) + ": ";
    const std::vector<std::string> cells = csv_cells(line);
    if (cells.size() != header.size()) {
      throw std::runtime_error(where + std::to_string(cells.size()) + " cells, the header has " +
                               std::to_string(header.size()));
    }
    const auto integer = [&](int col) {
      const std::string& c = cells[col];
      char* end = nullptr;
      errno = 0;
      const unsigned long long v = std::strtoull(c.c_str(), &end, 10);
      if (c.empty() || c[0] == '-' || *end != '\0' || errno != 0) {
        throw std::runtime_error(where + header[col] + ": '" + c + "' is not a non-negative integer");
      }
      return v;
    };
    const unsigned long long id = integer(flight_col);
    const auto it = index.find(static_cast<std::uint32_t>(id));
    if (id > 0xffffffffull || it == index.end()) {
      throw std::runtime_error(where + "flight " + cells[flight_col] + " is not in " + rec.path);
    }
    const dataset::Flight& f = rec.flights[it->second];
    evaluate::WindowPrediction p;
    p.flight = f.id;
    p.stamp_ns = integer(stamp_col);
    const auto at = std::lower_bound(f.stamp_ns.begin(), f.stamp_ns.end(), p.stamp_ns);
    if (at == f.stamp_ns.end() || *at != p.stamp_ns) {
      throw std::runtime_error(where + "flight " + std::to_string(f.id) + " has no IMU sample at stamp_ns " +
                               cells[stamp_col]);
    }
    p.truth = f.truth[static_cast<std::size_t>(at - f.stamp_ns.begin())];
    for (int l = 0; l < dataset::kLabels; ++l) {
      const std::string& c = cells[p_col[l]];
      char* end = nullptr;
      const float v = std::strtof(c.c_str(), &end);
      if (c.empty() || *end != '\0' || !std::isfinite(v) || v < 0) {
        throw std::runtime_error(where + header[p_col[l]] + ": '" + c + "' is not a probability (finite, >= 0)");
      }
      p.probabilities[l] = v;
    }
    named[it->second] = true;
    preds.push_back(p);
  }
  if (preds.empty()) throw std::runtime_error(path + ": no predictions after the header");
  std::stable_sort(preds.begin(), preds.end(), [](const auto& a, const auto& b) {
    return a.flight != b.flight ? a.flight < b.flight : a.stamp_ns < b.stamp_ns;
  });
  for (std::size_t i = 1; i < preds.size(); ++i) {
    if (preds[i].flight == preds[i - 1].flight && preds[i].stamp_ns == preds[i - 1].stamp_ns) {
      throw std::runtime_error(path + ": flight " + std::to_string(preds[i].flight) + ", stamp_ns " +
                               std::to_string(preds[i].stamp_ns) + " twice");
    }
  }
  for (std::size_t i = 0; i < rec.flights.size(); ++i) {
    rec.flights[i].split = named[i] ? dataset::Split::kTest : dataset::Split::kTrain;
  }
  return preds;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"rotorguard-eval: classifies every IMU window of a recording's flights with a trained model (or "
               "reads another classifier's predictions of them, --scores) and writes DIR/metrics.json (accuracy on the 6 conditions and the 21 labels, per-class precision, recall "
               "and F1, confusion matrices, one-vs-rest ROC AUC, detection latency per condition and severity, false "
               "alarms per nominal flight-hour per turbulence level) and DIR/index.html with its plots. On the "
               "recording the model was trained on (same data fingerprint) it evaluates the model's held-out test "
               "flights; on another recording every flight."};
  util::CommonOptions common;
  util::add_common_options(app, common);
  std::string model_path, data, report;
  std::string split = "auto";
  int stride = 4, timelines = 6;
  std::optional<double> hold_ms, min_fault_probability;
  std::vector<std::string> hold_for;
  std::string scores_path;
  auto* model_opt = app.add_option("--model", model_path, "Model file (rotorguard-train) to classify the windows with")
                        ->check(CLI::ExistingFile);
  app.add_option("--scores", scores_path,
                 "Instead of --model: score the predictions of another classifier (PyTorch, WEKA, ...): a CSV with "
                 "columns flight, stamp_ns (of an IMU sample of that flight in --data) and p_<label> for each of the "
                 "21 labels (any order; a p_ column must name a label; other columns, such as --predictions' truth, "
                 "predicted and margin, are ignored). The truth comes from the recording; the flights are those the "
                 "file names")
      ->check(CLI::ExistingFile)
      ->excludes(model_opt);
  app.add_option("--data", data, "Recording (.sqlite)")->required()->check(CLI::ExistingFile);
  app.add_option("--report", report, "Directory for metrics.json and index.html")->required();
  app.add_option("--flights", split,
                 "auto (the model's test flights on its own recording, else all), test, validation (the flights "
                 "that chose its epoch and decision rule), or all")
      ->check(CLI::IsMember({"auto", "test", "validation", "all"}))->capture_default_str();
  app.add_option("--stride", stride, "Samples between evaluated windows")->check(CLI::Range(1, 100000))->capture_default_str();
  app.add_option("--min-fault-probability", min_fault_probability,
                 "A window's fault label below this probability is predicted hover (0: argmax); default: the model "
                 "file's own rule, 0 with --scores")
      ->check(CLI::Range(0.0, 0.99));
  std::vector<std::string> min_fault_probability_for;
  app.add_option("--min-fault-probability-for", min_fault_probability_for,
                 "COND=P: condition COND's own threshold (stabilize, abrupt, destabilize, loss_signal, failure), "
                 "over --min-fault-probability's; repeatable; default: the model file's (none with "
                 "--min-fault-probability or --scores)")
      ->take_all();
  std::vector<std::string> weight_for;
  app.add_option("--weight-for", weight_for,
                 "COND=W: weigh the probability of each of condition COND's labels by W (in [0.001, 1000]; 1: "
                 "none) before the argmax and the thresholds, a prior shift (README, \"The decision rule: a condition's weight\"); "
                 "repeatable; default: the model file's weights (none with --scores), each COND given replacing its own")
      ->take_all();
  app.add_option("--hold-ms", hold_ms,
                 "A detection counts when it holds this long (and an alarm likewise), for every condition "
                 "(default: 100 ms, 1000 ms for loss_signal, 2000 ms for stabilize)")
      ->check(CLI::Range(0.0, 1e6));
  app.add_option("--hold-ms-for", hold_for, "COND=MS: the hold of one condition (stabilize, abrupt, destabilize, "
                                            "loss_signal, failure), after --hold-ms; repeatable")
      ->take_all();
  double release_ms = 500;
  app.add_option("--release-ms", release_ms,
                 "An alarm raised ends after this long of hover, as rotorguard-inference --release-ms: fault windows "
                 "before that are the same alarm (0: the first hover window ends it) [ms]")
      ->check(CLI::Range(0.0, 1e7))->capture_default_str();
  std::string arm = "in-air";
  double arm_after_takeoff_ms = labels::ArmGate::kDefaultAfterTakeoffMs;
  app.add_option("--arm", arm,
                 "When a window may count for a detection or an alarm, as rotorguard-inference --arm: in-air (from "
                 "--arm-after-takeoff after a take-off until a landing, by the recording's flight events: spawned, "
                 "took_off, landed, crashed; an imported log's from its land detector; a flight without them is "
                 "armed throughout) or always. The class figures take every window")
      ->check(CLI::IsMember({"in-air", "always"}))->capture_default_str();
  app.add_option("--arm-after-takeoff", arm_after_takeoff_ms, "--arm in-air: armed this long after a take-off [ms]")
      ->check(CLI::Range(0.0, 600000.0))->capture_default_str();
  app.add_option("--timelines", timelines, "Flights drawn as timelines (one per condition first)")
      ->check(CLI::Range(0, 1000))->capture_default_str();
  bool full_windows = false;
  app.add_flag("--full-windows", full_windows,
               "Classify one full window per evaluated sample even when the network streams (it then runs sample "
               "by sample, as rotorguard-inference runs it: the same within 1e-5, tens of times faster)");
  std::string predictions_csv;
  app.add_option("--predictions", predictions_csv,
                 "Also write every window's prediction as CSV: flight, stamp_ns, truth, predicted (label names), "
                 "margin, then p_<label> for each of the 21 labels; a model with per-rotor heads adds condition_rotor_1..4 and effectiveness_rotor_1..4");
  std::string command;
  for (int i = 0; i < argc; ++i) command += (i ? " " : "") + std::string(argv[i]);
  rotorguard::config::add_print_schema(app, "rotorguard-eval", {});
  return util::run_main(app, argc, argv, [&] {
    util::init_logging("eval", common.log_level);
    evaluate::EvalOptions options;
    if (hold_ms) options = evaluate::EvalOptions::uniform(*hold_ms);
    if (min_fault_probability) options.min_fault_probability = *min_fault_probability;
    for (const std::string& kv : min_fault_probability_for) {
      labels::set_condition_threshold(options.min_fault_probability_for, kv, "--min-fault-probability-for");
    }
    labels::ConditionWeights given_weight{0, 0, 0, 0, 0};  // 0: not given
    for (const std::string& kv : weight_for) labels::set_condition_weight(given_weight, kv, "--weight-for");
    for (std::size_t c = 0; c < given_weight.size(); ++c) {
      if (given_weight[c] > 0.0) options.condition_weight[c] = given_weight[c];
    }
    for (const std::string& kv : hold_for) labels::set_hold(options.hold_ms, kv, "--hold-ms-for");
    options.release_ms = release_ms;
    options.arm_in_air_only = arm == "in-air";
    options.arm_after_takeoff_ms = arm_after_takeoff_ms;
    if (model_path.empty() == scores_path.empty()) {
      throw std::runtime_error("give --model (a model to run) or --scores (predictions to score), one of them");
    }
    model::ModelFile m;
    dataset::WindowSpec spec;
    dataset::Recording rec;
    std::vector<evaluate::WindowPrediction> preds;
    std::vector<evaluate::RotorWindow> rotor_windows;  // with a model (not --scores): each window's rotors
    bool rotors_estimated = false;
    bool test_only = false;
    std::string own_split = "test", how;
    std::unique_ptr<cnn::StreamingNetwork> stream;
    const unsigned threads = std::max(1u, std::thread::hardware_concurrency());
    double infer_s = 0;
    if (!scores_path.empty()) {
      if (split == "test" || split == "validation") {
        throw std::runtime_error("--flights " + split + " names a model's split; --scores scores the flights it has");
      }
      if (full_windows) throw std::runtime_error("--full-windows is how a model classifies; --scores brings the predictions");
      spec.window = 1;
      rec = dataset::load(data, spec);
      preds = read_scores(scores_path, rec);
      how = "read from " + scores_path;
    } else {
      m = model::load(model_path);
      if (!min_fault_probability) options.min_fault_probability = m.min_fault_probability;
      for (std::size_t c = 0; c < m.min_fault_probability_for.size(); ++c) {
        if (options.min_fault_probability_for[c] < 0.0 && !min_fault_probability) {
          options.min_fault_probability_for[c] = m.min_fault_probability_for[c];
        }
        if (!(given_weight[c] > 0.0)) options.condition_weight[c] = m.condition_weight[c];
      }
      if (m.class_names != labels::label_names() && m.class_names != labels::condition_names()) {
        throw std::runtime_error(model_path + ": " + std::to_string(m.class_names.size()) +
                                 " classes; rotorguard-eval scores the 21 labels or the 6 conditions");
      }
      options.six_classes = m.class_names.size() == static_cast<std::size_t>(labels::kConditions);
      const auto nets = model::networks_of(m, model_path);  // one, or an ensemble's members
      spec.window = m.window;
      spec.stride = stride;
      spec.hover_stride = stride;
      spec.rows = m.input_kind == model::kPaperRows;
      if (spec.rows && m.channel_names != exporter::paper_features()) {
        throw std::runtime_error(model_path + ": a row model on other columns than the paper schema's features");
      }
      if (!spec.rows) dataset::set_channels_from_names(spec, m.channel_names, model_path);
      rec = spec.rows ? exporter::load_paper_rows(data) : dataset::load(data, spec);
      if (std::abs(rec.imu_rate_hz - m.imu_rate_hz) > 1e-6) {
        throw std::runtime_error(data + ": IMU at " + std::to_string(rec.imu_rate_hz) + " Hz, the model was trained at " +
                                 std::to_string(m.imu_rate_hz) + " Hz");
      }
      const bool own = m.training.value("data_fingerprint", "") == dataset::fingerprint(rec);
      if ((split == "test" || split == "validation") && !own) {
        throw std::runtime_error(data + ": not the recording " + model_path + " was trained on (data fingerprint " +
                                 m.training.value("data_fingerprint", "?") + "): its " + split + " flights are unknown here");
      }
      own_split = split == "validation" ? "validation" : "test";
      test_only = split == "test" || split == "validation" || (split == "auto" && own);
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
      if (!spec.rows && !full_windows) {
        try {
          stream = std::make_unique<cnn::StreamingNetwork>(model::pointers(nets), m.rotor_heads);
        } catch (const std::invalid_argument&) {
        }
      }
      preds.resize(ends.size());
      rotor_windows.resize(ends.size());
      rotors_estimated = m.rotor_heads > 0;
      const auto t0 = std::chrono::steady_clock::now();
      {
        std::atomic<std::size_t> next{0};
        const int c = rec.channels;
        std::vector<std::thread> pool;
        for (unsigned t = 0; t < threads; ++t) {
          pool.emplace_back([&] {
            std::vector<cnn::Network> local;
            for (const auto& n : nets) local.push_back(*n);
            const int classes = static_cast<int>(m.class_names.size());
            const cnn::Heads heads{classes, m.rotor_heads};
            std::vector<float> z(std::size_t(heads.outputs())), zm(z.size()), out(z.size());
            cnn::StreamingNetwork::State state = stream ? stream->make_state() : cnn::StreamingNetwork::State{};
            std::vector<float> x(static_cast<std::size_t>(c) * (spec.rows ? 1 : spec.window));
            // The window's outputs to its prediction: the classes' probabilities,
            // and each rotor's state (the heads', or the label's without them).
            const auto take = [&](std::size_t i, const float* o) {
              std::copy(o, o + classes, preds[i].probabilities.begin());
              evaluate::RotorWindow& rw = rotor_windows[i];
              for (int r = 0; r < 4; ++r) {
                if (heads.rotors > 0) {
                  rw.condition[std::size_t(r)] = static_cast<std::uint8_t>(cnn::rotor_condition_of(o, heads, r, options.condition_weight.data()));
                  rw.effectiveness[std::size_t(r)] = o[heads.effectiveness(r)];
                } else {
                  rw.effectiveness[std::size_t(r)] = std::numeric_limits<float>::quiet_NaN();
                }
              }
            };
            for (std::size_t r = next++; r < ranges.size(); r = next++) {
              const auto [first, last] = ranges[r];
              const dataset::Flight& f = rec.flights[ends[first].flight];
              for (std::size_t i = first; i < last; ++i) {
                const std::size_t s = ends[i].sample;
                preds[i].flight = f.id;
                preds[i].stamp_ns = f.stamp_ns[s];
                preds[i].truth = f.truth[s];
                if (!f.rotors.empty()) {
                  for (std::size_t k = 0; k < 4; ++k) {
                    rotor_windows[i].truth_condition[k] = f.rotors[s].condition[k];
                    rotor_windows[i].truth_effectiveness[k] = f.rotors[s].effectiveness_of(int(k));
                  }
                }
              }
              if (stream) {
                stream->reset(state);
                std::size_t i = first;
                for (std::size_t s = 0; s <= ends[last - 1].sample; ++s) {
                  for (int k = 0; k < c; ++k) x[k] = (f.samples[s * c + k] - norm.mean[k]) / norm.stddev[k];
                  stream->push(state, x.data(), out.data());
                  if (s == ends[i].sample) take(i++, out.data());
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
                if (local.size() == 1 && heads.rotors == 0) {
                  local.front().predict(x.data(), preds[i].probabilities.data());
                  continue;
                }
                // An ensemble: the softmax of the members' mean logits, as it streams.
                std::fill(z.begin(), z.end(), 0.0f);
                for (auto& n : local) {
                  n.predict_logits(x.data(), zm.data());
                  for (std::size_t k = 0; k < z.size(); ++k) z[k] += zm[k] / static_cast<float>(local.size());
                }
                cnn::activate(z.data(), heads, out.data());
                take(i, out.data());
              }
            }
          });
        }
        for (auto& th : pool) th.join();
      }
      infer_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      how = fmt::format("classified in {:.1f} s ({:.0f} windows/s on {} threads, {})", infer_s,
                        preds.size() / std::max(infer_s, 1e-9), threads,
                        stream ? "streaming: one column per sample" : "one full window per evaluated sample");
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
    if (!predictions_csv.empty()) {
      write_predictions(predictions_csv, preds, options, rotors_estimated && !rotor_windows.empty() ? &rotor_windows : nullptr);
    }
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
      s.labelled = f.labelled;
      s.phases = f.phases;
      flights.push_back(s);
    }
    const evaluate::Metrics metrics = evaluate::compute_metrics(preds, flights, options);
    std::filesystem::create_directories(report);
    evaluate::write_metrics_json(metrics, report + "/metrics.json");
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
              evaluate::predicted_label(preds[i].probabilities, options.min_fault_probability, options.min_fault_probability_for, options.condition_weight);
          if (!options.six_classes && label != 0) {
            rotor_windows[i].condition[std::size_t(labels::rotor_of(label) - 1)] =
                static_cast<std::uint8_t>(labels::condition_of(label));
          }
        }
      }
      const evaluate::RotorMetrics rm = evaluate::compute_rotor_metrics(preds, rotor_windows, options, rotors_estimated);
      evaluate::add_rotor_metrics_json(rm, report + "/metrics.json");
      rotor_text = evaluate::rotor_metrics_text(rm);
      rotor_html = evaluate::rotor_metrics_html(rm);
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
          t.predicted.push_back(
              evaluate::predicted_label(p.probabilities, options.min_fault_probability, options.min_fault_probability_for, options.condition_weight));
          t.margin.push_back(evaluate::margin(p.probabilities));
        }
        lines.push_back(std::move(t));
      }
    }
    evaluate::ReportInfo info;
    info.model = scores_path.empty() ? m.training.value("preset", std::string("model")) + " (" + model_path + ")"
                                     : "predictions from " + scores_path;
    info.data = data;
    info.split = !scores_path.empty() ? "the flights " + scores_path + " scores (" + std::to_string(flights.size()) +
                                            " of " + std::to_string(rec.flights.size()) + ")"
                 : test_only ? "the model's held-out " + own_split + " flights (" + std::to_string(flights.size()) + ")"
                             : "every flight (" + std::to_string(flights.size()) + ")";
    info.command_line = command;
    info.rotors_html = rotor_html;
    evaluate::write_report(metrics, lines, info, report);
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
    std::printf("report: %s/index.html, metrics: %s/metrics.json\n", report.c_str(), report.c_str());
    return 0;
  });
}
