// Every line rotorguard-echo prints parses back as JSON with the sample's
// values: NaN and infinities as null, strings with quotes, control characters
// and invalid UTF-8 escaped or replaced.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "sample_json.hpp"

namespace rotorguard::echo {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

Json round_trip(const Json& j) {
  const std::string line = dump_line(j);
  EXPECT_EQ(line.find('\n'), std::string::npos) << line;
  return Json::parse(line);  // throws on invalid JSON
}

TEST(SampleJson, AnImuSampleWithNaNAndInfinitiesParsesWithNulls) {
  ImuSample s;
  s.vehicle_id(7);
  s.stamp_ns(18446744073709551615ull);  // the largest stamp survives as an integer
  s.seq(42);
  s.gyro({0.125, kNaN, -kInf});
  s.specific_force({1e-300, 0.1, -9.81});
  const Json j = round_trip(to_json(s));
  EXPECT_EQ(j.at("vehicle_id").get<unsigned>(), 7u);
  EXPECT_EQ(j.at("stamp_ns").get<std::uint64_t>(), 18446744073709551615ull);
  EXPECT_EQ(j.at("seq").get<std::uint64_t>(), 42u);
  EXPECT_EQ(j.at("gyro")[0].get<double>(), 0.125);
  EXPECT_TRUE(j.at("gyro")[1].is_null());
  EXPECT_TRUE(j.at("gyro")[2].is_null());
  EXPECT_EQ(j.at("specific_force")[0].get<double>(), 1e-300);  // full precision: reads back exactly
  EXPECT_EQ(j.at("specific_force")[1].get<double>(), 0.1);
  EXPECT_EQ(j.at("specific_force")[2].get<double>(), -9.81);
}

TEST(SampleJson, StringsWithQuotesControlCharactersAndInvalidUtf8ParseBack) {
  VehicleEvent e;
  e.vehicle_id(3);
  e.kind(EVENT_CRASHED);
  e.impact_speed(kNaN);
  const std::string odd = std::string("say \"crashed\"\\ on\nline two\t\x01 end ") + "\xc3\xa9";  // é is valid UTF-8
  e.detail(odd);
  Json j = round_trip(to_json(e));
  EXPECT_EQ(j.at("detail").get<std::string>(), odd);
  EXPECT_TRUE(j.at("impact_speed").is_null());
  EXPECT_EQ(j.at("kind").get<int>(), static_cast<int>(EVENT_CRASHED));

  FlightInfo f;
  f.model(std::string("bad \xff\xfe utf-8"));  // invalid: replaced, the line still parses
  f.tag("{\"not\": json}");
  j = round_trip(to_json(f));
  EXPECT_EQ(j.at("tag").get<std::string>(), "{\"not\": json}");
  const std::string model = j.at("model").get<std::string>();
  EXPECT_EQ(model.rfind("bad ", 0), 0u) << model;
  EXPECT_NE(model.find("utf-8"), std::string::npos) << model;
  EXPECT_EQ(model.find('\xff'), std::string::npos) << model;
}

TEST(SampleJson, ADetectionWritesItsUsedProbabilitiesAndNullForAnEffectivenessNotEstimated) {
  Detection d;
  d.vehicle_id(1);
  d.classes(6);
  std::array<float, 21> p{};
  for (std::size_t k = 0; k < 21; ++k) p[k] = 0.1f * static_cast<float>(k);
  p[2] = std::numeric_limits<float>::quiet_NaN();
  d.probabilities(p);
  d.margin(0.3f);
  d.rotor_conditions({CONDITION_HOVER, CONDITION_FAILURE, CONDITION_HOVER, CONDITION_HOVER});
  d.rotor_effectiveness({1.0f, 0.0f, std::numeric_limits<float>::quiet_NaN(), 0.25f});
  const Json j = round_trip(to_json(d));
  ASSERT_EQ(j.at("probabilities").size(), 6u);  // only the model's classes
  EXPECT_EQ(j.at("probabilities")[1].get<double>(), 0.1);  // the float's shortest decimal
  EXPECT_TRUE(j.at("probabilities")[2].is_null());
  EXPECT_EQ(j.at("probabilities")[5].get<double>(), 0.5);
  EXPECT_EQ(j.at("margin").get<double>(), 0.3);
  EXPECT_EQ(j.at("rotor_conditions")[1].get<int>(), static_cast<int>(CONDITION_FAILURE));
  EXPECT_EQ(j.at("rotor_effectiveness")[0].get<double>(), 1.0);
  EXPECT_TRUE(j.at("rotor_effectiveness")[2].is_null());
  EXPECT_EQ(j.at("rotor_effectiveness")[3].get<double>(), 0.25);
}

TEST(SampleJson, AnImuBatchCarriesEverySampleOfItsStep) {
  ImuBatch b;
  b.plant_id(9);
  b.step(12);
  for (std::uint32_t v = 0; v < 3; ++v) {
    ImuSample s;
    s.vehicle_id(v);
    s.seq(100 + v);
    s.gyro({kNaN, 0.0, 1.0});
    b.imu().push_back(s);
  }
  const Json j = round_trip(to_json(b));
  EXPECT_EQ(j.at("plant_id").get<unsigned>(), 9u);
  EXPECT_EQ(j.at("step").get<std::uint64_t>(), 12u);
  ASSERT_EQ(j.at("imu").size(), 3u);
  EXPECT_EQ(j.at("imu")[2].at("vehicle_id").get<unsigned>(), 2u);
  EXPECT_EQ(j.at("imu")[2].at("seq").get<std::uint64_t>(), 102u);
  EXPECT_TRUE(j.at("imu")[0].at("gyro")[0].is_null());
}

TEST(SampleJson, HealthAndStatusKeepTheirCountersAndNullConfidences) {
  InferenceHealth h;
  h.instance_id(4);
  h.vehicle_ids("0-15");
  h.samples_in(123456789012ull);
  h.latency_p99_us(kInf);
  Json j = round_trip(to_json(h));
  EXPECT_EQ(j.at("samples_in").get<std::uint64_t>(), 123456789012ull);
  EXPECT_EQ(j.at("vehicle_ids").get<std::string>(), "0-15");
  EXPECT_TRUE(j.at("latency_p99_us").is_null());

  FaultStatus s;
  s.motor_failure_mask(0b0101);
  s.rotor_confidence({0.5f, std::numeric_limits<float>::infinity(), 0.0f, 1.0f});
  s.changed(true);
  j = round_trip(to_json(s));
  EXPECT_EQ(j.at("motor_failure_mask").get<unsigned>(), 5u);
  EXPECT_TRUE(j.at("rotor_confidence")[1].is_null());
  EXPECT_EQ(j.at("rotor_confidence")[0].get<double>(), 0.5);
  EXPECT_TRUE(j.at("changed").get<bool>());
}

}  // namespace
}  // namespace rotorguard::echo
