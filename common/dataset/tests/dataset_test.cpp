#include "dataset/dataset.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <functional>
#include <map>
#include <set>

#include "recording/recording.hpp"

namespace rg = rotorguard;
namespace ds = rotorguard::dataset;

namespace {

// Flights 1..n: flight f has `samples` IMU samples; sample s has gyro_x = f * 1000 + s
// (so a window's content says exactly which samples it holds) and the label of
// flight f (`labels[f-1]`, from sample `onset` on; hover before).
// `imu`, if given, sets flight f's sample s instead: gyro x y z, specific force x y z.
using ImuOf = std::function<std::array<double, 6>(std::uint32_t f, int s)>;
std::string make_recording(const std::vector<int>& labels, int samples, int onset, const ImuOf& imu = nullptr) {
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
      if (imu) {
        const std::array<double, 6> v = imu(id, s);
        x.gyro({v[0], v[1], v[2]});
        x.specific_force({v[3], v[4], v[5]});
      }
      b.imu().push_back(x);
      rg::GroundTruth t;
      t.vehicle_id(id);
      t.seq(s);
      t.stamp_ns(x.stamp_ns());
      const int label = s >= onset ? labels[i] : 0;
      t.condition(static_cast<rg::FaultCondition>(ds::condition_of(label)));
      t.rotor(static_cast<std::uint8_t>(label == 0 ? 0 : (label - 1) / 5 + 1));
      t.rotor_conditions().fill(rg::CONDITION_HOVER);
      t.rotor_effectiveness().fill(1.0);
      if (label != 0) {
        t.rotor_conditions()[t.rotor() - 1u] = t.condition();
        t.rotor_effectiveness()[t.rotor() - 1u] = 0.5;
      }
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

TEST(Dataset, WindowsAreDenserJustAfterTheOnset) {
  const std::string path = make_recording({5}, 100, 40);  // onset at sample 40
  ds::WindowSpec spec;
  spec.window = 16;
  spec.stride = 20;
  spec.hover_stride = 20;
  spec.onset_stride = 2;
  spec.onset_span = 10;
  ds::Recording r = ds::load(path, spec);
  ds::Normalisation identity{std::vector<float>(6, 0.0f), std::vector<float>(6, 1.0f)};
  const ds::Windows w = ds::windows(r, ds::Split::kTrain, spec, identity);
  std::vector<long> ends;
  for (std::size_t i = 0; i < w.size(); ++i) ends.push_back(static_cast<long>(w.x[i * 6 * 16 + 15]) - 1000);
  // Every 20 (15, 35), every 2 in [40, 50), then 20 after the last one (48).
  EXPECT_EQ(ends, (std::vector<long>{15, 35, 40, 42, 44, 46, 48, 68, 88}));
  for (std::size_t i = 0; i < w.size(); ++i) EXPECT_EQ(w.y[i], ends[i] >= 40 ? 5 : 0);
  // A nominal flight has no onset: its windows keep the hover stride.
  const std::string nominal = make_recording({0}, 100, 40);
  ds::Recording rn = ds::load(nominal, spec);
  EXPECT_EQ(ds::windows(rn, ds::Split::kTrain, spec, identity).size(), 5u);  // 15, 35, 55, 75, 95
  std::filesystem::remove(path);
}

// window_index() and window_at() make the windows windows() holds, with the
// same labels, per-rotor truth, flights and stamps: what the trainer makes
// when a batch needs them.
TEST(Dataset, AnIndexAndWindowAtMakeTheSameWindows) {
  const std::string path = make_recording({0, 7, 13}, 120, 50);
  ds::WindowSpec spec;
  spec.window = 16;
  spec.stride = 6;
  spec.hover_stride = 10;
  spec.onset_stride = 2;
  spec.onset_span = 12;
  spec.vibration_products = true;
  ds::Recording r = ds::load(path, spec);
  const ds::Normalisation norm{std::vector<float>(10, 0.25f), std::vector<float>(10, 2.0f)};
  const ds::Windows w = ds::windows(r, ds::Split::kTrain, spec, norm);
  std::vector<ds::WindowEnd> ends;
  const ds::Windows index = ds::window_index(r, ds::Split::kTrain, spec, ends);
  ASSERT_GT(w.size(), 20u);
  ASSERT_EQ(index.size(), w.size());
  ASSERT_EQ(ends.size(), w.size());
  EXPECT_TRUE(index.x.empty());
  EXPECT_EQ(index.y, w.y);
  EXPECT_EQ(index.flight, w.flight);
  EXPECT_EQ(index.stamp_ns, w.stamp_ns);
  ASSERT_EQ(index.rotors.size(), w.size());
  std::vector<float> x(10 * 16);
  int faulty = 0;
  for (std::size_t i = 0; i < w.size(); ++i) {
    ds::window_at(r, r.flights[ends[i].flight], ends[i].sample, 16, norm, x.data());
    EXPECT_EQ(std::memcmp(x.data(), w.x.data() + i * x.size(), x.size() * sizeof(float)), 0) << i;
    EXPECT_EQ(index.rotors[i].condition, w.rotors[i].condition);
    EXPECT_EQ(index.rotors[i].effectiveness, w.rotors[i].effectiveness);
    if (w.y[i] != 0) {
      ++faulty;
      const int rotor = ds::rotor_of(w.y[i]);
      EXPECT_EQ(w.rotors[i].condition[std::size_t(rotor - 1)], ds::condition_of(w.y[i]));
      EXPECT_EQ(w.rotors[i].effectiveness[std::size_t(rotor - 1)], 128);  // round(0.5 x 255)
    }
  }
  EXPECT_GT(faulty, 0);
  std::filesystem::remove(path);
}

TEST(Dataset, VibrationProductsMultiplyFirstDifferences) {
  // gyro = (2s, 3s, s^2), specific force = (s, -s, s^2 / 2): d(gyro_z) = 2s - 1,
  // d(accel_x) = 1, d(accel_y) = -1, d(gyro_x) = 2, d(gyro_y) = 3, d(accel_z) = s - 1/2.
  const std::string path = make_recording({0}, 20, 40, [](std::uint32_t, int s) {
    const double t = s;
    return std::array<double, 6>{2 * t, 3 * t, t * t, t, -t, t * t / 2};
  });
  ds::WindowSpec spec;
  spec.window = 4;
  spec.vibration_products = true;
  ds::Recording r = ds::load(path, spec);
  ASSERT_EQ(r.channels, 10);
  const ds::Flight& f = r.flights[0];
  ASSERT_EQ(f.samples.size(), 20u * 10u);
  for (int k = 6; k < 10; ++k) EXPECT_EQ(f.samples[k], 0.0f) << "first sample, channel " << k;
  for (std::size_t s = 1; s < 20; ++s) {
    const float* x = &f.samples[s * 10];
    const float d = 2.0f * s - 1;
    EXPECT_FLOAT_EQ(x[2], static_cast<float>(s * s));  // the IMU channels stay in front
    EXPECT_FLOAT_EQ(x[3], static_cast<float>(s));
    EXPECT_FLOAT_EQ(x[6], d) << s;           // d(gyro_z) * d(accel_x)
    EXPECT_FLOAT_EQ(x[7], -d) << s;          // d(gyro_z) * d(accel_y)
    EXPECT_FLOAT_EQ(x[8], 2 * d / 2) << s;   // d(gyro_x) * d(accel_z)
    EXPECT_FLOAT_EQ(x[9], 3 * d / 2) << s;   // d(gyro_y) * d(accel_z)
  }
  std::filesystem::remove(path);
}

TEST(Dataset, VibrationProductsOfARotatingForceTellTheRotorsApart) {
  // A force of constant magnitude turning about z at 150 Hz, applied at rotor
  // 1's position (front right, +x +y) in flight 1 and rotor 2's (back left) in
  // flight 2: the yaw rate it drives follows r x F. Over the flight, the mean
  // of each z product has the opposite sign in the two.
  const double w0 = 2 * M_PI * 150;
  const std::string path = make_recording({0, 0}, 512, 600, [&](std::uint32_t f, int s) {
    const double r = f == 1 ? 1.0 : -1.0, th = w0 * s / 500.0;
    // tau_z = rx Fy - ry Fx with F = (cos, sin); the rate is its integral over time.
    return std::array<double, 6>{0.0, 0.0, (-r * std::cos(th) - r * std::sin(th)) / w0, std::cos(th), std::sin(th), -9.81};
  });
  ds::WindowSpec spec;
  spec.window = 4;
  spec.vibration_products = true;
  const ds::Recording r = ds::load(path, spec);
  ASSERT_EQ(r.flights.size(), 2u);
  std::array<std::array<double, 2>, 2> mean{};
  for (int k = 0; k < 2; ++k) {
    const ds::Flight& f = r.flights[k];
    for (std::size_t s = 0; s < f.truth.size(); ++s) {
      for (int p = 0; p < 2; ++p) mean[k][p] += f.samples[s * 10 + 6 + p] / f.truth.size();
    }
  }
  for (int p = 0; p < 2; ++p) {
    EXPECT_GT(std::abs(mean[0][p]), 1e-6) << p;
    EXPECT_LT(mean[0][p] * mean[1][p], 0) << "product " << p << ": " << mean[0][p] << " and " << mean[1][p];
  }
  std::filesystem::remove(path);
}

TEST(Dataset, ChannelNamesRoundTripAndStrangersAreRefused) {
  for (const bool products : {false, true}) {
    for (const bool motors : {false, true}) {
      ds::WindowSpec spec;
      spec.vibration_products = products;
      spec.motor_commands = motors;
      const auto names = ds::channel_names(spec);
      EXPECT_EQ(static_cast<int>(names.size()), spec.channels());
      ds::WindowSpec back;
      back.vibration_products = !products;
      back.motor_commands = !motors;
      ds::set_channels_from_names(back, names, "m.rgm");
      EXPECT_EQ(back.vibration_products, products);
      EXPECT_EQ(back.motor_commands, motors);
    }
  }
  ds::WindowSpec spec;
  try {
    ds::set_channels_from_names(spec, {"gyro_x", "gyro_y", "gyro_z", "mag_x"}, "m.rgm");
    FAIL() << "accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("m.rgm: input channels [gyro_x, gyro_y, gyro_z, mag_x]"), std::string::npos)
        << e.what();
  }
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
