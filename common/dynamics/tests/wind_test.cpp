// Wind against MIL-F-8785C: the Dryden turbulence's intensities, correlations
// and spectra, the 1-cosine discrete gusts, wind changes mid-flight and the
// YAML side (wind_schema(), wind_from()).
//
// The statistical tests run long enough that each tolerance is at least four
// standard errors of its estimate (worked out next to each), so with fixed seeds
// they pass for the right reason and a 30% error in a time constant or an
// intensity fails them.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstddef>
#include <cstdio>
#include <string>
#include <vector>

#include "dynamics/wind.hpp"

namespace rotorguard::dynamics {
namespace {

constexpr double kPi = 3.14159265358979323846;

// MIL-F-8785C low altitude (10 to 1000 ft), written out here in feet so that the
// tests do not take the scales from the code under test.
struct DrydenForm {
  double L_u, L_w, sigma_u, sigma_w;  // [m], [m/s]
  DrydenForm(double altitude_m, double w20) {
    const double h = altitude_m / 0.3048;  // [ft]
    const double k = 0.177 + 0.000823 * h;
    L_u = h / std::pow(k, 1.2) * 0.3048;
    L_w = h * 0.3048;
    sigma_w = 0.1 * w20;
    sigma_u = sigma_w / std::pow(k, 0.4);
  }
};

TEST(Dryden, ScalesFollowTheLowAltitudeForm) {
  double L_u, L_w, s_u, s_w;
  DrydenTurbulence::scales(100 * 0.3048, 15.0, L_u, L_w, s_u, s_w);  // 100 ft, W20 = 15 m/s
  EXPECT_NEAR(L_w, 100 * 0.3048, 1e-9);
  EXPECT_NEAR(L_u, 100 / std::pow(0.177 + 0.0823, 1.2) * 0.3048, 1e-9);
  EXPECT_NEAR(s_w, 1.5, 1e-12);
  EXPECT_NEAR(s_u, 1.5 / std::pow(0.177 + 0.0823, 0.4), 1e-12);
  const DrydenForm f(100 * 0.3048, 15.0);
  EXPECT_NEAR(f.L_u, L_u, 1e-9);
  EXPECT_NEAR(f.sigma_u, s_u, 1e-12);
  // Outside 10..1000 ft the form is held at its ends.
  double L_u2, L_w2, s_u2, s_w2;
  DrydenTurbulence::scales(1.0, 15.0, L_u2, L_w2, s_u2, s_w2);
  EXPECT_NEAR(L_w2, 10 * 0.3048, 1e-9);
  DrydenTurbulence::scales(2000.0, 15.0, L_u2, L_w2, s_u2, s_w2);
  EXPECT_NEAR(L_w2, 1000 * 0.3048, 1e-9);
}

// Moments over 30000 s at 10 m, 10 m/s: T_u = T_v = L_u / V = 6.7 s, T_w = 1 s,
// i.e. ~4500 u/v and ~30000 w correlation times. Standard errors for a run of
// length R, from the correlation functions rho below (Bartlett's formulas):
//  - sample variance: relative sd sqrt(2 int rho^2 / R) = 2.1% (u), 1.7% (v),
//    0.65% (w), so sigma to 1.1%, 0.8%, 0.3%; tolerance 5%;
//  - mean: sd = sigma sqrt(int rho / R) = 0.021 sigma (u), 0.015 (v), 0.006 (w);
//    tolerance 0.1 sigma;
//  - correlation between independent components: sd sqrt(int rho_x rho_y / R)
//    = 0.013 (u, v), 0.006 (u, w); tolerances 0.06 and 0.03;
//  - correlation one time constant later: sd 0.012 (u), 0.010 (v), 0.004 (w);
//    tolerances 0.05, 0.05, 0.02.
// So each tolerance is >= 4.3 standard errors. Dryden correlations at lag tau:
// u (first order) e^(-tau/T); v and w (second order) (1 - tau/(2T)) e^(-tau/T),
// 0.18 at one time constant.
TEST(Dryden, VariancesMeansAndCorrelationsMatchTheIntensities) {
  const double h = 10.0, V = 10.0, dt = 0.01, w20 = 10.0;
  WindParams p;
  p.turbulence_w20 = w20;
  DrydenTurbulence t(p, 3);
  const DrydenForm d(h, w20);
  const double L_u = d.L_u, L_w = d.L_w, s_u = d.sigma_u, s_w = d.sigma_w;
  const int n = 3'000'000;
  const int k_u = static_cast<int>(std::lround(L_u / V / dt));  // one time constant, in steps
  const int k_w = static_cast<int>(std::lround(L_w / V / dt));
  ASSERT_GT(k_u, k_w);
  // direction = 0: x = -u, y = -v, z = w. Sign flips cancel in every product below.
  Eigen::Vector3d sum = Eigen::Vector3d::Zero(), sq = Eigen::Vector3d::Zero();
  double uv = 0, uw = 0, lag_u = 0, lag_v = 0, lag_w = 0;
  std::vector<Eigen::Vector3d> ring(k_u + 1);  // the last k_u + 1 samples
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d g = t.step(dt, h, V);
    ring[i % (k_u + 1)] = g;
    sum += g;
    sq += g.cwiseProduct(g);
    uv += g.x() * g.y();
    uw += g.x() * g.z();
    if (i >= k_u) {
      const Eigen::Vector3d& old_u = ring[(i - k_u) % (k_u + 1)];
      lag_u += g.x() * old_u.x();
      lag_v += g.y() * old_u.y();
      lag_w += g.z() * ring[(i - k_w) % (k_u + 1)].z();
    }
  }
  const Eigen::Vector3d mean = sum / n, var = sq / n;
  EXPECT_NEAR(std::sqrt(var.x()), s_u, 0.05 * s_u);
  EXPECT_NEAR(std::sqrt(var.y()), s_u, 0.05 * s_u);
  EXPECT_NEAR(std::sqrt(var.z()), s_w, 0.05 * s_w);
  EXPECT_NEAR(mean.x(), 0.0, 0.1 * s_u);
  EXPECT_NEAR(mean.y(), 0.0, 0.1 * s_u);
  EXPECT_NEAR(mean.z(), 0.0, 0.1 * s_w);
  EXPECT_NEAR(uv / n / std::sqrt(var.x() * var.y()), 0.0, 0.06);  // independent components
  EXPECT_NEAR(uw / n / std::sqrt(var.x() * var.z()), 0.0, 0.03);
  const double m = n - k_u;  // lagged products summed
  const double x_u = k_u * dt / (L_u / V), x_w = k_w * dt / (L_w / V);  // lags in time constants, ~1
  EXPECT_NEAR(lag_u / m / var.x(), std::exp(-x_u), 0.05);
  EXPECT_NEAR(lag_v / m / var.y(), (1 - x_u / 2) * std::exp(-x_u), 0.05);
  EXPECT_NEAR(lag_w / m / var.z(), (1 - x_w / 2) * std::exp(-x_w), 0.02);
}

// ---- Spectra --------------------------------------------------------------

// In-place radix-2 FFT, X_k = sum_n x_n e^(-2 pi i k n / N), N = twiddle.size() * 2.
void fft(std::vector<std::complex<double>>& x, const std::vector<std::complex<double>>& twiddle) {
  const std::size_t n = x.size();
  for (std::size_t i = 1, j = 0; i < n; ++i) {  // bit-reversed order
    std::size_t bit = n >> 1;
    for (; j & bit; bit >>= 1) j ^= bit;
    j ^= bit;
    if (i < j) std::swap(x[i], x[j]);
  }
  for (std::size_t len = 2; len <= n; len <<= 1) {
    const std::size_t half = len / 2, stride = n / len;
    for (std::size_t k = 0; k < half; ++k) {
      const double wr = twiddle[k * stride].real(), wi = twiddle[k * stride].imag();
      for (std::size_t i = k; i < n; i += len) {  // butterflies (x_i, x_i+half), real arithmetic
        const double br = x[i + half].real() * wr - x[i + half].imag() * wi;
        const double bi = x[i + half].real() * wi + x[i + half].imag() * wr;
        const std::complex<double> a = x[i];
        x[i] = {a.real() + br, a.imag() + bi};
        x[i + half] = {a.real() - br, a.imag() - bi};
      }
    }
  }
}

// Welch's estimates of the one-sided PSDs of two real signals a and b: Hann-
// windowed segments of n samples overlapping by half, periodograms averaged.
// One complex FFT serves both, of z = a + i b: A_k = (Z_k + conj Z_(n-k)) / 2,
// B_k = (Z_k - conj Z_(n-k)) / 2i. Convention (that of MIL-F-8785C's Phi):
// one-sided in angular frequency, per rad/s, so that the integral of Phi(omega)
// over omega in [0, inf) is the variance. From a segment's DFT X_k of the
// windowed samples, Phi(omega_k) = dt |X_k|^2 / (pi sum w^2) at
// omega_k = 2 pi k / (n dt), 0 < k < n/2 (= the usual one-sided per-Hz
// 2 dt |X_k|^2 / sum w^2, divided by 2 pi).
class Welch {
 public:
  Welch(std::size_t n, double dt)
      : n_(n), dt_(dt), window_(n), sum_a_(n / 2, 0.0), sum_b_(n / 2, 0.0), work_(n), twiddle_(n / 2) {
    for (std::size_t i = 0; i < n; ++i) {
      window_[i] = 0.5 * (1 - std::cos(2 * kPi * i / n));  // periodic Hann
      window_power_ += window_[i] * window_[i];
    }
    for (std::size_t k = 0; k < n / 2; ++k) twiddle_[k] = std::polar(1.0, -2 * kPi * k / n);
    buffer_.reserve(n);
  }

  void add(double a, double b) {
    buffer_.emplace_back(a, b);
    if (buffer_.size() < n_) return;
    for (std::size_t i = 0; i < n_; ++i) work_[i] = window_[i] * buffer_[i];
    fft(work_, twiddle_);
    for (std::size_t k = 1; k < n_ / 2; ++k) {
      const std::complex<double> z = work_[k], zc = std::conj(work_[n_ - k]);
      sum_a_[k] += 0.25 * std::norm(z + zc);
      sum_b_[k] += 0.25 * std::norm(z - zc);
    }
    ++segments_;
    buffer_.erase(buffer_.begin(), buffer_.begin() + static_cast<std::ptrdiff_t>(n_ / 2));
  }

  double omega(std::size_t k) const { return 2 * kPi * static_cast<double>(k) / (n_ * dt_); }
  double psd_a(std::size_t k) const { return scale(sum_a_[k]); }
  double psd_b(std::size_t k) const { return scale(sum_b_[k]); }
  int segments() const { return segments_; }

 private:
  double scale(double sum) const { return sum / segments_ * dt_ / (kPi * window_power_); }
  std::size_t n_;
  double dt_;
  std::vector<double> window_, sum_a_, sum_b_;
  std::vector<std::complex<double>> buffer_, work_, twiddle_;
  double window_power_ = 0;
  int segments_ = 0;
};

// MIL-F-8785C Dryden, temporal form (frozen turbulence, V airspeed), one-sided
// per rad/s like Welch's estimates.
double dryden_longitudinal(double w, double sigma, double L, double V) {
  const double x = L * w / V;
  return sigma * sigma * (2 * L / (kPi * V)) / (1 + x * x);
}
double dryden_transverse(double w, double sigma, double L, double V) {
  const double x = L * w / V;
  return sigma * sigma * (L / (kPi * V)) * (1 + 3 * x * x) / ((1 + x * x) * (1 + x * x));
}

// The PSDs of u, v and w at 50 m, 10 m/s, W20 = 15 m/s, sampled at dt = 4 ms
// (T_u = T_v = 20 s, T_w = 5 s: the bands below lie above both corners, where
// Phi ~ sigma^2 / T, with the corner's curvature still showing in the lowest),
// against the analytic forms with the scales of DrydenForm, not of the code.
// Bands: six octaves from 0.2 to 12.8 Hz; estimate and analytic PSD are both
// averaged over the same DFT bins.
//
// Tolerance of a band: 4 relative standard errors + 2% for bias.
//  - Standard error: each bin's periodogram of one segment has a relative sd of 1
//    (chi^2 with 2 dof); Welch averages K segments that overlap by half (their
//    periodograms correlate by (1/6)^2 for Hann: variance x 1.056), and a band
//    averages B bins (neighbours correlate by (2/3)^2, next-but-one by (1/6)^2:
//    variance x 1.944), so se = sqrt(2.05 / (K B)). With 16384-sample segments
//    (0.0153 Hz bins) and 2e6 steps (8000 s, K = 243): se = 2.55% in the lowest
//    band (13 bins), 0.45% in the highest (419 bins).
//  - Bias: the Hann window smooths a 1/f^2 spectrum by ~1/k^2 at bin k (<= 0.6%
//    from bin 13 up); the discretisation (u: exact AR(1) aliasing; v, w: held
//    noise and the trapezoid in the second stage) adds <= 0.9% below 12.8 Hz.
// So the tolerance is 12.2% in the lowest band and 3.8% in the highest. A time
// constant 30% too long or short moves every band by about -23% or +43%
// (Phi ~ sigma^2 / T; -21% in the lowest band, nearer the corner), an intensity
// 30% off by +69% or -51%: all fail (checked once on perturbed copies of
// wind.cpp: T_u, T_v/T_w, L_u, L_w, sigma_u, sigma_w, the v/w gain and the u
// innovation, each x1.3 or x0.7).
TEST(Dryden, SpectraMatchTheDrydenForms) {
  const double h = 50.0, V = 10.0, dt = 0.004, w20 = 15.0;
  const std::size_t n = 1 << 14;
  const int steps = 2'000'000;
  WindParams p;
  p.turbulence_w20 = w20;  // direction 0: x = -u, y = -v, z = w
  DrydenTurbulence t(p, 11);
  Welch uv(n, dt), wz(n, dt);  // wz pairs w with nothing
  for (int i = 0; i < steps; ++i) {
    const Eigen::Vector3d g = t.step(dt, h, V);
    uv.add(g.x(), g.y());
    wz.add(g.z(), 0.0);
  }
  const DrydenForm d(h, w20);
  const int K = uv.segments();
  const double df = 1.0 / (n * dt);  // bin width [Hz]
  double worst = 0;
  for (double f0 = 0.2; f0 < 12.8 - 1e-9; f0 *= 2) {
    const auto k0 = static_cast<std::size_t>(std::ceil(f0 / df));
    const auto k1 = static_cast<std::size_t>(std::floor(2 * f0 / df));  // inclusive
    const double B = static_cast<double>(k1 - k0 + 1);
    const double se = std::sqrt(2.05 / (K * B));
    ASSERT_LT(se, 0.03);  // as designed above: a shorter run would loosen the test
    const double tol = 4 * se + 0.02;
    double est_u = 0, est_v = 0, est_w = 0, ana_u = 0, ana_v = 0, ana_w = 0;
    for (std::size_t k = k0; k <= k1; ++k) {
      const double w = uv.omega(k);
      est_u += uv.psd_a(k);
      est_v += uv.psd_b(k);
      est_w += wz.psd_a(k);
      ana_u += dryden_longitudinal(w, d.sigma_u, d.L_u, V);
      ana_v += dryden_transverse(w, d.sigma_u, d.L_u, V);
      ana_w += dryden_transverse(w, d.sigma_w, d.L_w, V);
    }
    const double e_u = est_u / ana_u - 1, e_v = est_v / ana_v - 1, e_w = est_w / ana_w - 1;
    std::printf("band %5.2f-%5.2f Hz (%3.0f bins, se %.2f%%, tol %.1f%%): u %+.2f%%  v %+.2f%%  w %+.2f%%\n", f0,
                2 * f0, B, 100 * se, 100 * tol, 100 * e_u, 100 * e_v, 100 * e_w);
    EXPECT_NEAR(e_u, 0.0, tol) << "u, band from " << f0 << " Hz";
    EXPECT_NEAR(e_v, 0.0, tol) << "v, band from " << f0 << " Hz";
    EXPECT_NEAR(e_w, 0.0, tol) << "w, band from " << f0 << " Hz";
    worst = std::max({worst, std::abs(e_u) / tol, std::abs(e_v) / tol, std::abs(e_w) / tol});
  }
  std::printf("worst band error: %.2f of its tolerance\n", worst);
}

TEST(Dryden, SteadyWindBlowsFromItsDirection) {
  WindParams p;
  p.speed = 5.0;
  p.direction = kPi / 2;  // from the east
  DrydenTurbulence t(p, 1);
  const Eigen::Vector3d w = t.step(0.01, 10, 0);
  EXPECT_NEAR(w.x(), 0.0, 1e-12);
  EXPECT_NEAR(w.y(), -5.0, 1e-12);  // moving west
}

// ---- Gusts ----------------------------------------------------------------

// MIL-F-8785C 1-cosine, in time.
double one_minus_cosine(double t, double onset, double duration) {
  if (t < onset || t > onset + duration) return 0.0;
  return 0.5 * (1 - std::cos(2 * kPi * (t - onset) / duration));
}

TEST(Gust, OneMinusCosineOnTheMeanWindWithoutTurbulence) {
  WindParams p;
  p.speed = 2.0;  // from the north: (-2, 0, 0)
  p.gusts = {{/*onset*/ 2.0, /*duration*/ 4.0, /*amplitude*/ 6.0, /*direction*/ kPi / 2, /*down*/ 1.5}};
  DrydenTurbulence t(p, 1);
  EXPECT_EQ(t.time(), 0.0);
  const double dt = 0.125;  // exact in binary: the clock hits 2.0, 4.0 and 6.0 exactly
  double peak = 0, t_peak = -1;
  for (int i = 1; i <= 64; ++i) {
    const Eigen::Vector3d w = t.step(dt, 10, 5);
    const double now = i * dt;
    ASSERT_EQ(t.time(), now);
    const double s = one_minus_cosine(now, 2.0, 4.0);
    // From the east: the air moves west (-y); down is +z.
    EXPECT_NEAR(w.x(), -2.0, 1e-12) << now;
    EXPECT_NEAR(w.y(), -6.0 * s, 1e-12) << now;
    EXPECT_NEAR(w.z(), 1.5 * s, 1e-12) << now;
    if (now <= 2.0 || now >= 6.0) {
      EXPECT_NEAR(w.y(), 0.0, 1e-12) << "outside the gust at " << now;
    }
    if (-w.y() > peak) peak = -w.y(), t_peak = now;
  }
  EXPECT_EQ(t_peak, 4.0);  // onset + duration / 2
  EXPECT_NEAR(peak, 6.0, 1e-12);
  // Symmetric about the peak, rising before it.
  const WindParams::Gust g{2.0, 4.0, 6.0, 0.0, 0.0};
  EXPECT_NEAR(gust_velocity({g}, 3.0).norm(), gust_velocity({g}, 5.0).norm(), 1e-12);
  EXPECT_NEAR(gust_velocity({g}, 3.0).norm(), 3.0, 1e-12);  // a quarter in: half the amplitude
  EXPECT_LT(gust_velocity({g}, 2.5).norm(), gust_velocity({g}, 3.0).norm());
}

TEST(Gust, BlowsFromItsDirectionAndGustsAdd) {
  const auto at_peak = [](double direction) {
    return gust_velocity({{0.0, 2.0, 4.0, direction, 0.0}}, 1.0);
  };
  EXPECT_NEAR((at_peak(0) - Eigen::Vector3d(-4, 0, 0)).norm(), 0.0, 1e-12);           // from north: south
  EXPECT_NEAR((at_peak(kPi / 2) - Eigen::Vector3d(0, -4, 0)).norm(), 0.0, 1e-12);     // from east: west
  EXPECT_NEAR((at_peak(kPi) - Eigen::Vector3d(4, 0, 0)).norm(), 0.0, 1e-12);          // from south: north
  EXPECT_NEAR((at_peak(-kPi / 2) - Eigen::Vector3d(0, 4, 0)).norm(), 0.0, 1e-12);     // from west: east
  // Two overlapping gusts add; a gust of no duration adds nothing.
  const std::vector<WindParams::Gust> gusts = {{0.0, 2.0, 4.0, 0.0, -1.0}, {0.5, 1.0, 3.0, kPi / 2, 0.0},
                                               {0.9, 0.0, 9.0, 0.0, 9.0}};
  const Eigen::Vector3d sum = gust_velocity(gusts, 1.0);
  EXPECT_NEAR((sum - Eigen::Vector3d(-4, -3, -1)).norm(), 0.0, 1e-12);
  EXPECT_EQ(gust_velocity(gusts, 2.5), Eigen::Vector3d::Zero());
}

TEST(Gust, AddsToTheTurbulenceWithoutDisturbingIt) {
  WindParams calm;
  calm.turbulence_w20 = 10.0;
  calm.direction = 0.7;
  WindParams gusty = calm;
  gusty.gusts = {{0.5, 0.4, 5.0, 2.0, -2.0}, {0.6, 1.0, 3.0, -1.0, 1.0}};
  DrydenTurbulence a(calm, 42), b(gusty, 42);  // same seed: the same turbulence
  const double dt = 0.004;
  for (int i = 0; i < 500; ++i) {
    const Eigen::Vector3d diff = b.step(dt, 20, 8) - a.step(dt, 20, 8);
    EXPECT_NEAR((diff - gust_velocity(gusty.gusts, b.time())).norm(), 0.0, 1e-12) << b.time();
  }
}

// ---- Wind changes ------------------------------------------------------------

TEST(WindChange, SetParamsKeepsTheTurbulenceAndTheClock) {
  WindParams p;
  p.turbulence_w20 = 15.0;
  p.speed = 3.0;
  DrydenTurbulence a(p, 7), ref(p, 7);  // ref never changes
  const double dt = 0.004, h = 30, V = 10;  // V above both mean speeds: same time constants
  for (int i = 0; i < 2000; ++i) {
    a.step(dt, h, V);
    ref.step(dt, h, V);
  }
  // A wind change at 8 s: stronger mean wind, a gust at 8.5 s.
  WindParams q = p;
  q.speed = 6.0;
  q.gusts = {{8.5, 1.0, 4.0, 0.0, 0.0}};
  a.set_params(q);
  EXPECT_EQ(a.time(), ref.time());
  const Eigen::Vector3d mean_step(-3.0, 0.0, 0.0);  // from north: 3 m/s more towards the south
  for (int i = 0; i < 500; ++i) {
    const Eigen::Vector3d diff = a.step(dt, h, V) - ref.step(dt, h, V);
    // The turbulence carries on untouched: only the mean and the gust differ.
    EXPECT_NEAR((diff - mean_step - gust_velocity(q.gusts, a.time())).norm(), 0.0, 1e-12) << a.time();
  }
  EXPECT_EQ(a.time(), ref.time());
  EXPECT_NEAR(a.time(), 10.0, 1e-9);

  // Halving the intensity: v and w (second-order filters, intensity applied at
  // the output) halve at once; u (state in m/s) continues from where it was and
  // differs only by the new step's innovation, sigma_u sqrt(1 - a^2) n, a few
  // cm/s. The switch comes where |u| > sigma_u, so that a reset would show.
  double L_u, L_w, s_u, s_w;
  DrydenTurbulence::scales(h, 15.0, L_u, L_w, s_u, s_w);
  const double innovation = s_u * std::sqrt(1 - std::exp(-2 * dt * V / L_u));
  Eigen::Vector3d before;
  for (int i = 0; i < 100'000; ++i) {  // both advance together
    before = ref.step(dt, h, V);
    a.step(dt, h, V);
    if (std::abs(before.x() + 3.0) > s_u) break;  // x = -3 - u
  }
  ASSERT_GT(std::abs(before.x() + 3.0), s_u);
  WindParams r = p;
  r.turbulence_w20 = 7.5;
  a.set_params(r);
  const Eigen::Vector3d half = a.step(dt, h, V), full = ref.step(dt, h, V);
  EXPECT_NEAR(half.y(), 0.5 * full.y(), 1e-12);
  EXPECT_NEAR(half.z(), 0.5 * full.z(), 1e-12);
  EXPECT_NEAR(half.x(), full.x(), 5 * innovation);
  EXPECT_NEAR(full.x(), before.x(), 5 * innovation);  // the reference moves as little
  EXPECT_EQ(a.time(), ref.time());
}

// ---- YAML -----------------------------------------------------------------

WindParams parse(const std::string& text) {
  return wind_from(config::validate(YAML::Load(text), wind_schema(), "wind.yaml"));
}

// The what() of the ConfigError that validating text throws ("" if none).
std::string error_of(const std::string& text) {
  try {
    parse(text);
  } catch (const config::ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(WindYaml, ParsesGustsWithTheirDefaults) {
  const WindParams p = parse(
      "speed: 3.5\n"
      "direction: 1.5\n"
      "turbulence_w20: 4\n"
      "gusts:\n"
      "  - {onset: 10, duration: 2, amplitude: 5}\n"
      "  - onset: 20\n"
      "    duration: 0.5\n"
      "    amplitude: 8\n"
      "    direction: -1\n"
      "    down: -2\n");
  EXPECT_EQ(p.speed, 3.5);
  EXPECT_EQ(p.direction, 1.5);
  EXPECT_EQ(p.turbulence_w20, 4.0);
  ASSERT_EQ(p.gusts.size(), 2u);
  EXPECT_EQ(p.gusts[0].onset, 10.0);
  EXPECT_EQ(p.gusts[0].duration, 2.0);
  EXPECT_EQ(p.gusts[0].amplitude, 5.0);
  EXPECT_EQ(p.gusts[0].direction, 1.5);  // the wind's
  EXPECT_EQ(p.gusts[0].down, 0.0);
  EXPECT_EQ(p.gusts[1].onset, 20.0);
  EXPECT_EQ(p.gusts[1].duration, 0.5);
  EXPECT_EQ(p.gusts[1].amplitude, 8.0);
  EXPECT_EQ(p.gusts[1].direction, -1.0);
  EXPECT_EQ(p.gusts[1].down, -2.0);

  const WindParams still = parse("{}");
  EXPECT_EQ(still.speed, 0.0);
  EXPECT_EQ(still.direction, 0.0);
  EXPECT_EQ(still.turbulence_w20, 0.0);
  EXPECT_TRUE(still.gusts.empty());
  const WindParams gust_only = parse("gusts: [{onset: 1, duration: 1, amplitude: 2}]\n");
  ASSERT_EQ(gust_only.gusts.size(), 1u);
  EXPECT_EQ(gust_only.gusts[0].direction, 0.0);  // neither gives one
}

TEST(WindYaml, RefusesABadGustNamingTheKey) {
  EXPECT_EQ(error_of("gusts:\n  - {onset: 1, duration: -1, amplitude: 2}\n"),
            "wind.yaml:2: gusts[0].duration: -1 is out of range [0.05, 600] s");
  EXPECT_EQ(error_of("speed: 2\ngusts:\n  - {onset: 1, duration: 1, amplitude: 2}\n  - {onset: 5, duration: 1}\n"),
            "wind.yaml:4: gusts[1].amplitude: missing required key (expected a number in [0, 40] m/s)");
  EXPECT_EQ(error_of("gusts:\n  - onset: 1\n    duration: 1\n    amplitude: 2\n    down: 30\n"),
            "wind.yaml:5: gusts[0].down: 30 is out of range [-20, 20] m/s");
  EXPECT_EQ(error_of("gusts:\n  - {onset: -0.5, duration: 1, amplitude: 2}\n"),
            "wind.yaml:2: gusts[0].onset: -0.5 is out of range [0, 10000000] s");
  EXPECT_EQ(error_of("gusts:\n  - {onset: 1, duration: 1, amplitude: 2, strength: 3}\n").rfind(
                "wind.yaml:2: gusts[0].strength: unknown key", 0),
            0u);
  EXPECT_EQ(error_of("speed: 41\n"), "wind.yaml:1: speed: 41 is out of range [0, 40] m/s");
}

}  // namespace
}  // namespace rotorguard::dynamics
