#include "train/train_config.hpp"

namespace rotorguard::train {

using config::Schema;

Schema train_schema() {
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
  Schema input = Schema::Map("the IMU windows")
                     .optional("window", Schema::Integer(1, 100000, "samples per window"), YAML::Node(64))
                     .optional("stride", Schema::Integer(1, 100000, "samples between windows"), YAML::Node(8))
                     .optional("hover_stride", Schema::Integer(1, 100000, "samples between nominal windows"),
                               YAML::Node(8))
                     .optional("onset_stride", Schema::Integer(0, 100000, "samples between windows just after a "
                                                                       "fault's onset (0: no denser windows there)"),
                               YAML::Node(0))
                     .optional("onset_span", Schema::Integer(0, 1000000, "samples from the onset that onset_stride covers"),
                               YAML::Node(0))
                     .optional("vibration_products",
                               Schema::Bool("add d(gyro_z)*d(accel_x), d(gyro_z)*d(accel_y), d(gyro_x)*d(accel_z), "
                                            "d(gyro_y)*d(accel_z) as channels (common/dataset/dataset.hpp)"),
                               YAML::Node(false))
                     .optional("motor_commands", Schema::Bool("add u1..u4 as channels"), YAML::Node(false))
                     .optional("rows", Schema::Bool("row-level mode: one row of the paper's export columns per item, "
                                                    "its features along the convolution axis (window unused)"),
                               YAML::Node(false));
  Schema split = Schema::Map("flights into train, validation and test")
                     .optional("train", Schema::Number("", 0.05, 1, "share of each label's flights"), YAML::Node(0.7))
                     .optional("validation", Schema::Number("", 0, 0.95, "share for validation"), YAML::Node(0.15))
                     .optional("seed", Schema::Integer(0, 9007199254740991LL, "split seed"), YAML::Node(1));
  Schema training =
      Schema::Map("optimisation")
          .optional("optimizer", Schema::Enum({"sgd", "adam"}, "update rule"), YAML::Node("adam"))
          .optional("learning_rate", Schema::Number("", 1e-7, 10, "step size"), YAML::Node(0.001))
          .optional("momentum", Schema::Number("", 0, 0.9999, "sgd momentum"), YAML::Node(0.9))
          .optional("weight_decay", Schema::Number("", 0, 1, "L2 coefficient"), YAML::Node(0.0))
          .optional("lr_decay", Schema::Number("", 0.01, 1, "learning rate factor after each epoch (1: constant)"),
                    YAML::Node(1.0))
          .optional("batch", Schema::Integer(1, 100000, "windows per batch"), YAML::Node(128))
          .optional("epochs", Schema::Integer(1, 100000, "most epochs"), YAML::Node(30))
          .optional("patience", Schema::Integer(0, 100000, "early stopping: epochs without a better validation accuracy (0: off)"),
                    YAML::Node(5))
          .optional("seed", Schema::Integer(0, 9007199254740991LL, "weights and shuffling"), YAML::Node(1))
          .optional("seeds", Schema::List(Schema::Integer(0, 9007199254740991LL), 1, 16,
                                          "one network per seed (replaces seed and members): an ensemble when more "
                                          "than one"))
          .optional("members", Schema::Integer(1, 16, "networks trained (seeds seed, seed+1, ..): an ensemble "
                                                      "when more than one"), YAML::Node(1))
          .optional("threads", Schema::Integer(1, 256, "worker threads"), YAML::Node(2))
          .optional("class_weights", Schema::Enum({"none", "balanced"}, "loss weight per class"),
                    YAML::Node("balanced"));
  return Schema::Map("training preset")
      .optional("name", Schema::String("model name"), YAML::Node("model"))
      .optional("description", Schema::String("free text"), YAML::Node(""))
      .optional("classes", Schema::Enum({"21", "6"}, "the 21 labels or the 6 conditions"), YAML::Node("21"))
      .optional("input", input, YAML::Node(YAML::NodeType::Map))
      .optional("split", split, YAML::Node(YAML::NodeType::Map))
      .optional("network", Schema::List(layer, 1, 1000,
                                        "layers, input to logits; absent in a fine-tuning preset, whose network "
                                        "is the --init model's"))
      .optional("training", training, YAML::Node(YAML::NodeType::Map))
      .optional("heads",
                Schema::Map("per-rotor heads after the classes (common/cnn/heads.hpp): each rotor's condition "
                            "and remaining effectiveness, learnt from the recording's per-rotor ground truth")
                    .optional("rotors", Schema::Bool("add them (the last dense layer, units 0, gets 28 more outputs)"),
                              YAML::Node(false))
                    .optional("condition_weight", Schema::Number("", 0, 100, "loss weight of the rotors' condition term"),
                              YAML::Node(1.0))
                    .optional("effectiveness_weight",
                              Schema::Number("", 0, 1000, "loss weight of the rotors' effectiveness term"), YAML::Node(1.0)),
                YAML::Node(YAML::NodeType::Map))
      .optional("decision",
                Schema::Map("the rule from probabilities to a label, written into the model file")
                    .optional("min_fault_probability",
                              Schema::Number("", 0, 0.99,
                                             "a fault label below this probability counts as hover (0: argmax)"),
                              YAML::Node(0.0))
                    .optional("min_fault_probability_for",
                              [] {
                                Schema m = Schema::Map("a fault condition's own threshold, over min_fault_probability");
                                for (const char* c : labels::kFaultConditionKeys) {
                                  m.optional(c, Schema::Number("", 0, 0.99,
                                                               std::string("a ") + c + " label below this probability counts as hover"));
                                }
                                return m;
                              }())
                    .optional("weight_for",
                              [] {
                                Schema m = Schema::Map("a weight on a fault condition's labels' probabilities before the "
                                                       "argmax and the thresholds, a prior shift (1: none)");
                                for (const char* c : labels::kFaultConditionKeys) {
                                  m.optional(c, Schema::Number("", 0.001, 1000,
                                                               std::string("the weight on each ") + c + " label's probability"));
                                }
                                return m;
                              }()),
                YAML::Node(YAML::NodeType::Map));
}

TrainConfig load_train_config(const std::string& path) {
  const config::Document doc = config::load(path, train_schema());
  const YAML::Node& r = doc.root;
  TrainConfig c;
  c.name = r["name"].as<std::string>();
  c.description = r["description"].as<std::string>();
  c.classes = r["classes"].as<std::string>();
  c.input.window = r["input"]["window"].as<int>();
  c.input.stride = r["input"]["stride"].as<int>();
  c.input.hover_stride = r["input"]["hover_stride"].as<int>();
  c.input.onset_stride = r["input"]["onset_stride"].as<int>();
  c.input.onset_span = r["input"]["onset_span"].as<int>();
  if ((c.input.onset_stride > 0) != (c.input.onset_span > 0)) {
    throw doc.error_at(r["input"], "input.onset_stride", "onset_stride and onset_span go together: set both or neither");
  }
  c.input.motor_commands = r["input"]["motor_commands"].as<bool>();
  c.input.vibration_products = r["input"]["vibration_products"].as<bool>();
  c.input.rows = r["input"]["rows"].as<bool>();
  if (c.input.rows && c.input.vibration_products) {
    throw doc.error_at(r["input"], "input.rows", "row-level mode reads the paper's columns: rows and vibration_products exclude each other");
  }
  if (c.input.rows && c.input.motor_commands) {
    throw doc.error_at(r["input"], "input.rows", "the paper's rows have no motor commands: rows and motor_commands exclude each other");
  }
  c.split.train = r["split"]["train"].as<double>();
  c.split.validation = r["split"]["validation"].as<double>();
  c.split.seed = r["split"]["seed"].as<std::uint64_t>();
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
  const auto lr = t["learning_rate"].as<float>();
  c.trainer.optimizer = t["optimizer"].as<std::string>() == "sgd"
                            ? cnn::OptimizerOptions::sgd(lr, t["momentum"].as<float>(), t["weight_decay"].as<float>())
                            : cnn::OptimizerOptions::adam(lr);
  c.trainer.optimizer.weight_decay = t["weight_decay"].as<float>();
  c.lr_decay = t["lr_decay"].as<float>();
  c.trainer.batch_size = t["batch"].as<int>();
  c.trainer.epochs = t["epochs"].as<int>();
  c.trainer.seed = t["seed"].as<std::uint64_t>();
  c.trainer.threads = t["threads"].as<int>();
  c.members = t["members"].as<int>();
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
  c.patience = t["patience"].as<int>();
  const YAML::Node heads = r["heads"];
  c.trainer.rotor_heads = heads["rotors"].as<bool>() ? cnn::kMaxRotorHeads : 0;
  c.trainer.rotor_condition_weight = heads["condition_weight"].as<float>();
  c.trainer.effectiveness_weight = heads["effectiveness_weight"].as<float>();
  if (c.trainer.rotor_heads > 0 && c.input.rows) {
    throw doc.error_at(heads, "heads.rotors", "the paper's rows carry no per-rotor truth: rows and rotor heads exclude each other");
  }
  c.balanced_classes = t["class_weights"].as<std::string>() == "balanced";
  c.min_fault_probability = r["decision"]["min_fault_probability"].as<double>();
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
