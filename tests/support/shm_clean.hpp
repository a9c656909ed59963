// After a test SIGKILLed a participant: removes the shared-memory files it
// could not, the segments (`fastdds shm clean` finds the zombies) and the
// port files of `domain`, whose numbers are 7400 + 250 domain + offset (RTPS
// well-known ports).
#pragma once

#include <cstdlib>
#include <filesystem>
#include <regex>
#include <string>

namespace rotorguard::testing {

inline void clean_shm(int domain) {
  if (std::system("fastdds shm clean >/dev/null 2>&1") != 0) {
    // Not fatal: the port files below are removed anyway.
  }
  const int lo = 7400 + 250 * domain, hi = lo + 250;
  for (const auto& e : std::filesystem::directory_iterator("/dev/shm")) {
    const std::string name = e.path().filename().string();
    std::smatch m;
    if (std::regex_match(name, m, std::regex(R"((?:sem\.)?fastrtps_port(\d+)(?:_el|_mutex)?)"))) {
      const int port = std::stoi(m[1]);
      if (port >= lo && port < hi) std::filesystem::remove(e.path());
    }
  }
}

// Declared before a test's processes: when the test ends, passed or failed
// (an ASSERT returns early, the processes are killed by their handles), what
// they left of `domain` goes too.
class ShmCleanup {
 public:
  explicit ShmCleanup(int domain) : domain_(domain) {}
  ~ShmCleanup() { clean_shm(domain_); }
  ShmCleanup(const ShmCleanup&) = delete;
  ShmCleanup& operator=(const ShmCleanup&) = delete;

 private:
  int domain_;
};

}  // namespace rotorguard::testing
