// A vehicle the integrator cannot carry further ends alone: CVODE failing on
// one vehicle (here a vehicle whose inertia is not a number, which no vehicle
// file passes but a bug could make) gives that vehicle a SIM_FAILED event with
// CVODE's reason and a final state, and the plant's other vehicle flies its
// whole run to the end as if it had been alone.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "control/cascade.hpp"
#include "plant/plant.hpp"

namespace rotorguard {
namespace {

struct Events : plant::PlantOutput {
  std::map<std::uint32_t, dynamics::RigidBodyState> last;
  std::map<std::uint32_t, std::uint64_t> imu;
  struct Event {
    std::uint32_t vehicle;
    std::uint64_t stamp_ns;
    plant::EventKind kind;
    std::string detail;
  };
  std::vector<Event> events;
  void on_imu(std::uint32_t v, std::uint64_t, std::uint64_t, const dynamics::ImuReading&,
              const dynamics::FaultLabel&) override {
    ++imu[v];
  }
  void on_state(std::uint32_t v, std::uint64_t, const dynamics::RigidBodyState& s) override { last[v] = s; }
  void on_event(std::uint32_t v, std::uint64_t ns, plant::EventKind k, double, const std::string& d) override {
    events.push_back({v, ns, k, d});
  }
  int count(std::uint32_t v, plant::EventKind k) const {
    int n = 0;
    for (const auto& e : events) n += e.vehicle == v && e.kind == k ? 1 : 0;
    return n;
  }
};

// Two vehicles hovering at 5 m for 3 s; vehicle 2's inertia NaN if `broken`.
Events fly(bool broken, plant::Plant** out_plant = nullptr) {
  plant::PlantConfig cfg;
  cfg.duration_s = 3.0;
  for (std::uint32_t id : {1u, 2u}) {
    plant::VehicleSpec v;
    v.id = id;
    v.start_position = {5.0 * id, 0, -5};
    v.seed = 7;  // each flies the same alone or together
    if (broken && id == 2) v.params.inertia.x() = std::numeric_limits<double>::quiet_NaN();
    cfg.vehicles.push_back(v);
  }
  Events out;
  plant::Plant p(cfg, out);
  const dynamics::VehicleParams iris = dynamics::VehicleParams::iris();
  control::CascadedController c1(iris, control::ControllerGains{}), c2(iris, control::ControllerGains{});
  control::Setpoint sp1, sp2;
  sp1.position = {5, 0, -5};
  sp2.position = {10, 0, -5};
  p.start();
  while (!p.duration_elapsed() && p.flying_count() > 0) {
    if (p.flying(0)) p.set_command(0, c1.update(out.last[1], sp1, 0.004));
    if (p.flying(1)) p.set_command(1, c2.update(out.last[2], sp2, 0.004));
    p.step();
  }
  EXPECT_EQ(p.failed_count(), broken ? 1u : 0u);
  EXPECT_EQ(p.flying_count(), broken ? 1u : 2u);
  p.finish();
  return out;
}

TEST(SimFailure, OneVehiclesIntegratorFailureEndsThatVehicleAlone) {
  const Events ok = fly(false);
  const Events bad = fly(true);
  ASSERT_EQ(bad.count(2, plant::EventKind::kSimFailed), 1);
  const auto failed = std::find_if(bad.events.begin(), bad.events.end(),
                                   [](const Events::Event& e) { return e.kind == plant::EventKind::kSimFailed; });
  EXPECT_EQ(failed->detail.rfind("CVODE CVode failed (flag ", 0), 0u) << failed->detail;
  // CVODE's own reason follows, kept from its error handler (not printed to stderr).
  const std::size_t colon = failed->detail.find(" s: CVode: ");
  ASSERT_NE(colon, std::string::npos) << failed->detail;
  EXPECT_GT(failed->detail.size(), colon + 12) << failed->detail;
  EXPECT_LE(failed->stamp_ns, 100'000'000u) << "it fails in its first steps";
  EXPECT_EQ(bad.count(2, plant::EventKind::kFinished), 0) << "a failed vehicle does not finish";
  EXPECT_EQ(bad.last.at(2).phase, dynamics::Phase::kFinished) << "its last state tells a controller it is over";
  // Vehicle 1 flies its whole run, sample for sample as beside a healthy vehicle 2.
  EXPECT_EQ(bad.count(1, plant::EventKind::kSimFailed), 0);
  EXPECT_EQ(bad.count(1, plant::EventKind::kFinished), 1);
  EXPECT_EQ(bad.imu.at(1), ok.imu.at(1));
  EXPECT_EQ(ok.imu.at(1), 1500u) << "3 s at 500 Hz";
  EXPECT_EQ(bad.last.at(1).position, ok.last.at(1).position);
  EXPECT_NEAR(bad.last.at(1).position.z(), -5.0, 0.1);
  EXPECT_LT(bad.imu.count(2) ? bad.imu.at(2) : 0u, ok.imu.at(2));
}

}  // namespace
}  // namespace rotorguard
