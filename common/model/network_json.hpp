// A CNN architecture (common/cnn's NetworkSpec) as JSON for the model file, and
// a trained network rebuilt from a model file.
#pragma once

#include <nlohmann/json.hpp>

#include <memory>
#include <vector>

#include "cnn/network.hpp"
#include "model/model_file.hpp"

namespace rotorguard::model {

nlohmann::json to_json(const cnn::NetworkSpec& spec);
// Throws std::invalid_argument naming the layer for an unknown kind or parameter.
cnn::NetworkSpec spec_from_json(const nlohmann::json& j);

// The network of a model file with its trained parameters; throws
// std::runtime_error "path: ..." when they do not fit the architecture.
std::unique_ptr<cnn::Network> network_of(const ModelFile& m, const std::string& path);
// Every network of the model: the one above, then an ensemble's members.
std::vector<std::unique_ptr<cnn::Network>> networks_of(const ModelFile& m, const std::string& path);
// Their pointers, in the same order (for cnn::StreamingNetwork and ensemble_predict).
std::vector<const cnn::Network*> pointers(const std::vector<std::unique_ptr<cnn::Network>>& nets);

}  // namespace rotorguard::model
