// The paper's row-level set-up on our data: every IMU row of a recording with
// the paper's export columns (docs/architecture.md), as a dataset::Recording for
// rotorguard-train and rotorguard-eval (their `input: {rows: true}` mode).
#pragma once

#include <string>
#include <vector>

#include "dataset/dataset.hpp"

namespace rotorguard::exporter {

// The features: the paper schema's columns but flight, time and the label
// (rotors_condition), in file order: 23 numbers per row.
std::vector<std::string> paper_features();

// Every flight's rows: Flight::samples holds the features (NaN where the export
// would leave the field empty, e.g. before the first state), truth the label.
// Recording::channels is the feature count. Throws naming the file.
dataset::Recording load_paper_rows(const std::string& path);

}  // namespace rotorguard::exporter
