// A CNN architecture (common/cnn's NetworkSpec) as JSON for the model file, and
// a trained network rebuilt from a model file.
#pragma once

#include <nlohmann/json.hpp>

#include <memory>

#include "cnn/network.hpp"
#include "model/model_file.hpp"

namespace rotorguard::model {

nlohmann::json to_json(const cnn::NetworkSpec& spec);
// Throws std::invalid_argument naming the layer for an unknown kind or parameter.
cnn::NetworkSpec spec_from_json(const nlohmann::json& j);

// The network of a model file with its trained parameters; throws
// std::runtime_error "path: ..." when they do not fit the architecture.
std::unique_ptr<cnn::Network> network_of(const ModelFile& m, const std::string& path);

}  // namespace rotorguard::model
