// Mission planner: trapezoidal segments stop at every corner within the speed and
// acceleration limits; missions are pure functions of time and of the seed.
#include "control/mission.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace rotorguard::control {
namespace {

constexpr double kStep = 0.001;  // sampling of the trajectory [s]

MissionConfig square_mission() {
  MissionConfig c;
  c.type = MissionType::kWaypoints;
  c.altitude_m = 3.0;
  c.cruise_speed = 2.0;
  c.max_accel = 1.5;
  c.waypoints = {{{10.0, 0.0, -3.0}, 0.0, 1.0, 0.0},
                 {{10.0, 10.0, -5.0}, 1.57, 0.5, 0.0},
                 {{10.5, 10.0, -5.0}, 3.0, 0.0, 0.0},   // 0.5 m: a triangle profile
                 {{0.0, 0.0, -3.0}, -3.0, 2.0, 4.0}};   // faster per-waypoint speed
  return c;
}

bool same(const Setpoint& a, const Setpoint& b) {
  return a.position == b.position && a.velocity == b.velocity && a.acceleration == b.acceleration &&
         a.yaw == b.yaw;
}

TEST(Mission, HoverTakesOffAndHoldsForever) {
  MissionConfig c;  // hover, 5 m
  const MissionPlanner m(c, Eigen::Vector3d(1.0, 2.0, 0.0), 0.3);
  EXPECT_FALSE(m.done(0.0));
  EXPECT_TRUE(m.setpoint(0.0).position.isApprox(Eigen::Vector3d(1.0, 2.0, 0.0)));
  const double t_end = m.duration();  // 5 m at 1 m/s, 1 m/s^2: 6 s
  EXPECT_NEAR(t_end, 6.0, 1e-9);
  EXPECT_TRUE(m.done(t_end));
  for (double t : {t_end, 100.0, 1e6}) {
    const Setpoint sp = m.setpoint(t);
    EXPECT_TRUE(sp.position.isApprox(Eigen::Vector3d(1.0, 2.0, -5.0)));
    EXPECT_TRUE(sp.velocity.isZero());
    EXPECT_NEAR(sp.yaw, 0.3, 1e-12);
  }
  EXPECT_EQ(m.waypoint_index(1e6), 0u);
}

// A mission taken over in the air (a restarted controller) flies from where
// the vehicle is to the mission's altitude above the ground, not that much
// above the vehicle: at 4.5 m, a 5 m hover climbs 0.5 m and holds.
TEST(Mission, TakenOverInTheAirCountsAltitudeFromTheGround) {
  MissionConfig c;  // hover, 5 m
  const Eigen::Vector3d here(1.0, 2.0, -4.5);
  const MissionPlanner m(c, here, 0.3, 0.0);
  EXPECT_TRUE(m.setpoint(0.0).position.isApprox(here));
  EXPECT_TRUE(m.targets()[0].position.isApprox(Eigen::Vector3d(1.0, 2.0, -5.0)));
  for (double t = 0.0; t <= m.duration(); t += kStep) {
    EXPECT_GE(m.setpoint(t).position.z(), -5.0 - 1e-9) << "above the mission's altitude at t=" << t;
  }
  EXPECT_TRUE(m.setpoint(1e3).position.isApprox(Eigen::Vector3d(1.0, 2.0, -5.0)));
  // Standing at the same point, the take-off altitude counts from there.
  const MissionPlanner standing(c, here, 0.3);
  EXPECT_TRUE(standing.setpoint(1e3).position.isApprox(Eigen::Vector3d(1.0, 2.0, -9.5)));
}

TEST(Mission, TrapezoidStopsAtEachWaypointWithinLimits) {
  const MissionConfig c = square_mission();
  const MissionPlanner m(c, Eigen::Vector3d::Zero());
  ASSERT_EQ(m.targets().size(), 5u);  // take-off point + 4
  const double max_speed = 4.0;       // the fastest segment's own speed
  Setpoint prev = m.setpoint(0.0);
  std::size_t index = 0;
  for (double t = kStep; t <= m.duration() + 1.0; t += kStep) {
    const Setpoint sp = m.setpoint(t);
    const std::size_t k = m.waypoint_index(t);
    EXPECT_LE(sp.velocity.norm(), max_speed + 1e-9);
    EXPECT_LE(sp.acceleration.norm(), c.max_accel + 1e-9);
    // Feed-forward is consistent: position advances by the mean velocity.
    EXPECT_NEAR((sp.position - prev.position).norm(), 0.5 * kStep * (sp.velocity + prev.velocity).norm(), 1e-5);
    if (k != index) {
      // A new segment begins only once the previous target is reached and stopped.
      EXPECT_LT((prev.position - m.targets()[index].position).norm(), 1e-5) << t;
      EXPECT_LT(prev.velocity.norm(), 1e-2) << t;
      index = k;
    }
    prev = sp;
  }
  EXPECT_EQ(index, 4u);
  EXPECT_TRUE(m.done(m.duration()));
  EXPECT_TRUE(m.setpoint(m.duration() + 50.0).position.isApprox(c.waypoints.back().position));
  // Segment 1 cruises at the mission speed; segment 4 at its waypoint's 4 m/s.
  double peak1 = 0.0, peak4 = 0.0;
  for (double t = 0.0; t < m.duration(); t += 0.01) {
    const double v = m.setpoint(t).velocity.norm();
    if (m.waypoint_index(t) == 1) peak1 = std::max(peak1, v);
    if (m.waypoint_index(t) == 4) peak4 = std::max(peak4, v);
  }
  EXPECT_NEAR(peak1, 2.0, 1e-9);
  EXPECT_NEAR(peak4, 4.0, 1e-9);
}

TEST(Mission, CruiseAndCornerLimitsForEverySpeed) {
  for (double v : {0.5, 1.0, 3.0, 8.0}) {
    MissionConfig c = square_mission();
    c.cruise_speed = v;
    for (auto& w : c.waypoints) w.speed = 0.0;
    const MissionPlanner m(c, Eigen::Vector3d::Zero());
    for (double t = 0.0; t < m.duration(); t += 0.005) {
      EXPECT_LE(m.setpoint(t).velocity.norm(), std::max(v, c.takeoff_speed) + 1e-9);
    }
  }
}

TEST(Mission, LandingSegmentTouchesDownAtLandSpeed) {
  // A waypoint on the start's ground level is a landing: descend at land_speed
  // with no final deceleration, then keep a land_speed descent feed-forward.
  MissionConfig c;
  c.type = MissionType::kWaypoints;
  c.waypoints = {{{0.0, 0.0, -5.0}, 0.0, 1.0, 0.0}, {{2.0, 0.0, 0.0}, 0.0, 0.0, 0.0}};
  const MissionPlanner m(c, Eigen::Vector3d::Zero());
  double max_speed_landing = 0.0;
  for (double t = 0.0; t <= m.duration() + 5.0; t += kStep) {
    const Setpoint sp = m.setpoint(t);
    if (m.waypoint_index(t) == 2) max_speed_landing = std::max(max_speed_landing, sp.velocity.norm());
    EXPECT_LE(sp.acceleration.norm(), c.max_accel + 1e-9);
  }
  EXPECT_NEAR(max_speed_landing, c.land_speed, 1e-9);
  EXPECT_TRUE(m.done(m.duration()));
  const Setpoint end = m.setpoint(m.duration() + 100.0);
  EXPECT_TRUE(end.position.isApprox(Eigen::Vector3d(2.0, 0.0, 0.0)));
  EXPECT_TRUE(end.velocity.isApprox(Eigen::Vector3d(0.0, 0.0, c.land_speed)));  // down, NED
  EXPECT_TRUE(end.acceleration.isZero());
}

TEST(Mission, DeterministicInTime) {
  const MissionPlanner a(square_mission(), Eigen::Vector3d::Zero());
  const MissionPlanner b(square_mission(), Eigen::Vector3d::Zero());
  for (double t : {0.0, 1.234, 7.5, 20.0, 33.3, 1e4}) {
    EXPECT_TRUE(same(a.setpoint(t), b.setpoint(t)));
    EXPECT_TRUE(same(a.setpoint(t), a.setpoint(t)));
  }
}

TEST(Mission, LoopRepeatsFromLastToFirst) {
  MissionConfig c = square_mission();
  c.loop = true;
  const MissionPlanner m(c, Eigen::Vector3d::Zero());
  EXPECT_FALSE(m.done(1e6));
  // After the first pass it flies last -> first: the index returns to 1.
  bool back_to_first = false;
  for (double t = m.duration(); t < 3.0 * m.duration(); t += 0.01) {
    if (m.waypoint_index(t) == 1) back_to_first = true;
    EXPECT_LE(m.setpoint(t).velocity.norm(), 4.0 + 1e-9);
  }
  EXPECT_TRUE(back_to_first);
}

TEST(Mission, RandomSameSeedSameMissionOtherSeedDiffers) {
  MissionConfig c;
  c.type = MissionType::kRandom;
  c.random.seed = 42;
  c.random.count = 6;
  const Eigen::Vector3d start(5.0, -5.0, 0.0);
  const MissionPlanner a(c, start);
  const MissionPlanner b(c, start);
  c.random.seed = 43;
  const MissionPlanner other(c, start);
  ASSERT_EQ(a.targets().size(), 7u);
  bool differs = false;
  for (std::size_t i = 1; i < a.targets().size(); ++i) {
    const Waypoint& w = a.targets()[i];
    EXPECT_EQ(w.position, b.targets()[i].position);
    EXPECT_EQ(w.speed, b.targets()[i].speed);
    differs = differs || w.position != other.targets()[i].position;
    // Inside the box and the altitude band around the start.
    EXPECT_LE(std::abs(w.position.x() - start.x()), c.random.box_m);
    EXPECT_LE(std::abs(w.position.y() - start.y()), c.random.box_m);
    EXPECT_GE(-w.position.z(), c.random.min_alt);
    EXPECT_LE(-w.position.z(), c.random.max_alt);
    EXPECT_GE(w.speed, c.random.min_speed);
    EXPECT_LE(w.speed, c.random.max_speed);
  }
  EXPECT_TRUE(differs);
  for (double t = 0.0; t < a.duration(); t += 0.37) EXPECT_TRUE(same(a.setpoint(t), b.setpoint(t)));
}

TEST(Mission, ParseFromYaml) {
  const YAML::Node node = YAML::Load(
      "type: waypoints\n"
      "altitude_m: 2.0\n"
      "cruise_speed: 1.5\n"
      "waypoints:\n"
      "  - {position: [1.0, 2.0, -3.0], yaw: 0.5, hold_s: 1.0}\n"
      "  - {position: [4.0, 2.0, -3.0]}\n"
      "loop: true\n");
  const MissionConfig c = parse_mission(node, "scenario.yaml", "mission");
  EXPECT_EQ(c.type, MissionType::kWaypoints);
  EXPECT_DOUBLE_EQ(c.altitude_m, 2.0);
  EXPECT_DOUBLE_EQ(c.cruise_speed, 1.5);
  EXPECT_DOUBLE_EQ(c.max_accel, 1.0);  // default
  ASSERT_EQ(c.waypoints.size(), 2u);
  EXPECT_EQ(c.waypoints[0].position, Eigen::Vector3d(1.0, 2.0, -3.0));
  EXPECT_DOUBLE_EQ(c.waypoints[0].yaw, 0.5);
  EXPECT_DOUBLE_EQ(c.waypoints[1].hold_s, 0.0);
  EXPECT_TRUE(c.loop);

  const MissionConfig r = parse_mission(YAML::Load("type: random\nrandom: {seed: 7, count: 3}\n"), "s.yaml");
  EXPECT_EQ(r.type, MissionType::kRandom);
  EXPECT_EQ(r.random.seed, 7u);
  EXPECT_EQ(r.random.count, 3);

  EXPECT_THROW(parse_mission(YAML::Load("type: waypoints\n"), "s.yaml"), config::ConfigError);
  EXPECT_THROW(parse_mission(YAML::Load("type: circle\n"), "s.yaml"), config::ConfigError);
  EXPECT_THROW(parse_mission(YAML::Load("type: random\nrandom: {min_alt: 9, max_alt: 3}\n"), "s.yaml"),
               config::ConfigError);
}

}  // namespace
}  // namespace rotorguard::control
