#include "train/run.hpp"

#include <spdlog/spdlog.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <limits>

#include "cnn/network.hpp"
#include "cnn/trainer.hpp"
#include "dataset/dataset.hpp"
#include "export/rows.hpp"
#include "labels/holds.hpp"
#include "model/model_file.hpp"
#include "model/network_json.hpp"
#include "train/models.hpp"
#include "train/progress.hpp"
#include "train/train_config.hpp"
#include "util/app.hpp"

namespace rotorguard::train {

int run_train(const TrainRequest& r) {
  labels::ConditionThresholds own = labels::kNoConditionThresholds;
  for (const std::string& kv : r.min_fault_probability_for) {
    labels::set_condition_threshold(own, kv, "--min-fault-probability-for");
  }
  labels::ConditionWeights given_weight{0, 0, 0, 0, 0};  // 0: not given
  for (const std::string& kv : r.weight_for) labels::set_condition_weight(given_weight, kv, "--weight-for");
  const auto apply_weights = [&](labels::ConditionWeights& weight) {
    for (std::size_t c = 0; c < weight.size(); ++c)
      if (given_weight[c] > 0.0) weight[c] = given_weight[c];
  };
  // The rule given on the command line over the preset's or model's `rule`.
  const auto apply_rule = [&](double& common_p, labels::ConditionThresholds& for_condition) {
    if (r.min_fault_probability >= 0.0) {
      common_p = r.min_fault_probability;
      for_condition = labels::kNoConditionThresholds;
    }
    for (std::size_t c = 0; c < own.size(); ++c)
      if (own[c] >= 0.0) for_condition[c] = own[c];
  };
  if (!r.combine.empty()) {
    if (!r.data.empty() || !r.preset.empty()) throw std::runtime_error("--combine trains nothing: no --data or --preset");
    model::ModelFile m = combine_models(r.combine, r.command_line, -1.0);
    apply_rule(m.min_fault_probability, m.min_fault_probability_for);
    apply_weights(m.condition_weight);
    model::save(r.out, m);
    if (r.combine.size() == 1) {
      spdlog::info("{}: {} with the decision rule given", r.out, r.combine.front());
    } else {
      spdlog::info("{}: an ensemble of {} networks", r.out, 1 + m.members.size());
    }
    return 0;
  }
  if (r.data.empty() || r.preset.empty()) throw std::runtime_error("--data and --preset are required (or --combine)");
  const std::atomic<bool>& stop = *r.stop;
  const std::string preset_path = util::resolve_preset("config/models", r.preset);
  TrainConfig cfg = load_train_config(preset_path);
  if (r.epochs > 0) cfg.trainer.epochs = r.epochs;
  if (r.threads > 0) cfg.trainer.threads = r.threads;
  if (r.patience >= 0) cfg.patience = r.patience;
  apply_rule(cfg.min_fault_probability, cfg.min_fault_probability_for);
  apply_weights(cfg.condition_weight);
  if (r.members > 0) {
    cfg.members = r.members;
    cfg.seeds.clear();
    for (int k = 0; k < r.members; ++k) cfg.seeds.push_back(cfg.trainer.seed + static_cast<std::uint64_t>(k));
  }
  const int classes = cfg.classes == "6" ? dataset::kConditions : dataset::kLabels;
  model::ModelFile init;
  if (!r.init_path.empty()) {
    init = model::load(r.init_path);
    if (init.input_kind != model::kImuWindow) throw std::runtime_error(r.init_path + ": fine-tunes IMU-window models only");
    if (!cfg.network.empty() && model::to_json(cfg.network) != init.architecture) {
      throw std::runtime_error(preset_path + ": its network is not " + r.init_path +
                               "'s; a fine-tuning preset has none (config/models/finetune.yaml)");
    }
    if (static_cast<int>(init.class_names.size()) != classes) {
      throw std::runtime_error(fmt::format("{}: {} classes, the preset trains {}", r.init_path, init.class_names.size(),
                                           classes));
    }
    cfg.network = model::spec_from_json(init.architecture);
    cfg.trainer.rotor_heads = init.rotor_heads;  // its heads, as its network
    cfg.input.window = init.window;
    // One network per network of the model (its own seeds), unless --members says otherwise.
    if (r.members <= 0) {
      cfg.seeds = {init.training.value("seed", cfg.trainer.seed)};
      for (const auto& mm : init.members) cfg.seeds.push_back(mm.training.value("seed", cfg.seeds.back() + 1));
      cfg.members = static_cast<int>(cfg.seeds.size());
      cfg.trainer.seed = cfg.seeds.front();
    }
    dataset::set_channels_from_names(cfg.input, init.channel_names, r.init_path);
    if (r.min_fault_probability < 0.0 && r.min_fault_probability_for.empty()) {
      cfg.min_fault_probability = init.min_fault_probability;
      cfg.min_fault_probability_for = init.min_fault_probability_for;
    }
    // The model's weights, each COND given on the command line over its own.
    cfg.condition_weight = init.condition_weight;
    apply_weights(cfg.condition_weight);
  } else if (cfg.network.empty()) {
    throw std::runtime_error(preset_path + ": no network: a fine-tuning preset, for --init MODEL");
  }
  const auto t0 = std::chrono::steady_clock::now();

  dataset::Recording rec = cfg.input.rows ? exporter::load_paper_rows(r.data) : dataset::load(r.data, cfg.input);
  dataset::split(rec, cfg.split);
  // A fine-tuned network keeps the scale it learned on.
  const dataset::Normalisation norm =
      r.init_path.empty() ? dataset::normalisation(rec) : dataset::Normalisation{init.mean, init.stddev};
  if (!r.init_path.empty() && std::abs(rec.imu_rate_hz - init.imu_rate_hz) > 1e-6) {
    spdlog::warn("{}: IMU at {:.2f} Hz, {} was trained at {:.2f} Hz: the model written is for {:.2f} Hz", r.data,
                 rec.imu_rate_hz, r.init_path, init.imu_rate_hz, rec.imu_rate_hz);
  }
  // Windows of a window model are made when a batch needs them, from the
  // recording's samples (window_index, window_at): the same values as
  // materialised ones, without their copy (11 GB for the default
  // campaign's train windows). Row models' items are small: materialised.
  std::vector<dataset::WindowEnd> train_ends, val_ends;
  const auto windows_of = [&](dataset::Split split, std::vector<dataset::WindowEnd>& ends) {
    if (cfg.input.rows) return to_cnn(dataset::windows(rec, split, cfg.input, norm), classes, cfg.trainer.rotor_heads > 0);
    cnn::Dataset d = to_cnn(dataset::window_index(rec, split, cfg.input, ends), classes, cfg.trainer.rotor_heads > 0);
    d.fill = [&rec, &norm, &ends, window = cfg.input.window](std::size_t i, float* into) {
      dataset::window_at(rec, rec.flights[ends[i].flight], ends[i].sample, window, norm, into);
    };
    return d;
  };
  cnn::Dataset train_d = windows_of(dataset::Split::kTrain, train_ends);
  if (train_d.size() == 0) throw std::runtime_error(r.data + ": no training windows (flights shorter than the window?)");
  cnn::Dataset val_d = windows_of(dataset::Split::kValidation, val_ends);
  std::size_t n_flights[3] = {0, 0, 0};
  for (const auto& f : rec.flights) ++n_flights[static_cast<int>(f.split)];
  spdlog::info("{}: {} flights ({} train, {} validation, {} test), {} train and {} validation windows of {} x {}, "
               "loaded in {:.1f} s",
               r.data, rec.flights.size(), n_flights[0], n_flights[1], n_flights[2], train_d.size(), val_d.size(),
               train_d.channels, train_d.window,
               std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  if (cfg.balanced_classes) {
    std::vector<double> count(classes, 0.0);
    for (int y : train_d.y) count[y] += 1;
    cfg.trainer.class_weights.assign(classes, 0.0f);
    for (int k = 0; k < classes; ++k) {
      if (count[k] > 0) cfg.trainer.class_weights[k] = static_cast<float>(train_d.size() / (classes * count[k]));
    }
  }
  if (!r.dump.empty()) dump_windows(r.dump, train_d, cfg);
  // One network per seed (seed, seed+1, ..) on the same windows; more than
  // one make an ensemble, whose logits are their mean.
  struct Trained {
    std::vector<float> parameters;
    std::vector<std::pair<std::string, std::vector<int>>> shapes;
    nlohmann::json record;  // seed, epochs, best epoch, validation figures
  };
  Progress bar(r.progress, static_cast<int>(cfg.seeds.size()), cfg.trainer.epochs);
  std::size_t member_index = 0;
  const auto train_one = [&](std::uint64_t seed) {
    cnn::TrainerOptions options = cfg.trainer;
    options.seed = seed;
    options.stop = &stop;
    options.on_batch = [&bar](const cnn::BatchReport& b) { bar.batch(b); };
    cnn::Network net(cfg.network, train_d.channels, train_d.window,
                     classes + cfg.trainer.rotor_heads * (cnn::kRotorConditions + 1), seed);
    if (!r.init_path.empty()) {
      // Member k of the ensemble starts from the init model's member k (its
      // first network, then its members, round).
      const std::size_t k = member_index;
      const std::size_t n = 1 + init.members.size();
      const std::vector<float>& from = k % n == 0 ? init.parameters : init.members[k % n - 1].parameters;
      net.set_flat_parameters(from);
    }
    if (seed == cfg.seeds.front()) spdlog::info("network '{}':\n{}", cfg.name, net.describe());
    cnn::Trainer trainer(net, options);
    cnn::Evaluation best_rotors;  // the best epoch's validation figures
    double best_loss = std::numeric_limits<double>::infinity(), best_acc = 0;
    int best_epoch = 0, since_best = 0;
    std::vector<float> best = net.flat_parameters();
    double train_s = 0;
    const auto on_epoch = [&](const cnn::EpochReport& e) {
      train_s += e.seconds;
      if (stop.load()) return false;  // before the validation pass
      const auto v0 = std::chrono::steady_clock::now();
      const cnn::Evaluation v = val_d.size() > 0 ? trainer.evaluate(val_d) : cnn::Evaluation{e.loss, e.accuracy, 0};
      const double validation_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - v0).count();
      // The best epoch by validation accuracy: with balanced class weights the
      // weighted validation loss follows the rare classes' calibration, not
      // how often the model is right.
      if (v.accuracy > best_acc || best_epoch == 0) {
        best_rotors = v;
        best_loss = v.loss;
        best_acc = v.accuracy;
        best_epoch = e.epoch;
        best = net.flat_parameters();
        since_best = 0;
      } else {
        ++since_best;
      }
      bar.epoch(e, validation_s, v, since_best == 0);
      if (stop.load()) return false;
      trainer.optimizer().set_learning_rate(cfg.trainer.optimizer.learning_rate *
                                            static_cast<float>(std::pow(cfg.lr_decay, e.epoch)));
      const bool go_on = cfg.patience == 0 || since_best < cfg.patience;
      if (!go_on && e.epoch < cfg.trainer.epochs) {
        spdlog::info("seed {}: stopped early after epoch {}: {} accuracy not better than epoch {}'s for {} "
                     "epoch(s) (patience {})", seed, e.epoch, val_d.size() > 0 ? "validation" : "training (no validation flights)",
                     best_epoch, since_best, cfg.patience);
      }
      return go_on;
    };
    const auto reports = trainer.fit(train_d, on_epoch);
    if (stop.load()) throw std::runtime_error("stopped on request: no model written");
    Trained t;
    t.parameters = best;
    for (const auto& p : net.parameters()) t.shapes.emplace_back(p.name, p.shape);
    t.record = {{"seed", seed},
                {"epochs_run", reports.size()},
                {"best_epoch", best_epoch},
                {"validation_loss", best_loss},
                {"validation_accuracy", best_acc},
                {"train_seconds", train_s},
                {"flops_per_window", net.flops_per_sample()}};
    if (cfg.trainer.rotor_heads > 0 && val_d.size() > 0) {
      // The best epoch's rotor heads on the validation windows (its validation pass's).
      const cnn::Evaluation& v = best_rotors;
      t.record["validation_rotor_accuracy"] = v.rotor_accuracy;
      t.record["validation_effectiveness_mae"] = v.effectiveness_mae;
      spdlog::info("seed {}: per-rotor heads on the validation windows: condition right on {:.4f} of the rotors, "
                   "effectiveness mean absolute error {:.4f}", seed, v.rotor_accuracy, v.effectiveness_mae);
    }
    spdlog::info("seed {}: best epoch {} of {} (validation loss {:.4f}, accuracy {:.4f}), {} parameters, {:.1f} s "
                 "training", seed, best_epoch, reports.size(), best_loss, best_acc, t.parameters.size(), train_s);
    return t;
  };
  std::vector<Trained> trained;
  for (std::size_t k = 0; k < cfg.seeds.size(); ++k) {
    bar.member(static_cast<int>(k), cfg.seeds[k]);
    member_index = k;
    trained.push_back(train_one(cfg.seeds[k]));
  }

  model::ModelFile m;
  m.architecture = model::to_json(cfg.network);
  if (cfg.input.rows) {
    m.input_kind = model::kPaperRows;
    m.channel_names = exporter::paper_features();
    m.channels = static_cast<int>(m.channel_names.size());
    m.window = 1;
  } else {
    m.channels = train_d.channels;
    m.channel_names = dataset::channel_names(cfg.input);
    m.window = train_d.window;
  }
  m.imu_rate_hz = rec.imu_rate_hz;
  m.min_fault_probability = cfg.min_fault_probability;
  m.min_fault_probability_for = cfg.min_fault_probability_for;
  m.condition_weight = cfg.condition_weight;
  m.class_names = classes == dataset::kLabels ? labels::label_names() : labels::condition_names();
  m.rotor_heads = cfg.trainer.rotor_heads;
  m.mean = norm.mean;
  m.stddev = norm.stddev;
  nlohmann::json splits = {{"train", nlohmann::json::array()}, {"validation", nlohmann::json::array()},
                           {"test", nlohmann::json::array()}};
  for (const auto& f : rec.flights) {
    splits[f.split == dataset::Split::kTrain ? "train" : f.split == dataset::Split::kValidation ? "validation" : "test"]
        .push_back(f.id);
  }
  m.training = {{"command", r.command_line},
                {"preset", cfg.name},
                {"preset_file", preset_path},
                {"data", std::filesystem::absolute(r.data).string()},
                {"data_fingerprint", dataset::fingerprint(rec)},
                {"input", {{"stride", cfg.input.stride}, {"hover_stride", cfg.input.hover_stride},
                           {"onset_stride", cfg.input.onset_stride}, {"onset_span", cfg.input.onset_span}}},
                {"split", {{"train", cfg.split.train}, {"validation", cfg.split.validation}, {"seed", cfg.split.seed}}},
                {"flights", splits},
                {"optimizer", optimizer_json(cfg)},
                {"batch", cfg.trainer.batch_size},
                {"threads", cfg.trainer.threads},
                {"members", cfg.members},
                {"train_windows", train_d.size()}};
  m.training.update(trained.front().record);
  if (!r.init_path.empty()) {
    m.training["init"] = {{"model", std::filesystem::absolute(r.init_path).string()},
                          {"preset", init.training.value("preset", "")},
                          {"data_fingerprint", init.training.value("data_fingerprint", "")},
                          {"imu_rate_hz", init.imu_rate_hz}};
  }
  m.parameter_shapes = trained.front().shapes;
  m.parameters = std::move(trained.front().parameters);
  for (std::size_t k = 1; k < trained.size(); ++k) {
    m.members.push_back({m.architecture, std::move(trained[k].parameters), trained[k].shapes, trained[k].record});
  }
  model::save(r.out, m);
  spdlog::info("{}: {} network(s), {} parameters each", r.out, trained.size(), m.parameters.size());
  return 0;
}

}  // namespace rotorguard::train
