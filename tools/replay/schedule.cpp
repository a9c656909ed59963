#include <algorithm>

#include "replay/replay.hpp"

namespace rotorguard::replay {
namespace {
constexpr std::uint64_t kLandDetectedPeriodNs = 1'000'000'000;  // PX4 repeats its land state about once a second
}  // namespace

std::vector<Due> schedule(const std::vector<Flight>& fl, bool px4_repeat) {
  std::vector<Due> due;
  for (std::size_t f = 0; f < fl.size(); ++f) {
    const std::uint64_t first = fl[f].imu.front().stamp_ns, last = fl[f].imu.back().stamp_ns;
    for (std::size_t k = 0; k < fl[f].imu.size(); ++k) due.push_back({fl[f].imu[k].stamp_ns - first, f, k});
    // Each phase report at its time (one before the first sample at the
    // start); as PX4 the state so far again every second.
    const auto& ph = fl[f].phases;
    for (std::size_t k = 0; k < ph.size(); ++k) {
      if (ph[k].first > last) break;
      const std::uint64_t at = ph[k].first > first ? ph[k].first - first : 0;
      due.push_back({at, f, k, true});
      if (!px4_repeat) continue;
      const std::uint64_t until = k + 1 < ph.size() ? std::min(ph[k + 1].first, last) : last;
      for (std::uint64_t t = std::max(ph[k].first, first) + kLandDetectedPeriodNs; t < until; t += kLandDetectedPeriodNs)
        due.push_back({t - first, f, k, true});
    }
  }
  std::stable_sort(due.begin(), due.end(), [](const Due& a, const Due& b) { return a.at_ns < b.at_ns; });
  return due;
}

}  // namespace rotorguard::replay
