// A service instance's share of the vehicles: the vehicle ids it handles, as
// written on its command line (--vehicles 0-15,32 --share 1/2) or as a systemd
// instance name (rotorguard-inference@0-15).
//
// K instances of a service split a fleet by content-filtered topics on the
// samples' vehicle_id key: each reader hands DDS a filter of its ids
// (vehicle_filter.hpp), Fast DDS drops every other sample on arrival, before
// it is deserialised or reaches the service's callback (on the readers' side:
// see Participant::create_writer for why not the writers'). Writers stay as they are (a plant does
// not know how many inference processes listen, and need not), any DDS tool
// without a filter still sees every vehicle, and starting or stopping one
// instance changes nothing for the others. DDS partitions would put the split
// on the writer's side instead: the plant would have to publish each share
// under its own partition and know the shares.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace rotorguard::dds {

class VehicleSet {
 public:
  // Every vehicle.
  VehicleSet() = default;

  // "all", or ids and inclusive ranges separated by commas: "0-15,32,40-47".
  // Throws std::invalid_argument "<origin>: ..." naming the bad part.
  static VehicleSet parse(const std::string& spec, const std::string& origin = "--vehicles");

  // The index-th (0-based) of `count` parts of this set, in id order, the
  // sizes differing by at most one: "0-31" share 1 of 2 is "16-31". "I/N"
  // strings parse with parse_share(). Throws std::invalid_argument for an
  // index out of range, a set of all vehicles (no ids to divide) or a part
  // that would be empty.
  VehicleSet share(int index, int count, const std::string& origin = "--share") const;
  static std::pair<int, int> parse_share(const std::string& spec, const std::string& origin = "--share");

  bool all() const noexcept { return all_; }
  bool contains(std::uint32_t id) const noexcept;
  std::uint64_t size() const noexcept;  // ids in the set (all: 2^32)

  // The same set as a DDS-SQL filter on `field` ("vehicle_id BETWEEN 0 AND 15 OR
  // vehicle_id = 32"; empty for all), for tools that filter with Fast DDS's
  // built-in class.
  std::string filter_expression(const std::string& field = "vehicle_id") const;
  // As parse() reads it: "0-15,32", or "all".
  std::string text() const;

  const std::vector<std::pair<std::uint32_t, std::uint32_t>>& ranges() const noexcept { return ranges_; }

 private:
  bool all_ = true;
  std::vector<std::pair<std::uint32_t, std::uint32_t>> ranges_;  // sorted, disjoint, not adjacent; inclusive
};

}  // namespace rotorguard::dds
