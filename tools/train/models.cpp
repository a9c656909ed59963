#include "train/models.hpp"

#include <spdlog/spdlog.h>

#include <fstream>
#include <stdexcept>

namespace rotorguard::train {
namespace {

void write_raw(const std::string& path, const void* data, std::size_t bytes) {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  f.write(static_cast<const char*>(data), static_cast<std::streamsize>(bytes));
  if (!f.flush()) throw std::runtime_error(path + ": cannot write");
}

}  // namespace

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

// The optimisation as the model file and the windows dump record it.
nlohmann::json optimizer_json(const TrainConfig& cfg) {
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
void dump_windows(const std::string& prefix, const cnn::Dataset& d, const TrainConfig& cfg) {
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

}  // namespace rotorguard::train
