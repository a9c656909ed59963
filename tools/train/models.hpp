// rotorguard-train's pieces around the training loop: the windows as the
// trainer takes them, the optimisation as the model file records it, the
// train windows for another framework, and trained models joined into one
// ensemble.
#pragma once

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

#include "cnn/trainer.hpp"
#include "dataset/dataset.hpp"
#include "model/model_file.hpp"
#include "train/train_config.hpp"

namespace rotorguard::train {

// Takes the windows' data over (a copy would double the largest allocation).
cnn::Dataset to_cnn(dataset::Windows&& w, int classes, bool rotor_heads);

nlohmann::json optimizer_json(const TrainConfig& cfg);

// PREFIX.x.f32, PREFIX.y.i32 and PREFIX.json (--dump-windows).
void dump_windows(const std::string& prefix, const cnn::Dataset& d, const TrainConfig& cfg);

// Trained models that can make one ensemble (one recording, split, input,
// normalisation and classes; else std::runtime_error naming the file). One
// model: itself, its decision command recorded.
model::ModelFile combine_models(const std::vector<std::string>& paths, const std::string& command,
                                double min_fault_probability);

}  // namespace rotorguard::train
