// Test support: start the real rotorguard binaries as child processes
// (process::Child: output to a log file, waited for with a timeout, never
// left running), in scratch directories removed afterwards.
#pragma once

#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "process/process.hpp"

namespace rotorguard::testing {

inline std::string bin(const std::string& name) { return std::string(ROTORGUARD_BIN_DIR) + "/" + name; }
inline std::string source(const std::string& rel) { return std::string(ROTORGUARD_SOURCE_DIR) + "/" + rel; }

// A scratch directory removed at destruction.
class TempDir {
 public:
  TempDir() {
    std::string tmpl = (std::filesystem::temp_directory_path() / "rotorguard-test-XXXXXX").string();
    if (!mkdtemp(tmpl.data())) throw std::runtime_error("mkdtemp failed");
    path_ = tmpl;
  }
  ~TempDir() {
    if (std::getenv("ROTORGUARD_KEEP_TEST_DIRS")) return;
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  std::string file(const std::string& name, const std::string& content) const {
    const std::string p = path_ + "/" + name;
    std::ofstream(p) << content;
    return p;
  }
  std::string path(const std::string& name) const { return path_ + "/" + name; }
  const std::string& dir() const { return path_; }

 private:
  std::string path_;
};

// The project's process library owns the children (common/process).
using process::Child;
using process::ExitStatus;

// Runs one of the project's tools (bin/NAME ARGS...) to its end (up to a
// minute), its output in DIR/NAME.log and in *log.
inline ExitStatus run_tool(const TempDir& dir, const std::string& name, std::vector<std::string> args,
                           std::string* log) {
  args.insert(args.begin(), bin(name));
  Child c(args, dir.path(name + ".log"));
  const ExitStatus st = c.wait(std::chrono::seconds(60));
  *log = c.log();
  return st;
}

}  // namespace rotorguard::testing
