// config::Fields: one declaration per key validates, documents, loads and
// defaults (from the struct's own initialisers).
#include <gtest/gtest.h>

#include <array>

#include "config/fields.hpp"

namespace rotorguard::config {
namespace {

enum class Mode { kSlow, kFast };

struct Pid {
  double p = 1.5, i = 0.25;
};

struct Settings {
  std::string name = "default";
  double rate_hz = 250.0;
  int retries = 3;
  bool verbose = false;
  Mode mode = Mode::kFast;
  Pid pid;
  std::array<double, 3> offset{1.0, 2.0, 3.0};
};

Fields<Settings> fields() {
  Fields<Settings> f("test settings");
  f.bind("name", Schema::String("its name"), &Settings::name);
  f.bind("rate", Schema::Number("Hz", 1, 1000, "the rate"), &Settings::rate_hz);
  f.bind("retries", Schema::Integer(0, 10, "tries again"), &Settings::retries);
  f.bind("verbose", Schema::Bool("says more"), &Settings::verbose);
  f.choice<Mode>("mode", {{"slow", Mode::kSlow}, {"fast", Mode::kFast}}, "how fast", &Settings::mode);
  f.section("pid", "a PI loop");
  f.bind<double>("pid.p", Schema::Number("1", 0, 10, "proportional"), [](Settings& s) -> double& { return s.pid.p; });
  f.bind<double>("pid.i", Schema::Number("1", 0, 10, "integral"), [](Settings& s) -> double& { return s.pid.i; });
  f.bind("offset", Schema::Vector(3, "m", -10, 10, "where"), &Settings::offset);
  f.declare("extra", Schema::Any("read by the caller"));
  f.require("must", Schema::Integer(0, 9, "always given"));
  return f;
}

Settings load_text(const std::string& text) {
  const Fields<Settings> f = fields();
  return f.load(validate(YAML::Load(text), f.schema(), "settings.yaml"));
}

TEST(Fields, AnAbsentKeyTakesTheStructsDefault) {
  const Settings s = load_text("must: 1\n");
  const Settings d;
  EXPECT_EQ(s.name, d.name);
  EXPECT_EQ(s.rate_hz, d.rate_hz);
  EXPECT_EQ(s.retries, d.retries);
  EXPECT_EQ(s.verbose, d.verbose);
  EXPECT_EQ(s.mode, d.mode);
  EXPECT_EQ(s.pid.p, d.pid.p);
  EXPECT_EQ(s.offset, d.offset);
  // ... and the schema documents the same defaults.
  const std::string doc = fields().schema().describe();
  EXPECT_NE(doc.find("250"), std::string::npos) << doc;
  EXPECT_NE(doc.find("fast"), std::string::npos) << doc;
  EXPECT_NE(doc.find("1.5"), std::string::npos) << doc;
}

TEST(Fields, AGivenKeyLoadsIntoItsField) {
  const Settings s =
      load_text("name: x\nrate: 50\nretries: 0\nverbose: true\nmode: slow\npid: {i: 2}\noffset: [0, -1, 9]\nmust: 2\n"
                "extra: {anything: [1, 2]}\n");
  EXPECT_EQ(s.name, "x");
  EXPECT_EQ(s.rate_hz, 50.0);
  EXPECT_EQ(s.retries, 0);
  EXPECT_TRUE(s.verbose);
  EXPECT_EQ(s.mode, Mode::kSlow);
  EXPECT_EQ(s.pid.p, 1.5) << "a section's absent key keeps its default";
  EXPECT_EQ(s.pid.i, 2.0);
  EXPECT_EQ(s.offset, (std::array<double, 3>{0, -1, 9}));
}

TEST(Fields, TheOneDeclarationAlsoValidates) {
  const auto error = [](const std::string& text) {
    try {
      load_text(text);
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(error("rate: 5000\nmust: 1\n").find("settings.yaml:1: rate"), std::string::npos) << error("rate: 5000\nmust: 1\n");
  EXPECT_NE(error("mode: medium\nmust: 1\n").find("mode"), std::string::npos);
  EXPECT_NE(error("pid: {d: 1}\nmust: 1\n").find("pid.d"), std::string::npos) << "an unknown key";
  EXPECT_NE(error("name: x\n").find("must"), std::string::npos) << "a required key missing";
}

struct Band {
  double lo = 1, hi = 2;
};
struct WithBand {
  Band band;
};

}  // namespace

template <>
struct Codec<Band> {
  static YAML::Node to(const Band& b) { return Schema::range_default(b.lo, b.hi); }
  static void from(const YAML::Node& n, Band& b) { b = {n[0].as<double>(), n[1].as<double>()}; }
};

namespace {

TEST(Fields, ATypeWithItsOwnCodecAndACheckReportTheirKeyAndLine) {
  Fields<WithBand> f("with a band");
  f.bind<Band>("band", Schema::Range("m", 0, 10, "a band"), &WithBand::band,
               [](const Band& b) { return b.lo > b.hi ? std::string("lo > hi") : std::string(); });
  EXPECT_NE(f.schema().describe().find("[1, 2]"), std::string::npos) << f.schema().describe();
  const auto load = [&](const std::string& text) {
    const YAML::Node root = YAML::Load(text);
    return f.load(Document{validate(root, f.schema(), "band.yaml"), "band.yaml"});
  };
  EXPECT_EQ(load("{}").band.hi, 2.0);
  EXPECT_EQ(load("band: [3, 4]\n").band.lo, 3.0);
  try {
    load("# a comment\nband: [5, 4]\n");
    ADD_FAILURE() << "lo > hi accepted";
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()), "band.yaml:2: band: lo > hi");
  }
}

TEST(Fields, AFileWithDefaultsOfItsOwnTakesThemNotTheStructs) {
  Settings file;  // the file's defaults, unlike a Settings made in code
  file.rate_hz = 500.0;
  file.mode = Mode::kSlow;
  Fields<Settings> f("settings of another file", file);
  f.bind("rate", Schema::Number("Hz", 1, 1000, "the rate"), &Settings::rate_hz);
  f.choice<Mode>("mode", {{"slow", Mode::kSlow}, {"fast", Mode::kFast}}, "how fast", &Settings::mode);
  f.choice_required<Mode>("must_mode", {{"slow", Mode::kSlow}, {"fast", Mode::kFast}}, "always given",
                          &Settings::mode);
  const std::string doc = f.schema().describe();
  EXPECT_NE(doc.find("500"), std::string::npos) << doc;
  const auto load = [&](const std::string& text) { return f.load(validate(YAML::Load(text), f.schema(), "x.yaml")); };
  // An absent key: the file's default; the required choice must be there.
  const Settings s = load("must_mode: slow\n");
  EXPECT_EQ(s.rate_hz, 500.0);
  EXPECT_EQ(s.mode, Mode::kSlow);
  EXPECT_EQ(s.retries, Settings{}.retries);  // an unbound field: as the file's defaults have it
  EXPECT_EQ(load("rate: 20\nmust_mode: fast\n").rate_hz, 20.0);
  EXPECT_THROW(load("rate: 20\n"), ConfigError);
}

}  // namespace
}  // namespace rotorguard::config
