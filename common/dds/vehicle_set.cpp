#include "dds/vehicle_set.hpp"

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <limits>
#include <stdexcept>

namespace rotorguard::dds {
namespace {

std::uint32_t parse_id(const std::string& text, const std::string& origin, const std::string& spec) {
  if (text.empty() || text.find_first_not_of("0123456789") != std::string::npos) {
    throw std::invalid_argument(origin + " '" + spec + "': '" + text + "' is not a vehicle id");
  }
  errno = 0;
  const unsigned long long v = std::strtoull(text.c_str(), nullptr, 10);
  if (errno == ERANGE || v > std::numeric_limits<std::uint32_t>::max()) {
    throw std::invalid_argument(origin + " '" + spec + "': vehicle id " + text + " is beyond 4294967295");
  }
  return static_cast<std::uint32_t>(v);
}

}  // namespace

VehicleSet VehicleSet::parse(const std::string& spec, const std::string& origin) {
  if (spec == "all") return {};
  if (spec.empty()) throw std::invalid_argument(origin + ": empty; 'all' or ids and ranges such as 0-15,32");
  VehicleSet s;
  s.all_ = false;
  std::size_t at = 0;
  while (at <= spec.size()) {
    const std::size_t comma = std::min(spec.find(',', at), spec.size());
    const std::string part = spec.substr(at, comma - at);
    const std::size_t dash = part.find('-');
    const std::uint32_t lo = parse_id(part.substr(0, dash), origin, spec);
    const std::uint32_t hi = dash == std::string::npos ? lo : parse_id(part.substr(dash + 1), origin, spec);
    if (hi < lo) throw std::invalid_argument(origin + " '" + spec + "': range '" + part + "' ends before it starts");
    s.ranges_.emplace_back(lo, hi);
    at = comma + 1;
  }
  std::sort(s.ranges_.begin(), s.ranges_.end());
  std::vector<std::pair<std::uint32_t, std::uint32_t>> merged;
  for (const auto& r : s.ranges_) {
    if (!merged.empty() && std::uint64_t(r.first) <= std::uint64_t(merged.back().second) + 1) {
      merged.back().second = std::max(merged.back().second, r.second);
    } else {
      merged.push_back(r);
    }
  }
  s.ranges_ = std::move(merged);
  return s;
}

std::pair<int, int> VehicleSet::parse_share(const std::string& spec, const std::string& origin) {
  const std::size_t slash = spec.find('/');
  const auto number = [&](const std::string& t) {
    if (t.empty() || t.size() > 6 || t.find_first_not_of("0123456789") != std::string::npos) {
      throw std::invalid_argument(origin + " '" + spec + "': expected I/N, the I-th (from 0) of N shares");
    }
    return std::atoi(t.c_str());
  };
  if (slash == std::string::npos) number("");
  const int index = number(spec.substr(0, slash)), count = number(spec.substr(slash + 1));
  if (count < 1 || index >= count) {
    throw std::invalid_argument(origin + " '" + spec + "': share " + std::to_string(index) + " of " +
                                std::to_string(count) + " does not exist (I is 0 .. N-1)");
  }
  return {index, count};
}

VehicleSet VehicleSet::share(int index, int count, const std::string& origin) const {
  if (count < 1 || index < 0 || index >= count) {
    throw std::invalid_argument(origin + ": share " + std::to_string(index) + " of " + std::to_string(count) +
                                " does not exist");
  }
  if (all_) {
    throw std::invalid_argument(origin + ": shares divide the ids of --vehicles (e.g. --vehicles 0-31 --share 0/2); "
                                "all vehicles have none to count");
  }
  const std::uint64_t n = size();
  const std::uint64_t from = n * std::uint64_t(index) / std::uint64_t(count);
  const std::uint64_t to = n * std::uint64_t(index + 1) / std::uint64_t(count);  // [from, to) in id order
  if (from == to) {
    throw std::invalid_argument(origin + ": share " + std::to_string(index) + " of " + std::to_string(count) + " of " +
                                text() + " (" + std::to_string(n) + " vehicles) would be empty");
  }
  VehicleSet out;
  out.all_ = false;
  std::uint64_t seen = 0;
  for (const auto& [lo, hi] : ranges_) {
    const std::uint64_t len = std::uint64_t(hi) - lo + 1;
    const std::uint64_t a = std::max(from, seen), b = std::min(to, seen + len);
    if (a < b) out.ranges_.emplace_back(static_cast<std::uint32_t>(lo + (a - seen)), static_cast<std::uint32_t>(lo + (b - seen) - 1));
    seen += len;
  }
  return out;
}

bool VehicleSet::contains(std::uint32_t id) const noexcept {
  if (all_) return true;
  auto it = std::upper_bound(ranges_.begin(), ranges_.end(), std::make_pair(id, std::numeric_limits<std::uint32_t>::max()));
  return it != ranges_.begin() && std::prev(it)->second >= id;
}

std::uint64_t VehicleSet::size() const noexcept {
  if (all_) return std::uint64_t(1) << 32;
  std::uint64_t n = 0;
  for (const auto& [lo, hi] : ranges_) n += std::uint64_t(hi) - lo + 1;
  return n;
}

std::string VehicleSet::filter_expression(const std::string& field) const {
  if (all_) return {};
  std::string out;
  for (const auto& [lo, hi] : ranges_) {
    if (!out.empty()) out += " OR ";
    out += lo == hi ? field + " = " + std::to_string(lo)
                    : field + " BETWEEN " + std::to_string(lo) + " AND " + std::to_string(hi);
  }
  return out;
}

std::string VehicleSet::text() const {
  if (all_) return "all";
  std::string out;
  for (const auto& [lo, hi] : ranges_) {
    if (!out.empty()) out += ',';
    out += std::to_string(lo);
    if (hi != lo) out += "-" + std::to_string(hi);
  }
  return out;
}

}  // namespace rotorguard::dds
