// rotorguard-train and rotorguard-eval end to end on a small recording made in
// the test: three labels with distinct IMU signatures after a known onset.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <set>
#include <sstream>
#include <stdexcept>

#include "labels/holds.hpp"
#include "model/model_file.hpp"
#include "process.hpp"
#include "recording/recording.hpp"

namespace rotorguard::testing {
namespace {

// 30 flights of 2000 samples (4 s at 500 Hz): 10 nominal, 10 rotor 1 failure, 10
// rotor 3 abrupt, the faults from sample 1000 on; noise 0.05 on every channel.
void make_recording(const std::string& path) {
  recording::RecordingWriter w(path);
  std::mt19937_64 rng(7);
  std::normal_distribution<double> noise(0.0, 0.05);
  for (std::uint32_t id = 1; id <= 30; ++id) {
    const int kind = static_cast<int>((id - 1) % 3);  // 0 hover, 1 rotor 1 failure, 2 rotor 3 abrupt
    FlightInfo info;
    info.vehicle_id(id);
    info.imu_rate(500);
    info.control_rate(250);
    info.turbulence_w20(kind == 0 ? 5.0 : 0.0);
    w.add(info);
    if (kind != 0) {
      FaultCommand f;
      f.vehicle_id(id);
      f.condition(kind == 1 ? CONDITION_FAILURE : CONDITION_ABRUPT);
      f.rotor(kind == 1 ? 1 : 3);
      f.severity(kind == 1 ? 1.0 : 0.4);
      f.onset_ns(2'002'000'000ull);  // the stamp of sample 1000
      w.add(f);
    }
    RecordBatch b;
    for (int s = 0; s < 2000; ++s) {
      const bool faulty = kind != 0 && s >= 1000;
      ImuSample x;
      x.vehicle_id(id);
      x.seq(s);
      x.stamp_ns(static_cast<std::uint64_t>(s + 1) * 2'000'000);
      x.gyro({noise(rng) + (faulty && kind == 1 ? 0.5 : faulty ? -0.8 : 0.0), noise(rng),
              noise(rng) + (faulty && kind == 1 ? 2.0 : 0.0)});
      x.specific_force({noise(rng), noise(rng), -9.81 + noise(rng) + (faulty && kind == 2 ? 1.0 : 0.0)});
      b.imu().push_back(x);
      GroundTruth t;
      t.vehicle_id(id);
      t.seq(s);
      t.stamp_ns(x.stamp_ns());
      t.condition(!faulty ? CONDITION_HOVER : kind == 1 ? CONDITION_FAILURE : CONDITION_ABRUPT);
      t.rotor(!faulty ? 0 : kind == 1 ? 1 : 3);
      // Each rotor's own state: rotor 1 failed (0 left), rotor 3 at 0.6.
      t.rotor_conditions().fill(CONDITION_HOVER);
      t.rotor_effectiveness().fill(1.0);
      if (faulty) {
        t.rotor_conditions()[std::size_t(t.rotor() - 1)] = t.condition();
        t.rotor_effectiveness()[std::size_t(t.rotor() - 1)] = kind == 1 ? 0.0 : 0.6;
      }
      b.truth().push_back(t);
    }
    w.add(b);
    VehicleEvent e;
    e.vehicle_id(id);
    e.stamp_ns(4'000'000'000ull);
    e.kind(EVENT_FINISHED);
    w.add(e);
  }
  w.close();
}

const char* kPreset =
    "name: tiny\ninput: {window: 16, stride: 8, hover_stride: 8}\nsplit: {train: 0.6, validation: 0.2, seed: 3}\n"
    "network:\n  - {kind: conv1d, filters: 8, kernel: 3}\n  - {kind: relu}\n  - {kind: global_avg_pool}\n"
    "  - {kind: dense}\ntraining: {optimizer: adam, learning_rate: 0.02, batch: 64, epochs: 8, patience: 0, "
    "seed: 5, threads: 2}\n";

// kPreset with its text `from` replaced by `to` (from must be there).
std::string preset_with(const std::string& from, const std::string& to) {
  std::string text = kPreset;
  const std::size_t at = text.find(from);
  if (at == std::string::npos) throw std::logic_error("kPreset has no '" + from + "'");
  return text.replace(at, from.size(), to);
}

struct ToolRun {
  ExitStatus status;
  std::string log;
};
ToolRun run(const std::vector<std::string>& argv, const std::string& log) {
  Child c(argv, log);
  ToolRun r;
  r.status = c.wait(std::chrono::seconds(240));
  r.log = c.log();
  return r;
}

// rotorguard-eval of a model on the recording at stride 4, its metrics.json.
struct Evaluated {
  ExitStatus status;
  std::string log;
  nlohmann::json metrics;
};
Evaluated evaluate(const TempDir& dir, const std::string& model, const std::string& rec) {
  const ToolRun r = run({bin("rotorguard-eval"), "--model", model, "--data", rec, "--report", dir.path("report"),
                         "--stride", "4"},
                        dir.path("eval.log"));
  Evaluated e{r.status, r.log, {}};
  if (r.status.code == 0) {
    std::ifstream in(dir.path("report/metrics.json"));
    e.metrics = nlohmann::json::parse(in);
  }
  return e;
}

// rotorguard-eval of dir/model at stride 4 into dir/name (report), name.csv
// (every window's prediction) and name.log; --full-windows when `full`.
ToolRun evaluate_with_predictions(const TempDir& dir, const std::string& model, const std::string& rec,
                                  const std::string& name, bool full) {
  std::vector<std::string> argv = {bin("rotorguard-eval"), "--model", dir.path(model), "--data", rec, "--report",
                                   dir.path(name), "--stride", "4", "--predictions", dir.path(name + ".csv")};
  if (full) argv.push_back("--full-windows");
  return run(argv, dir.path(name + ".log"));
}

// Every test: its own directory and the small recording in it.
class TrainEval : public ::testing::Test {
 protected:
  void SetUp() override { make_recording(rec); }
  TempDir dir;
  const std::string rec = dir.path("tiny.sqlite");
};

TEST_F(TrainEval, LearnsTheSignaturesAndReportsOnTheHeldOutFlights) {
  const std::string preset = dir.file("tiny.yaml", kPreset);
  const ToolRun train = run({bin("rotorguard-train"), "--data", rec, "--preset", preset, "--out", dir.path("a.rgm"),
                         "--no-progress"},
                        dir.path("train-a.log"));
  ASSERT_EQ(train.status.code, 0) << train.log;
  const model::ModelFile m = model::load(dir.path("a.rgm"));
  EXPECT_EQ(m.window, 16);
  EXPECT_EQ(m.class_names.size(), 21u);
  EXPECT_EQ(m.training["flights"]["test"].size(), 6u);  // 20% of each label's 10 flights
  EXPECT_NE(m.training["command"].get<std::string>().find("--preset " + preset), std::string::npos);

  // The same seed and threads train the same network bit for bit.
  const ToolRun again = run({bin("rotorguard-train"), "--data", rec, "--preset", preset, "--out", dir.path("b.rgm"),
                         "--no-progress"},
                        dir.path("train-b.log"));
  ASSERT_EQ(again.status.code, 0) << again.log;
  EXPECT_EQ(model::load(dir.path("b.rgm")).parameters, m.parameters);

  const Evaluated eval = evaluate(dir, dir.path("a.rgm"), rec);
  ASSERT_EQ(eval.status.code, 0) << eval.log;
  const nlohmann::json& j = eval.metrics;
  EXPECT_EQ(j["flights"], 6);
  EXPECT_GT(j["accuracy_6"].get<double>(), 0.9) << eval.log;
  EXPECT_GT(j["accuracy_21"].get<double>(), 0.9) << eval.log;
  EXPECT_EQ(j["latency_ms"]["failure"]["n"], 2);
  EXPECT_EQ(j["latency_ms"]["failure"]["missed"], 0);
  EXPECT_LT(j["latency_ms"]["failure"]["median"].get<double>(), 100.0);
  EXPECT_TRUE(std::filesystem::exists(dir.path("report/index.html")));
}

// A model of the 6 conditions (the paper's classes, `classes: "6"`) is scored
// on its conditions: accuracy over 6, condition latency and false alarms;
// the 21 labels and the rotor are not (null, and no 21-label figures in the
// report); its --predictions have one column per condition.
TEST_F(TrainEval, ASixClassModelIsScoredOnTheSixConditions) {
  const std::string preset = dir.file("six.yaml", preset_with("name: tiny\n", "name: tiny6\nclasses: \"6\"\n"));
  const ToolRun train = run({bin("rotorguard-train"), "--data", rec, "--preset", preset, "--out", dir.path("six.rgm"),
                             "--no-progress"},
                            dir.path("train-six.log"));
  ASSERT_EQ(train.status.code, 0) << train.log;
  ASSERT_EQ(model::load(dir.path("six.rgm")).class_names.size(), 6u);
  const ToolRun eval = evaluate_with_predictions(dir, "six.rgm", rec, "six", false);
  ASSERT_EQ(eval.status.code, 0) << eval.log;
  std::ifstream in(dir.path("six/metrics.json"));
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_EQ(j["classes"], 6);
  EXPECT_GT(j["accuracy_6"].get<double>(), 0.9) << eval.log;
  EXPECT_TRUE(j["accuracy_21"].is_null());
  EXPECT_TRUE(j["labels_21"].empty());
  EXPECT_EQ(j["labels_6"].size(), 6u);
  EXPECT_EQ(j["detection_latency_ms"]["failure"]["n"], 2);
  EXPECT_EQ(j["detection_latency_ms"]["failure"]["missed"], 0);
  EXPECT_EQ(j["latency_ms"]["failure"]["n"], 0);
  EXPECT_NE(eval.log.find("the 21 labels are not scored"), std::string::npos) << eval.log;
  EXPECT_TRUE(std::filesystem::exists(dir.path("six/confusion_6.svg")));
  EXPECT_FALSE(std::filesystem::exists(dir.path("six/confusion_21.svg")));
  std::ifstream csv(dir.path("six.csv"));
  std::string header, line;
  std::getline(csv, header);
  EXPECT_EQ(header, "flight,stamp_ns,truth,predicted,margin,p_hover,p_stabilize,p_abrupt,p_destabilize,p_loss signal,"
                    "p_failure");
  int failure_rows = 0;
  while (std::getline(csv, line)) failure_rows += line.find(",\"failure\",\"failure\",") != std::string::npos;
  EXPECT_GT(failure_rows, 0);
}

// Fine-tuning: --init starts from a model's weights and keeps its network,
// window, channels and normalisation; a fine-tuning preset has no network of
// its own; a preset whose network differs, or a model of other classes, is
// refused.
TEST_F(TrainEval, FineTuningStartsFromTheModelAndKeepsItsInput) {
  const std::string preset = dir.file("tiny.yaml", kPreset);
  ASSERT_EQ(run({bin("rotorguard-train"), "--data", rec, "--preset", preset, "--out", dir.path("base.rgm"),
                 "--no-progress"},
                dir.path("base.log"))
                .status.code,
            0);
  const model::ModelFile base = model::load(dir.path("base.rgm"));
  // One epoch at a learning rate of 1e-7: the weights stay the base model's.
  const std::string frozen = dir.file(
      "frozen.yaml",
      "name: ft\ninput: {stride: 8, hover_stride: 8}\nsplit: {train: 0.6, validation: 0.2, seed: 3}\n"
      "training: {optimizer: sgd, learning_rate: 1e-7, momentum: 0, batch: 64, epochs: 1, patience: 0, seed: 9, "
      "threads: 1}\n");
  ToolRun r = run({bin("rotorguard-train"), "--init", dir.path("base.rgm"), "--data", rec, "--preset", frozen, "--out",
                   dir.path("ft0.rgm"), "--no-progress"},
                  dir.path("ft0.log"));
  ASSERT_EQ(r.status.code, 0) << r.log;
  const model::ModelFile ft0 = model::load(dir.path("ft0.rgm"));
  EXPECT_EQ(ft0.architecture, base.architecture);
  EXPECT_EQ(ft0.window, base.window);
  EXPECT_EQ(ft0.channel_names, base.channel_names);
  EXPECT_EQ(ft0.mean, base.mean);
  EXPECT_EQ(ft0.stddev, base.stddev);
  ASSERT_EQ(ft0.parameters.size(), base.parameters.size());
  double moved = 0.0;
  for (std::size_t i = 0; i < base.parameters.size(); ++i)
    moved = std::max(moved, double(std::abs(ft0.parameters[i] - base.parameters[i])));
  EXPECT_LT(moved, 1e-4) << "a step of 1e-7 from the base model";
  EXPECT_EQ(ft0.training["init"]["model"], std::filesystem::absolute(dir.path("base.rgm")).string());
  // The shipped fine-tuning preset trains on, and the model still works.
  r = run({bin("rotorguard-train"), "--init", dir.path("base.rgm"), "--data", rec, "--preset",
           source("config/models/finetune.yaml"), "--epochs", "2", "--out", dir.path("ft.rgm"), "--no-progress"},
          dir.path("ft.log"));
  ASSERT_EQ(r.status.code, 0) << r.log;
  const model::ModelFile ft = model::load(dir.path("ft.rgm"));
  EXPECT_EQ(ft.members.size(), 0u) << "one network per network of the base model";
  EXPECT_EQ(ft.training.at("seed"), base.training.at("seed")) << "with its seed";
  EXPECT_NE(ft.parameters, base.parameters);
  const Evaluated eval = evaluate(dir, dir.path("ft.rgm"), rec);
  ASSERT_EQ(eval.status.code, 0) << eval.log;
  EXPECT_GT(eval.metrics["accuracy_6"].get<double>(), 0.9) << eval.log;
  // Refusals: no network and no --init; another network than the model's.
  r = run({bin("rotorguard-train"), "--data", rec, "--preset", frozen, "--out", dir.path("x.rgm")}, dir.path("x.log"));
  EXPECT_EQ(r.status.code, 1);
  EXPECT_NE(r.log.find("no network: a fine-tuning preset, for --init MODEL"), std::string::npos) << r.log;
  const std::string other = dir.file("other.yaml", preset_with("filters: 8", "filters: 4"));
  r = run({bin("rotorguard-train"), "--init", dir.path("base.rgm"), "--data", rec, "--preset", other, "--out",
           dir.path("y.rgm")},
          dir.path("y.log"));
  EXPECT_EQ(r.status.code, 1);
  EXPECT_NE(r.log.find("its network is not"), std::string::npos) << r.log;
  EXPECT_FALSE(std::filesystem::exists(dir.path("x.rgm")) || std::filesystem::exists(dir.path("y.rgm")));
}

// The row-level mode: each IMU row of the paper's export columns on its own.
// The test's faults offset gyro and specific force on every row after the
// onset, so single rows separate them; the recording has no state rows, so the
// state columns are missing everywhere and must not poison the normalisation.
TEST_F(TrainEval, RowLevelModeLearnsFromThePapersExportColumns) {
  const std::string preset = dir.file(
      "rows.yaml",
      "name: rows\ninput: {rows: true, stride: 4, hover_stride: 4}\nsplit: {train: 0.6, validation: 0.2, seed: 3}\n"
      "network:\n  - {kind: conv1d, filters: 3, kernel: 3}\n  - {kind: tanh}\n  - {kind: flatten}\n  - {kind: dense}\n"
      "training: {optimizer: adam, learning_rate: 0.02, batch: 100, epochs: 6, patience: 0, seed: 5, threads: 2}\n");
  const ToolRun train = run({bin("rotorguard-train"), "--data", rec, "--preset", preset, "--out", dir.path("r.rgm"),
                             "--no-progress"},
                            dir.path("train.log"));
  ASSERT_EQ(train.status.code, 0) << train.log;
  const model::ModelFile m = model::load(dir.path("r.rgm"));
  EXPECT_EQ(m.input_kind, model::kPaperRows);
  EXPECT_EQ(m.window, 1);
  ASSERT_EQ(m.channels, 23);
  EXPECT_EQ(m.channel_names.front(), "wind_speed");
  EXPECT_EQ(m.channel_names.back(), "altitude");
  for (float s : m.stddev) EXPECT_TRUE(std::isfinite(s) && s > 0);
  for (float x : m.mean) EXPECT_TRUE(std::isfinite(x));
  const Evaluated eval = evaluate(dir, dir.path("r.rgm"), rec);
  ASSERT_EQ(eval.status.code, 0) << eval.log;
  const nlohmann::json& j = eval.metrics;
  EXPECT_EQ(j["flights"], 6);
  EXPECT_GT(j["accuracy_21"].get<double>(), 0.9) << eval.log;
  // 2000 rows per flight, every 4th: 500 per flight.
  EXPECT_EQ(j["windows"], 6 * 500);
}

// The vibration products as extra channels and denser windows after the onset:
// the model file names its ten channels, rotorguard-eval computes the same ones
// from those names, and the validation flights' predictions come out as CSV.
TEST_F(TrainEval, VibrationProductsAndOnsetWindowsReachTheModelAndTheEvaluation) {
  const std::string text = preset_with(
      "input: {window: 16, stride: 8, hover_stride: 8}",
      "input: {window: 16, stride: 8, hover_stride: 8, onset_stride: 2, onset_span: 40, vibration_products: true}");
  const std::string preset = dir.file("vp.yaml", text);
  const ToolRun train = run({bin("rotorguard-train"), "--data", rec, "--preset", preset, "--out", dir.path("v.rgm"),
                             "--no-progress"},
                            dir.path("train.log"));
  ASSERT_EQ(train.status.code, 0) << train.log;
  const model::ModelFile m = model::load(dir.path("v.rgm"));
  ASSERT_EQ(m.channels, 10);
  EXPECT_EQ(m.channel_names[6], "d_gyro_z*d_accel_x");
  EXPECT_EQ(m.channel_names[9], "d_gyro_y*d_accel_z");
  EXPECT_EQ(m.training["input"]["onset_stride"], 2);
  // 18 train flights (60% of each label's 10). A nominal one ends windows at
  // samples 15, 23, .., 1999: 249. A fault one at 15, .., 999 (124), every 2nd
  // sample in the 40 from the onset (1000, .., 1038: 20), then 1046, .., 1998 (120).
  EXPECT_NE(train.log.find(" 4662 train and "), std::string::npos) << train.log;  // 6 x 249 + 12 x 264

  const ToolRun eval = run({bin("rotorguard-eval"), "--model", dir.path("v.rgm"), "--data", rec, "--report",
                            dir.path("report"), "--stride", "4", "--flights", "validation", "--predictions",
                            dir.path("p.csv")},
                           dir.path("eval.log"));
  ASSERT_EQ(eval.status.code, 0) << eval.log;
  std::ifstream in(dir.path("report/metrics.json"));
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_EQ(j["flights"], 6);  // 20% of each label's 10 flights
  EXPECT_GT(j["accuracy_21"].get<double>(), 0.9) << eval.log;
  std::ifstream csv(dir.path("p.csv"));
  std::string header, line;
  std::getline(csv, header);
  EXPECT_EQ(header.rfind("flight,stamp_ns,truth,predicted,margin,p_hover,p_rotor 1 stabilize,", 0), 0u) << header;
  EXPECT_EQ(std::count(header.begin(), header.end(), ','), 4 + 21);
  std::set<std::string> flights;
  std::size_t rows = 0;
  while (std::getline(csv, line)) {
    ++rows;
    flights.insert(line.substr(0, line.find(',')));
    EXPECT_EQ(std::count(line.begin(), line.end(), ','), 4 + 21) << line;
  }
  EXPECT_EQ(rows, j["windows"].get<std::size_t>());
  std::set<std::string> validation;
  for (const auto& id : m.training["flights"]["validation"]) validation.insert(std::to_string(id.get<int>()));
  EXPECT_EQ(flights, validation);
}

// Per-rotor heads: the model file says them, rotorguard-eval scores every
// rotor's condition and effectiveness, and its severity error is the one
// worked out from its own --predictions CSV and the truth the recording was
// made with (rotor 1 failed: 0; rotor 3 abrupt: 0.6; the others 1).
TEST_F(TrainEval, PerRotorHeadsSayEachRotorsConditionAndEffectiveness) {
  const std::string preset =
      dir.file("heads.yaml", preset_with("training:", "heads: {rotors: true, effectiveness_weight: 4}\ntraining:"));
  const ToolRun train = run({bin("rotorguard-train"), "--data", rec, "--preset", preset, "--out", dir.path("h.rgm"),
                             "--no-progress"},
                            dir.path("train.log"));
  ASSERT_EQ(train.status.code, 0) << train.log;
  EXPECT_NE(train.log.find("per-rotor heads on the validation windows"), std::string::npos) << train.log;
  const model::ModelFile m = model::load(dir.path("h.rgm"));
  EXPECT_EQ(m.rotor_heads, 4);
  EXPECT_EQ(m.outputs(), 21 + 28);
  const ToolRun eval = evaluate_with_predictions(dir, "h.rgm", rec, "report", false);
  ASSERT_EQ(eval.status.code, 0) << eval.log;
  EXPECT_NE(eval.log.find("effectiveness error: faulty rotors MAE"), std::string::npos) << eval.log;
  std::ifstream in(dir.path("report/metrics.json"));
  const nlohmann::json j = nlohmann::json::parse(in);
  const nlohmann::json& r = j["rotors"];
  ASSERT_TRUE(r["estimated"].get<bool>()) << r.dump();
  EXPECT_GT(r["condition_accuracy"].get<double>(), 0.95) << r.dump();
  // The faulty rotors' error from the CSV: stamps after sample 1000's
  // (2.002 s) are faulty on rotor 1 (failure flights) or rotor 3 (abrupt).
  std::ifstream csv(dir.path("report.csv"));
  std::string line;
  std::getline(csv, line);
  ASSERT_NE(line.find(",condition_rotor_1,condition_rotor_2,condition_rotor_3,condition_rotor_4,effectiveness_rotor_1,"),
            std::string::npos)
      << line;
  double sum = 0;
  std::size_t n = 0;
  while (std::getline(csv, line)) {
    std::vector<std::string> cells;
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) cells.push_back(c);
    ASSERT_EQ(cells.size(), 5u + 21u + 8u) << line;
    const std::uint64_t stamp = std::stoull(cells[1]);
    const std::string truth = cells[2];
    if (stamp < 2'002'000'000ull || truth == "\"hover\"") continue;
    const bool failure = truth == "\"rotor 1 failure\"";
    const int rotor = failure ? 1 : 3;
    sum += std::abs(std::stod(cells[5 + 21 + 4 + std::size_t(rotor - 1)]) - (failure ? 0.0 : 0.6));
    ++n;
  }
  const nlohmann::json& faulty = r["effectiveness_error"]["faulty"];
  ASSERT_EQ(faulty["n"].get<std::size_t>(), n);
  ASSERT_GT(n, 0u);
  EXPECT_NEAR(faulty["mae"].get<double>(), sum / double(n), 1e-6);
  EXPECT_LT(faulty["mae"].get<double>(), 0.1) << r.dump();
  EXPECT_EQ(r["effectiveness_error"]["by_condition"]["failure"]["by_loss"]["0.75-1.00"]["n"].get<std::size_t>() +
                r["effectiveness_error"]["by_condition"]["abrupt"]["by_loss"]["0.25-0.50"]["n"].get<std::size_t>(),
            n);
  EXPECT_EQ(r["double_faults"]["flights"], 0);
  std::ifstream html(dir.path("report/index.html"));
  const std::string page((std::istreambuf_iterator<char>(html)), {});
  EXPECT_NE(page.find("<h2>Each rotor</h2>"), std::string::npos);
  EXPECT_NE(page.find("<td colspan=\"2\">faulty rotors</td><td>" + std::to_string(n) + "</td>"), std::string::npos);
}

// lr_decay scales the learning rate after every epoch: the first epoch runs at
// the preset's rate, the later ones slower, so the first epoch's line is the
// same with and without a decay and the later ones are not; the model file
// records the schedule.
TEST_F(TrainEval, LearningRateDecaysAfterEachEpoch) {
  const std::string text = preset_with("learning_rate: 0.02,", "learning_rate: 0.02, lr_decay: 0.25,");
  // "epoch   2/3  loss 0.1234  acc 0.9876 | validation ..." without its timing.
  const auto epoch_line = [](const std::string& log, int e) {
    const std::size_t at = log.find("epoch " + std::string(e < 10 ? "  " : " ") + std::to_string(e) + "/");
    return at == std::string::npos ? std::string() : log.substr(at, log.find(" | ", at) - at);
  };
  const auto train = [&](const std::string& preset, const std::string& out) {
    const ToolRun r = run({bin("rotorguard-train"), "--data", rec, "--preset", preset, "--out", dir.path(out),
                           "--epochs", "3", "--patience", "0"},
                          dir.path(out + ".log"));
    EXPECT_EQ(r.status.code, 0) << r.log;
    return r.log;
  };
  const std::string c = train(dir.file("constant.yaml", kPreset), "c.rgm");
  const std::string d = train(dir.file("decayed.yaml", text), "d.rgm");
  ASSERT_FALSE(epoch_line(c, 3).empty()) << c;
  EXPECT_EQ(epoch_line(c, 1), epoch_line(d, 1));
  EXPECT_NE(epoch_line(c, 2), epoch_line(d, 2));
  EXPECT_NE(epoch_line(c, 3), epoch_line(d, 3));
  EXPECT_DOUBLE_EQ(model::load(dir.path("d.rgm")).training["optimizer"]["lr_decay"].get<double>(), 0.25);
  EXPECT_DOUBLE_EQ(model::load(dir.path("c.rgm")).training["optimizer"]["lr_decay"].get<double>(), 1.0);

  const ToolRun bad = run({bin("rotorguard-train"), "--data", rec, "--preset",
                           dir.file("bad.yaml", "name: x\ntraining: {lr_decay: 1.5}\nnetwork:\n  - {kind: dense}\n"),
                           "--out", dir.path("x.rgm")},
                          dir.path("bad.log"));
  EXPECT_NE(bad.status.code, 0);
  EXPECT_NE(bad.log.find(dir.path("bad.yaml") + ":2: training.lr_decay"), std::string::npos) << bad.log;
}

// Early stopping: with patience P, training stops once P epochs in a row have
// not beaten the best validation accuracy, and the file keeps the best epoch's
// weights. The tiny task levels off within a few epochs, so 40 epochs with
// patience 2 stop long before the last. Each epoch run prints its line with an
// ETA.
TEST_F(TrainEval, EarlyStoppingKeepsTheBestEpoch) {
  const std::string text = preset_with("epochs: 8, patience: 0,", "epochs: 40, patience: 2,");
  const std::string preset = dir.file("early.yaml", text);
  const ToolRun r = run({bin("rotorguard-train"), "--data", rec, "--preset", preset, "--out", dir.path("e.rgm")},
                        dir.path("e.log"));
  ASSERT_EQ(r.status.code, 0) << r.log;
  const model::ModelFile m = model::load(dir.path("e.rgm"));
  const int run_epochs = m.training["epochs_run"], best = m.training["best_epoch"];
  EXPECT_LT(run_epochs, 40);
  EXPECT_EQ(run_epochs, best + 2);
  EXPECT_NE(r.log.find("stopped early after epoch " + std::to_string(run_epochs) + ": validation accuracy not better "
                       "than epoch " + std::to_string(best) + "'s for 2 epoch(s)"),
            std::string::npos)
      << r.log;
  std::istringstream lines(r.log);
  int epoch_lines = 0;
  for (std::string line; std::getline(lines, line);) {
    if (line.find("/40  loss ") == std::string::npos) continue;
    ++epoch_lines;
    EXPECT_NE(line.find(" | validation loss "), std::string::npos) << line;
    EXPECT_NE(line.find("  ETA "), std::string::npos) << line;
  }
  EXPECT_EQ(epoch_lines, run_epochs);
  // The best epoch's weights: the same seed trained for exactly that many
  // epochs ends with the same parameters, bit for bit.
  const ToolRun exact = run({bin("rotorguard-train"), "--data", rec, "--preset", preset, "--out", dir.path("b.rgm"),
                             "--epochs", std::to_string(best), "--patience", "0", "--no-progress"},
                            dir.path("b.log"));
  ASSERT_EQ(exact.status.code, 0) << exact.log;
  EXPECT_EQ(model::load(dir.path("b.rgm")).parameters, m.parameters);
}

// rotorguard-eval --scores on the recording made here: a crafted prediction
// set, every figure of it worked out by hand from metrics.hpp's definitions.
// Flights 1 (nominal, W20 5 m/s), 2 (rotor 1 failure) and 3 (rotor 3 abrupt,
// severity 0.4), both faults from stamp 2.002 s; a window every 50 samples,
// stamps 100, 200, .., 4000 ms: 40 per flight, 120 in all. Each window gives its
// predicted label 0.8 and the other twenty 0.01.
//  - flight 1: hover, but rotor 2 failure at 1000 and 1100 ms: one false alarm
//    (the run holds failure's 30 ms) in its 4 s;
//  - flight 2: hover to 2000 ms; then right at 2100, hover at 2200, right from
//    2300: the window at 2100 holds failure's 30 ms (no other window within
//    it): latency 98 ms; with a 100 ms hold the first that holds is 2300 (298);
//  - flight 3: hover to 2000 ms; then rotor 4 abrupt (the right condition, the
//    wrong rotor) to 2900, right (rotor 3 abrupt) from 3000: latency 998 ms,
//    by condition 98 ms.
TEST_F(TrainEval, ScoresACraftedPredictionSetAsComputedByHand) {
  constexpr int kHover = 0, kR1Failure = 5, kR2Failure = 10, kR3Abrupt = 12, kR4Abrupt = 17;
  std::ostringstream csv;
  csv << "flight,stamp_ns,comment";
  const char* names[21] = {"hover", "rotor 1 stabilize", "rotor 1 abrupt", "rotor 1 destabilize", "rotor 1 loss signal",
                           "rotor 1 failure", "rotor 2 stabilize", "rotor 2 abrupt", "rotor 2 destabilize",
                           "rotor 2 loss signal", "rotor 2 failure", "rotor 3 stabilize", "rotor 3 abrupt",
                           "rotor 3 destabilize", "rotor 3 loss signal", "rotor 3 failure", "rotor 4 stabilize",
                           "rotor 4 abrupt", "rotor 4 destabilize", "rotor 4 loss signal", "rotor 4 failure"};
  for (int l = 20; l >= 0; --l) csv << ",p_" << names[l];  // any column order
  csv << "\n";
  for (int flight = 1; flight <= 3; ++flight) {
    for (int ms = 100; ms <= 4000; ms += 100) {
      int predicted = kHover;
      if (flight == 1 && (ms == 1000 || ms == 1100)) predicted = kR2Failure;
      if (flight == 2 && ms > 2000 && ms != 2200) predicted = kR1Failure;
      if (flight == 3 && ms > 2000) predicted = ms < 3000 ? kR4Abrupt : kR3Abrupt;
      csv << flight << ',' << ms * 1'000'000ull << ",\"crafted, by hand\"";
      for (int l = 20; l >= 0; --l) csv << ',' << (l == predicted ? "0.8" : "0.01");
      csv << "\n";
    }
  }
  const std::string scores = dir.file("scores.csv", csv.str());
  const ToolRun r = run({bin("rotorguard-eval"), "--scores", scores, "--data", rec, "--report", dir.path("report")},
                        dir.path("eval.log"));
  ASSERT_EQ(r.status.code, 0) << r.log;
  std::ifstream in(dir.path("report/metrics.json"));
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_EQ(j["windows"], 120);
  EXPECT_EQ(j["flights"], 3);
  // Truth: 80 hover windows (40 + 20 + 20), 20 rotor 1 failure, 20 rotor 3 abrupt.
  const auto& c21 = j["confusion_21"];
  EXPECT_EQ(c21[kHover][kHover], 78);
  EXPECT_EQ(c21[kHover][kR2Failure], 2);
  EXPECT_EQ(c21[kR1Failure][kR1Failure], 19);
  EXPECT_EQ(c21[kR1Failure][kHover], 1);
  EXPECT_EQ(c21[kR3Abrupt][kR3Abrupt], 11);
  EXPECT_EQ(c21[kR3Abrupt][kR4Abrupt], 9);
  std::uint64_t total = 0;
  for (const auto& row : c21) {
    for (const auto& v : row) total += v.get<std::uint64_t>();
  }
  EXPECT_EQ(total, 120u);
  EXPECT_DOUBLE_EQ(j["accuracy_21"].get<double>(), 108.0 / 120);
  // Conditions: rotor 2 failure on flight 1 is still a failure; rotor 4 abrupt is abrupt.
  const auto& c6 = j["confusion_6"];
  EXPECT_EQ(c6[0][0], 78);
  EXPECT_EQ(c6[0][5], 2);
  EXPECT_EQ(c6[5][5], 19);
  EXPECT_EQ(c6[5][0], 1);
  EXPECT_EQ(c6[2][2], 20);
  EXPECT_DOUBLE_EQ(j["accuracy_6"].get<double>(), 117.0 / 120);
  // F1 = 2TP / (2TP + FP + FN).
  const auto cls = [&](int l) -> const nlohmann::json& { return j["per_class"]["21"].at(names[l]); };
  EXPECT_DOUBLE_EQ(cls(kHover)["precision"].get<double>(), 78.0 / 79);
  EXPECT_DOUBLE_EQ(cls(kHover)["recall"].get<double>(), 78.0 / 80);
  EXPECT_DOUBLE_EQ(cls(kHover)["f1"].get<double>(), 156.0 / 159);
  EXPECT_DOUBLE_EQ(cls(kR1Failure)["f1"].get<double>(), 38.0 / 39);
  EXPECT_DOUBLE_EQ(cls(kR3Abrupt)["recall"].get<double>(), 11.0 / 20);
  EXPECT_DOUBLE_EQ(cls(kR3Abrupt)["f1"].get<double>(), 22.0 / 31);
  EXPECT_DOUBLE_EQ(cls(kR2Failure)["precision"].get<double>(), 0.0);
  EXPECT_TRUE(cls(kR2Failure)["recall"].is_null());  // no support
  // AUC, ties half: rotor 1 failure's 20 positives, 19 at 0.8 and 1 at 0.01,
  // against 100 negatives all at 0.01: (19 x 100 + 0.5 x 100) / 2000. Hover's
  // 80 positives (78 at 0.8, 2 at 0.01) against 40 negatives (1 at 0.8, 39 at
  // 0.01): (78 x 39 + 0.5 x 78 + 0.5 x 78) / 3200.
  EXPECT_DOUBLE_EQ(j["roc_auc"]["21"][names[kR1Failure]].get<double>(), 1950.0 / 2000);
  EXPECT_DOUBLE_EQ(j["roc_auc"]["21"][names[kHover]].get<double>(), 3120.0 / 3200);
  // Latency from the onset at 2002 ms.
  const auto& lat = j["latency_ms"];
  EXPECT_EQ(lat["failure"]["n"], 1);
  EXPECT_NEAR(lat["failure"]["median"].get<double>(), 98.0, 1e-9);
  EXPECT_NEAR(lat["abrupt"]["median"].get<double>(), 998.0, 1e-9);
  EXPECT_NEAR(lat["abrupt"]["by_severity"]["0.25-0.50"]["median"].get<double>(), 998.0, 1e-9);
  EXPECT_NEAR(lat["abrupt"]["severity_at_least_0.30"]["median"].get<double>(), 998.0, 1e-9);
  EXPECT_EQ(lat["abrupt"]["missed"], 0);
  EXPECT_NEAR(j["detection_latency_ms"]["abrupt"]["median"].get<double>(), 98.0, 1e-9);
  EXPECT_EQ(lat["destabilize"]["n"], 0);
  // One false alarm in flight 1's 4 s (light turbulence); none before the onsets.
  const auto& fa = j["false_alarms_per_hour"];
  EXPECT_EQ(fa["alarms"], 1);
  EXPECT_EQ(fa["flights"], 1);
  EXPECT_NEAR(fa["overall"].get<double>(), 900.0, 1e-6);
  EXPECT_EQ(fa["by_turbulence_detail"]["light"]["alarms"], 1);
  EXPECT_NEAR(fa["by_turbulence"]["light"].get<double>(), 900.0, 1e-6);
  EXPECT_EQ(fa["pre_onset"]["alarms"], 0);

  // Bad score files are refused with file:line and what is wrong.
  const auto refused = [&](const std::string& name, const std::string& text, const std::string& expect) {
    const std::string f = dir.file(name, text);
    const ToolRun bad = run({bin("rotorguard-eval"), "--scores", f, "--data", rec, "--report", dir.path("bad")},
                            dir.path(name + ".log"));
    EXPECT_EQ(bad.status.code, 1) << name;
    EXPECT_NE(bad.log.find(f + expect), std::string::npos) << bad.log;
  };
  const std::string header = csv.str().substr(0, csv.str().find('\n') + 1);
  const std::string row = [&] {
    std::string line = "1,100000000,x";
    for (int l = 0; l < 21; ++l) line += l == 0 ? ",0.8" : ",0.01";
    return line + "\n";
  }();
  refused("unknown-flight.csv", header + "99" + row.substr(1), ":2: flight 99 is not in ");
  refused("no-sample.csv", header + "1,100000001" + row.substr(row.find(",x")), ":2: flight 1 has no IMU sample at");
  refused("nan.csv", header + row + "1,200000000,x,nan" + row.substr(row.find(",x") + 6), ":3: p_rotor 4 failure: 'nan'");
  refused("short.csv", header + "1,100000000\n", ":2: 2 cells, the header has 24");
  refused("twice.csv", header + row + row, ": flight 1, stamp_ns 100000000 twice");
  refused("label.csv", "flight,stamp_ns,p_rotor 5 failure\n", ":1: column 'p_rotor 5 failure': no such label");
}

// A network that ends in last_step streams: rotorguard-eval then runs it sample
// by sample, as the live service does, and says so; --full-windows classifies
// each window whole. Both give the same predictions (within 1e-5) and metrics.
TEST_F(TrainEval, AStreamingNetworkIsEvaluatedSampleBySampleAsItIsWhole) {
  const std::string text = preset_with("  - {kind: global_avg_pool}\n",
                                       "  - {kind: avg_pool1d, size: 2}\n  - {kind: conv1d, filters: 8, kernel: 3, "
                                       "dilation: 2}\n  - {kind: relu}\n  - {kind: last_step}\n");
  const std::string preset = dir.file("tcn.yaml", text);
  ASSERT_EQ(run({bin("rotorguard-train"), "--data", rec, "--preset", preset, "--out", dir.path("t.rgm"), "--no-progress"},
                dir.path("train.log"))
                .status.code,
            0);
  const ToolRun streamed = evaluate_with_predictions(dir, "t.rgm", rec, "streamed", false),
                whole = evaluate_with_predictions(dir, "t.rgm", rec, "whole", true);
  ASSERT_EQ(streamed.status.code, 0) << streamed.log;
  ASSERT_EQ(whole.status.code, 0) << whole.log;
  EXPECT_NE(streamed.log.find("streaming: one column per sample"), std::string::npos) << streamed.log;
  EXPECT_NE(whole.log.find("one full window per evaluated sample"), std::string::npos) << whole.log;
  const auto metrics = [&](const std::string& name) {
    std::ifstream in(dir.path(name + "/metrics.json"));
    return nlohmann::json::parse(in);
  };
  const nlohmann::json a = metrics("streamed"), b = metrics("whole");
  EXPECT_EQ(a["windows"], b["windows"]);
  EXPECT_EQ(a["confusion_21"], b["confusion_21"]);
  EXPECT_GT(a["accuracy_21"].get<double>(), 0.9) << streamed.log;
  std::ifstream ca(dir.path("streamed.csv")), cb(dir.path("whole.csv"));
  std::string la, lb;
  std::getline(ca, la), std::getline(cb, lb);
  double worst = 0;
  std::size_t rows = 0;
  while (std::getline(ca, la) && std::getline(cb, lb)) {
    ++rows;
    // flight, stamp, truth, predicted, margin, then the 21 probabilities.
    std::stringstream sa(la), sb(lb);
    std::string fa, fb;
    for (int k = 0; k < 26; ++k) {
      std::getline(sa, fa, ','), std::getline(sb, fb, ',');
      if (k < 4) {
        ASSERT_EQ(fa, fb) << la << "\n" << lb;
      } else {
        worst = std::max(worst, std::abs(std::stod(fa) - std::stod(fb)));
      }
    }
  }
  EXPECT_EQ(rows, a["windows"].get<std::size_t>());
  EXPECT_LT(worst, 1e-5);
}

// --members 2 trains the networks --combine would join, bit for bit; the
// ensemble streams in rotorguard-eval exactly as its full windows average.
TEST_F(TrainEval, AnEnsembleIsItsMembersTrainedAloneAndStreamsAsItIsWhole) {
  const std::string text = preset_with("  - {kind: global_avg_pool}\n", "  - {kind: last_step}\n");
  const std::string seed5 = dir.file("s5.yaml", text);
  std::string six = text;
  six.replace(six.find("seed: 5"), 7, "seed: 6");
  const std::string seed6 = dir.file("s6.yaml", six);
  const auto train = [&](const std::string& preset, const std::string& out, std::vector<std::string> extra) {
    std::vector<std::string> argv = {bin("rotorguard-train"), "--data", rec, "--preset", preset, "--out", dir.path(out),
                                     "--no-progress"};
    argv.insert(argv.end(), extra.begin(), extra.end());
    return run(argv, dir.path(out + ".log"));
  };
  ToolRun r = train(seed5, "e.rgm", {"--members", "2"});
  ASSERT_EQ(r.status.code, 0) << r.log;
  ASSERT_EQ((r = train(seed5, "a.rgm", {})).status.code, 0) << r.log;
  ASSERT_EQ((r = train(seed6, "b.rgm", {})).status.code, 0) << r.log;
  r = run({bin("rotorguard-train"), "--combine", dir.path("a.rgm"), dir.path("b.rgm"), "--out", dir.path("c.rgm")},
          dir.path("combine.log"));
  ASSERT_EQ(r.status.code, 0) << r.log;
  const model::ModelFile e = model::load(dir.path("e.rgm")), c = model::load(dir.path("c.rgm"));
  const model::ModelFile a = model::load(dir.path("a.rgm")), b = model::load(dir.path("b.rgm"));
  ASSERT_EQ(e.members.size(), 1u);
  ASSERT_EQ(c.members.size(), 1u);
  EXPECT_EQ(e.parameters, a.parameters);
  EXPECT_EQ(e.members[0].parameters, b.parameters);
  EXPECT_EQ(c.parameters, a.parameters);
  EXPECT_EQ(c.members[0].parameters, b.parameters);
  EXPECT_NE(a.parameters, b.parameters);
  EXPECT_EQ(e.members[0].training["seed"], 6);
  EXPECT_EQ(e.training["members"], 2);
  // seeds: [5, 6] in the preset is the same ensemble; seeds with another
  // members count is refused.
  std::string listed = text;
  listed.replace(listed.find("seed: 5"), 7, "seeds: [5, 6]");
  ASSERT_EQ((r = train(dir.file("s56.yaml", listed), "l.rgm", {})).status.code, 0) << r.log;
  const model::ModelFile l = model::load(dir.path("l.rgm"));
  ASSERT_EQ(l.members.size(), 1u);
  EXPECT_EQ(l.parameters, a.parameters);
  EXPECT_EQ(l.members[0].parameters, b.parameters);
  std::string both = text;
  both.replace(both.find("seed: 5"), 7, "seeds: [5, 6], members: 3");
  r = train(dir.file("both.yaml", both), "x.rgm", {});
  EXPECT_EQ(r.status.code, 1) << r.log;
  EXPECT_NE(r.log.find("training.seeds: both seeds and members"), std::string::npos) << r.log;

  const ToolRun streamed = evaluate_with_predictions(dir, "e.rgm", rec, "streamed", false),
                whole = evaluate_with_predictions(dir, "e.rgm", rec, "whole", true),
                first = evaluate_with_predictions(dir, "a.rgm", rec, "first", false);
  ASSERT_EQ(streamed.status.code, 0) << streamed.log;
  ASSERT_EQ(whole.status.code, 0) << whole.log;
  ASSERT_EQ(first.status.code, 0) << first.log;
  const auto probabilities = [&](const std::string& name) {
    std::ifstream in(dir.path(name + ".csv"));
    std::string line;
    std::getline(in, line);
    std::vector<double> p;
    while (std::getline(in, line)) {
      std::stringstream ss(line);
      std::string f;
      for (int k = 0; k < 26; ++k) {
        std::getline(ss, f, ',');
        if (k >= 5) p.push_back(std::stod(f));
      }
    }
    return p;
  };
  const std::vector<double> ps = probabilities("streamed"), pw = probabilities("whole"), pa = probabilities("first");
  ASSERT_EQ(ps.size(), pw.size());
  ASSERT_EQ(ps.size(), pa.size());
  ASSERT_GT(ps.size(), 0u);
  double worst = 0, apart = 0;
  for (std::size_t i = 0; i < ps.size(); ++i) {
    worst = std::max(worst, std::abs(ps[i] - pw[i]));
    apart = std::max(apart, std::abs(ps[i] - pa[i]));
  }
  EXPECT_LT(worst, 1e-5);
  EXPECT_GT(apart, 1e-3);  // the ensemble, not its first network

  // Models of another split cannot join.
  std::string other = text;
  other.replace(other.find("seed: 3"), 7, "seed: 4");
  ASSERT_EQ((r = train(dir.file("o.yaml", other), "o.rgm", {})).status.code, 0) << r.log;
  r = run({bin("rotorguard-train"), "--combine", dir.path("a.rgm"), dir.path("o.rgm"), "--out", dir.path("x.rgm")},
          dir.path("combine-bad.log"));
  EXPECT_EQ(r.status.code, 1) << r.log;
  EXPECT_NE(r.log.find("o.rgm: cannot join"), std::string::npos) << r.log;
  EXPECT_NE(r.log.find("another recording or split"), std::string::npos) << r.log;
  EXPECT_FALSE(std::filesystem::exists(dir.path("x.rgm")));
}

// --combine with one model and --weight-for writes the same networks with the
// weights in their decision rule; rotorguard-eval then decides each window by
// them (its predicted label is the weighted decision of its probabilities),
// as --weight-for given to rotorguard-eval on the unweighted model does.
TEST_F(TrainEval, ConditionWeightsTravelInTheModelAndDecideTheEvaluatedLabels) {
  const std::string preset = dir.file("tiny.yaml", std::string(kPreset));
  ToolRun r = run({bin("rotorguard-train"), "--data", rec, "--preset", preset, "--out", dir.path("m.rgm"), "--epochs",
                   "1", "--no-progress"},
                  dir.path("train.log"));
  ASSERT_EQ(r.status.code, 0) << r.log;
  r = run({bin("rotorguard-train"), "--combine", dir.path("m.rgm"), "--weight-for", "failure=40", "stabilize=0.5",
           "--out", dir.path("w.rgm")},
          dir.path("weigh.log"));
  ASSERT_EQ(r.status.code, 0) << r.log;
  const model::ModelFile m = model::load(dir.path("m.rgm")), w = model::load(dir.path("w.rgm"));
  EXPECT_EQ(w.parameters, m.parameters);
  EXPECT_TRUE(w.members.empty());
  EXPECT_EQ(w.condition_weight, (labels::ConditionWeights{0.5, 1, 1, 1, 40}));
  EXPECT_EQ(m.condition_weight, labels::kNoConditionWeights);
  ASSERT_EQ((r = evaluate_with_predictions(dir, "w.rgm", rec, "weighted", false)).status.code, 0) << r.log;
  ASSERT_EQ((r = evaluate_with_predictions(dir, "m.rgm", rec, "plain", false)).status.code, 0) << r.log;
  r = run({bin("rotorguard-eval"), "--model", dir.path("m.rgm"), "--data", rec, "--report", dir.path("given"),
           "--stride", "4", "--weight-for", "failure=40", "stabilize=0.5"},
          dir.path("given.log"));
  ASSERT_EQ(r.status.code, 0) << r.log;
  const auto metrics = [&](const std::string& name) {
    std::ifstream in(dir.path(name + "/metrics.json"));
    return nlohmann::json::parse(in);
  };
  const nlohmann::json weighted = metrics("weighted"), given = metrics("given"), plain = metrics("plain");
  EXPECT_EQ(weighted["options"]["weight_for"]["failure"], 40.0);
  EXPECT_EQ(weighted["options"]["weight_for"]["stabilize"], 0.5);
  EXPECT_TRUE(plain["options"]["weight_for"].empty());
  EXPECT_EQ(weighted["confusion_21"], given["confusion_21"]);
  // Every window's predicted label is the weighted decision of its probabilities.
  std::ifstream in(dir.path("weighted.csv"));
  std::string line;
  std::getline(in, line);
  std::stringstream header(line);
  std::vector<std::string> names;
  for (std::string f; std::getline(header, f, ',');) names.push_back(f);
  int rows = 0, moved = 0;
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::vector<std::string> f;
    for (std::string x; std::getline(ss, x, ',');) f.push_back(x);
    ASSERT_GE(f.size(), 26u);
    float p[21];
    for (int k = 0; k < 21; ++k) p[k] = std::stof(f[5 + std::size_t(k)]);
    const int decided = labels::decide_label(p, 21, 0.0, labels::kNoConditionThresholds, w.condition_weight);
    EXPECT_EQ(f[3], "\"" + names[5 + std::size_t(decided)].substr(2) + "\"") << line;  // p_<label>; labels quoted
    moved += decided != labels::decide_label(p, 21, 0.0);
    ++rows;
  }
  EXPECT_GT(rows, 100);
  EXPECT_GT(moved, 0) << "the weights changed no window's label: the test shows nothing";
  // A preset's decision.weight_for goes into the model it trains.
  r = run({bin("rotorguard-train"), "--data", rec, "--preset",
           dir.file("weighed.yaml", std::string(kPreset) + "decision:\n  weight_for: {abrupt: 3}\n"), "--out",
           dir.path("p.rgm"), "--epochs", "1", "--no-progress"},
          dir.path("preset.log"));
  ASSERT_EQ(r.status.code, 0) << r.log;
  EXPECT_EQ(model::load(dir.path("p.rgm")).condition_weight, (labels::ConditionWeights{1, 3, 1, 1, 1}));
  // Fine-tuning keeps the model's weights, each given replacing its own.
  r = run({bin("rotorguard-train"), "--init", dir.path("w.rgm"), "--data", rec, "--preset",
           source("config/models/finetune.yaml"), "--epochs", "1", "--weight-for", "abrupt=2", "--out",
           dir.path("ft.rgm"), "--no-progress"},
          dir.path("ft.log"));
  ASSERT_EQ(r.status.code, 0) << r.log;
  EXPECT_EQ(model::load(dir.path("ft.rgm")).condition_weight, (labels::ConditionWeights{0.5, 2, 1, 1, 40}));
}

TEST_F(TrainEval, BadModelsAndMismatchedDataAreRefused) {
  const std::string preset = dir.file("tiny.yaml", std::string(kPreset) + "");
  ASSERT_EQ(run({bin("rotorguard-train"), "--data", rec, "--preset", preset, "--out", dir.path("m.rgm"), "--epochs",
                 "1", "--no-progress"},
                dir.path("train.log"))
                .status.code,
            0);
  std::ifstream f(dir.path("m.rgm"), std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(f)), {});
  const std::string cut = dir.file("cut.rgm", bytes.substr(0, bytes.size() / 2));
  const ToolRun r = run({bin("rotorguard-eval"), "--model", cut, "--data", rec, "--report", dir.path("r")},
                    dir.path("eval-cut.log"));
  EXPECT_EQ(r.status.code, 1);
  EXPECT_NE(r.log.find(cut + ": truncated"), std::string::npos) << r.log;
  const ToolRun p = run({bin("rotorguard-train"), "--data", rec, "--preset",
                     dir.file("bad.yaml", "network:\n  - {kind: conv1d, filters: 4}\n"), "--out", dir.path("x.rgm")},
                    dir.path("train-bad.log"));
  EXPECT_EQ(p.status.code, 1);
  EXPECT_NE(p.log.find(dir.path("bad.yaml") + ":2: network[0].kernel: a conv1d layer needs kernel"), std::string::npos)
      << p.log;
  const ToolRun o = run({bin("rotorguard-train"), "--data", rec, "--preset",
                         dir.file("onset.yaml", "name: x\ninput: {window: 16, onset_stride: 4}\nnetwork:\n  - {kind: dense}\n"),
                         "--out", dir.path("x.rgm")},
                        dir.path("train-onset.log"));
  EXPECT_EQ(o.status.code, 1);
  EXPECT_NE(o.log.find(dir.path("onset.yaml") + ":2: input.onset_stride: onset_stride and onset_span go together"),
            std::string::npos)
      << o.log;
}

}  // namespace
}  // namespace rotorguard::testing
