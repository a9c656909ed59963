// The classifier's label sets (docs/architecture.md): 21 labels and the 6 conditions they
// fall into, with the index helpers the dataset, training, evaluation and
// export share.
//
//   label 0:                    "hover"
//   label(rotor r, condition c) = 1 + (r - 1) * 5 + (c - 1), r = 1..4,
//                                 c = 1 stabilize, 2 abrupt, 3 destabilize,
//                                 4 loss signal, 5 failure
//   condition_of(label)         = label == 0 ? 0 : (label - 1) % 5 + 1
//
// Names as the paper writes them (and dynamics::label_name() spells them):
// "hover", "rotor 2 failure", "rotor 3 loss signal"; conditions "hover",
// "stabilize", "abrupt", "destabilize", "loss signal", "failure".
#pragma once

#include <string>
#include <vector>

namespace rotorguard::labels {

inline constexpr int kLabels = 21;
inline constexpr int kConditions = 6;
inline constexpr int kRotors = 4;
inline constexpr int kFaultConditions = 5;  // conditions 1..5 (all but hover)

constexpr bool valid_label(int label) noexcept { return label >= 0 && label < kLabels; }
constexpr bool valid_condition(int condition) noexcept { return condition >= 0 && condition < kConditions; }

// rotor 1..4, condition 1..5; hover (condition 0) is label 0 whatever the rotor.
constexpr int label_of(int rotor, int condition) noexcept {
  return condition == 0 ? 0 : 1 + (rotor - 1) * kFaultConditions + (condition - 1);
}
constexpr int condition_of(int label) noexcept { return label == 0 ? 0 : (label - 1) % kFaultConditions + 1; }
// 1..4; 0 for hover.
constexpr int rotor_of(int label) noexcept { return label == 0 ? 0 : (label - 1) / kFaultConditions + 1; }

inline const char* condition_name(int condition) {
  static constexpr const char* kNames[kConditions] = {"hover",       "stabilize",   "abrupt",
                                                      "destabilize", "loss signal", "failure"};
  return valid_condition(condition) ? kNames[condition] : "?";
}

inline std::string label_name(int label) {
  if (!valid_label(label)) return "?";
  if (label == 0) return "hover";
  return "rotor " + std::to_string(rotor_of(label)) + " " + condition_name(condition_of(label));
}

namespace detail {
template <class Name>
std::vector<std::string> names_of(int count, Name name) {
  std::vector<std::string> v;
  for (int i = 0; i < count; ++i) v.emplace_back(name(i));
  return v;
}
}  // namespace detail

// Every name in index order.
inline const std::vector<std::string>& condition_names() {
  static const std::vector<std::string> names = detail::names_of(kConditions, condition_name);
  return names;
}
inline const std::vector<std::string>& label_names() {
  static const std::vector<std::string> names = detail::names_of(kLabels, label_name);
  return names;
}

}  // namespace rotorguard::labels
