#include "dds/vehicle_set.hpp"

#include <gtest/gtest.h>

#include <set>
#include <stdexcept>

namespace rotorguard::dds {
namespace {

std::string error_of(const std::string& spec) {
  try {
    VehicleSet::parse(spec);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(VehicleSet, ParsesIdsAndRangesAndMergesThem) {
  const VehicleSet s = VehicleSet::parse("40-47,3,0-2,5,6-9");
  EXPECT_EQ(s.text(), "0-3,5-9,40-47");
  EXPECT_EQ(s.size(), 17u);
  EXPECT_TRUE(s.contains(0));
  EXPECT_TRUE(s.contains(3));
  EXPECT_FALSE(s.contains(4));
  EXPECT_TRUE(s.contains(47));
  EXPECT_FALSE(s.contains(48));
  EXPECT_EQ(s.filter_expression(), "vehicle_id BETWEEN 0 AND 3 OR vehicle_id BETWEEN 5 AND 9 OR vehicle_id BETWEEN 40 AND 47");
  EXPECT_EQ(VehicleSet::parse("7").filter_expression(), "vehicle_id = 7");
  EXPECT_EQ(VehicleSet::parse("4294967295").text(), "4294967295");
  const VehicleSet all = VehicleSet::parse("all");
  EXPECT_TRUE(all.all());
  EXPECT_TRUE(all.contains(123456));
  EXPECT_EQ(all.filter_expression(), "");
}

TEST(VehicleSet, RefusesWhatIsNotASet) {
  EXPECT_EQ(error_of(""), "--vehicles: empty; 'all' or ids and ranges such as 0-15,32");
  EXPECT_EQ(error_of("0-15,"), "--vehicles '0-15,': '' is not a vehicle id");
  EXPECT_EQ(error_of("a-3"), "--vehicles 'a-3': 'a' is not a vehicle id");
  EXPECT_EQ(error_of("9-3"), "--vehicles '9-3': range '9-3' ends before it starts");
  EXPECT_EQ(error_of("4294967296"), "--vehicles '4294967296': vehicle id 4294967296 is beyond 4294967295");
  EXPECT_EQ(error_of("-1"), "--vehicles '-1': '' is not a vehicle id");
}

// N shares of a set cover every id exactly once, in near-equal parts.
TEST(VehicleSet, SharesCoverEveryVehicleExactlyOnce) {
  const VehicleSet fleet = VehicleSet::parse("0-9,20-31,100");
  for (int n = 1; n <= 23; ++n) {
    std::multiset<std::uint32_t> seen;
    std::uint64_t smallest = ~0ull, largest = 0;
    for (int i = 0; i < n; ++i) {
      const VehicleSet part = fleet.share(i, n);
      smallest = std::min(smallest, part.size());
      largest = std::max(largest, part.size());
      for (const auto& [lo, hi] : part.ranges())
        for (std::uint32_t id = lo; id <= hi; ++id) seen.insert(id);
    }
    ASSERT_EQ(seen.size(), fleet.size()) << n << " shares";
    for (std::uint32_t id : seen) {
      EXPECT_TRUE(fleet.contains(id));
      EXPECT_EQ(seen.count(id), 1u) << id;
    }
    EXPECT_LE(largest - smallest, 1u) << n << " shares";
  }
  EXPECT_EQ(VehicleSet::parse("0-31").share(1, 2).text(), "16-31");
  EXPECT_EQ(fleet.share(1, 2).text(), "21-31,100");  // ids 11 .. 22 of the 23
}

TEST(VehicleSet, RefusesSharesThatCannotBe) {
  EXPECT_EQ(VehicleSet::parse_share("1/2"), std::make_pair(1, 2));
  EXPECT_THROW(VehicleSet::parse_share("2/2"), std::invalid_argument);
  EXPECT_THROW(VehicleSet::parse_share("1"), std::invalid_argument);
  EXPECT_THROW(VehicleSet::parse_share("0/0"), std::invalid_argument);
  EXPECT_THROW(VehicleSet::parse_share("x/2"), std::invalid_argument);
  EXPECT_THROW(VehicleSet().share(0, 2), std::invalid_argument);        // all: nothing to count
  EXPECT_THROW(VehicleSet::parse("1-2").share(0, 3), std::invalid_argument);  // would be empty
}

}  // namespace
}  // namespace rotorguard::dds
