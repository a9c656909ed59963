#include "train/train_config.hpp"

#include <type_traits>
#include <utility>

#include "config/fields.hpp"

namespace rotorguard::train {

using config::Schema;

namespace {

// The preset's keys, bound to TrainConfig's fields (their defaults: its
// initialisers); the network and the seeds are read by the loader.
config::Fields<TrainConfig> train_fields() {
  Schema layer = Schema::Map("one layer (common/cnn/layer_spec.hpp)")
                     .required("kind", Schema::Enum({"conv1d", "max_pool1d", "avg_pool1d", "global_avg_pool",
                                                     "last_step", "flatten", "dense", "tanh", "relu", "multiply"},
                                                    "layer kind"))
                     .optional("filters", Schema::Integer(1, 4096, "conv1d: output channels"))
                     .optional("kernel", Schema::Integer(1, 1024, "conv1d: taps"))
                     .optional("dilation", Schema::Integer(1, 1024, "conv1d: samples between taps"))
                     .optional("causal", Schema::Bool("conv1d: see only the past (default true)"))
                     .optional("size", Schema::Integer(1, 4096, "pooling window"))
                     .optional("stride", Schema::Integer(0, 4096, "pooling step (0: size)"))
                     .optional("units", Schema::Integer(0, 65536, "dense outputs (0: the class count)"));
  using C = TrainConfig;
  config::Fields<C> f("training preset");
  f.bind("name", Schema::String("model name"), &C::name);
  f.bind("description", Schema::String("free text"), &C::description);
  f.choice<std::string>("classes", {{"21", "21"}, {"6", "6"}}, "the 21 labels or the 6 conditions", &C::classes);
  f.section("input", "the IMU windows");
  const auto in = [&f](const std::string& key, Schema schema, auto member) {
    using V = std::remove_reference_t<decltype(std::declval<dataset::WindowSpec&>().*member)>;
    f.template bind<V>("input." + key, std::move(schema), [member](C& c) -> V& { return c.input.*member; });
  };
  in("window", Schema::Integer(1, 100000, "samples per window"), &dataset::WindowSpec::window);
  in("stride", Schema::Integer(1, 100000, "samples between windows"), &dataset::WindowSpec::stride);
  in("hover_stride", Schema::Integer(1, 100000, "samples between nominal windows"), &dataset::WindowSpec::hover_stride);
  in("onset_stride",
     Schema::Integer(0, 100000, "samples between windows just after a fault's onset (0: no denser windows there)"),
     &dataset::WindowSpec::onset_stride);
  in("onset_span", Schema::Integer(0, 1000000, "samples from the onset that onset_stride covers"),
     &dataset::WindowSpec::onset_span);
  in("vibration_products",
     Schema::Bool("add d(gyro_z)*d(accel_x), d(gyro_z)*d(accel_y), d(gyro_x)*d(accel_z), d(gyro_y)*d(accel_z) as "
                  "channels (common/dataset/dataset.hpp)"),
     &dataset::WindowSpec::vibration_products);
  in("motor_commands", Schema::Bool("add u1..u4 as channels"), &dataset::WindowSpec::motor_commands);
  in("rows",
     Schema::Bool("row-level mode: one row of the paper's export columns per item, its features along the "
                  "convolution axis (window unused)"),
     &dataset::WindowSpec::rows);
  f.section("split", "flights into train, validation and test");
  f.bind<double>("split.train", Schema::Number("", 0.05, 1, "share of each label's flights"),
                 [](C& c) -> double& { return c.split.train; });
  f.bind<double>("split.validation", Schema::Number("", 0, 0.95, "share for validation"),
                 [](C& c) -> double& { return c.split.validation; });
  f.bind<std::uint64_t>("split.seed", Schema::Integer(0, 9007199254740991LL, "split seed"),
                        [](C& c) -> std::uint64_t& { return c.split.seed; });
  f.declare("network", Schema::List(layer, 1, 1000,
                                    "layers, input to logits; absent in a fine-tuning preset, whose network is the "
                                    "--init model's"));
  f.section("training", "optimisation");
  f.choice<std::string>("training.optimizer", {{"sgd", "sgd"}, {"adam", "adam"}}, "update rule", &C::optimizer);
  f.bind("training.learning_rate", Schema::Number("", 1e-7, 10, "step size"), &C::learning_rate);
  f.bind("training.momentum", Schema::Number("", 0, 0.9999, "sgd momentum"), &C::momentum);
  f.bind("training.weight_decay", Schema::Number("", 0, 1, "L2 coefficient"), &C::weight_decay);
  f.bind("training.lr_decay", Schema::Number("", 0.01, 1, "learning rate factor after each epoch (1: constant)"),
         &C::lr_decay);
  f.bind<int>("training.batch", Schema::Integer(1, 100000, "windows per batch"),
              [](C& c) -> int& { return c.trainer.batch_size; });
  f.bind<int>("training.epochs", Schema::Integer(1, 100000, "most epochs"),
              [](C& c) -> int& { return c.trainer.epochs; });
  f.bind("training.patience",
         Schema::Integer(0, 100000, "early stopping: epochs without a better validation accuracy (0: off)"),
         &C::patience);
  f.bind<std::uint64_t>("training.seed", Schema::Integer(0, 9007199254740991LL, "weights and shuffling"),
                        [](C& c) -> std::uint64_t& { return c.trainer.seed; });
  f.declare("training.seeds", Schema::List(Schema::Integer(0, 9007199254740991LL), 1, 16,
                                           "one network per seed (replaces seed and members): an ensemble when more "
                                           "than one"));
  f.bind("training.members",
         Schema::Integer(1, 16, "networks trained (seeds seed, seed+1, ..): an ensemble when more than one"),
         &C::members);
  f.bind<int>("training.threads", Schema::Integer(1, 256, "worker threads"),
              [](C& c) -> int& { return c.trainer.threads; });
  f.choice<bool>("training.class_weights", {{"none", false}, {"balanced", true}}, "loss weight per class",
                 &C::balanced_classes);
  f.section("heads",
            "per-rotor heads after the classes (common/cnn/heads.hpp): each rotor's condition and remaining "
            "effectiveness, learnt from the recording's per-rotor ground truth");
  f.declare("heads.rotors", Schema::Bool("add them (the last dense layer, units 0, gets 28 more outputs)"),
            YAML::Node(false));
  f.bind<float>("heads.condition_weight", Schema::Number("", 0, 100, "loss weight of the rotors' condition term"),
                [](C& c) -> float& { return c.trainer.rotor_condition_weight; });
  f.bind<float>("heads.effectiveness_weight",
                Schema::Number("", 0, 1000, "loss weight of the rotors' effectiveness term"),
                [](C& c) -> float& { return c.trainer.effectiveness_weight; });
  f.section("decision", "the rule from probabilities to a label, written into the model file");
  f.bind("decision.min_fault_probability",
         Schema::Number("", 0, 0.99, "a fault label below this probability counts as hover (0: argmax)"),
         &C::min_fault_probability);
  f.declare("decision.min_fault_probability_for", [] {
    Schema m = Schema::Map("a fault condition's own threshold, over min_fault_probability");
    for (const char* c : labels::kFaultConditionKeys) {
      m.optional(c, Schema::Number("", 0, 0.99, std::string("a ") + c + " label below this probability counts as hover"));
    }
    return m;
  }());
  f.declare("decision.weight_for", [] {
    Schema m = Schema::Map("a weight on a fault condition's labels' probabilities before the argmax and the "
                           "thresholds, a prior shift (1: none)");
    for (const char* c : labels::kFaultConditionKeys) {
      m.optional(c, Schema::Number("", 0.001, 1000, std::string("the weight on each ") + c + " label's probability"));
    }
    return m;
  }());
  return f;
}

}  // namespace

Schema train_schema() { return train_fields().schema(); }

TrainConfig load_train_config(const std::string& path) {
  const config::Fields<TrainConfig> fields = train_fields();
  const config::Document doc = config::load(path, fields.schema());
  const YAML::Node& r = doc.root;
  TrainConfig c = fields.load(r);
  if ((c.input.onset_stride > 0) != (c.input.onset_span > 0)) {
    throw doc.error_at(r["input"], "input.onset_stride", "onset_stride and onset_span go together: set both or neither");
  }
  if (c.input.rows && c.input.vibration_products) {
    throw doc.error_at(r["input"], "input.rows", "row-level mode reads the paper's columns: rows and vibration_products exclude each other");
  }
  if (c.input.rows && c.input.motor_commands) {
    throw doc.error_at(r["input"], "input.rows", "the paper's rows have no motor commands: rows and motor_commands exclude each other");
  }
  if (c.split.train + c.split.validation > 1.0) {
    throw doc.error_at(r["split"], "split", "train + validation > 1");
  }
  for (std::size_t i = 0; r["network"] && i < r["network"].size(); ++i) {
    const YAML::Node l = r["network"][i];
    const std::string kind = l["kind"].as<std::string>();
    const std::string key = "network[" + std::to_string(i) + "]";
    auto need = [&](const char* k) {
      if (!l[k]) throw doc.error_at(l, key + "." + k, std::string("a ") + kind + " layer needs " + k);
      return l[k].as<int>();
    };
    if (kind == "conv1d") {
      c.network.push_back(cnn::LayerSpec::conv1d(need("filters"), need("kernel"), l["dilation"] ? l["dilation"].as<int>() : 1,
                                                 l["causal"] ? l["causal"].as<bool>() : true));
    } else if (kind == "max_pool1d" || kind == "avg_pool1d") {
      const int size = need("size"), stride = l["stride"] ? l["stride"].as<int>() : 0;
      c.network.push_back(kind == "max_pool1d" ? cnn::LayerSpec::max_pool1d(size, stride)
                                               : cnn::LayerSpec::avg_pool1d(size, stride));
    } else if (kind == "global_avg_pool") {
      c.network.push_back(cnn::LayerSpec::global_avg_pool());
    } else if (kind == "last_step") {
      c.network.push_back(cnn::LayerSpec::last_step());
    } else if (kind == "flatten") {
      c.network.push_back(cnn::LayerSpec::flatten());
    } else if (kind == "dense") {
      c.network.push_back(cnn::LayerSpec::dense(l["units"] ? l["units"].as<int>() : 0));
    } else if (kind == "tanh") {
      c.network.push_back(cnn::LayerSpec::tanh());
    } else if (kind == "multiply") {
      c.network.push_back(cnn::LayerSpec::multiply());
    } else {
      c.network.push_back(cnn::LayerSpec::relu());
    }
  }
  const YAML::Node t = r["training"];
  c.trainer.optimizer = c.optimizer == "sgd" ? cnn::OptimizerOptions::sgd(c.learning_rate, c.momentum, c.weight_decay)
                                             : cnn::OptimizerOptions::adam(c.learning_rate);
  c.trainer.optimizer.weight_decay = c.weight_decay;
  for (int k = 0; k < c.members; ++k) c.seeds.push_back(c.trainer.seed + static_cast<std::uint64_t>(k));
  if (t["seeds"]) {
    if (t["members"].as<int>() != 1 && t["members"].as<int>() != static_cast<int>(t["seeds"].size())) {
      throw doc.error_at(t["seeds"], "training.seeds", "both seeds and members: give one of them");
    }
    c.seeds.clear();
    for (const auto& v : t["seeds"]) c.seeds.push_back(v.as<std::uint64_t>());
    c.trainer.seed = c.seeds.front();
    c.members = static_cast<int>(c.seeds.size());
  }
  const YAML::Node heads = r["heads"];
  c.trainer.rotor_heads = heads["rotors"].as<bool>() ? cnn::kMaxRotorHeads : 0;
  if (c.trainer.rotor_heads > 0 && c.input.rows) {
    throw doc.error_at(heads, "heads.rotors", "the paper's rows carry no per-rotor truth: rows and rotor heads exclude each other");
  }
  // decision.<key>: a value per fault condition, where given.
  const auto per_condition = [&](const char* key, std::array<double, 5>& out) {
    const YAML::Node map = r["decision"][key];
    if (!map || !map.IsMap()) return;
    for (std::size_t k = 0; k < 5; ++k) {
      if (const YAML::Node v = map[labels::kFaultConditionKeys[k]]) out[k] = v.as<double>();
    }
  };
  per_condition("min_fault_probability_for", c.min_fault_probability_for);
  per_condition("weight_for", c.condition_weight);
  return c;
}

config::FileSchema train_file_schema() { return {"training preset", "config/models/*.yaml", train_schema}; }

}  // namespace rotorguard::train
