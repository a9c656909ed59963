// The propellers' residual imbalance in closed form (dynamics::ImbalanceModel)
// gives the IMU the spectrum the integrated imbalance gives it.
//
// The Iris hovers at 5 m under the cascaded controller for 8 s, once with
// every rotor's imbalance resolved by CVODE and once in closed form, with the
// same seed. Over 2-8 s the amplitude spectra (Hann window, 1/6 Hz bins) are
// compared per group of channels: the in-plane gyro (x and y together) and
// specific force (x, y), and the z axes. The rotating forces of the two
// propeller senses add to an ellipse whose split between x and y follows the
// rotors' relative phases, which drift apart differently in the two runs; their
// sum does not.
//  - Without IMU noise (the lines themselves): the once-per-revolution lines
//    around the hover rotor speed (110-145 Hz) have the same band power and
//    the strongest at the same frequency; below the band (the controller's
//    motion) the same power too.
//  - With the vehicle's IMU noise (what a detector sees): the same band and
//    below-band powers.
// The lines must stand above what noise would put in the band, or the
// comparison would say nothing.
// One difference is expected, and only in the resolved run: the controller
// reads the true state at 250 Hz, which there carries the 126 Hz vibration;
// sampled, it aliases to 250 - 126 Hz, and the commanded thrust beats with the
// propeller at |2 f_rotor - f_control| (2.6 Hz). An autopilot filters its gyro
// before its rate loop; the closed form leaves the state free of the lines,
// as if filtered. That beat band (f_beat / 2 to 2 f_beat) is left out of the
// below-band comparison and shown apart.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <complex>
#include <vector>

#include "control/cascade.hpp"
#include "plant/plant.hpp"

namespace rotorguard {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kImuRate = 500.0;
constexpr double kFlight = 8.0, kFrom = 2.0;  // [s]
constexpr double kBandLo = 110.0, kBandHi = 145.0;  // [Hz]: the lines at hover
const char* const kChannels[6] = {"gyro x", "gyro y", "gyro z", "force x", "force y", "force z"};

struct Flight : plant::PlantOutput {
  std::vector<std::array<double, 6>> imu;
  dynamics::RigidBodyState state;
  void on_imu(std::uint32_t, std::uint64_t ns, std::uint64_t, const dynamics::ImuReading& r,
              const dynamics::FaultLabel&) override {
    if (static_cast<double>(ns) * 1e-9 < kFrom - 1e-9) return;
    imu.push_back({r.gyro.x(), r.gyro.y(), r.gyro.z(), r.specific_force.x(), r.specific_force.y(), r.specific_force.z()});
  }
  void on_state(std::uint32_t, std::uint64_t, const dynamics::RigidBodyState& s) override { state = s; }
  void on_event(std::uint32_t, std::uint64_t, plant::EventKind, double, const std::string&) override {}
};

Flight fly(dynamics::ImbalanceModel model, bool noise) {
  plant::PlantConfig cfg;
  cfg.duration_s = kFlight;
  cfg.seed = 11;
  cfg.imu_rate_hz = kImuRate;
  cfg.imbalance = model;
  plant::VehicleSpec v;
  v.start_position = {0, 0, -5};
  if (!noise) v.params.imu = dynamics::ImuParams{0, 0, 0, 0};
  cfg.vehicles.push_back(v);
  Flight f;
  plant::Plant p(cfg, f);
  control::CascadedController c(v.params, control::ControllerGains{});
  control::Setpoint sp;
  sp.position = v.start_position;
  p.start();
  while (!p.duration_elapsed() && p.flying(0)) {
    p.set_command(0, c.update(f.state, sp, 1.0 / cfg.control_rate_hz));
    p.step();
  }
  return f;
}

// |X(f)|^2 of a group of channels, summed, each Hann-windowed, mean removed, bins 0..N/2.
std::vector<double> power(const Flight& f, const std::vector<int>& channels) {
  const std::size_t n = f.imu.size();
  std::vector<double> out(n / 2 + 1, 0.0);
  std::vector<std::complex<double>> twiddle(n);
  for (std::size_t i = 0; i < n; ++i) twiddle[i] = std::polar(1.0, -2 * kPi * static_cast<double>(i) / static_cast<double>(n));
  for (int ch : channels) {
    double mean = 0;
    for (const auto& s : f.imu) mean += s[std::size_t(ch)];
    mean /= static_cast<double>(n);
    std::vector<double> x(n);
    for (std::size_t i = 0; i < n; ++i) {
      const double w = 0.5 - 0.5 * std::cos(2 * kPi * static_cast<double>(i) / static_cast<double>(n - 1));
      x[i] = w * (f.imu[i][std::size_t(ch)] - mean);
    }
    for (std::size_t k = 0; k < out.size(); ++k) {
      std::complex<double> X = 0;
      for (std::size_t i = 0; i < n; ++i) X += x[i] * twiddle[(k * i) % n];
      out[k] += std::norm(X);
    }
  }
  return out;
}

struct Band {
  double line_power = 0, peak_hz = 0, below_power = 0, beat_power = 0;
};

// The beat band's edges [Hz] (see above): 126.3 Hz at hover, 250 Hz control.
constexpr double kBeat = 2 * 126.3 - 250.0;
constexpr double kBeatLo = kBeat / 2, kBeatHi = 2 * kBeat;

Band band(const std::vector<double>& p, std::size_t n) {
  Band b;
  const double df = kImuRate / static_cast<double>(n);
  double peak = -1;
  for (std::size_t k = 1; k < p.size(); ++k) {
    const double hz = static_cast<double>(k) * df;
    if (hz >= kBandLo && hz <= kBandHi) {
      b.line_power += p[k];
      if (p[k] > peak) peak = p[k], b.peak_hz = hz;
    } else if (hz >= kBeatLo && hz <= kBeatHi) {
      b.beat_power += p[k];
    } else if (hz < kBandLo) {
      b.below_power += p[k];
    }
  }
  return b;
}

// What the noise alone puts in the band: the noisy flight's median bin above
// 160 Hz (no line there), times the band's bins.
double noise_in_band(const std::vector<double>& p, std::size_t n) {
  const double df = kImuRate / static_cast<double>(n);
  std::vector<double> above;
  for (std::size_t k = 1; k < p.size(); ++k) {
    if (static_cast<double>(k) * df > 160.0) above.push_back(p[k]);
  }
  std::nth_element(above.begin(), above.begin() + long(above.size() / 2), above.end());
  return above[above.size() / 2] * (kBandHi - kBandLo) / df;
}

struct Group {
  const char* name;
  std::vector<int> channels;
  bool has_lines;  // the in-plane forces and their torques; z's lines are far weaker
};
// The rotors' hubs are in the body's x-y plane: an in-plane force there has a
// torque about z alone, and gyro x and y see no line to speak of.
const Group kGroups[] = {{"gyro x+y", {0, 1}, false},
                         {"gyro z", {2}, true},
                         {"force x+y", {3, 4}, true},
                         {"force z", {5}, false}};

TEST(ImbalanceSpectrum, ClosedFormGivesTheImuTheSpectrumOfTheResolvedImbalance) {
  const Flight resolved = fly(dynamics::ImbalanceModel::kResolved, false);
  const Flight closed = fly(dynamics::ImbalanceModel::kClosedForm, false);
  const Flight resolved_noisy = fly(dynamics::ImbalanceModel::kResolved, true);
  const Flight closed_noisy = fly(dynamics::ImbalanceModel::kClosedForm, true);
  const std::size_t n = static_cast<std::size_t>((kFlight - kFrom) * kImuRate) + 1;
  for (const Flight* f : {&resolved, &closed, &resolved_noisy, &closed_noisy}) ASSERT_EQ(f->imu.size(), n);
  const double df = kImuRate / static_cast<double>(n);
  for (const Group& g : kGroups) {
    SCOPED_TRACE(g.name);
    const Band r = band(power(resolved, g.channels), n), c = band(power(closed, g.channels), n);
    const std::vector<double> rn_power = power(resolved_noisy, g.channels);
    const Band rn = band(rn_power, n), cn = band(power(closed_noisy, g.channels), n);
    const double noise = noise_in_band(rn_power, n);
    std::printf("%-9s  noise-free: lines %.3e vs %.3e at %.2f vs %.2f Hz (noise would put %.1e there), below "
                "%.2e vs %.2e, beat %.2e vs %.2e; noisy: lines %.3e vs %.3e, below %.3e vs %.3e, beat %.2e vs %.2e\n",
                g.name, r.line_power, c.line_power, r.peak_hz, c.peak_hz, noise, r.below_power, c.below_power,
                r.beat_power, c.beat_power, rn.line_power, cn.line_power, rn.below_power, cn.below_power,
                rn.beat_power, cn.beat_power);
    if (g.has_lines) {
      EXPECT_GT(r.line_power, 4 * noise) << "the lines are lost in the noise: the comparison says nothing";
      EXPECT_NEAR(c.line_power / r.line_power, 1.0, 0.05);
      EXPECT_NEAR(c.peak_hz, r.peak_hz, 1.01 * df);
    }
    // Below the band (the beat apart), noise-free: nothing in either beside the noisy flight's motion.
    EXPECT_LT(r.below_power, 0.01 * rn.below_power);
    EXPECT_LT(c.below_power, 0.01 * rn.below_power);
    EXPECT_LE(c.beat_power, r.beat_power);  // the closed form adds no beat of its own
    EXPECT_NEAR(cn.line_power / rn.line_power, 1.0, 0.05);
    EXPECT_NEAR(cn.below_power / rn.below_power, 1.0, 0.02);
  }
}

}  // namespace
}  // namespace rotorguard
