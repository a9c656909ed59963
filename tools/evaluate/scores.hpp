// rotorguard-eval's CSV files of window predictions: another classifier's to
// score (--scores: flight, stamp_ns and p_<label> per label) and its own to
// write (--predictions).
#pragma once

#include <string>
#include <vector>

#include "dataset/dataset.hpp"
#include "evaluate/metrics.hpp"
#include "evaluate/rotors.hpp"

namespace rotorguard::evaluate {

// --scores: another classifier's window predictions, keyed by flight and the
// stamp of an IMU sample of that flight; the truth is the recording's at that
// sample. The flights the file names become the evaluated ones (kTest).
// Throws std::runtime_error naming file:line: column for what is wrong.
std::vector<WindowPrediction> read_scores(const std::string& path, dataset::Recording& rec);

// --predictions: every window's prediction (flight, stamp_ns, truth,
// predicted, margin, one p_ column per class); with `rotors`, each rotor's
// condition and effectiveness. Written whole or not at all.
void write_predictions(const std::string& path, const std::vector<WindowPrediction>& preds,
                       const EvalOptions& options, const std::vector<RotorWindow>* rotors);

}  // namespace rotorguard::evaluate
