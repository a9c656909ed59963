// Detection latency and false alarms on hand-made flights: windows every 10 ms,
// hold 100 ms on every condition (hold100(): a run holds at window i if every
// window in [t_i, t_i + 100 ms], 11 windows, is correct, or the data ends
// first). The default table holds failure 30 ms
// (Holds.TheDefaultTableHoldsAFailureThirtyMsAndTheOthersLonger).
#include <gtest/gtest.h>

#include "evaluate/metrics.hpp"
#include "helpers.hpp"

namespace rotorguard::evaluate::testing {
namespace {

constexpr int kR2Failure = label_of(2, 5);      // 10
constexpr int kR1Failure = label_of(1, 5);      // 5
constexpr int kR1Destabilize = label_of(1, 3);  // 3
constexpr int kR3Failure = label_of(3, 5);      // 15

const ConditionLatency& failure(const LatencyTable& t) { return t[5 - 1]; }

EvalOptions hold100() { return EvalOptions::uniform(100); }
const ConditionLatency& destabilize(const LatencyTable& t) { return t[3 - 1]; }

TEST(Holds, ClosedIntervalAndDataEnd) {
  const std::vector<std::uint64_t> t = {0, 10, 20, 30, 40, 50};
  // ok over [0, 30], bad at 40, ok at 50 (the end): the data end before 50
  // has held for anything but 0.
  const std::vector<bool> ok = {true, true, true, true, false, true};
  EXPECT_EQ(detail::holds(t, ok, 30), (std::vector<bool>{true, false, false, false, false, false}));
  EXPECT_EQ(detail::holds(t, ok, 40), (std::vector<bool>{false, false, false, false, false, false}));
  EXPECT_EQ(detail::holds(t, ok, 0), ok);
  // The data reach 50: 20 + 30 holds; 30 + 30 needs data to 60.
  const std::vector<bool> tail = {false, false, true, true, true, true};
  EXPECT_EQ(detail::holds(t, tail, 30), (std::vector<bool>{false, false, true, false, false, false}));
  // Cut at 55 (not the end of data): 50 + 30 >= 55 does not hold, 0 + 30 < 55 does.
  EXPECT_EQ(detail::holds(t, ok, 30, 55), (std::vector<bool>{true, false, false, false, false, false}));
  // The same windows predicting one condition (1) where ok, hover elsewhere.
  std::vector<int> c(ok.size());
  for (std::size_t i = 0; i < ok.size(); ++i) c[i] = ok[i] ? 1 : 0;
  auto all = [](std::uint64_t h) { return std::array<std::uint64_t, kFaultConditions>{h, h, h, h, h}; };
  EXPECT_EQ(detail::count_alarms(t, c, all(30)), 1u);
  EXPECT_EQ(detail::count_alarms(t, c, all(30), 55), 1u);
  EXPECT_EQ(detail::count_alarms(t, c, all(40)), 0u);
}

TEST(Holds, EachWindowHoldsForTheConditionItPredicts) {
  const std::vector<std::uint64_t> t = {0, 10, 20, 30, 40, 50, 60, 70};
  // Run 1: stabilize at 0-10, then abrupt at 20-30; hover at 40; run 2: stabilize 50-70 (the end).
  const std::vector<int> c = {1, 1, 2, 2, 0, 1, 1, 1};
  // stabilize 50, abrupt 10: the abrupt window at 20 holds "not hover" over [20, 30]: one alarm in run 1;
  // run 2 needs data up to 100 and they end at 70: it never held (no live alarm either).
  EXPECT_EQ(detail::count_alarms(t, c, {50, 10, 10, 10, 10}), 1u);
  // stabilize 20: run 2 holds at 50 (data reach 70).
  EXPECT_EQ(detail::count_alarms(t, c, {20, 10, 10, 10, 10}), 2u);
  // stabilize 21: it needs 71.
  EXPECT_EQ(detail::count_alarms(t, c, {21, 10, 10, 10, 10}), 1u);
  // abrupt 20 as well: [20, 40] has hover at 40, and stabilize at 0 needs [0, 50]: run 1 raises nothing.
  EXPECT_EQ(detail::count_alarms(t, c, {50, 20, 10, 10, 10}), 0u);
  // One run is one alarm however many of its windows hold.
  EXPECT_EQ(detail::count_alarms(t, c, {0, 0, 0, 0, 0}), 2u);
  // Cut at 75 (the onset, not the end of the data): run 2 would need 50 + 20 < 75 and data to 70.
  EXPECT_EQ(detail::count_alarms(t, c, {20, 10, 10, 10, 10}, 75), 2u);
  EXPECT_EQ(detail::count_alarms(t, c, {20, 10, 10, 10, 10}, 70), 1u);
}

// An alarm raised lasts until the release's hover in a row, as the service's
// debounced ALARM: runs of fault windows 10 apart from hover count once while
// the hover between them is shorter than the release, twice once it is not.
TEST(Holds, AnAlarmLastsUntilTheReleasesHoverInARow) {
  const std::vector<std::uint64_t> t = {0, 10, 20, 30, 40, 50, 60, 70, 80, 90, 100};
  // Run 1 at 0-20, hover at 30-40 (two windows: 10 of hover in a row), run 2 at 50-70, hover 80-100.
  const std::vector<int> c = {2, 2, 2, 0, 0, 2, 2, 2, 0, 0, 0};
  const std::array<std::uint64_t, kFaultConditions> hold{10, 10, 10, 10, 10};
  EXPECT_EQ(detail::count_alarms(t, c, hold), 2u);              // release 0: the first hover window ends it
  EXPECT_EQ(detail::count_alarms(t, c, hold, detail::kNoCut, 10), 2u);  // 30..40 is 10 of hover: released
  EXPECT_EQ(detail::count_alarms(t, c, hold, detail::kNoCut, 11), 1u);  // not released: run 2 is the same alarm
  // A run that never held raised nothing, and then the hover does not matter.
  const std::vector<int> short_first = {2, 0, 0, 0, 0, 2, 2, 2, 0, 0, 0};
  EXPECT_EQ(detail::count_alarms(t, short_first, {10, 20, 10, 10, 10}, detail::kNoCut, 500), 1u);
}

// Flight 1: rotor 2 failure at 1.0 s, severity 0.8, windows 0..2000 ms.
//   < 1000 hover (correct before the onset); 1000-1040 hover;
//   1050-1070 rotor 2 failure: a 20 ms blip, does not hold;
//   1080-1190 rotor 1 failure: condition right, rotor wrong;
//   1200-1290 rotor 2 failure, 1300 hover: [1200, 1300] holds a wrong window: no;
//   1310-2000 rotor 2 failure: holds: latency 310 ms.
//   Condition only: failure from 1050 to 2000 except 1300: holds at 1050: 50 ms.
// Flight 2: rotor 1 destabilize at 0.5 s, correct only 600-650: missed both ways.
// Flight 3: rotor 3 failure at 1.0 s, severity 0.3, data ends at 1050 ms with
//   1000-1050 correct: the data end before 100 ms have held: missed (no live
//   alarm either); with no hold, latency 0.
std::vector<WindowPrediction> latency_windows() {
  std::vector<WindowPrediction> w;
  add_windows(w, 1, 0, 2000, 10, [](double t) { return t >= 1000 ? kR2Failure : 0; },
              [](double t) {
                if (t < 1045) return 0;
                if (t < 1075) return kR2Failure;
                if (t < 1195) return kR1Failure;
                if (t > 1295 && t < 1305) return 0;
                return kR2Failure;
              });
  add_windows(w, 2, 0, 1000, 10, [](double t) { return t >= 500 ? kR1Destabilize : 0; },
              [](double t) { return t >= 600 && t <= 650 ? kR1Destabilize : 0; });
  add_windows(w, 3, 0, 1050, 10, [](double t) { return t >= 1000 ? kR3Failure : 0; },
              [](double t) { return t >= 1000 ? kR3Failure : 0; });
  return w;
}

std::vector<FlightSummary> latency_flights() {
  return {fault_flight(1, kR2Failure, 1.0, 0.8, 2.0), fault_flight(2, kR1Destabilize, 0.5, 0.1, 1.0),
          fault_flight(3, kR3Failure, 1.0, 0.3, 1.05)};
}

TEST(Latency, CorrectLabelHolds) {
  const Metrics m = compute_metrics(latency_windows(), latency_flights(), hold100());
  EXPECT_EQ(m.fault_flights, 3u);
  const ConditionLatency& f = failure(m.latency);
  EXPECT_EQ(f.all.n, 2u);
  EXPECT_EQ(f.all.missed, 1u);  // flight 3: the data end within the hold
  ASSERT_EQ(f.all.latencies_ms.size(), 1u);
  EXPECT_DOUBLE_EQ(f.all.latencies_ms[0], 310.0);  // flight 1: not the blip, not the broken run
  EXPECT_DOUBLE_EQ(f.all.median_ms, 310.0);
  EXPECT_DOUBLE_EQ(f.all.p95_ms, 310.0);
  // By severity: flight 1 in [0.75, 1], flight 3 in [0.25, 0.5).
  EXPECT_EQ(f.by_severity[3].n, 1u);
  EXPECT_DOUBLE_EQ(f.by_severity[3].median_ms, 310.0);
  EXPECT_EQ(f.by_severity[1].n, 1u);
  EXPECT_EQ(f.by_severity[1].missed, 1u);
  // Severity 0.3 or more: both (0.3 is in).
  EXPECT_EQ(f.at_least_floor.n, 2u);
  EXPECT_EQ(f.at_least_floor.missed, 1u);
  EXPECT_DOUBLE_EQ(f.at_least_floor.median_ms, 310.0);
  EXPECT_TRUE(std::isnan(f.by_severity[1].median_ms));
  // With no hold flight 3 is caught at its onset.
  const Metrics m0 = compute_metrics(latency_windows(), latency_flights(), EvalOptions::uniform(0));
  const ConditionLatency& f0 = failure(m0.latency);
  ASSERT_EQ(f0.all.latencies_ms.size(), 2u);
  EXPECT_DOUBLE_EQ(f0.all.latencies_ms[0], 0.0);
  EXPECT_EQ(f.by_severity[0].n, 0u);
  EXPECT_TRUE(std::isnan(f.by_severity[0].median_ms));
}

TEST(Latency, ShortBlipIsMissed) {
  const Metrics m = compute_metrics(latency_windows(), latency_flights(), hold100());
  for (const LatencyTable* t : {&m.latency, &m.detection_latency}) {
    const ConditionLatency& d = destabilize(*t);
    EXPECT_EQ(d.all.n, 1u);
    EXPECT_EQ(d.all.missed, 1u);
    EXPECT_TRUE(std::isnan(d.all.median_ms));
    EXPECT_TRUE(std::isnan(d.all.p95_ms));
    EXPECT_EQ(d.by_severity[0].missed, 1u);
  }
  // With no hold the first correct window counts: 600 - 500 ms.
  const Metrics m0 = compute_metrics(latency_windows(), latency_flights(), EvalOptions::uniform(0));
  EXPECT_DOUBLE_EQ(destabilize(m0.latency).all.median_ms, 100.0);
  EXPECT_DOUBLE_EQ(failure(m0.latency).all.latencies_ms[1], 50.0);
}

TEST(Latency, DetectionIgnoresRotor) {
  const Metrics m = compute_metrics(latency_windows(), latency_flights(), hold100());
  const ConditionLatency& f = failure(m.detection_latency);
  ASSERT_EQ(f.all.latencies_ms.size(), 1u);
  EXPECT_DOUBLE_EQ(f.all.latencies_ms[0], 50.0);
  EXPECT_DOUBLE_EQ(f.all.p95_ms, 50.0);
}

TEST(Latency, FlightWithoutWindowsOrCorrectWindowIsMissed) {
  std::vector<WindowPrediction> w;
  add_windows(w, 5, 0, 3000, 10, [](double t) { return t >= 1000 ? kR2Failure : 0; }, [](double) { return 0; });
  const Metrics m =
      compute_metrics(w, {fault_flight(5, kR2Failure, 1.0, 0.5, 3.0), fault_flight(6, kR2Failure, 1.0, 0.5, 2.0)}, hold100());
  EXPECT_EQ(failure(m.latency).all.n, 2u);
  EXPECT_EQ(failure(m.latency).all.missed, 2u);
  EXPECT_EQ(failure(m.latency).by_severity[2].missed, 2u);
}

TEST(Latency, UnsortedWindowsAreOrderedPerFlight) {
  std::vector<WindowPrediction> w = latency_windows();
  std::reverse(w.begin(), w.end());
  const Metrics m = compute_metrics(w, latency_flights(), hold100());
  EXPECT_DOUBLE_EQ(failure(m.latency).all.latencies_ms[0], 310.0);
}

// Nominal flights, hold 100 ms:
//  10 (W20 0, 1 h): a 10-window run 500-590 (spans 90 ms: hover at 600 is within
//     the hold): no alarm; 1000-1100 (11 windows): alarm; 2000-2500 with two labels:
//     one alarm; 2850-3000 runs to the end of the data, which last its hold: alarm.
//     3 alarms with a release of 0, 2 with 500 ms. (A run the data cut short is none:
//     Holds.ClosedIntervalAndDataEnd.)
//  11 (W20 5 m/s, light, 0.5 h): one run 100-400: 1 alarm.
//  12 (W20 7.7, moderate, 0.5 h): none.  13 (W20 20, severe, 0.25 h): none.
std::vector<WindowPrediction> nominal_windows() {
  std::vector<WindowPrediction> w;
  add_windows(w, 10, 0, 3000, 10, [](double) { return 0; },
              [](double t) {
                if (t > 495 && t < 595) return kR1Failure;
                if (t > 995 && t < 1105) return kR1Failure;
                if (t > 1995 && t < 2205) return kR1Destabilize;
                if (t > 2205 && t < 2505) return kR2Failure;
                if (t > 2845) return kR3Failure;
                return 0;
              });
  add_windows(w, 11, 0, 1000, 10, [](double) { return 0; },
              [](double t) { return t > 95 && t < 405 ? kR2Failure : 0; });
  add_windows(w, 12, 0, 1000, 10, [](double) { return 0; }, [](double) { return 0; });
  add_windows(w, 13, 0, 1000, 10, [](double) { return 0; }, [](double) { return 0; });
  return w;
}

std::vector<FlightSummary> nominal_flights() {
  return {nominal_flight(10, 3600, 0), nominal_flight(11, 1800, 5), nominal_flight(12, 1800, 7.7),
          nominal_flight(13, 900, 20)};
}

TEST(FalseAlarms, DebouncedRunsPerHour) {
  EvalOptions at_first_hover = hold100();
  at_first_hover.release_ms = 0;  // each run its own alarm
  const Metrics m = compute_metrics(nominal_windows(), nominal_flights(), at_first_hover);
  const FalseAlarms& fa = m.false_alarms;
  EXPECT_EQ(m.nominal_flights, 4u);
  EXPECT_EQ(fa.overall.alarms, 4u);
  EXPECT_DOUBLE_EQ(fa.overall.hours, 2.25);
  EXPECT_DOUBLE_EQ(fa.overall.per_hour(), 4 / 2.25);
  EXPECT_EQ(fa.by_turbulence[kTurbulenceNone].alarms, 3u);
  EXPECT_DOUBLE_EQ(fa.by_turbulence[kTurbulenceNone].per_hour(), 3.0);
  EXPECT_EQ(fa.by_turbulence[kTurbulenceLight].alarms, 1u);
  EXPECT_DOUBLE_EQ(fa.by_turbulence[kTurbulenceLight].per_hour(), 2.0);
  EXPECT_EQ(fa.by_turbulence[kTurbulenceModerate].flights, 1u);
  EXPECT_DOUBLE_EQ(fa.by_turbulence[kTurbulenceModerate].per_hour(), 0.0);
  EXPECT_DOUBLE_EQ(fa.by_turbulence[kTurbulenceSevere].hours, 0.25);
  EXPECT_DOUBLE_EQ(fa.by_turbulence[kTurbulenceSevere].per_hour(), 0.0);
  EXPECT_EQ(fa.pre_onset.flights, 0u);
  EXPECT_TRUE(std::isnan(fa.pre_onset.per_hour()));
  // The default release (500 ms, the service's): flight 10's run from 2850
  // comes 340 ms after the alarm of 2000-2500 ended in hover, so it is that
  // alarm still; 1000-1100 and 2000 are 900 ms apart: two alarms.
  const Metrics released = compute_metrics(nominal_windows(), nominal_flights(), hold100());
  EXPECT_EQ(released.false_alarms.overall.alarms, 3u);
  EXPECT_EQ(released.false_alarms.by_turbulence[kTurbulenceNone].alarms, 2u);
}

TEST(FalseAlarms, BlipShorterThanHoldIsNone) {
  std::vector<WindowPrediction> w;
  // 1000-1090: 10 windows; the hover window at 1100 is within 100 ms of 1000.
  add_windows(w, 20, 0, 2000, 10, [](double) { return 0; },
              [](double t) { return t > 995 && t < 1095 ? kR2Failure : 0; });
  Metrics m = compute_metrics(w, {nominal_flight(20, 7200, 10)}, hold100());
  EXPECT_EQ(m.false_alarms.overall.alarms, 0u);
  EXPECT_DOUBLE_EQ(m.false_alarms.by_turbulence[kTurbulenceModerate].per_hour(), 0.0);
  // One window longer (1000-1100): it holds.
  w.clear();
  add_windows(w, 20, 0, 2000, 10, [](double) { return 0; },
              [](double t) { return t > 995 && t < 1105 ? kR2Failure : 0; });
  m = compute_metrics(w, {nominal_flight(20, 7200, 10)}, hold100());
  EXPECT_EQ(m.false_alarms.overall.alarms, 1u);
  EXPECT_DOUBLE_EQ(m.false_alarms.by_turbulence[kTurbulenceModerate].per_hour(), 0.5);
}

// Fault flight, onset 2.0 s, flown 10 s: a held run 1000-1150 before the onset is
// an alarm; 1950-2100 starts too close to the onset to hold before it: not one.
TEST(FalseAlarms, PreOnsetPartOfFaultFlights) {
  std::vector<WindowPrediction> w;
  add_windows(w, 30, 0, 3000, 10, [](double t) { return t >= 2000 ? kR2Failure : 0; },
              [](double t) { return (t > 995 && t < 1155) || t > 1945 ? kR2Failure : 0; });
  const Metrics m = compute_metrics(w, {fault_flight(30, kR2Failure, 2.0, 0.5, 10.0)}, hold100());
  EXPECT_EQ(m.false_alarms.pre_onset.alarms, 1u);
  EXPECT_EQ(m.false_alarms.pre_onset.flights, 1u);
  EXPECT_DOUBLE_EQ(m.false_alarms.pre_onset.hours, 2.0 / 3600);
  EXPECT_EQ(m.false_alarms.overall.alarms, 0u);  // nominal flights only
  // The run from 1950 continues past the onset: detected at the onset, 0 ms.
  EXPECT_DOUBLE_EQ(failure(m.latency).all.median_ms, 0.0);
}

// A rotor 4 stabilize at 1.0 s, predicted right over 1100-1590 ms, hover at
// 1600, right again from 1610 to the end (4000 ms): the 100 ms hold detects it
// at 1100 ms, stabilize's 2000 ms at 1610.
TEST(Latency, TheHoldIsTheFlightsConditions) {
  constexpr int kR4Stabilize = label_of(4, 1);
  std::vector<WindowPrediction> w;
  add_windows(w, 1, 0, 4000, 10, [](double t) { return t >= 1000 ? kR4Stabilize : 0; },
              [](double t) { return t >= 1100 && (t < 1595 || t > 1605) ? kR4Stabilize : 0; });
  const std::vector<FlightSummary> f = {fault_flight(1, kR4Stabilize, 1.0, 0.3, 4.0)};
  EXPECT_DOUBLE_EQ(compute_metrics(w, f, EvalOptions::uniform(100)).latency[0].all.median_ms, 100.0);
  EXPECT_DOUBLE_EQ(compute_metrics(w, f, {}).latency[0].all.median_ms, 610.0);
  EvalOptions bad;
  bad.hold_ms[3] = -1;
  EXPECT_THROW(compute_metrics(w, f, bad), std::invalid_argument);
}

// A fault flight that crashed at 0.8 s, before its onset at 1.0 s: not missed,
// in no latency figure, counted apart; its windows still count as pre-onset.
TEST(Latency, AFlightThatEndedBeforeItsOnsetIsNotAMissedFault) {
  std::vector<WindowPrediction> w = latency_windows();
  add_windows(w, 4, 0, 800, 10, [](double) { return 0; }, [](double t) { return t >= 300 ? kR3Failure : 0; });
  std::vector<FlightSummary> f = latency_flights();
  f.push_back(fault_flight(4, kR3Failure, 1.0, 1.0, 0.8));
  const Metrics with = compute_metrics(w, f, hold100());
  const Metrics without = compute_metrics(latency_windows(), latency_flights(), hold100());
  EXPECT_EQ(with.fault_flights, 4u);
  EXPECT_EQ(with.ended_before_onset, 1u);
  EXPECT_EQ(failure(with.latency).all.n, failure(without.latency).all.n);
  EXPECT_EQ(failure(with.latency).all.missed, failure(without.latency).all.missed);
  EXPECT_EQ(with.false_alarms.pre_onset.alarms, without.false_alarms.pre_onset.alarms + 1);
}

// The arm gate: the same predictions, on a flight that took off at 500 ms
// (settle 1000 ms, armed from 1500 ms) and landed at 5000 ms. Held runs
// at 200-400 (on the ground) and 1200-1400 (the take-off) are no alarms
// with --arm in-air; 3000-3200 is one; 5200-5400, after the landing, is
// not. A fault whose onset (1.3 s) falls before the arming is detected at
// its first held window once armed. The class figures are the same.
TEST(ArmGate, OnTheGroundAndInTheTakeoffNoWindowCounts) {
  std::vector<WindowPrediction> w;
  const auto run = [](double t) {
    return (t >= 200 && t <= 400) || (t >= 1200 && t <= 1400) || (t >= 3000 && t <= 3200) || (t >= 5200 && t <= 5400);
  };
  add_windows(w, 40, 0, 6000, 10, [](double) { return 0; }, [&](double t) { return run(t) ? kR2Failure : 0; });
  add_windows(w, 41, 0, 6000, 10, [](double t) { return t >= 1300 ? kR2Failure : 0; },
              [](double t) { return t >= 1300 ? kR2Failure : 0; });
  FlightSummary nominal = nominal_flight(40, 6.0, 0), fault = fault_flight(41, kR2Failure, 1.3, 1.0, 6.0);
  for (FlightSummary* f : {&nominal, &fault}) f->phases = {{0, false}, {500'000'000, true}, {5'000'000'000, false}};
  EvalOptions o;
  o.arm_after_takeoff_ms = 1000;
  const Metrics gated = compute_metrics(w, {nominal, fault}, o);
  EXPECT_EQ(gated.false_alarms.overall.alarms, 1u);
  EXPECT_EQ(gated.false_alarms.pre_onset.alarms, 0u);
  EXPECT_DOUBLE_EQ(failure(gated.latency).all.median_ms, 200.0);  // 1500 ms, the first armed window, minus 1300
  // Flight 40: 0-1490 and 5000-6000; flight 41: the same.
  EXPECT_EQ(gated.grounded_windows, 2u * (150 + 101));
  o.arm_in_air_only = false;
  const Metrics always = compute_metrics(w, {nominal, fault}, o);
  EXPECT_EQ(always.false_alarms.overall.alarms, 4u);
  EXPECT_EQ(always.false_alarms.pre_onset.alarms, 0u);
  EXPECT_DOUBLE_EQ(failure(always.latency).all.median_ms, 0.0);
  EXPECT_EQ(always.grounded_windows, 0u);
  EXPECT_EQ(always.labels.accuracy, gated.labels.accuracy);
  // No phase reports: armed throughout, as --arm always.
  nominal.phases.clear();
  EXPECT_EQ(compute_metrics(w, {nominal}, EvalOptions{}).false_alarms.overall.alarms, 4u);
}

// The default table: a 40 ms run of failure (5 windows, 1000-1040) holds its
// 30 ms and is an alarm, the same run of abrupt (100 ms) is none; failure
// from 1000 on is detected at 1000 whatever the hold.
TEST(Holds, TheDefaultTableHoldsAFailureThirtyMsAndTheOthersLonger) {
  EXPECT_DOUBLE_EQ(labels::kDefaultHoldMs[4], 30.0);
  EXPECT_DOUBLE_EQ(labels::kDefaultHoldMs[1], 100.0);
  const auto run_of = [](int label) {
    std::vector<WindowPrediction> w;
    add_windows(w, 50, 0, 3000, 10, [](double) { return 0; },
                [label](double t) { return t > 995 && t < 1045 ? label : 0; });
    return w;
  };
  const std::vector<FlightSummary> nominal = {nominal_flight(50, 3600, 0)};
  EXPECT_EQ(compute_metrics(run_of(kR2Failure), nominal, {}).false_alarms.overall.alarms, 1u);
  EXPECT_EQ(compute_metrics(run_of(label_of(2, 2)), nominal, {}).false_alarms.overall.alarms, 0u);
  EXPECT_EQ(compute_metrics(run_of(kR2Failure), nominal, hold100()).false_alarms.overall.alarms, 0u);
}

// The false-alarm rate's exact 95% Poisson interval: the chi-square table's
// values (chi2(0.975; 2) / 2 = 3.689, chi2(0.025; 18) / 2 = 4.115,
// chi2(0.975; 20) / 2 = 17.085).
TEST(FalseAlarms, ThePoissonIntervalOfTheRate) {
  AlarmRate none{0, 10, 10.0};
  EXPECT_DOUBLE_EQ(none.per_hour_low(), 0.0);
  EXPECT_NEAR(none.per_hour_high(), 0.3689, 1e-4);
  AlarmRate nine{9, 60, 1.0};
  EXPECT_NEAR(nine.per_hour_low(), 4.1154, 1e-3);
  EXPECT_NEAR(nine.per_hour_high(), 17.0848, 1e-3);
  AlarmRate empty;
  EXPECT_TRUE(std::isnan(empty.per_hour_low()));
}

}  // namespace
}  // namespace rotorguard::evaluate::testing
