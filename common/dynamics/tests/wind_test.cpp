// Dryden turbulence against MIL-F-8785C: variances of u, v, w and the u
// component's correlation time. Long runs keep the statistical error small:
// with N correlation times in a run, the sample variance of a Gauss-Markov
// process has a relative standard deviation of about sqrt(2/N); the tolerances
// below are about 4 of those.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "dynamics/wind.hpp"

namespace rotorguard::dynamics {
namespace {

TEST(Dryden, ScalesFollowTheLowAltitudeForm) {
  double L_u, L_w, s_u, s_w;
  DrydenTurbulence::scales(100 * 0.3048, 15.0, L_u, L_w, s_u, s_w);  // 100 ft, W20 = 15 m/s
  EXPECT_NEAR(L_w, 100 * 0.3048, 1e-9);
  EXPECT_NEAR(L_u, 100 / std::pow(0.177 + 0.0823, 1.2) * 0.3048, 1e-9);
  EXPECT_NEAR(s_w, 1.5, 1e-12);
  EXPECT_NEAR(s_u, 1.5 / std::pow(0.177 + 0.0823, 0.4), 1e-12);
}

TEST(Dryden, VariancesMatchTheIntensities) {
  const double h = 10.0, V = 10.0, dt = 0.01, w20 = 10.0;
  WindParams p;
  p.speed = 0.0;
  p.turbulence_w20 = w20;
  DrydenTurbulence t(p, 3);
  double L_u, L_w, s_u, s_w;
  DrydenTurbulence::scales(h, w20, L_u, L_w, s_u, s_w);
  const int n = 4'000'000;  // 40000 s: ~6000 u and ~40000 w correlation times
  double su = 0, sv = 0, sw = 0, lag = 0;
  const int k_lag = static_cast<int>(std::lround(L_u / V / dt));
  std::vector<double> us(n);
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d g = t.step(dt, h, V);
    us[i] = g.x();  // p.direction = 0: the wind blows from north, u along -x... sign irrelevant for moments
    su += g.x() * g.x();
    sv += g.y() * g.y();
    sw += g.z() * g.z();
  }
  for (int i = 0; i + k_lag < n; ++i) lag += us[i] * us[i + k_lag];
  su /= n;
  sv /= n;
  sw /= n;
  lag /= (n - k_lag);
  EXPECT_NEAR(std::sqrt(su), s_u, 0.05 * s_u);
  EXPECT_NEAR(std::sqrt(sv), s_u, 0.05 * s_u);
  EXPECT_NEAR(std::sqrt(sw), s_w, 0.05 * s_w);
  // First-order u: autocorrelation e^-1 one time constant L_u / V later.
  EXPECT_NEAR(lag / su, std::exp(-1.0), 0.05);
}

TEST(Dryden, SteadyWindBlowsFromItsDirection) {
  WindParams p;
  p.speed = 5.0;
  p.direction = 3.14159265358979323846 / 2;  // from the east
  DrydenTurbulence t(p, 1);
  const Eigen::Vector3d w = t.step(0.01, 10, 0);
  EXPECT_NEAR(w.x(), 0.0, 1e-12);
  EXPECT_NEAR(w.y(), -5.0, 1e-12);  // moving west
}

}  // namespace
}  // namespace rotorguard::dynamics
