// rotorguard's IDL (idl/*.idl) as a ROS 2 message package (ros2/rotorguard_msgs):
// every struct of every top-level .idl file becomes msg/<Name>.msg with the
// same fields in the same order and the same CDR types, so that a sample's
// bytes are the same under rotorguard's type and under the ROS 2 type
// (dds/ros2_names.hpp writes the same samples under both names).
//
// The mapping (ROS 2 design article "Interface definition and language
// mapping"; rosidl_adapter's name rules):
//   boolean -> bool, octet -> uint8, char -> char, [unsigned] short / long /
//   long long -> [u]int16 / [u]int32 / [u]int64 (and the IDL 4 names int8 ..
//   uint64), float -> float32, double -> float64, string[<N>] -> string[<=N]
//   enum E -> uint32 (its CDR size) plus one constant per enumerator
//            (uint32 CONDITION_HOVER=0) in each message that uses E
//   T x[N] -> T[N] x, sequence<T[, N]> -> T[] (T[<=N]), a struct -> its own
//   message of the package, or pkg/Name for a struct of module pkg::msg
//   (idl/foreign/: a ROS 2 package such as px4_msgs).
// Keys (@key) are dropped: ROS 2 messages have none. What ROS 2 cannot say
// (unions, inheritance, multi-dimensional arrays, nested sequences,
// @optional, @appendable/@mutable, long double, names outside rosidl's
// patterns) is refused with file:line and why.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace rotorguard::ros2_msgs {

struct PackageFile {
  std::string path;  // relative to the package directory: package.xml, CMakeLists.txt, msg/Name.msg
  std::string text;
};

struct PackageOptions {
  std::string name = "rotorguard_msgs";
  std::string version = "0.1.0";
  // How the generated files name the IDL directory (not an absolute path, so
  // that the output does not depend on where the tree is).
  std::string idl_label = "idl";
};

// The package made from every *.idl file directly in `idl_dir` (files they
// include, e.g. idl/foreign/..., only resolve types). Files sorted by path.
// Throws std::runtime_error "file:line: what is wrong".
std::vector<PackageFile> generate_package(const std::filesystem::path& idl_dir, const PackageOptions& options = {});

// Writes the files under `dir` and removes msg/*.msg files that are not among them.
void write_package(const std::vector<PackageFile>& files, const std::filesystem::path& dir);

// What differs between `files` and the package under `dir` (a file missing,
// extra in msg/, or with other text), one line each; empty when equal.
std::vector<std::string> compare_package(const std::vector<PackageFile>& files, const std::filesystem::path& dir);

// The DDS IDL of the messages in `msg_dir` as ROS 2 puts them on DDS: module
// <package>::msg::dds_, struct <Name>_, no keys, nested types declared
// before use. Read from the .msg files, as rosidl reads them, not from idl/.
std::string msg_to_dds_idl(const std::filesystem::path& msg_dir, const std::string& package);

// rosidl_adapter's patterns.
bool is_valid_field_name(const std::string& name);
bool is_valid_message_name(const std::string& name);
bool is_valid_constant_name(const std::string& name);

}  // namespace rotorguard::ros2_msgs
