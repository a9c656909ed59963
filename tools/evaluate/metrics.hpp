// Evaluation of a rotor-fault classifier's window predictions (rotorguard-eval):
// classification figures over windows, ROC/AUC, detection latency per fault
// flight and false alarms per flight-hour, and metrics.json.
//
// Definitions (every figure below uses them):
//
//  - Predicted label of a window: argmax of its probabilities (the lowest index
//    on ties); with a decision rule (EvalOptions::min_fault_probability, from
//    the model file) a fault label below that probability is hover. Condition figures (6 classes) map truth and prediction through
//    condition_of() (labels.hpp).
//
//  - Precision / recall / F1 of class k from the confusion counts:
//      precision = TP / (TP + FP)    undefined (null) when nothing is predicted k
//      recall    = TP / (TP + FN)    undefined when k has no support
//      F1        = 2TP / (2TP + FP + FN)   undefined when both are 0 (then TP = 0
//                  too); it equals the harmonic mean where both are defined and
//                  is 0 when TP = 0.
//    Macro averages: the mean over the classes with support > 0; an undefined
//    precision of such a class counts as 0 (scikit-learn's zero_division=0).
//
//  - ROC AUC, one class against the rest: score of a window = the probability of
//    that label (21) or the sum of the probabilities of the condition's labels (6).
//    AUC is the Mann-Whitney statistic: the probability that a random positive
//    scores above a random negative, ties counted half, computed exactly from
//    mid-ranks in O(n log n). Undefined when the class has no positive or no
//    negative window.
//
//  - "Holds" (the debounce of detections and alarms): in one flight's windows in
//    time order, window i with predicate P (e.g. "predicted label is correct")
//    holds if P is true for every window j of the flight with
//        stamp_i <= stamp_j <= stamp_i + hold_ms      (closed interval)
//    hold_ms is per fault condition (EvalOptions; the table is
//    labels::kDefaultHoldMs in common/labels/holds.hpp): by default 30 ms
//    for failure, 100 ms for abrupt and destabilize, 1000 ms for loss_signal
//    and 2000 ms for stabilize. Stabilize ramps in over seconds, and a single 20-100 ms
//    drop-out of loss_signal looks like a manoeuvre's dip of one motor; a
//    second of them does not. A live detector confirms a condition
//    that much later than the window at which it is counted here.
//    The flight's data must reach stamp_i + hold_ms: a flight whose data end
//    sooner does not hold at i, as rotorguard-inference's debounced state never
//    turns to ALARM on a run that the data cut short. (Until 2026-12 such a run
//    held; on the 4 h nominal set 4 of the default model's (then a single TCN) 6 false alarms were
//    stabilize calls in a flight's last 0.7 s.)
//
//  - Detection latency of a fault flight (FlightSummary::label != 0): the first
//    window with stamp >= onset that is correct and holds; latency = its stamp
//    minus the onset [ms]. Correct: the window's truth is the flight's label (the
//    fault is active at its newest sample) and the predicted label equals it
//    ("latency_ms": condition and rotor) or the predicted condition equals the
//    flight's condition ("detection_latency_ms": rotor ignored). hold_ms is the
//    flight's condition's. Missed: no such window before the flight's data ends
//    (also a fault flight without windows). A fault flight that ended before
//    its onset (flown_s <= onset_s: it crashed in nominal flight) never had its
//    fault: it is in no latency figure, only counted (ended_before_onset), and
//    its windows count for the pre-onset false alarms.
//
//  - Percentiles are nearest-rank over the detected flights: the p-th percentile
//    of n sorted values is the value at 1-based rank ceil(p/100 * n) (at least 1).
//    The median is the nearest-rank 50th percentile, so for even n it is the lower
//    of the two middle values; every figure reported is an observed latency.
//
//  - False alarm: on a nominal flight (label 0), a maximal run of non-hover
//    predictions (any fault label; one run is one alarm however its labels
//    change) in which some window i holds "not hover" for the hold_ms of the
//    condition predicted at i (no hover window within that time after i, and
//    the flight's data last that long). With one hold_ms for all conditions
//    that is the run's first window. Once raised, an alarm lasts until
//    release_ms of hover in a row (rotorguard-inference's --release-ms, 500
//    ms): fault windows before that belong to it, as the service's debounced
//    ALARM stays up through them, so one alarm is one ALARM a user sees.
//    (Until 2026-12 the first hover window ended it: one oscillating flight
//    of the paper's Table 2 gains counted 14 alarms where the service raised
//    fewer.)
//    Flight-hours = sum of flown_s of the nominal flights / 3600. Turbulence
//    levels by the flight's W20: none (0), light (0 < W20 < 7.7 m/s = 15 kt),
//    moderate (7.7 <= W20 < 15.4 m/s = 30 kt), severe (>= 15.4 m/s).
//    Pre-onset false alarms of fault flights are counted separately the same way
//    on their windows with stamp < onset, over min(onset_s, flown_s) of each; the
//    run only counts if it held for hold_ms before the onset (stamp + hold_ms <
//    onset).
//
//  - Armed: the latency and the alarms above count a window's prediction only
//    while the arm gate (labels::ArmGate, rotorguard-inference's) arms the
//    detector, by the flight's phase reports (the recording's events: spawned,
//    took_off, landed, crashed): in the air, from arm_after_takeoff_ms after a
//    take-off. A window it holds off is hover there (a flight without phase
//    reports: every window armed). Accuracy, the confusion matrices and ROC
//    take every window as the model labelled it.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "evaluate/labels.hpp"
#include "labels/holds.hpp"

namespace rotorguard::evaluate {

inline constexpr double kUndefined = std::numeric_limits<double>::quiet_NaN();  // written as null

// One classified IMU window, in time order per flight.
struct WindowPrediction {
  std::uint32_t flight = 0;
  std::uint64_t stamp_ns = 0;               // stamp of the window's newest IMU sample (simulation time)
  int truth = 0;                            // label index 0..20 of that newest sample
  std::array<float, kLabels> probabilities{};  // softmax output (sums to 1); predicted = argmax
};

struct FlightSummary {
  std::uint32_t flight = 0;
  int label = 0;                            // the flight's fault label (0: nominal flight)
  double onset_s = kUndefined;              // fault onset [s] (NaN for nominal flights)
  double severity = 0;                      // 0..1 (0 for nominal)
  double turbulence_w20 = 0;                // [m/s]
  double flown_s = 0;                       // simulated time flown (to the end or the crash)
  bool crashed = false;
  // false: an imported flight without a label: its windows are in no
  // accuracy, latency or false-alarm figure; its alarms (the false-alarm rule)
  // are counted apart (Metrics::unlabelled).
  bool labelled = true;
  // Flight-phase reports (stamp_ns, airborne) in time order: the arm gate's
  // input (EvalOptions::arm_in_air_only); empty: always armed.
  std::vector<std::pair<std::uint64_t, bool>> phases;
};

struct EvalOptions {
  // See "Holds" above; each >= 0. Index 0 = stabilize (condition 1) .. 4 = failure.
  labels::HoldTable hold_ms = labels::kDefaultHoldMs;
  double hold_for(int condition) const noexcept { return hold_ms[condition - 1]; }
  // Hover this long ends an alarm ("False alarm" above), as
  // rotorguard-inference's --release-ms [ms].
  double release_ms = 500;
  // The decision rule (labels::decide_label): a fault label below this
  // probability is predicted hover; 0 is argmax.
  double min_fault_probability = 0.0;
  // Per fault condition its own threshold (negative: min_fault_probability).
  labels::ConditionThresholds min_fault_probability_for = labels::kNoConditionThresholds;
  // Per fault condition the weight on its labels' probabilities (1: none).
  labels::ConditionWeights condition_weight = labels::kNoConditionWeights;
  // A model of the 6 conditions (the paper's classes): each window's
  // probabilities hold condition c's at label_of(1, c) and 0 at the other
  // rotors' labels, so that the 6-condition figures, the condition latency
  // (detection_latency) and the false alarms are its own; the 21-label
  // figures and the label latency are not scored (undefined, empty).
  bool six_classes = false;
  // The arm gate (labels::ArmGate, as rotorguard-inference's): a window on
  // the ground or within arm_after_takeoff_ms of a take-off, by its flight's
  // phases, is hover for the latency and the alarms ("Armed" above); the
  // class figures take every window as it is.
  bool arm_in_air_only = true;
  double arm_after_takeoff_ms = labels::ArmGate::kDefaultAfterTakeoffMs;
  static EvalOptions uniform(double ms) noexcept {
    EvalOptions o;
    o.hold_ms.fill(ms);
    return o;
  }
};

// argmax (lowest index on ties) of the weighted probabilities, a fault label
// below min_fault_probability taken as hover (labels::decide_label); and
// top minus second probability.
int predicted_label(const std::array<float, kLabels>& probabilities, double min_fault_probability = 0.0,
                    const labels::ConditionThresholds& for_condition = labels::kNoConditionThresholds,
                    const labels::ConditionWeights& weight = labels::kNoConditionWeights) noexcept;
float margin(const std::array<float, kLabels>& probabilities) noexcept;

struct ClassStats {
  double precision = kUndefined, recall = kUndefined, f1 = kUndefined;
  std::uint64_t support = 0;                // windows whose truth is the class
};

struct RocCurve {
  std::vector<double> fpr, tpr;             // from (0,0) to (1,1), thresholds descending, <= kRocPoints
};
inline constexpr std::size_t kRocPoints = 200;

// The figures of one label set (6 conditions or 21 labels).
struct ClassMetrics {
  std::vector<std::string> names;
  std::vector<std::vector<std::uint64_t>> confusion;  // [truth][predicted]
  std::vector<ClassStats> per_class;
  double accuracy = kUndefined;
  double macro_precision = kUndefined, macro_recall = kUndefined, macro_f1 = kUndefined;
  std::vector<double> auc;                  // per class; kUndefined without positives or negatives
  std::vector<RocCurve> roc;                // per class; empty where auc is undefined
};

struct LatencyStats {
  std::size_t n = 0;                        // fault flights
  std::size_t missed = 0;
  double median_ms = kUndefined, p95_ms = kUndefined;  // nearest rank over the detected ones
  std::vector<double> latencies_ms;         // the detected flights', ascending
};

// Severity bins [0,0.25), [0.25,0.5), [0.5,0.75), [0.75,1].
inline constexpr int kSeverityBins = 4;
const char* severity_bin_name(int bin);     // "0.00-0.25", ..., "0.75-1.00"
int severity_bin(double severity) noexcept;  // 0..3 (clamped)

// The severity from which the abrupt latency floor holds (30%).
inline constexpr double kFloorSeverity = 0.3;

struct ConditionLatency {
  LatencyStats all;
  std::array<LatencyStats, kSeverityBins> by_severity;
  LatencyStats at_least_floor;  // the flights of severity >= kFloorSeverity
};
// Its key in metrics.json under each condition: "severity_at_least_0.30".
std::string severity_floor_key();
// Index 0 = stabilize (condition 1) .. 4 = failure (condition 5).
using LatencyTable = std::array<ConditionLatency, kFaultConditions>;

enum Turbulence : int { kTurbulenceNone, kTurbulenceLight, kTurbulenceModerate, kTurbulenceSevere };
inline constexpr int kTurbulenceLevels = 4;
inline constexpr double kLightModerateW20 = 7.7;   // [m/s] 15 kt
inline constexpr double kModerateSevereW20 = 15.4;  // [m/s] 30 kt
Turbulence turbulence_level(double w20) noexcept;
const char* turbulence_name(int level);     // "none", "light", "moderate", "severe"

struct AlarmRate {
  std::uint64_t alarms = 0;
  std::size_t flights = 0;
  double hours = 0;
  double per_hour() const noexcept { return hours > 0 ? alarms / hours : kUndefined; }
  // The rate's exact (Garwood) 95% Poisson confidence interval per hour:
  // [chi2(0.025; 2k) / 2, chi2(0.975; 2k + 2) / 2] / hours for k alarms, the
  // lower end 0 for none; undefined without hours. 0 alarms in 10 h is
  // [0, 0.37] per hour: a nominal set must be long for a small rate to say much.
  double per_hour_low() const;
  double per_hour_high() const;
};

struct FalseAlarms {
  AlarmRate overall;                        // nominal flights
  std::array<AlarmRate, kTurbulenceLevels> by_turbulence;
  AlarmRate pre_onset;                      // the part of fault flights before their onset
};

struct Metrics {
  EvalOptions options;
  std::size_t windows = 0;
  std::size_t flights = 0;                  // flight summaries
  std::size_t fault_flights = 0, nominal_flights = 0;
  std::size_t ended_before_onset = 0;       // fault flights that ended before their fault's onset
  ClassMetrics conditions;                  // 6
  ClassMetrics labels;                      // 21
  LatencyTable latency;                     // correct label (condition and rotor)
  LatencyTable detection_latency;           // correct condition
  FalseAlarms false_alarms;
  AlarmRate unlabelled;                     // the unlabelled flights' alarms
  std::size_t grounded_windows = 0;         // of the flights' windows, those the arm gate held off
};

// Throws std::invalid_argument on a truth label outside 0..20, a flight label
// outside 0..20, a repeated flight in `flights`, a hold_ms < 0 or not finite, or a
// fault flight without a finite onset. Windows need not be sorted: each flight's
// are ordered by stamp (stable). Windows of flights without a summary count in
// the window figures only.
Metrics compute_metrics(const std::vector<WindowPrediction>& windows, const std::vector<FlightSummary>& flights,
                        const EvalOptions& options);

// metrics.json: accuracy_6, accuracy_21, per_class, macro_avg, confusion_6/21 with
// labels_6/21, roc_auc, roc_curves, latency_ms, detection_latency_ms,
// false_alarms_per_hour, windows, flights, options; null where undefined.
// Throws std::runtime_error if the file cannot be written.
void write_metrics_json(const Metrics& metrics, const std::string& path);

// Building blocks, exposed for the tests.
namespace detail {
inline constexpr std::uint64_t kNoCut = std::numeric_limits<std::uint64_t>::max();
// Mann-Whitney AUC of scores[i] with positive[i]; kUndefined without both kinds.
double roc_auc(const std::vector<double>& scores, const std::vector<bool>& positive);
// The ROC curve's corner points, downsampled to <= max_points (first and last kept).
RocCurve roc_curve(const std::vector<double>& scores, const std::vector<bool>& positive,
                   std::size_t max_points = kRocPoints);
// Nearest-rank percentile (p in (0, 100]) of ascending values; kUndefined if empty.
double nearest_rank(const std::vector<double>& sorted, double p);
// Sorts s.latencies_ms and sets its median and p95 from them.
void finish(LatencyStats& s);
// holds[i] per "Holds" above, for stamps ascending. cut_ns: the windows given
// stop there without the flight's data ending (the pre-onset part: its onset);
// window i then only holds if stamp_i + hold_ns < cut_ns as well. The default:
// the last window is the end of the flight's data.
std::vector<bool> holds(const std::vector<std::uint64_t>& stamps_ns, const std::vector<bool>& ok,
                        std::uint64_t hold_ns, std::uint64_t cut_ns = kNoCut);
// Alarms per "False alarm" above: conditions[i] is window i's predicted
// condition (0 hover, 1..5), hold_ns[c - 1] condition c's hold.
// An alarm raised ends after release_ns of hover windows in a row (0: at the
// first hover window).
std::uint64_t count_alarms(const std::vector<std::uint64_t>& stamps_ns, const std::vector<int>& conditions,
                           const std::array<std::uint64_t, kFaultConditions>& hold_ns, std::uint64_t cut_ns = kNoCut,
                           std::uint64_t release_ns = 0);
}  // namespace detail

}  // namespace rotorguard::evaluate
