#include "evaluate/run.hpp"

namespace rotorguard::evaluate {

const char* eval_about() {
  return "rotorguard-eval: classifies every IMU window of a recording's flights with a trained model (or "
         "reads another classifier's predictions of them, --scores) and writes DIR/metrics.json (accuracy on the 6 conditions and the 21 labels, per-class precision, recall "
         "and F1, confusion matrices, one-vs-rest ROC AUC, detection latency per condition and severity, false "
         "alarms per nominal flight-hour per turbulence level) and DIR/index.html with its plots. On the "
         "recording the model was trained on (same data fingerprint) it evaluates the model's held-out test "
         "flights; on another recording every flight.";
}

void add_eval_options(CLI::App& app, EvalRequest& r) {
  auto* model_opt = app.add_option("--model", r.model_path, "Model file (rotorguard-train) to classify the windows with")
                        ->check(CLI::ExistingFile);
  app.add_option("--scores", r.scores_path,
                 "Instead of --model: score the predictions of another classifier (PyTorch, WEKA, ...): a CSV with "
                 "columns flight, stamp_ns (of an IMU sample of that flight in --data) and p_<label> for each of the "
                 "21 labels (any order; a p_ column must name a label; other columns, such as --predictions' truth, "
                 "predicted and margin, are ignored). The truth comes from the recording; the flights are those the "
                 "file names")
      ->check(CLI::ExistingFile)
      ->excludes(model_opt);
  app.add_option("--data", r.data, "Recording (.sqlite)")->required()->check(CLI::ExistingFile);
  app.add_option("--report", r.report, "Directory for metrics.json and index.html")->required();
  app.add_option("--flights", r.split,
                 "auto (the model's test flights on its own recording, else all), test, validation (the flights "
                 "that chose its epoch and decision rule), or all")
      ->check(CLI::IsMember({"auto", "test", "validation", "all"}))->capture_default_str();
  app.add_option("--stride", r.stride, "Samples between evaluated windows")->check(CLI::Range(1, 100000))->capture_default_str();
  app.add_option("--min-fault-probability", r.min_fault_probability,
                 "A window's fault label below this probability is predicted hover (0: argmax); default: the model "
                 "file's own rule, 0 with --scores")
      ->check(CLI::Range(0.0, 0.99));
  app.add_option("--min-fault-probability-for", r.min_fault_probability_for,
                 "COND=P: condition COND's own threshold (stabilize, abrupt, destabilize, loss_signal, failure), "
                 "over --min-fault-probability's; repeatable; default: the model file's (none with "
                 "--min-fault-probability or --scores)")
      ->take_all();
  app.add_option("--weight-for", r.weight_for,
                 "COND=W: weigh the probability of each of condition COND's labels by W (in [0.001, 1000]; 1: "
                 "none) before the argmax and the thresholds, a prior shift (README, \"The decision rule: a condition's weight\"); "
                 "repeatable; default: the model file's weights (none with --scores), each COND given replacing its own")
      ->take_all();
  app.add_option("--hold-ms", r.hold_ms,
                 "A detection counts when it holds this long (and an alarm likewise), for every condition "
                 "(default: 100 ms, 30 ms for failure, 1000 ms for loss_signal, 2000 ms for stabilize)")
      ->check(CLI::Range(0.0, 1e6));
  app.add_option("--hold-ms-for", r.hold_for, "COND=MS: the hold of one condition (stabilize, abrupt, destabilize, "
                                            "loss_signal, failure), after --hold-ms; repeatable")
      ->take_all();
  app.add_option("--release-ms", r.release_ms,
                 "An alarm raised ends after this long of hover, as rotorguard-inference --release-ms: fault windows "
                 "before that are the same alarm (0: the first hover window ends it) [ms]")
      ->check(CLI::Range(0.0, 1e7))->capture_default_str();
  app.add_option("--arm", r.arm,
                 "When a window may count for a detection or an alarm, as rotorguard-inference --arm: in-air (from "
                 "--arm-after-takeoff after a take-off until a landing, by the recording's flight events: spawned, "
                 "took_off, landed, crashed; an imported log's from its land detector; a flight without them is "
                 "armed throughout) or always. The class figures take every window")
      ->check(CLI::IsMember({"in-air", "always"}))->capture_default_str();
  app.add_option("--arm-after-takeoff", r.arm_after_takeoff_ms, "--arm in-air: armed this long after a take-off [ms]")
      ->check(CLI::Range(0.0, 600000.0))->capture_default_str();
  app.add_option("--timelines", r.timelines, "Flights drawn as timelines (one per condition first)")
      ->check(CLI::Range(0, 1000))->capture_default_str();
  app.add_flag("--full-windows", r.full_windows,
         "Classify one full window per evaluated sample even when the network streams (it then runs sample "
         "by sample, as rotorguard-inference runs it: the same within 1e-5, tens of times faster)");
  app.add_option("--predictions", r.predictions_csv,
                 "Also write every window's prediction as CSV: flight, stamp_ns, truth, predicted (label names), "
                 "margin, then p_<label> for each of the 21 labels; a model with per-rotor heads adds condition_rotor_1..4 and effectiveness_rotor_1..4");
}

}  // namespace rotorguard::evaluate
