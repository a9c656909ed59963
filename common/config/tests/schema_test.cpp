// Unit tests of the YAML schema validator: each error kind's exact message
// ("<file>:<line>: <key.path>: <what>"), defaults, nested maps and lists, paths.
#include "config/schema.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace rotorguard::config {
namespace {

namespace fs = std::filesystem;

// A vehicle-like schema: numbers with units, a nested map, a list of maps.
Schema vehicle_schema() {
  Schema rotor = Schema::Map("one rotor");
  rotor.required("position", Schema::Vector(3, "m", -10, 10, "rotor hub in body FRD"))
      .required("direction", Schema::Enum({"cw", "ccw"}, "spin seen from above"))
      .optional("time_constant", Schema::Number("s", 0.001, 1), YAML::Node(0.0125));
  Schema imu = Schema::Map("IMU noise");
  imu.optional("gyro_density", Schema::Number("rad/s/sqrt(Hz)", 0, 1), YAML::Node(1.8665e-4))
      .optional("rate", Schema::Integer(1, 10000), YAML::Node(250));
  Schema root = Schema::Map("a vehicle");
  root.required("name", Schema::String("vehicle name"))
      .required("mass", Schema::Number("kg", 0.01, 100, "total mass"))
      .optional("rotor_count", Schema::Integer(1, 16), YAML::Node(4))
      .optional("armed", Schema::Bool(), YAML::Node(false))
      .optional("imu", imu, YAML::Node(YAML::NodeType::Map))
      .optional("rotors", Schema::List(rotor, 1, 8))
      .optional("notes", Schema::String());
  return root;
}

class SchemaTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string tmpl = (fs::temp_directory_path() / "rg_schema_XXXXXX").string();
    ASSERT_NE(mkdtemp(tmpl.data()), nullptr);
    dir_ = tmpl;
    file_ = (dir_ / "v.yaml").string();  // where error_of() writes its text
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string write(const std::string& name, const std::string& text) {
    const fs::path p = dir_ / name;
    fs::create_directories(p.parent_path());
    std::ofstream(p) << text;
    return p.string();
  }

  // The what() of the ConfigError that loading text throws ("" if none).
  std::string error_of(const std::string& text, const Schema& schema = vehicle_schema()) {
    write("v.yaml", text);
    try {
      load(file_, schema);
    } catch (const ConfigError& e) {
      return e.what();
    }
    return "";
  }

  fs::path dir_;
  std::string file_;
};

const char* kMinimal = "name: iris\nmass: 1.5\n";

TEST_F(SchemaTest, ValidFileLoads) {
  const auto f = write("v.yaml", kMinimal);
  const Document doc = load(f, vehicle_schema());
  EXPECT_EQ(doc.file, f);
  EXPECT_EQ(doc.root["name"].as<std::string>(), "iris");
  EXPECT_DOUBLE_EQ(doc.root["mass"].as<double>(), 1.5);
}

TEST_F(SchemaTest, ErrorMessageForms) {
  EXPECT_STREQ(ConfigError("a.yaml", 3, "x.y", "bad").what(), "a.yaml:3: x.y: bad");
  EXPECT_STREQ(ConfigError("a.yaml", 0, "x.y", "bad").what(), "a.yaml: x.y: bad");
  EXPECT_STREQ(ConfigError("a.yaml", 7, "", "bad").what(), "a.yaml:7: bad");
  EXPECT_STREQ(ConfigError("a.yaml", 0, "", "bad").what(), "a.yaml: bad");
  const ConfigError e("a.yaml", 3, "x.y", "bad");
  EXPECT_EQ(e.file(), "a.yaml");
  EXPECT_EQ(e.line(), 3);
  EXPECT_EQ(e.key(), "x.y");
  EXPECT_EQ(e.reason(), "bad");
}

TEST_F(SchemaTest, MissingFile) {
  const std::string f = (dir_ / "absent.yaml").string();
  try {
    load(f, vehicle_schema());
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()), f + ": cannot open: No such file or directory");
    EXPECT_EQ(e.line(), 0);
  }
}

TEST_F(SchemaTest, DirectoryIsNotAFile) {
  try {
    load(dir_.string(), vehicle_schema());
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()), dir_.string() + ": cannot open: Is a directory");
  }
}

TEST_F(SchemaTest, SyntaxErrorNamesParserLine) {
  const auto msg = error_of("name: iris\nmass: [1, 2\nnotes: x\n");
  EXPECT_EQ(msg.rfind(file_ + ":3: YAML syntax error: ", 0), 0u) << msg;
}

TEST_F(SchemaTest, UnknownKeySuggestsClosest) {
  EXPECT_EQ(error_of("name: iris\nmas: 1.5\n"),
            file_ + ":2: mas: unknown key (did you mean 'mass'?); allowed keys: "
                    "name, mass, rotor_count, armed, imu, rotors, notes");
}

TEST_F(SchemaTest, UnknownKeyWithoutCloseMatchListsAllowed) {
  EXPECT_EQ(error_of("name: iris\nmass: 1.5\ncolour: red\n"),
            file_ + ":3: colour: unknown key; allowed keys: "
                    "name, mass, rotor_count, armed, imu, rotors, notes");
}

TEST_F(SchemaTest, UnknownKeyInListElementHasIndexedPath) {
  EXPECT_EQ(error_of("name: iris\nmass: 1.5\nrotors:\n"
                     "  - position: [0.1, 0.2, 0]\n    direction: cw\n"
                     "  - position: [0.1, 0.2, 0]\n    postion: [1, 2, 3]\n"),
            file_ + ":7: rotors[1].postion: unknown key (did you mean 'position'?); "
                    "allowed keys: position, direction, time_constant");
}

TEST_F(SchemaTest, DuplicateKey) {
  EXPECT_EQ(error_of("name: iris\nmass: 1.5\nmass: 2\n"),
            file_ + ":3: mass: duplicate key (first given at line 2)");
}

TEST_F(SchemaTest, WrongTypeSaysExpectedAndGot) {
  EXPECT_EQ(error_of("name: iris\nmass: abc\n"),
            file_ + ":2: mass: expected a number in [0.01, 100] kg, got 'abc'");
  EXPECT_EQ(error_of("name: iris\nmass: [1]\n"),
            file_ + ":2: mass: expected a number in [0.01, 100] kg, got a list");
  EXPECT_EQ(error_of("name: iris\nmass: \"1.5\"\n"),
            file_ + ":2: mass: expected a number in [0.01, 100] kg, got the quoted string '1.5'");
  EXPECT_EQ(error_of("name: {a: 1}\nmass: 1\n"), file_ + ":1: name: expected a string, got a map");
  EXPECT_EQ(error_of("name: iris\nmass: 1\nimu: 3\n"), file_ + ":3: imu: expected a map, got '3'");
  EXPECT_EQ(error_of("name: iris\nmass: 1\nrotors: x\n"), file_ + ":3: rotors: expected a list, got 'x'");
  EXPECT_EQ(error_of("name: iris\nmass:\n"),
            file_ + ":2: mass: expected a number in [0.01, 100] kg, got null (no value)");
}

TEST_F(SchemaTest, OutOfRangeGivesValueRangeAndUnit) {
  EXPECT_EQ(error_of("name: iris\nmass: 150\n"), file_ + ":2: mass: 150 is out of range [0.01, 100] kg");
  EXPECT_EQ(error_of("name: iris\nmass: -1e-3\n"),
            file_ + ":2: mass: -1e-3 is out of range [0.01, 100] kg");
}

TEST_F(SchemaTest, NanAlwaysRejectedInfOnlyWithOpenRange) {
  EXPECT_EQ(error_of("name: iris\nmass: .nan\n"),
            file_ + ":2: mass: NaN is not allowed, expected a number in [0.01, 100] kg");
  EXPECT_EQ(error_of("name: iris\nmass: .inf\n"), file_ + ":2: mass: .inf is out of range [0.01, 100] kg");
  Schema open = Schema::Map();
  open.required("x", Schema::Number("m", 0, Schema::kInf));
  EXPECT_EQ(error_of("x: .inf\n", open), "");
  EXPECT_EQ(error_of("x: -.inf\n", open), file_ + ":1: x: -.inf is out of range [0, inf] m");
  EXPECT_EQ(error_of("x: .NaN\n", open), file_ + ":1: x: NaN is not allowed, expected a number in [0, inf] m");
}

TEST_F(SchemaTest, IntegersRejectFractionsNumbersAcceptIntegers) {
  EXPECT_EQ(error_of("name: iris\nmass: 2\nrotor_count: 1.5\n"),
            file_ + ":3: rotor_count: expected an integer in [1, 16], got '1.5'");
  EXPECT_EQ(error_of("name: iris\nmass: 2\nrotor_count: 17\n"),
            file_ + ":3: rotor_count: 17 is out of range [1, 16]");
  EXPECT_EQ(error_of("name: iris\nmass: 2\nrotor_count: 99999999999999999999\n"),
            file_ + ":3: rotor_count: 99999999999999999999 is out of range [1, 16]");
  EXPECT_EQ(error_of("name: iris\nmass: 2\nrotor_count: 6\n"), "");
}

TEST_F(SchemaTest, BoolsOnlyTrueOrFalse) {
  EXPECT_EQ(error_of("name: iris\nmass: 2\narmed: yes\n"), file_ + ":3: armed: expected true or false, got 'yes'");
  EXPECT_EQ(error_of("name: iris\nmass: 2\narmed: 1\n"), file_ + ":3: armed: expected true or false, got '1'");
  EXPECT_EQ(error_of("name: iris\nmass: 2\narmed: true\n"), "");
}

TEST_F(SchemaTest, EnumListsChoices) {
  const std::string head = "name: iris\nmass: 1\nrotors:\n  - position: [0, 0, 0]\n";
  EXPECT_EQ(error_of(head + "    direction: up\n"),
            file_ + ":5: rotors[0].direction: expected one of [cw, ccw], got 'up'");
  EXPECT_EQ(error_of(head + "    direction: ccv\n"),
            file_ + ":5: rotors[0].direction: expected one of [cw, ccw], got 'ccv' (did you mean 'ccw'?)");
}

TEST_F(SchemaTest, VectorChecksLengthAndElements) {
  const std::string head = "name: iris\nmass: 1\nrotors:\n  - direction: cw\n";
  EXPECT_EQ(error_of(head + "    position: [1, 2]\n"),
            file_ + ":5: rotors[0].position: expected a list of 3 numbers in [-10, 10] m, got a list of 2");
  EXPECT_EQ(error_of(head + "    position: [1, x, 3]\n"),
            file_ + ":5: rotors[0].position[1]: expected a number in [-10, 10] m, got 'x'");
  EXPECT_EQ(error_of(head + "    position:\n      - 1\n      - 2\n      - 30\n"),
            file_ + ":8: rotors[0].position[2]: 30 is out of range [-10, 10] m");
}

TEST_F(SchemaTest, ListSizeChecked) {
  EXPECT_EQ(error_of("name: iris\nmass: 1\nrotors: []\n"),
            file_ + ":3: rotors: expected a list of between 1 and 8 entries, got 0");
  Schema s = Schema::Map();
  s.required("xs", Schema::List(Schema::Integer(0, 9), 1));
  EXPECT_EQ(error_of("xs: []\n", s), file_ + ":1: xs: expected a list of at least 1 entry, got 0");
  EXPECT_EQ(error_of("xs: [1, 2.5]\n", s), file_ + ":1: xs[1]: expected an integer in [0, 9], got '2.5'");
}

TEST_F(SchemaTest, MissingRequiredKeyPointsAtItsMap) {
  EXPECT_EQ(error_of("name: iris\n"),
            file_ + ":1: mass: missing required key (expected a number in [0.01, 100] kg)");
  EXPECT_EQ(error_of("name: iris\nmass: 1\nrotors:\n"
                     "  - position: [0, 0, 0]\n    direction: cw\n"
                     "  - position: [0, 0, 0]\n"),
            file_ + ":6: rotors[1].direction: missing required key (expected one of [cw, ccw])");
}

TEST_F(SchemaTest, EmptyFile) {
  EXPECT_EQ(error_of(""), file_ + ": name: missing required key (expected a string)");
  Schema all_optional = Schema::Map();
  all_optional.optional("rate", Schema::Integer(1, 100), YAML::Node(50));
  const Document doc = load(write("e.yaml", ""), all_optional);
  EXPECT_EQ(doc.root["rate"].as<int>(), 50);
}

TEST_F(SchemaTest, DefaultsFilledInNestedMapsAndLists) {
  const auto f = write("v.yaml",
                       "name: iris\nmass: 1.5\nrotors:\n"
                       "  - position: [0.13, 0.22, 0]\n    direction: ccw\n"
                       "  - position: [-0.13, -0.2, 0]\n    direction: ccw\n    time_constant: 0.02\n");
  const Document doc = load(f, vehicle_schema());
  EXPECT_EQ(doc.root["rotor_count"].as<int>(), 4);
  EXPECT_FALSE(doc.root["armed"].as<bool>());
  ASSERT_TRUE(doc.root["imu"].IsMap());
  EXPECT_DOUBLE_EQ(doc.root["imu"]["gyro_density"].as<double>(), 1.8665e-4);
  EXPECT_EQ(doc.root["imu"]["rate"].as<int>(), 250);
  EXPECT_DOUBLE_EQ(doc.root["rotors"][0]["time_constant"].as<double>(), 0.0125);
  EXPECT_DOUBLE_EQ(doc.root["rotors"][1]["time_constant"].as<double>(), 0.02);
  // An optional key without a default stays absent.
  EXPECT_FALSE(doc.root["notes"].IsDefined());
}

TEST_F(SchemaTest, NullMapValueTakesNestedDefaults) {
  const Document doc = load(write("v.yaml", "name: iris\nmass: 1.5\nimu:\n"), vehicle_schema());
  ASSERT_TRUE(doc.root["imu"].IsMap());
  EXPECT_EQ(doc.root["imu"]["rate"].as<int>(), 250);
}

TEST_F(SchemaTest, DefaultsAreCopiesNotAliases) {
  const Schema schema = vehicle_schema();
  const auto f = write("v.yaml", kMinimal);
  Document a = load(f, schema);
  a.root["imu"]["rate"] = 1;
  a.root["rotor_count"] = 8;
  const Document b = load(f, schema);
  EXPECT_EQ(b.root["imu"]["rate"].as<int>(), 250);
  EXPECT_EQ(b.root["rotor_count"].as<int>(), 4);
  EXPECT_EQ(a.root["imu"]["rate"].as<int>(), 1);
  // The caller's default node is copied when the schema is built, too.
  YAML::Node def(7);
  Schema s = Schema::Map();
  s.optional("k", Schema::Integer(0, 100), def);
  def = 99;
  EXPECT_EQ(load(write("k.yaml", "{}\n"), s).root["k"].as<int>(), 7);
}

TEST_F(SchemaTest, InvalidDefaultRejectedWhenSchemaIsBuilt) {
  Schema s = Schema::Map();
  EXPECT_THROW(s.optional("k", Schema::Integer(0, 10), YAML::Node(11)), std::invalid_argument);
  EXPECT_THROW(s.optional("k", Schema::Bool(), YAML::Node("maybe")), std::invalid_argument);
  EXPECT_THROW(s.required("k", Schema::Bool()).required("k", Schema::Bool()), std::logic_error);
  EXPECT_THROW(Schema::Bool().required("k", Schema::Bool()), std::logic_error);
}

TEST_F(SchemaTest, SchemaIsAValueType) {
  Schema base = Schema::Map();
  base.required("a", Schema::Bool());
  Schema extended = base;
  extended.optional("b", Schema::Bool(), YAML::Node(true));
  EXPECT_EQ(error_of("a: true\nb: false\n", extended), "");
  EXPECT_EQ(error_of("a: true\nb: false\n", base), file_ + ":2: b: unknown key; allowed keys: a");
}

TEST_F(SchemaTest, PathsResolveRelativeToTheYamlFile) {
  write("sub/model.onnx", "x");
  Schema s = Schema::Map();
  s.required("model", Schema::Path(true))
      .optional("output", Schema::Path(false), YAML::Node("out/result.csv"))
      .optional("absolute", Schema::Path(false))
      .optional("inputs", Schema::List(Schema::Path(true)));
  const auto f = write("sub/run.yaml", "model: model.onnx\nabsolute: /tmp/x/../y\ninputs: [../sub/model.onnx]\n");
  const Document doc = load(f, s);
  const fs::path sub = fs::absolute(dir_ / "sub");
  EXPECT_EQ(doc.root["model"].as<std::string>(), (sub / "model.onnx").string());
  EXPECT_EQ(doc.root["output"].as<std::string>(), (sub / "out/result.csv").string());
  EXPECT_EQ(doc.root["absolute"].as<std::string>(), "/tmp/y");
  EXPECT_EQ(doc.root["inputs"][0].as<std::string>(), (sub / "model.onnx").string());
}

TEST_F(SchemaTest, MissingPathIsAClearError) {
  Schema s = Schema::Map();
  s.required("model", Schema::Path(true));
  EXPECT_EQ(error_of("\nmodel: nope.onnx\n", s),
            file_ + ":2: model: file 'nope.onnx' does not exist (resolved relative to the YAML file: '" +
                (fs::absolute(dir_) / "nope.onnx").string() + "')");
  EXPECT_EQ(error_of("model: 3.5e\n", Schema::Map().required("model", Schema::Path(false))), "");
  EXPECT_EQ(error_of("model: [a]\n", s), file_ + ":1: model: expected a path to an existing file, got a list");
}

TEST_F(SchemaTest, ErrorAtReportsTheNodesLine) {
  const auto f = write("v.yaml",
                       "name: iris\nmass: 1.5\nrotors:\n"
                       "  - position: [0, 0, 0]\n    direction: cw\n"
                       "  - position: [0, 0, 0]\n    direction: cw\n");
  const Document doc = load(f, vehicle_schema());
  EXPECT_STREQ(doc.error_at(doc.root["rotors"][1], "rotors[1]", "same as rotors[0]").what(),
               (f + ":6: rotors[1]: same as rotors[0]").c_str());
  EXPECT_STREQ(doc.error_at(doc.root["mass"], "mass", "too light").what(), (f + ":2: mass: too light").c_str());
  // A filled-in default has no line of its own.
  EXPECT_STREQ(doc.error_at(doc.root["rotor_count"], "rotor_count", "x").what(), (f + ": rotor_count: x").c_str());
}

TEST_F(SchemaTest, ValidateSubDocumentWithPrefix) {
  Schema outer = Schema::Map();
  outer.required("kind", Schema::Enum({"pid"})).required("params", Schema::Any());
  Schema pid = Schema::Map();
  pid.required("kp", Schema::Number("1", 0, 100)).optional("ki", Schema::Number("1", 0, 100), YAML::Node(0.5));
  const auto f = write("c.yaml", "kind: pid\nparams:\n  kp: 2\n");
  const Document doc = load(f, outer);
  const YAML::Node params = validate(doc.root["params"], pid, doc.file, "params");
  EXPECT_DOUBLE_EQ(params["ki"].as<double>(), 0.5);
  EXPECT_DOUBLE_EQ(params["kp"].as<double>(), 2.0);

  const auto bad = write("d.yaml", "kind: pid\nparams:\n  kp: 2\n  kd: 1\n");
  const Document doc2 = load(bad, outer);
  try {
    validate(doc2.root["params"], pid, doc2.file, "params");
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()), bad + ":4: params.kd: unknown key (did you mean 'kp'?); allowed keys: kp, ki");
  }
}

TEST_F(SchemaTest, KindReported) {
  EXPECT_EQ(Schema::Bool().kind(), Kind::kBool);
  EXPECT_EQ(vehicle_schema().kind(), Kind::kMap);
  EXPECT_EQ(Schema::List(Schema::String()).kind(), Kind::kList);
}

TEST_F(SchemaTest, DescribeIsATable) {
  const std::string table = vehicle_schema().describe();
  std::istringstream lines(table);
  std::string first, header, line;
  std::getline(lines, first);
  std::getline(lines, header);
  EXPECT_EQ(first, "a vehicle");
  EXPECT_EQ(header.rfind("key", 0), 0u);
  for (const char* col : {"kind", "unit", "range", "default", "doc"}) {
    EXPECT_NE(header.find(col), std::string::npos) << col;
  }
  auto row_of = [&](const std::string& key) {
    std::istringstream in(table);
    std::string l;
    while (std::getline(in, l)) {
      if (l.rfind(key + " ", 0) == 0) return l;
    }
    return std::string();
  };
  const std::string mass = row_of("mass");
  for (const char* part : {"number", "kg", "[0.01, 100]", "required", "total mass"}) {
    EXPECT_NE(mass.find(part), std::string::npos) << mass;
  }
  const std::string tc = row_of("rotors[].time_constant");
  EXPECT_NE(tc.find("0.0125"), std::string::npos) << table;
  EXPECT_NE(row_of("rotors[].direction").find("cw|ccw"), std::string::npos) << table;
  EXPECT_NE(row_of("imu.rate").find("250"), std::string::npos) << table;
  EXPECT_NE(row_of("rotors").find("1..8 entries"), std::string::npos) << table;
  // Columns line up: every row's second column starts at the same offset as "kind".
  EXPECT_EQ(mass.find("number"), header.find("kind"));
}

}  // namespace
}  // namespace rotorguard::config
