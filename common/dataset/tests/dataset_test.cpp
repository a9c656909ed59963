#include "dataset/dataset.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <map>
#include <set>

#include "recording/recording.hpp"

namespace rg = rotorguard;
namespace ds = rotorguard::dataset;

namespace {

// Flights 1..n: flight f has `samples` IMU samples; sample s has gyro_x = f * 1000 + s
// (so a window's content says exactly which samples it holds) and the label of
// flight f (`labels[f-1]`, from sample `onset` on; hover before).
std::string make_recording(const std::vector<int>& labels, int samples, int onset) {
  const auto path = (std::filesystem::temp_directory_path() /
                     ("rotorguard_dataset_" + std::to_string(::getpid()) + ".sqlite")).string();
  for (const char* s : {"", "-wal", "-shm"}) std::filesystem::remove(path + s);
  rg::recording::RecordingWriter w(path);
  for (std::size_t i = 0; i < labels.size(); ++i) {
    const auto id = static_cast<std::uint32_t>(i + 1);
    rg::FlightInfo info;
    info.vehicle_id(id);
    info.imu_rate(500);
    w.add(info);
    if (labels[i] != 0) {
      rg::FaultCommand fc;
      fc.vehicle_id(id);
      fc.condition(static_cast<rg::FaultCondition>(ds::condition_of(labels[i])));
      fc.rotor(static_cast<std::uint8_t>((labels[i] - 1) / 5 + 1));
      fc.onset_ns(static_cast<std::uint64_t>(onset) * 2000000);
      fc.severity(0.5);
      w.add(fc);
    }
    rg::RecordBatch b;
    for (int s = 0; s < samples; ++s) {
      rg::ImuSample x;
      x.vehicle_id(id);
      x.seq(s);
      x.stamp_ns(static_cast<std::uint64_t>(s + 1) * 2000000);
      x.gyro({1000.0 * id + s, 1.0, -1.0});
      x.specific_force({0.5 * s, 0.0, -9.81});
      b.imu().push_back(x);
      rg::GroundTruth t;
      t.vehicle_id(id);
      t.seq(s);
      t.stamp_ns(x.stamp_ns());
      const int label = s >= onset ? labels[i] : 0;
      t.condition(static_cast<rg::FaultCondition>(ds::condition_of(label)));
      t.rotor(static_cast<std::uint8_t>(label == 0 ? 0 : (label - 1) / 5 + 1));
      b.truth().push_back(t);
    }
    w.add(b);
  }
  w.close();
  return path;
}

}  // namespace

TEST(Dataset, LabelIndicesFollowDesignMd) {
  EXPECT_EQ(ds::label_of(0, 0), 0);
  EXPECT_EQ(ds::label_of(1, 1), 1);   // rotor 1 stabilize
  EXPECT_EQ(ds::label_of(4, 5), 20);  // rotor 4 failure
  EXPECT_EQ(ds::label_name(ds::label_of(3, 4)), "rotor 3 loss signal");
  for (int l = 0; l < ds::kLabels; ++l) EXPECT_EQ(ds::label_of(l == 0 ? 0 : (l - 1) / 5 + 1, ds::condition_of(l)), l);
}

TEST(Dataset, WindowsSeeOnlyThePastAndCarryTheNewestSamplesLabel) {
  const std::string path = make_recording({5}, 100, 40);  // rotor 1 failure from sample 40
  ds::WindowSpec spec;
  spec.window = 16;
  spec.stride = 4;
  spec.hover_stride = 4;
  ds::Recording r = ds::load(path, spec);
  ASSERT_EQ(r.flights.size(), 1u);
  EXPECT_EQ(r.flights[0].label, 5);
  EXPECT_DOUBLE_EQ(r.flights[0].onset_s, 0.08);
  ds::Normalisation identity{std::vector<float>(6, 0.0f), std::vector<float>(6, 1.0f)};
  const ds::Windows w = ds::windows(r, ds::Split::kTrain, spec, identity);
  // Ends at samples 15, 19, ..., 99.
  ASSERT_EQ(w.size(), 22u);
  for (std::size_t i = 0; i < w.size(); ++i) {
    const long end = 15 + 4 * static_cast<long>(i);
    EXPECT_EQ(w.y[i], end >= 40 ? 5 : 0) << "window ending at sample " << end;
    EXPECT_EQ(w.stamp_ns[i], static_cast<std::uint64_t>(end + 1) * 2000000);
    for (int t = 0; t < 16; ++t) {
      // channel 0 (gyro x), time t: sample end - 15 + t.
      EXPECT_EQ(w.x[i * 6 * 16 + t], 1000.0f + static_cast<float>(end - 15 + t));
    }
    EXPECT_EQ(w.x[i * 6 * 16 + 3 * 16 + 15], 0.5f * static_cast<float>(end));  // specific force x, newest
  }
  std::filesystem::remove(path);
}

TEST(Dataset, HoverWindowsCanBeThinned) {
  const std::string path = make_recording({5}, 100, 40);
  ds::WindowSpec spec;
  spec.window = 16;
  spec.stride = 4;
  spec.hover_stride = 12;
  ds::Recording r = ds::load(path, spec);
  ds::Normalisation identity{std::vector<float>(6, 0.0f), std::vector<float>(6, 1.0f)};
  const ds::Windows w = ds::windows(r, ds::Split::kTrain, spec, identity);
  std::size_t hover = 0, fault = 0;
  for (int y : w.y) (y == 0 ? hover : fault)++;
  EXPECT_EQ(hover, 3u);   // ends 15, 27, 39
  EXPECT_EQ(fault, 15u);  // ends 43 (first due after 39 + 4), ..., 99
  std::filesystem::remove(path);
}

TEST(Dataset, SplitsByFlightWithEveryLabelInEverySplit) {
  std::vector<int> labels;
  for (int l : {0, 5, 12}) labels.insert(labels.end(), 10, l);  // 10 flights of each of three labels
  const std::string path = make_recording(labels, 40, 10);
  ds::WindowSpec spec;
  spec.window = 8;
  ds::Recording r = ds::load(path, spec);
  ds::split(r, {0.7, 0.15, 3});
  std::map<int, std::map<ds::Split, int>> count;
  for (const auto& f : r.flights) ++count[f.label][f.split];
  for (int l : {0, 5, 12}) {
    EXPECT_EQ(count[l][ds::Split::kTrain], 7) << l;
    EXPECT_EQ(count[l][ds::Split::kValidation], 2) << l;  // 1.5 rounds to 2
    EXPECT_EQ(count[l][ds::Split::kTest], 1) << l;
  }
  // Windows of a split come from that split's flights only.
  ds::Normalisation norm = ds::normalisation(r);
  const ds::Windows test = ds::windows(r, ds::Split::kTest, spec, norm);
  std::set<std::uint32_t> test_flights;
  for (const auto& f : r.flights) {
    if (f.split == ds::Split::kTest) test_flights.insert(f.id);
  }
  for (std::uint32_t id : test.flight) EXPECT_TRUE(test_flights.count(id)) << id;
  // Another seed deals the flights differently; the same seed the same way.
  ds::Recording again = ds::load(path, spec), other = ds::load(path, spec);
  ds::split(again, {0.7, 0.15, 3});
  ds::split(other, {0.7, 0.15, 4});
  int same = 0, differ = 0;
  for (std::size_t i = 0; i < r.flights.size(); ++i) {
    EXPECT_EQ(again.flights[i].split, r.flights[i].split);
    (other.flights[i].split == r.flights[i].split ? same : differ)++;
  }
  EXPECT_GT(differ, 0);
  std::filesystem::remove(path);
}

TEST(Dataset, NormalisationComesFromTheTrainFlightsOnly) {
  const std::string path = make_recording({0, 0, 0, 0}, 10, 100);
  ds::WindowSpec spec;
  spec.window = 4;
  ds::Recording r = ds::load(path, spec);
  for (auto& f : r.flights) f.split = f.id <= 2 ? ds::Split::kTrain : ds::Split::kTest;
  const ds::Normalisation n = ds::normalisation(r);
  // gyro x of flights 1 and 2: 1000..1009 and 2000..2009: mean 1504.5.
  EXPECT_FLOAT_EQ(n.mean[0], 1504.5f);
  EXPECT_NEAR(n.stddev[0], std::sqrt(500.0 * 500.0 + (100 - 1) / 12.0), 1e-2);
  EXPECT_FLOAT_EQ(n.stddev[1], 1e-6f);  // constant channel: no division by zero
  std::filesystem::remove(path);
}

TEST(Dataset, FingerprintFollowsTheContent) {
  const std::string a = make_recording({0, 5}, 20, 10);
  ds::WindowSpec spec;
  const std::string fa = ds::fingerprint(ds::load(a, spec));
  EXPECT_EQ(fa, ds::fingerprint(ds::load(a, spec)));
  const std::string b = make_recording({0, 6}, 20, 10);
  EXPECT_NE(fa, ds::fingerprint(ds::load(b, spec)));
  std::filesystem::remove(b);
}

TEST(Dataset, NotARecordingIsNamed) {
  try {
    ds::load("/nonexistent/rec.sqlite", {});
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/rec.sqlite"), std::string::npos);
  }
}
