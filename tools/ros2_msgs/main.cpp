// rotorguard-ros2-msgs: rotorguard's IDL (idl/*.idl) as the ROS 2 message
// package rotorguard_msgs (idl_to_msg.hpp), so that ROS 2 tools read the
// topics of services started with --ros2-names also|only.
#include <cstdio>
#include <fstream>

#include "ros2_msgs/idl_to_msg.hpp"
#include "util/app.hpp"
#include "config/print_schema.hpp"

namespace rm = rotorguard::ros2_msgs;

int main(int argc, char** argv) {
  CLI::App app{"rotorguard's IDL as the ROS 2 message package rotorguard_msgs (package.xml, CMakeLists.txt, msg/*.msg)"};
  std::string idl_dir = "idl", out, check, dds_idl, msg_dir;
  rm::PackageOptions options;
  app.add_option("--idl", idl_dir, "Directory whose *.idl files (not its subdirectories') become messages")
      ->capture_default_str();
  app.add_option("--out", out, "Write the package into this directory (msg/*.msg that no struct makes are removed)");
  app.add_option("--check", check,
                 "Compare the package in this directory with what the IDL gives; exit 1 and list what differs");
  app.add_option("--version", options.version, "The package's version")->capture_default_str();
  app.add_option("--dds-idl", dds_idl,
                 "Instead: write the DDS IDL of --msg-dir's messages as ROS 2 puts them on DDS "
                 "(rotorguard_msgs::msg::dds_::Name_, keyless) into this file");
  app.add_option("--msg-dir", msg_dir, "The .msg files for --dds-idl");
  rotorguard::config::add_print_schema(app, "rotorguard-ros2-msgs", {});
  return rotorguard::util::run_main(app, argc, argv, [&] {
    if (!dds_idl.empty()) {
      if (msg_dir.empty()) throw std::invalid_argument("--dds-idl needs --msg-dir");
      const std::string text = rm::msg_to_dds_idl(msg_dir, options.name);
      std::ofstream f(dds_idl, std::ios::binary);
      f << text;
      if (!f) throw std::runtime_error("cannot write " + dds_idl);
      return 0;
    }
    if (out.empty() && check.empty()) throw std::invalid_argument("give --out DIR or --check DIR (or --dds-idl)");
    const auto files = rm::generate_package(idl_dir, options);
    if (!out.empty()) rm::write_package(files, out);
    if (!check.empty()) {
      const auto diffs = rm::compare_package(files, check);
      for (const auto& d : diffs) std::fprintf(stderr, "%s/%s\n", check.c_str(), d.c_str());
      if (!diffs.empty()) {
        std::fprintf(stderr, "%s is stale: cmake --build build --target rotorguard_msgs_update rewrites it\n",
                     check.c_str());
        return 1;
      }
    }
    return 0;
  });
}
