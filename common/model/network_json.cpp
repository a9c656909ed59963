#include "model/network_json.hpp"

#include <stdexcept>

namespace rotorguard::model {

nlohmann::json to_json(const cnn::NetworkSpec& spec) {
  nlohmann::json layers = nlohmann::json::array();
  for (const cnn::LayerSpec& l : spec) {
    nlohmann::json j = {{"kind", cnn::to_string(l.kind)}};
    switch (l.kind) {
      case cnn::LayerKind::kConv1D:
        j["filters"] = l.filters;
        j["kernel"] = l.kernel;
        j["dilation"] = l.dilation;
        j["causal"] = l.causal;
        break;
      case cnn::LayerKind::kMaxPool1D:
      case cnn::LayerKind::kAvgPool1D:
        j["size"] = l.size;
        j["stride"] = l.stride;
        break;
      case cnn::LayerKind::kDense:
        j["units"] = l.units;
        break;
      default:
        break;
    }
    layers.push_back(j);
  }
  return layers;
}

cnn::NetworkSpec spec_from_json(const nlohmann::json& j) {
  cnn::NetworkSpec spec;
  for (std::size_t i = 0; i < j.size(); ++i) {
    const nlohmann::json& l = j[i];
    const std::string kind = l.at("kind").get<std::string>();
    auto num = [&](const char* key, int fallback) { return l.contains(key) ? l.at(key).get<int>() : fallback; };
    if (kind == cnn::to_string(cnn::LayerKind::kConv1D)) {
      spec.push_back(cnn::LayerSpec::conv1d(num("filters", 0), num("kernel", 0), num("dilation", 1),
                                            l.contains("causal") ? l.at("causal").get<bool>() : true));
    } else if (kind == cnn::to_string(cnn::LayerKind::kMaxPool1D)) {
      spec.push_back(cnn::LayerSpec::max_pool1d(num("size", 0), num("stride", 0)));
    } else if (kind == cnn::to_string(cnn::LayerKind::kAvgPool1D)) {
      spec.push_back(cnn::LayerSpec::avg_pool1d(num("size", 0), num("stride", 0)));
    } else if (kind == cnn::to_string(cnn::LayerKind::kGlobalAvgPool)) {
      spec.push_back(cnn::LayerSpec::global_avg_pool());
    } else if (kind == cnn::to_string(cnn::LayerKind::kLastStep)) {
      spec.push_back(cnn::LayerSpec::last_step());
    } else if (kind == cnn::to_string(cnn::LayerKind::kFlatten)) {
      spec.push_back(cnn::LayerSpec::flatten());
    } else if (kind == cnn::to_string(cnn::LayerKind::kDense)) {
      spec.push_back(cnn::LayerSpec::dense(num("units", 0)));
    } else if (kind == cnn::to_string(cnn::LayerKind::kTanh)) {
      spec.push_back(cnn::LayerSpec::tanh());
    } else if (kind == cnn::to_string(cnn::LayerKind::kReLU)) {
      spec.push_back(cnn::LayerSpec::relu());
    } else if (kind == cnn::to_string(cnn::LayerKind::kMultiply)) {
      spec.push_back(cnn::LayerSpec::multiply());
    } else {
      throw std::invalid_argument("layer " + std::to_string(i) + ": unknown kind '" + kind + "'");
    }
  }
  return spec;
}

namespace {

std::unique_ptr<cnn::Network> build(const ModelFile& m, const nlohmann::json& architecture,
                                    const std::vector<float>& parameters,
                                    const std::vector<std::pair<std::string, std::vector<int>>>& shapes,
                                    const std::string& path, const std::string& which) {
  try {
    auto net = std::make_unique<cnn::Network>(spec_from_json(architecture), m.input_kind == kPaperRows ? 1 : m.channels,
                                              m.input_kind == kPaperRows ? m.channels : m.window,
                                              m.outputs(), 1);
    if (net->parameter_count() != parameters.size()) {
      throw std::invalid_argument("the architecture has " + std::to_string(net->parameter_count()) +
                                  " parameters, the file " + std::to_string(parameters.size()));
    }
    const auto& info = net->parameters();
    if (info.size() != shapes.size()) throw std::invalid_argument("parameter tensors do not match");
    for (std::size_t i = 0; i < info.size(); ++i) {
      if (info[i].name != shapes[i].first || info[i].shape != shapes[i].second) {
        throw std::invalid_argument("parameter " + shapes[i].first + " does not match " + info[i].name);
      }
    }
    net->set_flat_parameters(parameters);
    return net;
  } catch (const std::exception& e) {
    throw std::runtime_error(path + ": " + which + " does not fit its architecture: " + e.what());
  }
}

}  // namespace

std::unique_ptr<cnn::Network> network_of(const ModelFile& m, const std::string& path) {
  return build(m, m.architecture, m.parameters, m.parameter_shapes, path, "model");
}

std::vector<const cnn::Network*> pointers(const std::vector<std::unique_ptr<cnn::Network>>& nets) {
  std::vector<const cnn::Network*> out;
  for (const auto& n : nets) out.push_back(n.get());
  return out;
}

std::vector<std::unique_ptr<cnn::Network>> networks_of(const ModelFile& m, const std::string& path) {
  std::vector<std::unique_ptr<cnn::Network>> out;
  out.push_back(network_of(m, path));
  for (std::size_t i = 0; i < m.members.size(); ++i) {
    const ModelMember& mm = m.members[i];
    out.push_back(build(m, mm.architecture, mm.parameters, mm.parameter_shapes, path,
                        "ensemble member " + std::to_string(i + 2)));
  }
  return out;
}

}  // namespace rotorguard::model
