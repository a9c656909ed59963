// rotorguard-ros2-msgs: the committed ros2/rotorguard_msgs is what idl/ gives
// now; the IDL-to-.msg mapping, field by field; what ROS 2 cannot say is
// refused with file:line; a file added to idl/ later is picked up.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <algorithm>
#include <iterator>
#include <map>
#include <regex>
#include <sstream>

#include "ros2_msgs/idl_to_msg.hpp"

namespace rotorguard::ros2_msgs {
namespace {

namespace fs = std::filesystem;

class TempIdl {
 public:
  TempIdl() {
    std::string tmpl = (fs::temp_directory_path() / "ros2-msgs-test-XXXXXX").string();
    if (!mkdtemp(tmpl.data())) throw std::runtime_error("mkdtemp failed");
    dir_ = tmpl;
  }
  ~TempIdl() {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  void file(const std::string& rel, const std::string& text) const {
    fs::create_directories((dir_ / rel).parent_path());
    std::ofstream(dir_ / rel) << text;
  }
  const fs::path& dir() const { return dir_; }

 private:
  fs::path dir_;
};

std::map<std::string, std::string> by_path(const std::vector<PackageFile>& files) {
  std::map<std::string, std::string> m;
  for (const auto& f : files) m[f.path] = f.text;
  return m;
}

// The lines of a message that are on the wire (no comments, no blank lines).
std::vector<std::string> wire_lines(const std::string& msg) {
  std::vector<std::string> lines;
  std::istringstream in(msg);
  for (std::string l; std::getline(in, l);) {
    l = l.substr(0, l.find('#'));
    while (!l.empty() && l.back() == ' ') l.pop_back();
    if (!l.empty()) lines.push_back(l);
  }
  return lines;
}

TEST(Ros2Msgs, CommittedPackageIsWhatTheIdlGivesNow) {
  PackageOptions o;
  o.version = ROTORGUARD_VERSION;
  const auto files = generate_package(fs::path(ROTORGUARD_SOURCE_DIR) / "idl", o);
  const auto diffs = compare_package(files, fs::path(ROTORGUARD_SOURCE_DIR) / "ros2/rotorguard_msgs");
  std::string list;
  for (const auto& d : diffs) list += "  ros2/rotorguard_msgs/" + d + "\n";
  EXPECT_TRUE(diffs.empty()) << "the committed ROS 2 package is stale:\n"
                             << list << "cmake --build build --target rotorguard_msgs_update makes it again";
}

TEST(Ros2Msgs, TheShippedTypesMapFieldByField) {
  const auto files = by_path(generate_package(fs::path(ROTORGUARD_SOURCE_DIR) / "idl"));
  // idl/Imu.idl: key dropped, arrays T x[N] -> T[N] x, sequences of structs.
  EXPECT_EQ(wire_lines(files.at("msg/ImuSample.msg")),
            (std::vector<std::string>{"uint32 vehicle_id", "uint64 stamp_ns", "uint64 seq", "float64[3] gyro",
                                      "float64[3] specific_force"}));
  EXPECT_EQ(wire_lines(files.at("msg/ImuBatch.msg")),
            (std::vector<std::string>{"uint32 plant_id", "uint64 step", "ImuSample[] imu"}));
  // idl/Detection.idl: enums as uint32 with their constants, octet, float.
  const auto det = wire_lines(files.at("msg/Detection.msg"));
  const std::vector<std::string> constants = {"uint32 CONDITION_HOVER=0", "uint32 CONDITION_STABILIZE=1",
                                              "uint32 CONDITION_ABRUPT=2", "uint32 CONDITION_DESTABILIZE=3",
                                              "uint32 CONDITION_LOSS_SIGNAL=4", "uint32 CONDITION_FAILURE=5",
                                              "uint32 DETECTION_WARMING_UP=0", "uint32 DETECTION_NOMINAL=1",
                                              "uint32 DETECTION_ALARM=2", "uint32 DETECTION_GROUNDED=3"};
  const std::vector<std::string> fields = {"uint32 vehicle_id", "uint64 stamp_ns", "uint64 seq", "uint32 condition",
                                           "uint8 rotor", "uint8 classes", "float32[21] probabilities",
                                           "float32 margin", "uint32 state", "uint32 alarm_condition",
                                           "uint8 alarm_rotor", "uint64 latency_ns", "uint32[4] rotor_conditions",
                                           "float32[4] rotor_effectiveness"};
  std::vector<std::string> want = constants;
  want.insert(want.end(), fields.begin(), fields.end());
  EXPECT_EQ(det, want);
  // idl/Record.idl: boolean, strings.
  const auto rec = wire_lines(files.at("msg/RecordBatch.msg"));
  EXPECT_EQ(rec.back(), "bool last");
  EXPECT_NE(files.at("msg/FlightInfo.msg").find("\nstring model  # vehicle model name\n"), std::string::npos);
  // Units stay in the comments.
  EXPECT_NE(files.at("msg/ImuSample.msg").find("float64[3] gyro  # angular rate, body FRD [rad/s]"), std::string::npos);
  // Every struct of every top-level file (a file added later too), nothing
  // else: the structs as a plain scan of idl/*.idl finds them.
  std::vector<std::string> structs, msgs;
  const std::regex struct_def(R"(\bstruct\s+([A-Za-z0-9_]+)\s*\{)");
  for (const auto& e : fs::directory_iterator(fs::path(ROTORGUARD_SOURCE_DIR) / "idl")) {
    if (e.path().extension() != ".idl") continue;
    std::ifstream in(e.path());
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    for (std::sregex_iterator m(text.begin(), text.end(), struct_def), end; m != end; ++m) {
      structs.push_back("msg/" + (*m)[1].str() + ".msg");
    }
  }
  std::sort(structs.begin(), structs.end());
  for (const auto& [path, text] : files) {
    if (path.rfind("msg/", 0) == 0) msgs.push_back(path);
  }
  EXPECT_EQ(msgs, structs);
  EXPECT_GE(msgs.size(), 20u);
  EXPECT_NE(files.at("CMakeLists.txt").find("  \"msg/WindCommand.msg\"\n"), std::string::npos);
}

TEST(Ros2Msgs, EveryPrimitiveArraySequenceAndString) {
  TempIdl idl;
  idl.file("All.idl", R"(module rotorguard {
  enum Colour { RED, GREEN };
  typedef double Vec3[3];
  struct Inner { long a; };
  struct All {
    boolean b; octet o; char c; short s; unsigned short us; long l; unsigned long ul;
    long long ll; unsigned long long ull; float f; double d; string text; string<8> bounded;
    int8 i8; uint8 u8; int16 i16; uint16 u16; int32 i32; uint32 u32; int64 i64; uint64 u64;
    Colour colour; Colour colours[2]; sequence<Colour> more;
    Vec3 v; Inner inner; Inner inners[4]; sequence<Inner> many; sequence<double, 5> few;
  };
};
)");
  const auto files = by_path(generate_package(idl.dir()));
  EXPECT_EQ(wire_lines(files.at("msg/All.msg")),
            (std::vector<std::string>{
                "uint32 RED=0", "uint32 GREEN=1", "bool b", "uint8 o", "char c", "int16 s", "uint16 us", "int32 l",
                "uint32 ul", "int64 ll", "uint64 ull", "float32 f", "float64 d", "string text", "string<=8 bounded",
                "int8 i8", "uint8 u8", "int16 i16", "uint16 u16", "int32 i32", "uint32 u32", "int64 i64",
                "uint64 u64", "uint32 colour", "uint32[2] colours", "uint32[] more", "float64[3] v", "Inner inner",
                "Inner[4] inners", "Inner[] many", "float64[<=5] few"}));
  EXPECT_EQ(wire_lines(files.at("msg/Inner.msg")), (std::vector<std::string>{"int32 a"}));
  // The DDS side of the same messages, read back from the .msg files.
  const fs::path pkg = idl.dir() / "pkg";
  write_package(generate_package(idl.dir()), pkg);
  const std::string dds = msg_to_dds_idl(pkg / "msg", "rotorguard_msgs");
  EXPECT_NE(dds.find("module rotorguard_msgs {\n  module msg {\n    module dds_ {\n"), std::string::npos) << dds;
  const auto inner = dds.find("struct Inner_ {"), all = dds.find("struct All_ {");
  ASSERT_NE(inner, std::string::npos) << dds;
  EXPECT_LT(inner, all) << "a nested type is declared before its use:\n" << dds;
  for (const char* line : {"unsigned long colour;", "unsigned long colours[2];", "sequence<unsigned long> more;",
                           "sequence<Inner_> many;", "sequence<double, 5> few;", "string<8> bounded;",
                           "double v[3];", "Inner_ inners[4];", "boolean b;", "octet o;"}) {
    EXPECT_NE(dds.find(line), std::string::npos) << line << "\n" << dds;
  }
  EXPECT_EQ(dds.find("@key"), std::string::npos);
}

TEST(Ros2Msgs, AFileAddedLaterAndForeignTypesArePickedUp) {
  TempIdl idl;
  idl.file("A.idl", "module rotorguard { struct A { @key unsigned long vehicle_id; }; };\n");
  EXPECT_EQ(by_path(generate_package(idl.dir())).count("msg/FaultStatus.msg"), 0u);
  // As another engineer might add it: a new top-level file, including a
  // foreign ROS 2 type from idl/foreign/ (which is no message of ours).
  idl.file("foreign/px4_msgs/msg/VehicleStatus.idl",
           "module px4_msgs { module msg {\n  module VehicleStatus_Constants { const uint8 ARMED = 2; };\n"
           "  @verbatim (language=\"comment\", text=\"status\")\n  struct VehicleStatus { uint64 timestamp; };\n"
           "}; };\n");
  idl.file("FaultStatus.idl",
           "#include \"foreign/px4_msgs/msg/VehicleStatus.idl\"\n#include \"A.idl\"\n"
           "module rotorguard {\n  struct FaultStatus {\n    @key unsigned long vehicle_id;  // which one\n"
           "    px4_msgs::msg::VehicleStatus status;\n    A a;\n  };\n};\n");
  const auto files = by_path(generate_package(idl.dir()));
  ASSERT_EQ(files.count("msg/FaultStatus.msg"), 1u);
  EXPECT_EQ(files.count("msg/VehicleStatus.msg"), 0u);
  EXPECT_EQ(wire_lines(files.at("msg/FaultStatus.msg")),
            (std::vector<std::string>{"uint32 vehicle_id", "px4_msgs/VehicleStatus status", "A a"}));
  EXPECT_NE(files.at("msg/FaultStatus.msg").find("uint32 vehicle_id  # DDS key of rotorguard's own topic. which one"),
            std::string::npos)
      << files.at("msg/FaultStatus.msg");
  EXPECT_NE(files.at("package.xml").find("<depend>px4_msgs</depend>"), std::string::npos);
  EXPECT_NE(files.at("CMakeLists.txt").find("find_package(px4_msgs REQUIRED)"), std::string::npos);
  EXPECT_NE(files.at("CMakeLists.txt").find("DEPENDENCIES px4_msgs"), std::string::npos);
}

void expect_refused(const std::string& idl_text, const std::string& what) {
  TempIdl idl;
  idl.file("Bad.idl", idl_text);
  try {
    generate_package(idl.dir());
    ADD_FAILURE() << "accepted: " << idl_text;
  } catch (const std::runtime_error& e) {
    const std::string msg = e.what();
    EXPECT_EQ(msg.rfind("idl/Bad.idl:", 0), 0u) << msg;
    EXPECT_NE(msg.find(what), std::string::npos) << msg;
  }
}

TEST(Ros2Msgs, WhatRos2CannotSayIsRefusedWithFileAndLine) {
  expect_refused("module rotorguard { struct S { long Speed; }; };", "not a ROS 2 field name");
  expect_refused("module rotorguard { struct S { long speed_; }; };", "not a ROS 2 field name");
  expect_refused("module rotorguard { struct S { long a__b; }; };", "not a ROS 2 field name");
  expect_refused("module rotorguard { struct S { long class; }; };", "not a ROS 2 field name");
  expect_refused("module rotorguard { struct lower { long a; }; };", "not a ROS 2 message name");
  expect_refused("module rotorguard { enum E { lower_case }; struct S { E e; }; };", "not a ROS 2 constant name");
  expect_refused("module rotorguard { struct S { double m[3][3]; }; };", "multi-dimensional");
  expect_refused("module rotorguard { struct S { sequence<sequence<long>> s; }; };", "sequence of sequences");
  expect_refused("module rotorguard { struct S { @optional long a; }; };", "@optional");
  expect_refused("module rotorguard { @appendable struct S { long a; }; };", "@appendable");
  expect_refused("module rotorguard { struct S { long double a; }; };", "long double");
  expect_refused("module rotorguard { struct B { long a; }; struct S : B { long b; }; };", "inheritance");
  expect_refused("module rotorguard { union U switch (long) { case 1: long a; }; struct S { U u; }; };", "union U");
  expect_refused("module other { struct S { long a; }; };", "module rotorguard");
  expect_refused("module rotorguard { struct S { Missing m; }; };", "unknown type Missing");
  expect_refused("#include \"Nowhere.idl\"\nmodule rotorguard { struct S { long a; }; };", "no such file");
}

TEST(Ros2Msgs, RosidlNamePatterns) {
  EXPECT_TRUE(is_valid_field_name("specific_force"));
  EXPECT_TRUE(is_valid_field_name("gyro3"));
  EXPECT_FALSE(is_valid_field_name("3gyro"));
  EXPECT_FALSE(is_valid_field_name("vehicleId"));
  EXPECT_TRUE(is_valid_message_name("ImuSample"));
  EXPECT_FALSE(is_valid_message_name("Imu_Sample"));
  EXPECT_TRUE(is_valid_constant_name("CONDITION_LOSS_SIGNAL"));
  EXPECT_FALSE(is_valid_constant_name("CONDITION__X"));
  EXPECT_FALSE(is_valid_constant_name("X_"));
}

}  // namespace
}  // namespace rotorguard::ros2_msgs
