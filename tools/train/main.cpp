// rotorguard-train: trains the CNN on a recording's IMU windows.
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <unistd.h>

#include "cnn/network.hpp"
#include "cnn/trainer.hpp"
#include "dataset/dataset.hpp"
#include "export/rows.hpp"
#include "labels/holds.hpp"
#include "model/model_file.hpp"
#include "model/network_json.hpp"
#include "train/train_config.hpp"
#include "util/app.hpp"
#include "util/progress.hpp"
#include "config/print_schema.hpp"

using namespace rotorguard;

namespace {

// Takes the windows' data over: a copy would double the largest allocation
// (11 GB for the default campaign's train windows).
cnn::Dataset to_cnn(dataset::Windows&& w, int classes, bool rotor_heads) {
  cnn::Dataset d;
  d.channels = w.channels;
  d.window = w.window;
  d.classes = classes;
  d.x = std::move(w.x);
  d.y = std::move(w.y);
  if (rotor_heads) d.rotors = std::move(w.rotors);
  if (classes == dataset::kConditions) {
    for (int& y : d.y) y = dataset::condition_of(y);
  }
  return d;
}

// Progress of a whole run (every member's epochs): on a terminal a bar
// redrawn within each epoch, and a line per epoch either way. The ETA counts
// the run's remaining batches at the rate measured so far, plus a validation
// pass per remaining epoch; early stopping can only make it shorter.
class Progress {
 public:
  using Clock = std::chrono::steady_clock;
  // In a log no bar, a line per epoch (util::ProgressBar; a bar left on the
  // terminal by a run stopped mid-epoch ends its line).
  Progress(bool enabled, int members, int epochs)
      : enabled_(enabled), bar_(enabled, 0.0), members_(members), epochs_(epochs) {}

  void member(int index, std::uint64_t seed) {
    member_ = index;
    label_ = members_ > 1 ? fmt::format("seed {} ({}/{}) ", seed, index + 1, members_) : std::string();
  }

  void batch(const rotorguard::cnn::BatchReport& b) {
    batches_ = b.batches;
    rate_now_ = b.seconds / b.batch;
    const double frac = double(b.batch) / b.batches;
    bar_.draw(frac, fmt::format("{}epoch {}/{} ", label_, b.epoch, epochs_),
              fmt::format(" {:3d}% loss {:.4f} acc {:.4f} {:.0f}s ETA {}", static_cast<int>(frac * 100), b.loss,
                          b.accuracy, b.seconds, util::hms(eta(b.epoch - 1, b.batches - b.batch, true))));
  }

  void epoch(const rotorguard::cnn::EpochReport& e, double validation_s, const rotorguard::cnn::Evaluation& v,
             bool best) {
    train_s_ += e.seconds;
    validation_s_ += validation_s;
    epochs_seen_ += 1;
    batches_seen_ += batches_;
    if (!enabled_) return;
    const std::string rotors =
        v.rotor_accuracy > 0 ? fmt::format("  rotors {:.4f}  effectiveness MAE {:.4f}", v.rotor_accuracy, v.effectiveness_mae) : "";
    bar_.clear();
    fmt::print(stderr, "{}epoch {:3d}/{}  loss {:.4f}  acc {:.4f} | validation loss {:.4f}  acc {:.4f}{}{} | {:.1f} s  ETA {}\n",
               label_, e.epoch, epochs_, e.loss, e.accuracy, v.loss, v.accuracy, rotors, best ? " *" : "  ",
               e.seconds + validation_s, util::hms(eta(e.epoch, 0, false)));
    std::fflush(stderr);
  }

 private:
  // Seconds left when this member has finished `done` epochs and, when
  // `in_epoch`, has `batches_left` batches and the validation pass left of the
  // next one.
  double eta(int done, int batches_left, bool in_epoch) const {
    const double per_batch = batches_seen_ > 0 ? train_s_ / batches_seen_ : rate_now_;
    const double per_validation = epochs_seen_ > 0 ? validation_s_ / epochs_seen_ : 0.0;
    const int current = in_epoch ? 1 : 0;
    const int epochs_left = (epochs_ - done - current) + (members_ - member_ - 1) * epochs_;
    return per_batch * (batches_left + double(epochs_left) * batches_) + per_validation * (epochs_left + current);
  }

  bool enabled_;
  util::ProgressBar bar_;
  int members_, epochs_, member_ = 0, batches_ = 0;
  std::string label_;
  double train_s_ = 0, validation_s_ = 0, rate_now_ = 0;
  long epochs_seen_ = 0, batches_seen_ = 0;
};

void write_raw(const std::string& path, const void* data, std::size_t bytes) {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  f.write(static_cast<const char*>(data), static_cast<std::streamsize>(bytes));
  if (!f.flush()) throw std::runtime_error(path + ": cannot write");
}

// The optimisation as the model file and the windows dump record it.
nlohmann::json optimizer_json(const train::TrainConfig& cfg) {
  const cnn::OptimizerOptions& o = cfg.trainer.optimizer;
  return {{"kind", o.kind == cnn::OptimizerOptions::Kind::kAdam ? "adam" : "sgd"},
          {"learning_rate", o.learning_rate},
          {"momentum", o.momentum},
          {"weight_decay", o.weight_decay},
          {"lr_decay", cfg.lr_decay},
          {"beta1", o.beta1},
          {"beta2", o.beta2},
          {"epsilon", o.epsilon}};
}

// The train windows for another framework: raw little-endian arrays and their shapes.
void dump_windows(const std::string& prefix, const cnn::Dataset& d, const train::TrainConfig& cfg) {
  {
    // Window by window: made on demand, they are never all in memory.
    const std::string path = prefix + ".x.f32";
    std::ofstream f(path, std::ios::binary | std::ios::trunc);
    std::vector<float> w(std::size_t(d.channels) * d.window);
    for (std::size_t i = 0; i < d.size() && f; ++i) {
      d.window_into(i, w.data());
      f.write(reinterpret_cast<const char*>(w.data()), static_cast<std::streamsize>(w.size() * sizeof(float)));
    }
    if (!f.flush()) throw std::runtime_error(path + ": cannot write");
  }
  std::vector<std::int32_t> y(d.y.begin(), d.y.end());
  write_raw(prefix + ".y.i32", y.data(), y.size() * sizeof(std::int32_t));
  const nlohmann::json j = {{"windows", d.size()},
                            {"channels", d.channels},
                            {"window", d.window},
                            {"classes", d.classes},
                            {"class_weights", cfg.trainer.class_weights},
                            {"preset", cfg.name},
                            {"batch", cfg.trainer.batch_size},
                            {"epochs", cfg.trainer.epochs},
                            {"optimizer", optimizer_json(cfg)}};
  const std::string text = j.dump(1);
  write_raw(prefix + ".json", text.data(), text.size());
  spdlog::info("train windows written to {}.x.f32, {}.y.i32 and {}.json", prefix, prefix, prefix);
}

// Trained models that can make one ensemble: one recording, split, input,
// normalisation and classes. The first model's training record stays the
// ensemble's; each further network keeps its own.
model::ModelFile combine_models(const std::vector<std::string>& paths, const std::string& command,
                                double min_fault_probability) {
  model::ModelFile out = model::load(paths.front());
  if (min_fault_probability >= 0.0) out.min_fault_probability = min_fault_probability;
  const auto fail = [&](const std::string& path, const std::string& what) {
    return std::runtime_error(path + ": cannot join " + paths.front() + " in an ensemble: " + what);
  };
  for (std::size_t i = 1; i < paths.size(); ++i) {
    model::ModelFile m = model::load(paths[i]);
    if (m.input_kind != out.input_kind || m.channel_names != out.channel_names || m.window != out.window ||
        m.imu_rate_hz != out.imu_rate_hz)
      throw fail(paths[i], "another input (kind, channels, window or rate)");
    if (m.class_names != out.class_names) throw fail(paths[i], "other classes");
    if (m.rotor_heads != out.rotor_heads) throw fail(paths[i], "other per-rotor heads");
    if (m.training.value("data_fingerprint", "") != out.training.value("data_fingerprint", "") ||
        m.training.value("flights", nlohmann::json()) != out.training.value("flights", nlohmann::json()))
      throw fail(paths[i], "another recording or split");
    if (m.mean != out.mean || m.stddev != out.stddev) throw fail(paths[i], "another normalisation");
    out.members.push_back({m.architecture, std::move(m.parameters), m.parameter_shapes, m.training});
    for (auto& mm : m.members) out.members.push_back(std::move(mm));
  }
  if (paths.size() == 1) {
    out.training["decision_command"] = command;
    return out;
  }
  out.training["members"] = 1 + out.members.size();
  out.training["ensemble_command"] = command;
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"rotorguard-train: trains the 1D CNN on the IMU windows of a recording (rotorguard-campaign's "
               "output). Flights are split into train, validation and test by the preset's seed (no flight in two "
               "splits); normalisation comes from the train flights; training stops early when the validation accuracy "
               "has not improved for `patience` epochs and keeps the best epoch. The model file holds the "
               "architecture, weights, normalisation, window, classes, this command line, the data fingerprint and "
               "the split (rotorguard-eval evaluates its test flights). Presets: config/models/paper.yaml (the "
               "paper's network and training on 16-sample IMU windows), paper_rows.yaml (the same on single rows "
               "of the paper's export columns, as the paper classified them), default.yaml (the streaming network rotorguard-inference runs by default), family.yaml (the same network with per-rotor condition and effectiveness heads) and pooled.yaml (a mean over a 512 ms window, the earlier default)."};
  util::CommonOptions common;
  util::add_common_options(app, common);
  std::string data, preset, out;
  int epochs = 0, threads = 0, patience = -1;
  bool progress = true;
  std::vector<std::string> combine;
  int members = 0;
  app.add_option("--data", data, "Recording (.sqlite); required unless --combine")->check(CLI::ExistingFile);
  app.add_option("--preset", preset, "paper, paper_rows, default, pooled, family (the default network with per-rotor condition and effectiveness heads, for the family-double campaign), px4-250, px4-100, ardupilot (for autopilot IMU streams), finetune (with --init), or a training YAML; required unless --combine");
  app.add_option("-o,--out", out, "Model file to write")->required();
  app.add_option("--epochs", epochs, "Override the preset's epochs")->check(CLI::Range(1, 100000));
  app.add_option("--threads", threads, "Override the preset's worker threads")->check(CLI::Range(1, 256));
  app.add_option("--patience", patience, "Override the preset's early-stopping patience (0: run every epoch)")
      ->check(CLI::Range(0, 100000));
  app.add_option("--members", members,
                 "Override the preset's members: networks trained with seeds seed, seed+1, ..; more than one make an "
                 "ensemble (its logits are their mean)")
      ->check(CLI::Range(1, 16));
  app.add_option("--combine", combine,
                 "Instead of training: join these trained models (same recording, split, input, normalisation and "
                 "classes) into one ensemble in --out, the same as training them with --members; one model: the "
                 "same model with the decision rule given (--min-fault-probability, --min-fault-probability-for, "
                 "--weight-for)")
      ->check(CLI::ExistingFile)->expected(1, 16);
  std::string init_path;
  app.add_option("--init", init_path,
                 "Fine-tune: start every network from this model's weights (member k from its member k) and keep "
                 "its network, input window, channels and normalisation; the preset gives the training (a "
                 "fine-tuning preset such as config/models/finetune.yaml has no network of its own)")
      ->check(CLI::ExistingFile);
  double min_fault_probability = -1.0;
  app.add_option("--min-fault-probability", min_fault_probability,
                 "Override the preset's decision.min_fault_probability (with --combine: the first model's): a fault "
                 "label below this probability counts as hover; 0 is argmax")
      ->check(CLI::Range(0.0, 0.99));
  std::vector<std::string> min_fault_probability_for;
  app.add_option("--min-fault-probability-for", min_fault_probability_for,
                 "COND=P: condition COND's own threshold (stabilize, abrupt, destabilize, loss_signal, failure) "
                 "over the common one, into the model file; repeatable. --min-fault-probability alone clears the "
                 "preset's (or first model's) own thresholds")
      ->take_all();
  std::vector<std::string> weight_for;
  app.add_option("--weight-for", weight_for,
                 "COND=W: into the model file, a weight W (in [0.001, 1000]; 1: none) on the probability of each "
                 "of condition COND's labels before the argmax and the thresholds, a prior shift chosen on the "
                 "validation flights (README, \"The decision rule: a condition's weight\"); repeatable; each COND given "
                 "replaces its own in the preset's decision.weight_for (with --init or --combine: the model's)")
      ->take_all();
  app.add_flag("!--no-progress", progress, "No progress bar (on a terminal) and no line per epoch");
  std::string dump;
  app.add_option("--dump-windows", dump,
                 "Also write the normalised train windows as PREFIX.x.f32 (N x channels x window float32 LE), "
                 "PREFIX.y.i32 (labels, int32 LE) and PREFIX.json (shapes, class weights, preset), for other "
                 "frameworks (bench/train_vs_pytorch.sh)");
  std::string command;
  for (int i = 0; i < argc; ++i) command += (i ? " " : "") + std::string(argv[i]);
  rotorguard::config::add_print_schema(app, "rotorguard-train", {rotorguard::train::train_file_schema()});
  return util::run_main(app, argc, argv, [&] {
    util::init_logging("train", common.log_level);
    labels::ConditionThresholds own = labels::kNoConditionThresholds;
    for (const std::string& kv : min_fault_probability_for) {
      labels::set_condition_threshold(own, kv, "--min-fault-probability-for");
    }
    labels::ConditionWeights given_weight{0, 0, 0, 0, 0};  // 0: not given
    for (const std::string& kv : weight_for) labels::set_condition_weight(given_weight, kv, "--weight-for");
    const auto apply_weights = [&](labels::ConditionWeights& weight) {
      for (std::size_t c = 0; c < weight.size(); ++c)
        if (given_weight[c] > 0.0) weight[c] = given_weight[c];
    };
    // The rule given on the command line over the preset's or model's `rule`.
    const auto apply_rule = [&](double& common_p, labels::ConditionThresholds& for_condition) {
      if (min_fault_probability >= 0.0) {
        common_p = min_fault_probability;
        for_condition = labels::kNoConditionThresholds;
      }
      for (std::size_t c = 0; c < own.size(); ++c)
        if (own[c] >= 0.0) for_condition[c] = own[c];
    };
    if (!combine.empty()) {
      if (!data.empty() || !preset.empty()) throw std::runtime_error("--combine trains nothing: no --data or --preset");
      model::ModelFile m = combine_models(combine, command, -1.0);
      apply_rule(m.min_fault_probability, m.min_fault_probability_for);
      apply_weights(m.condition_weight);
      model::save(out, m);
      if (combine.size() == 1) {
        spdlog::info("{}: {} with the decision rule given", out, combine.front());
      } else {
        spdlog::info("{}: an ensemble of {} networks", out, 1 + m.members.size());
      }
      return 0;
    }
    if (data.empty() || preset.empty()) throw std::runtime_error("--data and --preset are required (or --combine)");
    auto& stop = util::install_stop_signals();
    const std::string preset_path = util::resolve_preset(
        "config/models", preset, {"paper", "paper_rows", "default", "pooled", "family", "px4-250", "px4-100", "ardupilot", "finetune"});
    train::TrainConfig cfg = train::load_train_config(preset_path);
    if (epochs > 0) cfg.trainer.epochs = epochs;
    if (threads > 0) cfg.trainer.threads = threads;
    if (patience >= 0) cfg.patience = patience;
    apply_rule(cfg.min_fault_probability, cfg.min_fault_probability_for);
    apply_weights(cfg.condition_weight);
    if (members > 0) {
      cfg.members = members;
      cfg.seeds.clear();
      for (int k = 0; k < members; ++k) cfg.seeds.push_back(cfg.trainer.seed + static_cast<std::uint64_t>(k));
    }
    const int classes = cfg.classes == "6" ? dataset::kConditions : dataset::kLabels;
    model::ModelFile init;
    if (!init_path.empty()) {
      init = model::load(init_path);
      if (init.input_kind != model::kImuWindow) throw std::runtime_error(init_path + ": fine-tunes IMU-window models only");
      if (!cfg.network.empty() && model::to_json(cfg.network) != init.architecture) {
        throw std::runtime_error(preset_path + ": its network is not " + init_path +
                                 "'s; a fine-tuning preset has none (config/models/finetune.yaml)");
      }
      if (static_cast<int>(init.class_names.size()) != classes) {
        throw std::runtime_error(fmt::format("{}: {} classes, the preset trains {}", init_path, init.class_names.size(),
                                             classes));
      }
      cfg.network = model::spec_from_json(init.architecture);
      cfg.trainer.rotor_heads = init.rotor_heads;  // its heads, as its network
      cfg.input.window = init.window;
      // One network per network of the model (its own seeds), unless --members says otherwise.
      if (members <= 0) {
        cfg.seeds = {init.training.value("seed", cfg.trainer.seed)};
        for (const auto& mm : init.members) cfg.seeds.push_back(mm.training.value("seed", cfg.seeds.back() + 1));
        cfg.members = static_cast<int>(cfg.seeds.size());
        cfg.trainer.seed = cfg.seeds.front();
      }
      dataset::set_channels_from_names(cfg.input, init.channel_names, init_path);
      if (min_fault_probability < 0.0 && min_fault_probability_for.empty()) {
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

    dataset::Recording rec = cfg.input.rows ? exporter::load_paper_rows(data) : dataset::load(data, cfg.input);
    dataset::split(rec, cfg.split);
    // A fine-tuned network keeps the scale it learned on.
    const dataset::Normalisation norm =
        init_path.empty() ? dataset::normalisation(rec) : dataset::Normalisation{init.mean, init.stddev};
    if (!init_path.empty() && std::abs(rec.imu_rate_hz - init.imu_rate_hz) > 1e-6) {
      spdlog::warn("{}: IMU at {:.2f} Hz, {} was trained at {:.2f} Hz: the model written is for {:.2f} Hz", data,
                   rec.imu_rate_hz, init_path, init.imu_rate_hz, rec.imu_rate_hz);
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
    if (train_d.size() == 0) throw std::runtime_error(data + ": no training windows (flights shorter than the window?)");
    cnn::Dataset val_d = windows_of(dataset::Split::kValidation, val_ends);
    std::size_t n_flights[3] = {0, 0, 0};
    for (const auto& f : rec.flights) ++n_flights[static_cast<int>(f.split)];
    spdlog::info("{}: {} flights ({} train, {} validation, {} test), {} train and {} validation windows of {} x {}, "
                 "loaded in {:.1f} s",
                 data, rec.flights.size(), n_flights[0], n_flights[1], n_flights[2], train_d.size(), val_d.size(),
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
    if (!dump.empty()) dump_windows(dump, train_d, cfg);
    // One network per seed (seed, seed+1, ..) on the same windows; more than
    // one make an ensemble, whose logits are their mean.
    struct Trained {
      std::vector<float> parameters;
      std::vector<std::pair<std::string, std::vector<int>>> shapes;
      nlohmann::json record;  // seed, epochs, best epoch, validation figures
    };
    Progress bar(progress, static_cast<int>(cfg.seeds.size()), cfg.trainer.epochs);
    std::size_t member_index = 0;
    const auto train_one = [&](std::uint64_t seed) {
      cnn::TrainerOptions options = cfg.trainer;
      options.seed = seed;
      options.stop = &stop;
      options.on_batch = [&bar](const cnn::BatchReport& b) { bar.batch(b); };
      cnn::Network net(cfg.network, train_d.channels, train_d.window,
                       classes + cfg.trainer.rotor_heads * (cnn::kRotorConditions + 1), seed);
      if (!init_path.empty()) {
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
    m.training = {{"command", command},
                  {"preset", cfg.name},
                  {"preset_file", preset_path},
                  {"data", std::filesystem::absolute(data).string()},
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
    if (!init_path.empty()) {
      m.training["init"] = {{"model", std::filesystem::absolute(init_path).string()},
                            {"preset", init.training.value("preset", "")},
                            {"data_fingerprint", init.training.value("data_fingerprint", "")},
                            {"imu_rate_hz", init.imu_rate_hz}};
    }
    m.parameter_shapes = trained.front().shapes;
    m.parameters = std::move(trained.front().parameters);
    for (std::size_t k = 1; k < trained.size(); ++k) {
      m.members.push_back({m.architecture, std::move(trained[k].parameters), trained[k].shapes, trained[k].record});
    }
    model::save(out, m);
    spdlog::info("{}: {} network(s), {} parameters each", out, trained.size(), m.parameters.size());
    return 0;
  });
}
