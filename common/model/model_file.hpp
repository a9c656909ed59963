// The model file: one self-describing, versioned, checksummed file per trained
// CNN.
//
//   offset  size  content
//   0       8     magic "RGMODEL\0"
//   8       4     format version (uint32 little-endian): 1 for one network,
//                 2 for an ensemble (the header's "members" lists the networks
//                 after the first); this build reads both
//   12      8     header length H (uint64 LE)
//   20      H     header: JSON (architecture, input channels and rate, window,
//                 class names, normalisation, training command and data
//                 fingerprint, parameter shapes)
//   20+H    8     parameter count P (uint64 LE)
//   28+H    4P    parameters, float32 LE, in the network's order (an
//                 ensemble: the first network's, then each member's)
//   28+H+4P 4     CRC-32 (zlib) of every byte before it
// Loading checks each of these and says which one failed: a truncated file, a
// flipped byte, another version, or parameters that do not fit the architecture.
#pragma once

#include <nlohmann/json.hpp>

#include <cstdint>
#include <string>
#include <vector>

#include "cnn/heads.hpp"
#include "labels/holds.hpp"

namespace rotorguard::model {

inline constexpr std::uint32_t kModelFormat = 1;          // one network
inline constexpr std::uint32_t kEnsembleModelFormat = 2;  // several on the same input

// A further network of an ensemble: its own architecture, weights and training
// record (seed, best epoch, validation figures).
struct ModelMember {
  nlohmann::json architecture;
  std::vector<float> parameters;
  std::vector<std::pair<std::string, std::vector<int>>> parameter_shapes;
  nlohmann::json training;
};

struct ModelFile {
  nlohmann::json architecture;          // the network spec (common/cnn's layers, as JSON)
  // What the network reads. "imu_window": `window` IMU samples of `channels`
  // channels. "paper_rows": one row of the paper's export columns, its
  // `channels` features (channel_names) laid along the convolution axis, so
  // the network's input is 1 x channels; `window` is 1.
  std::string input_kind = "imu_window";
  int channels = 6;                     // input channels
  std::vector<std::string> channel_names;
  int window = 64;                      // samples per window
  double imu_rate_hz = 500;             // the rate the window was trained at
  std::vector<std::string> class_names; // output order
  // Per-rotor heads after the classes' outputs (cnn/heads.hpp): 0 none, else
  // 4 (header "heads": {"rotors": 4}): each rotor's condition and remaining
  // effectiveness. The network gives class_names.size() + 7 x rotor_heads
  // outputs (outputs()).
  int rotor_heads = 0;
  int outputs() const noexcept { return static_cast<int>(class_names.size()) + (cnn::kRotorConditions + 1) * rotor_heads; }
  std::vector<float> mean, stddev;      // per-channel normalisation (train split)
  // The decision rule (labels::decide_label): a fault label below this
  // probability counts as hover; 0 (the default, and every file without a
  // "decision" in its header) is plain argmax. In [0, 1).
  double min_fault_probability = 0.0;
  // Per fault condition: its own threshold, negative for min_fault_probability
  // (decision.for in the file; labels::decide_label).
  labels::ConditionThresholds min_fault_probability_for = labels::kNoConditionThresholds;
  // Per fault condition: the weight on its labels' probabilities before the
  // decision (decision.weight_for in the file, 1 where absent;
  // labels::ConditionWeights).
  labels::ConditionWeights condition_weight = labels::kNoConditionWeights;
  nlohmann::json training;              // command line, preset, seed, data fingerprint, splits, results
  std::vector<float> parameters;        // flat, in the network's order
  std::vector<std::pair<std::string, std::vector<int>>> parameter_shapes;  // name, shape: their sizes sum to parameters.size()
  // An ensemble: the networks besides the one above, on the same input,
  // normalisation and classes. The model's logits are the mean of all the
  // networks' logits, so its probabilities are the normalised geometric mean
  // of theirs. Empty: one network (format version 1).
  std::vector<ModelMember> members;
};

inline constexpr const char* kImuWindow = "imu_window";
inline constexpr const char* kPaperRows = "paper_rows";

// Writes atomically (path.tmp, then rename). Throws std::runtime_error naming the file.
void save(const std::string& path, const ModelFile& m);
// Throws std::runtime_error "path: what is wrong" for a missing, truncated,
// corrupted, wrong-version or inconsistent file.
ModelFile load(const std::string& path);

}  // namespace rotorguard::model
