// The monitor's bookkeeping on crafted truth, detections and IMU: faults and
// their catch latency, false and misnamed alarms, alarms judged against the
// truth of their own stamp even when the detection comes first, rates and
// lost samples, silence; the latest fault status's PX4 mask.
#include <gtest/gtest.h>

#include <limits>
#include <vector>

#include "monitor/monitor.hpp"
#include "monitor/render.hpp"

using namespace rotorguard::monitor;

namespace {

constexpr std::uint64_t kMs = 1'000'000;

struct Harness {
  std::vector<nlohmann::json> events;
  Monitor m{[this](const nlohmann::json& e) { events.push_back(e); }, 3.0};
  std::int64_t now = 1'000'000'000;

  void truth(std::uint32_t v, std::uint64_t t_ms, int condition, int rotor, double severity = 0) {
    m.on_truth({v, t_ms * kMs, condition, rotor, severity}, now);
  }
  void detection(std::uint32_t v, std::uint64_t t_ms, int state, int alarm_condition = 0, int alarm_rotor = 0) {
    DetectionIn d;
    d.vehicle = v, d.stamp_ns = t_ms * kMs, d.state = state;
    d.alarm_condition = alarm_condition, d.alarm_rotor = alarm_rotor;
    d.latency_ns = 200'000;
    m.on_detection(d, now);
  }
  std::vector<std::string> kinds(const std::string& only = "") const {
    std::vector<std::string> k;
    for (const auto& e : events)
      if (only.empty() || e["event"] == only) k.push_back(e["event"]);
    return k;
  }
  const nlohmann::json* first(const std::string& kind) const {
    for (const auto& e : events)
      if (e["event"] == kind) return &e;
    return nullptr;
  }
};

}  // namespace

TEST(Monitor, AFaultIsCaughtByTheFirstAlarmThatNamesItsConditionAndRotor) {
  Harness h;
  for (std::uint64_t t = 0; t < 1000; t += 2) h.truth(1, t, 0, 0), h.detection(1, t, 1);
  for (std::uint64_t t = 1000; t < 2000; t += 2) {
    h.truth(1, t, 2, 3, 0.4);  // rotor 3 abrupt from 1000 ms
    if (t < 1050) h.detection(1, t, 1);
    else if (t < 1100) h.detection(1, t, 2, 2, 4);  // first an alarm naming rotor 4: misnamed
    else h.detection(1, t, 2, 2, 3);              // then rotor 3 from 1100 ms: caught, 100 ms
  }
  for (std::uint64_t t = 2000; t < 3000; t += 2) h.truth(1, t, 0, 0), h.detection(1, t, 1);
  const auto* caught = h.first("caught");
  ASSERT_NE(caught, nullptr);
  EXPECT_EQ((*caught)["label"], "rotor 3 abrupt");
  EXPECT_DOUBLE_EQ((*caught)["latency_ms"].get<double>(), 100.0);
  EXPECT_EQ(h.kinds("misnamed").size(), 1u);
  EXPECT_EQ(h.kinds("alarm").size(), 2u);  // the label change is a new alarm
  EXPECT_EQ(h.kinds("clear").size(), 1u);
  EXPECT_EQ(h.kinds("fault_end").size(), 1u);
  EXPECT_TRUE(h.kinds("false_alarm").empty());
  const nlohmann::json s = h.m.summary();
  EXPECT_EQ(s["faults_caught"], 1);
  EXPECT_EQ(s["faults_missed"], 0);
  EXPECT_EQ(s["misnamed_alarms"], 1);
  EXPECT_EQ(s["misnamed_wrong_rotor"], 1);  // rotor 4 named during rotor 3's fault
  ASSERT_EQ(s["misnamed"].size(), 1u);
  EXPECT_EQ(s["misnamed"][0]["label"], "rotor 4 abrupt");
  EXPECT_EQ(s["misnamed"][0]["truth"], "rotor 3 abrupt");
  EXPECT_EQ(s["false_alarms"], 0);
  EXPECT_EQ(s["detections"], 1500);
  EXPECT_DOUBLE_EQ(s["catch_latency_ms"]["median"].get<double>(), 100.0);
  EXPECT_NEAR(s["publish_latency_ms"]["mean"].get<double>(), 0.2, 1e-9);
}

TEST(Monitor, AnAlarmDuringHoverIsAFalseAlarmAndAFaultNeverNamedIsMissed) {
  Harness h;
  for (std::uint64_t t = 0; t < 2000; t += 2) {
    h.truth(2, t, t >= 1500 ? 5 : 0, t >= 1500 ? 1 : 0, 1.0);
    h.detection(2, t, t >= 500 && t < 700 ? 2 : 1, 4, 2);  // an alarm 500-700 ms, none after the onset
  }
  EXPECT_EQ(h.kinds("false_alarm").size(), 1u);
  EXPECT_EQ(h.kinds("caught").size(), 0u);
  const nlohmann::json s = h.m.summary();
  EXPECT_EQ(s["false_alarms"], 1);
  EXPECT_EQ(s["faults_missed"], 1);
  EXPECT_EQ(s["faults"][0]["label"], "rotor 1 failure");
  EXPECT_FALSE(s["faults"][0]["caught"].get<bool>());
  EXPECT_FALSE(s.contains("catch_latency_ms"));
}

TEST(Monitor, AnAlarmAheadOfItsTruthWaitsForIt) {
  // The detection of 1100 ms arrives before the truth of 1100 ms: it is judged
  // once that truth is in, as a catch, not as a false alarm on old truth.
  Harness h;
  for (std::uint64_t t = 0; t < 1000; t += 2) h.truth(3, t, 0, 0);
  h.detection(3, 1100, 2, 1, 2);
  EXPECT_TRUE(h.kinds("caught").empty());
  EXPECT_TRUE(h.kinds("false_alarm").empty());
  for (std::uint64_t t = 1000; t <= 1100; t += 2) h.truth(3, t, 1, 2, 0.2);
  const auto* caught = h.first("caught");
  ASSERT_NE(caught, nullptr);
  EXPECT_DOUBLE_EQ((*caught)["latency_ms"].get<double>(), 100.0);
  // At the end, an alarm whose truth never came is judged on what is known.
  h.detection(3, 5000, 2, 3, 4);
  h.m.tick(h.now, true);
  EXPECT_EQ(h.kinds("misnamed").size(), 1u);
}

TEST(Monitor, RatesLostSamplesSilenceAndHealth) {
  Harness h;
  h.m.tick(h.now);
  for (std::uint64_t seq = 0; seq < 500; ++seq) {
    if (seq % 100 == 50) continue;  // 5 lost
    h.m.on_imu(4, seq, h.now);
  }
  h.now += 1'000'000'000;
  h.m.tick(h.now);
  const Vehicle& v = h.m.vehicles().at(4);
  EXPECT_EQ(v.imu_lost, 5u);
  EXPECT_NEAR(v.imu_hz, 495.0, 1e-9);
  EXPECT_FALSE(v.silent);
  h.now += 4'000'000'000;
  h.m.tick(h.now);
  EXPECT_TRUE(h.m.vehicles().at(4).silent);
  EXPECT_EQ(h.kinds("silent").size(), 1u);
  HealthIn health;
  health.instance = 7, health.samples_in = 1000, health.dropped_duplicate = 2, health.dropped_ring_full = 1;
  h.m.on_health(health);
  const auto* e = h.first("health");
  ASSERT_NE(e, nullptr);
  EXPECT_EQ((*e)["dropped"], 3);
  EXPECT_EQ(h.m.summary()["health"][0]["instance"], 7);
}

TEST(Monitor, KeepsEachVehiclesLatestPx4MaskFromItsFaultStatus) {
  Harness h;
  h.detection(2, 0, 1);
  EXPECT_FALSE(h.m.vehicles().at(2).any_fault_status) << "no fault status yet: the column shows -";
  h.m.on_fault_status(2, 0x0, h.now);
  h.m.on_fault_status(2, 0x2, h.now);  // motor 2
  h.m.on_fault_status(5, 0x8, h.now);  // a vehicle first heard of by its fault status
  EXPECT_TRUE(h.m.vehicles().at(2).any_fault_status);
  EXPECT_EQ(h.m.vehicles().at(2).px4_mask, 0x2);
  EXPECT_EQ(h.m.vehicles().at(5).px4_mask, 0x8);
  EXPECT_EQ(h.kinds("vehicle").size(), 2u);
  h.m.on_fault_status(2, 0x0, h.now);  // cleared
  EXPECT_EQ(h.m.vehicles().at(2).px4_mask, 0x0);
  EXPECT_TRUE(h.m.vehicles().at(2).any_fault_status);
}

// Each rotor's state in the table: its effectiveness in percent, the letter of
// its condition when not nominal, "?" where the model gives none.
TEST(Monitor, RotorsTextSaysEachRotorsEffectivenessAndCondition) {
  using rotorguard::monitor::rotors_text;
  EXPECT_EQ(rotors_text({0, 2, 0, 5}, {1.0f, 0.584f, 0.996f, 0.0f}), "100 58a 100 0f");
  const float nan = std::numeric_limits<float>::quiet_NaN();
  EXPECT_EQ(rotors_text({1, 0, 4, 3}, {nan, 1.0f, nan, 1.2f}), "?s 100 ?l 100d");
}

// A run that ends as planned is an event, not a fault: once a vehicle has
// finished (or crashed), its silence and its streams' missed deadlines are
// counted, not said, and once every vehicle has ended, the writers that stop
// with the run are too. Before that, each is said as it was.
TEST(Monitor, TheEndOfARunIsAnEventNotAStallOrADeadWriter) {
  Harness h;
  for (std::uint32_t v : {1u, 2u}) {
    h.truth(v, 0, 0, 0);
    h.m.on_imu(v, 0, h.now);
  }
  h.m.on_deadline("rotorguard/imu", 2);  // vehicle 2 stalls while flying: said
  EXPECT_EQ(h.kinds("deadline").size(), 1u);
  h.m.on_vehicle_event(1, kEventCrashed, 12'500 * kMs, h.now);
  ASSERT_NE(h.first("ended"), nullptr);
  EXPECT_EQ((*h.first("ended"))["how"], "crashed");
  EXPECT_EQ((*h.first("ended"))["stamp_s"], 12.5);
  EXPECT_FALSE(h.m.run_ended());  // vehicle 2 still flies
  h.m.on_deadline("rotorguard/imu", 1);  // the crashed vehicle's streams end: counted only
  h.m.on_liveliness("rotorguard/imu", "rotorguard-plant", 0, 1, 0, 1);  // a writer dies mid-run: said
  EXPECT_EQ(h.kinds("deadline").size(), 1u);
  EXPECT_EQ(h.kinds("not_alive").size(), 1u);
  h.m.on_liveliness("rotorguard/imu", "rotorguard-plant", 1, -1, 1, 0);

  h.m.on_vehicle_event(2, 2, 60'000 * kMs, h.now);  // landed: not an end
  EXPECT_EQ(h.kinds("ended").size(), 1u);
  h.m.on_vehicle_event(2, kEventFinished, 60'000 * kMs, h.now);
  h.m.on_vehicle_event(2, kEventFinished, 60'000 * kMs, h.now);  // said once
  EXPECT_EQ(h.kinds("ended").size(), 2u);
  EXPECT_TRUE(h.m.run_ended());
  EXPECT_EQ(h.kinds("run_ended").size(), 1u);
  // What follows the end: the writers stop, the deadlines lapse, the vehicles go quiet.
  for (const char* topic : {"rotorguard/imu", "rotorguard/detection", "rotorguard/ground_truth"}) {
    h.m.on_liveliness(topic, "rotorguard-plant", 0, 1, 0, 1);
    h.m.on_deadline(topic, 2);
  }
  h.now += 10'000'000'000;
  h.m.tick(h.now, true);
  EXPECT_EQ(h.kinds("not_alive").size(), 1u);
  EXPECT_EQ(h.kinds("deadline").size(), 1u);
  EXPECT_EQ(h.kinds("silent").size(), 0u);
  const auto q = h.m.summary()["qos"];
  EXPECT_EQ(q["not_alive"], 1);
  EXPECT_EQ(q["stalled_now"], 0);  // vehicle 2's mid-run stall ended with its flight
  EXPECT_EQ(q["after_end"]["writers_gone"], 3);
  EXPECT_EQ(q["after_end"]["deadlines"], 4);
  EXPECT_EQ(q["after_end"]["silent"], 2);
  const auto ended = h.m.summary()["ended"];
  EXPECT_EQ(ended["finished"], 1);
  EXPECT_EQ(ended["crashed"], 1);
  EXPECT_EQ(ended["run_ended"], true);
  // As the user reads it: the end said once per vehicle, the rest counted in the summary.
  EXPECT_EQ(event_line(*h.first("ended")), "vehicle 1: flight crashed at 12.500 s");
  EXPECT_EQ(event_line(*h.first("run_ended")), "run ended: all 2 vehicle(s) finished or crashed");
  const std::string text = summary_text(h.m.summary());
  EXPECT_NE(text.find("flights ended: 1 finished, 1 crashed (the run ended); after their end (not faults): "
                      "3 writer(s) gone, 4 deadline(s) lapsed, 2 vehicle(s) gone quiet"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("QoS: 1 writer(s) turned not alive, 1 alive again; 1 deadline(s) missed, 0 stream(s) still stalled"),
            std::string::npos)
      << text;
}

TEST(Monitor, AlarmsAfterALandingReactionAreCountedNotJudgedAndTheLandingIsSaid) {
  // Rotor 2 lost at 1000 ms, caught at 1100 ms; from 2000 ms the spinning
  // vehicle's alarm names rotor 3. With `reaction`, the controller says at
  // 1104 ms that it flies on three rotors and lands.
  const auto fly = [](Harness& x, const char* reaction) {
    for (std::uint64_t t = 0; t < 1000; t += 2) x.truth(5, t, 0, 0), x.detection(5, t, 1);
    for (std::uint64_t t = 1000; t < 3000; t += 2) {
      x.truth(5, t, 5, 2, 1.0);
      if (reaction && t == 1104) x.m.on_vehicle_event(5, kEventReaction, t * kMs, x.now, reaction);
      if (t < 1100) x.detection(5, t, 1);
      else if (t < 2000) x.detection(5, t, 2, 5, 2);
      else x.detection(5, t, 2, 2, 3);
    }
  };
  Harness h;
  fly(h, nullptr);
  // Without a reaction the rotor 3 alarm is misnamed (another rotor).
  EXPECT_EQ(h.kinds("misnamed").size(), 1u);

  Harness r;
  fly(r, "rotor_lost rotor 2");
  r.m.on_vehicle_event(5, 2 /* landed */, 3000 * kMs, r.now, "");
  EXPECT_EQ(r.kinds("misnamed").size(), 0u) << "judged after the vehicle began to land on three rotors";
  EXPECT_EQ(r.kinds("caught").size(), 1u);
  EXPECT_EQ(r.kinds("reaction").size(), 1u);
  EXPECT_EQ(r.kinds("landed_after_reaction").size(), 1u);
  const nlohmann::json s = r.m.summary();
  EXPECT_EQ(s["alarms_after_landing_reaction"], 1);
  EXPECT_EQ(s["landed_after_reaction"], 1);
  ASSERT_EQ(s["reactions"].size(), 1u);
  EXPECT_EQ(s["reactions"][0]["detail"], "rotor_lost rotor 2");
  EXPECT_NE(summary_text(s).find("1 vehicle(s) landed after one"), std::string::npos) << summary_text(s);

  // A re-allocation does not land: later alarms are judged as before.
  Harness a;
  fly(a, "reallocate rotor 2 effectiveness 0.50");
  EXPECT_EQ(a.kinds("misnamed").size(), 1u);
  EXPECT_EQ(a.m.summary()["alarms_after_landing_reaction"], 0);
}
