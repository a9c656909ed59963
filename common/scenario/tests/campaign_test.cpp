#include "scenario/campaign.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>

#include "util/app.hpp"

namespace fi = rotorguard::scenario;
using rotorguard::dynamics::FaultCondition;

namespace {

std::string write_spec(const std::string& name, const std::string& text) {
  const auto p = std::filesystem::temp_directory_path() / ("rotorguard_campaign_" + name + ".yaml");
  std::ofstream(p) << text;
  return p.string();
}

std::string error_of(const std::string& path) {
  try {
    fi::load_campaign(path);
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(Campaign, DefaultPresetHasEveryFaultLabelFortyTimesAndEightyNominalFlights) {
  const auto spec = fi::load_campaign(rotorguard::util::resolve_shipped("config/campaigns/default.yaml"));
  const auto flights = fi::draw_campaign(spec, 1);
  ASSERT_EQ(flights.size(), 880u);
  std::map<std::string, int> by_label;
  for (const auto& f : flights) ++by_label[f.label()];
  EXPECT_EQ(by_label.size(), 21u);
  for (const auto& [label, n] : by_label) EXPECT_EQ(n, label == "hover" ? 80 : 40) << label;
  // Half the nominal flights on Table 2's gains, some 15% of the others.
  int hover_switched = 0;
  for (const auto& f : flights) hover_switched += f.condition == FaultCondition::kHover && f.gains;
  EXPECT_GE(hover_switched, 30);
  EXPECT_LE(hover_switched, 50);
  // Nominal flights in strong turbulence are part of it.
  int strong = 0;
  for (const auto& f : flights) strong += f.condition == FaultCondition::kHover && f.wind.turbulence_w20 >= 12.0;
  EXPECT_GE(strong, 5);
  // The gain switch keeps its own clock: on some flights Table 2's gains fly
  // before any fault, so that a model learns them as nominal flight.
  int before_fault = 0, switched = 0;
  for (const auto& f : flights) {
    if (!f.gains) continue;
    ++switched;
    EXPECT_GE(f.gains->at_s, 5.0);
    EXPECT_LE(f.gains->at_s, 55.0);
    before_fault += !f.fault || f.gains->at_s < f.fault->onset_s;
  }
  EXPECT_GT(switched, 0);
  EXPECT_GE(before_fault, switched / 4) << switched << " switches";
}

TEST(Campaign, PaperPresetIsTheSixConditionsOfOneHundredFlights) {
  const auto spec = fi::load_campaign(rotorguard::util::resolve_shipped("config/campaigns/paper.yaml"));
  const auto flights = fi::draw_campaign(spec, 3);
  ASSERT_EQ(flights.size(), 100u);
  std::map<FaultCondition, int> by_condition;
  int switched = 0;
  for (const auto& f : flights) {
    ++by_condition[f.condition];
    switched += f.gains.has_value();
    EXPECT_DOUBLE_EQ(f.start.z(), -25.0);
    EXPECT_LE(f.wind.speed, 6.0);
    if (f.fault) {
      EXPECT_GE(f.fault->onset_s, 10.0);
      EXPECT_LE(f.fault->onset_s, 40.0);
      if (f.gains) {
        EXPECT_DOUBLE_EQ(f.gains->at_s, f.fault->onset_s);  // the paper's switch at onset
      }
    }
  }
  ASSERT_EQ(by_condition.size(), 6u);
  for (const auto& [c, n] : by_condition) {
    EXPECT_GE(n, 16);
    EXPECT_LE(n, 17);
  }
  EXPECT_GT(switched, 30);
  EXPECT_LT(switched, 70);
  EXPECT_EQ(flights[0].gains ? flights[0].gains->name : "paper_table2", "paper_table2");
}

TEST(Campaign, SameSeedSameFlightsOtherSeedOthers) {
  const auto spec = fi::load_campaign(rotorguard::util::resolve_shipped("config/campaigns/default.yaml"));
  const auto a = fi::draw_campaign(spec, 7), b = fi::draw_campaign(spec, 7), c = fi::draw_campaign(spec, 8);
  ASSERT_EQ(a.size(), b.size());
  int same_as_other = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].seed, b[i].seed);
    EXPECT_EQ(a[i].label(), b[i].label());
    EXPECT_EQ(a[i].wind.speed, b[i].wind.speed);
    EXPECT_EQ(a[i].payload_kg, b[i].payload_kg);
    EXPECT_EQ(a[i].fault.has_value(), b[i].fault.has_value());
    if (a[i].fault) {
      EXPECT_EQ(a[i].fault->onset_s, b[i].fault->onset_s);
    }
    same_as_other += a[i].label() == c[i].label() && a[i].wind.speed == c[i].wind.speed;
  }
  EXPECT_LT(same_as_other, 10);
}

TEST(Campaign, ScenarioHoldsEveryFaultGainSwitchAndWindChange) {
  const auto spec = fi::load_campaign(rotorguard::util::resolve_shipped("config/campaigns/default.yaml"));
  const auto flights = fi::draw_campaign(spec, 2);
  const fi::Scenario s = fi::scenario_of(flights, spec.name, 2);
  std::size_t faults = 0, gains = 0, winds = 0;
  for (const auto& f : flights) {
    faults += f.fault.has_value();
    gains += f.gains.has_value();
    winds += f.wind_change.has_value();
  }
  EXPECT_EQ(s.events.size(), faults);
  EXPECT_EQ(faults, 800u);  // every flight but the 40 hover ones
  EXPECT_EQ(s.gains.size(), gains);
  EXPECT_EQ(s.winds.size(), winds);
  EXPECT_GT(winds, 40u);
  EXPECT_EQ(s.name, "default");
  EXPECT_EQ(s.seed, 2u);
}

TEST(Campaign, BadSpecsAreRefusedWithFileLineAndKey) {
  const std::string reversed = write_spec("reversed", "flights: 4\nfault:\n  onset: [30, 10]\n");
  EXPECT_EQ(error_of(reversed), reversed + ":3: fault.onset: range [lo, hi] has lo > hi");
  const std::string nofile = write_spec("nofile", "flights: 4\ngain_switch: {probability: 0.5}\n");
  EXPECT_EQ(error_of(nofile), nofile + ":2: gain_switch.file: a gain switch probability > 0 needs a gains file");
  const std::string rotor = write_spec("rotor", "flights: 4\nrotors: [1, 5]\n");
  EXPECT_NE(error_of(rotor).find(rotor + ":2: rotors[1]:"), std::string::npos) << error_of(rotor);
  const std::string severity = write_spec("severity", "flights: 4\nfault:\n  severity:\n    abrupt: [-0.1, 0.5]\n");
  EXPECT_NE(error_of(severity).find(severity + ":4: fault.severity.abrupt"), std::string::npos) << error_of(severity);
  const std::string weights = write_spec("weights", "flights: 4\nlabels: {hover: 0, stabilize: 0, abrupt: 0, "
                                                    "destabilize: 0, loss_signal: 0, failure: 0}\n");
  EXPECT_NE(error_of(weights).find(":2: labels: every weight is 0"), std::string::npos) << error_of(weights);
  for (const auto& p : {reversed, nofile, rotor, severity, weights}) std::filesystem::remove(p);
}

TEST(Campaign, GainSwitchShareOfHoverAppliesToNominalFlightsOnly) {
  const std::string gains = rotorguard::util::resolve_shipped("config/gains/paper_table2.yaml");
  const std::string path = write_spec("gain_share", "flights: 2000\nlabels: {hover: 1, stabilize: 0, abrupt: 1, destabilize: 0, loss_signal: 0, failure: 0}\nrotors: [1]\n"
                                                    "gain_switch: {probability: 0.1, share_of_hover: 0.8, file: " +
                                                        gains + ", at: [5, 55]}\n");
  const auto flights = fi::draw_campaign(fi::load_campaign(path), 1);
  int hover = 0, hover_switched = 0, faulty = 0, faulty_switched = 0;
  for (const auto& f : flights) {
    const bool nominal = f.condition == FaultCondition::kHover;
    (nominal ? hover : faulty)++;
    if (f.gains) (nominal ? hover_switched : faulty_switched)++;
  }
  ASSERT_EQ(hover, 1000);
  ASSERT_EQ(faulty, 1000);
  EXPECT_NEAR(hover_switched / 1000.0, 0.8, 0.05);
  EXPECT_NEAR(faulty_switched / 1000.0, 0.1, 0.03);
  // Without it, nominal flights switch as often as the others.
  const std::string same = write_spec("gain_same", "flights: 2000\nlabels: {hover: 1, stabilize: 0, abrupt: 1, destabilize: 0, loss_signal: 0, failure: 0}\nrotors: [1]\n"
                                                   "gain_switch: {probability: 0.3, file: " + gains + "}\n");
  hover_switched = 0;
  for (const auto& f : fi::draw_campaign(fi::load_campaign(same), 1))
    hover_switched += f.condition == FaultCondition::kHover && f.gains;
  EXPECT_NEAR(hover_switched / 1000.0, 0.3, 0.05);
}

// The family preset: the default campaign's flights (labels, faults, winds,
// missions: the same draws), each with its own vehicle; the fault forces and
// the payload to the vehicle's size.
TEST(Campaign, TheFamilyPresetIsTheDefaultCampaignOnDrawnVehicles) {
  const auto base = fi::load_campaign(rotorguard::util::resolve_shipped("config/campaigns/default.yaml"));
  const auto fam = fi::load_campaign(rotorguard::util::resolve_shipped("config/campaigns/family.yaml"));
  ASSERT_TRUE(fam.family.has_value());
  EXPECT_FALSE(base.family.has_value());
  const auto a = fi::draw_campaign(base, 3), b = fi::draw_campaign(fam, 3);
  ASSERT_EQ(a.size(), b.size());
  double lightest = 1e9, heaviest = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].label(), b[i].label());
    EXPECT_EQ(a[i].wind.speed, b[i].wind.speed);
    EXPECT_FALSE(a[i].vehicle.has_value());
    ASSERT_TRUE(b[i].vehicle.has_value());
    const auto& v = b[i].vehicle->params;
    EXPECT_EQ(v.mass, rotorguard::dynamics::draw_vehicle(*fam.family, 3, b[i].vehicle_id).params.mass);
    EXPECT_DOUBLE_EQ(b[i].payload_kg, a[i].payload_kg * v.mass / 1.5);
    if (a[i].fault) {
      EXPECT_EQ(a[i].fault->severity, b[i].fault->severity);
      EXPECT_DOUBLE_EQ(b[i].fault->vibration_force,
                       a[i].fault->vibration_force * v.hover_thrust_per_rotor() / fam.family->base.hover_thrust_per_rotor());
    }
    lightest = std::min(lightest, v.mass), heaviest = std::max(heaviest, v.mass);
  }
  EXPECT_LT(lightest, 0.55);
  EXPECT_GT(heaviest, 2.95);
}

// rotorguard-campaign --vehicle: the family preset's flights (the same labels,
// faults, winds for a seed) on one vehicle file, no family draw, the fault
// forces and payloads scaled to it from the family's base; the default
// preset's scale from its own vehicle.
TEST(Campaign, FlyVehicleFliesThePresetsFlightsOnOneVehicleScaled) {
  std::string iris;
  {
    std::ifstream in(rotorguard::util::resolve_shipped("config/vehicles/iris.yaml"));
    iris.assign(std::istreambuf_iterator<char>(in), {});
  }
  const std::string heavy = write_spec("heavy_vehicle", std::string(iris).replace(iris.find("mass: 1.5"), 9, "mass: 2.4"));
  for (const char* preset : {"config/campaigns/family.yaml", "config/campaigns/default.yaml"}) {
    const auto spec = fi::load_campaign(rotorguard::util::resolve_shipped(preset));
    auto on = spec;
    fi::fly_vehicle(on, heavy);
    EXPECT_FALSE(on.family.has_value()) << preset;
    EXPECT_EQ(on.vehicle_path, heavy);
    const auto base = fi::load_campaign(rotorguard::util::resolve_shipped("config/campaigns/default.yaml"));
    const auto a = fi::draw_campaign(base, 5), b = fi::draw_campaign(on, 5);
    ASSERT_EQ(a.size(), b.size());
    std::size_t faults = 0;
    for (std::size_t i = 0; i < a.size(); ++i) {
      EXPECT_EQ(a[i].label(), b[i].label());
      EXPECT_FALSE(b[i].vehicle.has_value()) << "every flight on the one file";
      EXPECT_DOUBLE_EQ(b[i].payload_kg, a[i].payload_kg * 2.4 / 1.5);
      if (!a[i].fault) continue;
      ++faults;
      EXPECT_EQ(a[i].fault->onset_s, b[i].fault->onset_s);
      EXPECT_DOUBLE_EQ(b[i].fault->vibration_force, a[i].fault->vibration_force * 2.4 / 1.5);
    }
    EXPECT_GT(faults, 700u);
  }
  try {
    auto spec = fi::load_campaign(rotorguard::util::resolve_shipped("config/campaigns/default.yaml"));
    fi::fly_vehicle(spec, "/nonexistent/vehicle.yaml");
    ADD_FAILURE() << "flew a vehicle file that does not exist";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/vehicle.yaml"), std::string::npos) << e.what();
  }
}

// Two faults in one flight: the second on another rotor, drawn from its own
// stream (the first faults, winds and missions stay the spec's without it),
// together with the first or after it by the gap; the scenario plays both.
TEST(Campaign, SecondFaultsComeOnAnotherRotorTogetherOrInSequence) {
  const std::string one = write_spec("second_off", "flights: 400\nlabels: {hover: 1}\n");
  const std::string two = write_spec("second_on", "flights: 400\nlabels: {hover: 1}\nfault:\n  second:\n"
                                                  "    probability: 0.5\n    together: 0.4\n    gap: [3, 6]\n"
                                                  "    conditions: {stabilize: 0, abrupt: 1, destabilize: 0, loss_signal: 0, failure: 1}\n");
  const auto a = fi::draw_campaign(fi::load_campaign(one), 7), b = fi::draw_campaign(fi::load_campaign(two), 7);
  ASSERT_EQ(a.size(), b.size());
  int doubles = 0, together = 0, faulty = 0;
  std::map<FaultCondition, int> seconds;
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].label(), b[i].label());
    EXPECT_EQ(a[i].wind.speed, b[i].wind.speed);
    EXPECT_FALSE(a[i].second_fault.has_value());
    if (!b[i].fault) {
      EXPECT_FALSE(b[i].second_fault.has_value());
      continue;
    }
    ++faulty;
    EXPECT_EQ(a[i].fault->severity, b[i].fault->severity);
    EXPECT_EQ(a[i].fault->onset_s, b[i].fault->onset_s);
    if (!b[i].second_fault) continue;
    ++doubles;
    const auto& s = *b[i].second_fault;
    EXPECT_NE(s.rotor, b[i].fault->rotor);
    ++seconds[s.condition];
    const double gap = s.onset_s - b[i].fault->onset_s;
    if (gap == 0) {
      ++together;
    } else {
      EXPECT_GE(gap, 3.0);
      EXPECT_LE(gap, 6.0);
    }
  }
  EXPECT_NEAR(doubles / double(faulty), 0.5, 0.08);
  EXPECT_NEAR(together / double(doubles), 0.4, 0.12);
  EXPECT_EQ(seconds[FaultCondition::kAbrupt] + seconds[FaultCondition::kFailure], doubles);
  EXPECT_GT(seconds[FaultCondition::kAbrupt], doubles / 4);
  EXPECT_GT(seconds[FaultCondition::kFailure], doubles / 4);
  // The same seed draws the same second faults; the scenario has both faults.
  const auto again = fi::draw_campaign(fi::load_campaign(two), 7);
  std::size_t events = 0;
  for (std::size_t i = 0; i < b.size(); ++i) {
    ASSERT_EQ(again[i].second_fault.has_value(), b[i].second_fault.has_value());
    if (b[i].second_fault) {
      EXPECT_EQ(again[i].second_fault->severity, b[i].second_fault->severity);
    }
    events += b[i].fault.has_value() + b[i].second_fault.has_value();
  }
  EXPECT_EQ(fi::scenario_of(b, "two", 7).events.size(), events);
  const std::string single = write_spec("second_single", "flights: 4\nrotors: [2]\nfault:\n  second: {probability: 0.3}\n");
  EXPECT_NE(error_of(single).find(single + ":4: fault.second.probability: a second fault needs another rotor"),
            std::string::npos)
      << error_of(single);
  for (const auto& p : {one, two, single}) std::filesystem::remove(p);
}

// The family presets for two faults and for false alarms: the family's draws,
// a second fault in about half the fault flights, or no fault at all.
TEST(Campaign, TheFamilyDoubleAndNominalPresetsDrawWhatTheySay) {
  const auto dbl = fi::load_campaign(rotorguard::util::resolve_shipped("config/campaigns/family-double.yaml"));
  const auto nom = fi::load_campaign(rotorguard::util::resolve_shipped("config/campaigns/family-nominal.yaml"));
  ASSERT_TRUE(dbl.family && nom.family);
  int doubles = 0, faulty = 0;
  for (const auto& f : fi::draw_campaign(dbl, 1)) {
    faulty += f.fault.has_value();
    doubles += f.second_fault.has_value();
  }
  EXPECT_EQ(faulty, 800);
  EXPECT_NEAR(doubles / 800.0, 0.5, 0.06);
  const auto nominal = fi::draw_campaign(nom, 2);
  EXPECT_EQ(nominal.size(), 600u);
  for (const auto& f : nominal) {
    EXPECT_FALSE(f.fault.has_value());
    ASSERT_TRUE(f.vehicle.has_value());
  }
}
