#include "fit/fit.hpp"

#include <fmt/format.h>
#include <unsupported/Eigen/FFT>

#include <algorithm>
#include <cmath>
#include <complex>
#include <numeric>
#include <stdexcept>

namespace rotorguard::fit {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kGravity = 9.80665;

struct Window {
  std::size_t from = 0, to = 0;  // IMU sample indices [from, to)
  std::size_t lead = 0;          // index the motor model starts from (before `from`: its state settles)
};

// The air time: from the first take-off + settle to the next landing, crash
// or end; a flight without events is taken whole, its first and last second
// apart.
Window air_time(const recording::FlightData& d, double settle_s) {
  const auto at = [&](std::uint64_t ns) {
    return static_cast<std::size_t>(std::lower_bound(d.imu_ns.begin(), d.imu_ns.end(), ns) - d.imu_ns.begin());
  };
  std::uint64_t start = d.imu_ns.front() + 1'000'000'000ull, end = d.imu_ns.back() - 1'000'000'000ull;
  bool took_off = false;
  for (const auto& [ns, kind] : d.events) {
    if (!took_off && kind == "took_off") {
      took_off = true;
      start = ns + static_cast<std::uint64_t>(settle_s * 1e9);
    } else if (took_off && (kind == "landed" || kind == "crashed" || kind == "finished")) {
      end = std::min(end, ns);
      break;
    }
  }
  Window w;
  w.from = at(start);
  w.to = std::max(w.from, at(end));
  w.lead = at(start > 1'000'000'000ull ? start - 1'000'000'000ull : 0);
  return w;
}

// Each IMU sample's motor commands: the newest at or before its stamp (held
// over the control step, as the ESCs hold them).
std::vector<std::array<double, 4>> held_commands(const recording::FlightData& d) {
  std::vector<std::array<double, 4>> out(d.imu.size());
  std::size_t c = 0;
  for (std::size_t i = 0; i < d.imu.size(); ++i) {
    while (c + 1 < d.command_ns.size() && d.command_ns[c + 1] <= d.imu_ns[i]) ++c;
    out[i] = d.commands[c];
  }
  return out;
}

// The rotors' squared speeds through the motor lag, per IMU sample from w.lead.
void rotor_speeds_squared(const std::vector<std::array<double, 4>>& u, const Window& w, double dt, double w_max,
                          double tau_up, double tau_down, std::vector<std::array<double, 4>>& out) {
  out.resize(u.size());
  const double a_up = std::exp(-dt / tau_up), a_down = std::exp(-dt / tau_down);
  std::array<double, 4> speed{};
  for (int r = 0; r < 4; ++r) speed[std::size_t(r)] = std::clamp(u[w.lead][std::size_t(r)], 0.0, 1.0) * w_max;
  for (std::size_t i = w.lead; i < w.to; ++i) {
    for (std::size_t r = 0; r < 4; ++r) {
      out[i][r] = speed[r] * speed[r];
      const double target = std::clamp(u[i][r], 0.0, 1.0) * w_max;
      const double a = target > speed[r] ? a_up : a_down;
      speed[r] = target + (speed[r] - target) * a;
    }
  }
}

struct ThrustFit {
  double k = 0, residual = 1e300, tau_up = 0, tau_down = 0, rms_az = 0;
};

// k minimising sum (a_z + k s / m)^2 for given lags, and that sum.
ThrustFit thrust_for(const recording::FlightData& d, const std::vector<std::array<double, 4>>& u, const Window& w,
                     double dt, double w_max, double mass, double tau_up, double tau_down,
                     std::vector<std::array<double, 4>>& w2) {
  rotor_speeds_squared(u, w, dt, w_max, tau_up, tau_down, w2);
  double ss = 0, sa = 0, aa = 0;
  for (std::size_t i = w.from; i < w.to; ++i) {
    const double s = (w2[i][0] + w2[i][1] + w2[i][2] + w2[i][3]) / mass;
    const double az = d.imu[i][5];
    ss += s * s, sa += s * az, aa += az * az;
  }
  ThrustFit f;
  f.tau_up = tau_up, f.tau_down = tau_down;
  f.k = ss > 0 ? -sa / ss : 0;
  f.residual = aa + 2 * f.k * sa + f.k * f.k * ss;  // sum (a_z + k s)^2
  return f;
}

ThrustFit fit_thrust(const recording::FlightData& d, const std::vector<std::array<double, 4>>& u, const Window& w,
                     double dt, double w_max, double mass, std::vector<std::array<double, 4>>& w2) {
  ThrustFit best;
  const auto grid = [](double lo, double hi, int n) {
    std::vector<double> v(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) v[std::size_t(i)] = lo * std::pow(hi / lo, double(i) / (n - 1));
    return v;
  };
  for (double up : grid(0.003, 0.2, 24)) {
    for (double down : grid(0.003, 0.2, 24)) {
      const ThrustFit f = thrust_for(d, u, w, dt, w_max, mass, up, down, w2);
      if (f.residual < best.residual) best = f;
    }
  }
  const double step = std::pow(0.2 / 0.003, 1.0 / 23);  // the grid's ratio: refine within one step either side
  const ThrustFit coarse = best;
  for (double up : grid(coarse.tau_up / step, coarse.tau_up * step, 9)) {
    for (double down : grid(coarse.tau_down / step, coarse.tau_down * step, 9)) {
      const ThrustFit f = thrust_for(d, u, w, dt, w_max, mass, up, down, w2);
      if (f.residual < best.residual) best = f;
    }
  }
  best = thrust_for(d, u, w, dt, w_max, mass, best.tau_up, best.tau_down, w2);  // leaves w2 at the best lags
  double mean = 0;
  for (std::size_t i = w.from; i < w.to; ++i) mean += d.imu[i][5];
  mean /= double(w.to - w.from);
  double var = 0;
  for (std::size_t i = w.from; i < w.to; ++i) var += (d.imu[i][5] - mean) * (d.imu[i][5] - mean);
  best.rms_az = std::sqrt(var / double(w.to - w.from));
  return best;
}

// Centred moving average of `n` (odd) samples over [from, to); the ends as they are.
std::vector<double> smooth(const std::vector<double>& x, int n) {
  std::vector<double> out = x;
  const int h = n / 2;
  for (std::size_t i = std::size_t(h); i + std::size_t(h) < x.size(); ++i) {
    double s = 0;
    for (int k = -h; k <= h; ++k) s += x[std::size_t(long(i) + k)];
    out[i] = s / n;
  }
  return out;
}

// Welch's one-sided PSD of x (Hann, 512-sample segments, half overlapping),
// bins 0..256 at fs / 512 spacing, in units^2 / Hz.
std::vector<double> psd(const std::vector<double>& x, double fs) {
  constexpr std::size_t kSeg = 512;
  std::vector<double> out(kSeg / 2 + 1, 0.0);
  if (x.size() < kSeg) return out;
  std::vector<double> win(kSeg);
  double wss = 0;
  for (std::size_t i = 0; i < kSeg; ++i) {
    win[i] = 0.5 - 0.5 * std::cos(2 * kPi * double(i) / double(kSeg));
    wss += win[i] * win[i];
  }
  Eigen::FFT<double> fft;
  std::vector<double> seg(kSeg);
  std::vector<std::complex<double>> spec;
  int n = 0;
  for (std::size_t at = 0; at + kSeg <= x.size(); at += kSeg / 2, ++n) {
    double mean = 0;
    for (std::size_t i = 0; i < kSeg; ++i) mean += x[at + i];
    mean /= double(kSeg);
    for (std::size_t i = 0; i < kSeg; ++i) seg[i] = (x[at + i] - mean) * win[i];
    fft.fwd(spec, seg);
    for (std::size_t k = 0; k < out.size(); ++k) {
      const double scale = (k == 0 || k == kSeg / 2) ? 1.0 : 2.0;
      out[k] += scale * std::norm(spec[k]) / (fs * wss);
    }
  }
  for (double& v : out) v /= n;
  return out;
}

double median_above(const std::vector<double>& p, double df, double from_hz) {
  std::vector<double> v;
  for (std::size_t k = 0; k < p.size(); ++k) {
    if (double(k) * df >= from_hz) v.push_back(p[k]);
  }
  if (v.empty()) return 0;
  std::nth_element(v.begin(), v.begin() + long(v.size() / 2), v.end());
  return v[v.size() / 2];
}

}  // namespace

const Estimate* FitResult::find(const std::string& name) const {
  for (const Estimate& e : estimates) {
    if (e.name == name) return &e;
  }
  return nullptr;
}

std::string FitResult::report() const {
  std::string out = fmt::format("fitted {:.1f} s of air time ({} IMU samples)\n", window_s, samples);
  for (const Estimate& e : estimates) {
    out += fmt::format("  {:<22} {:>12.6g} {:<10} (base {:.6g}){}{}\n", e.name, e.value, e.unit, e.base,
                       e.identified ? "  " : "  NOT IDENTIFIED, the base's kept: ", e.how);
  }
  out += fmt::format("  imbalance line at {:.1f} Hz; the fitted thrust constant's hover rotor frequency {:.1f} Hz\n",
                     hover_line_hz, expected_line_hz);
  out += "not identified from a flight (the base file's): mass (unless the recording says it), geometry, top rotor "
         "speed, moment constant, drag, bias random walks, crash limits\n";
  return out;
}

FitResult fit_vehicle(const recording::FlightData& d, const dynamics::VehicleParams& base, const FitOptions& o) {
  if (d.commands.empty()) throw std::runtime_error(fmt::format("flight {}: no motor commands to fit", d.flight));
  if (d.imu.size() < 2000) {
    throw std::runtime_error(fmt::format("flight {}: {} IMU samples, too few to fit (2000 at least)", d.flight, d.imu.size()));
  }
  const double fs = d.imu_rate > 0 ? d.imu_rate
                                   : 1e9 * double(d.imu.size() - 1) / double(d.imu_ns.back() - d.imu_ns.front());
  const double dt = 1.0 / fs;
  const Window w = air_time(d, o.settle_s);
  if (w.to < w.from + 1000) {
    throw std::runtime_error(fmt::format("flight {}: {:.1f} s of air time after the settle, too little to fit (2 s at least)",
                                         d.flight, double(w.to - w.from) * dt));
  }
  const double mass = o.mass_kg > 0 ? o.mass_kg : d.mass > 0 ? d.mass : base.mass;
  FitResult r;
  r.params = base;
  r.params.name = base.name + "-fit";
  r.window_s = double(w.to - w.from) * dt;
  r.samples = w.to - w.from;
  const std::vector<std::array<double, 4>> u = held_commands(d);

  // Thrust constant and motor lags.
  std::vector<std::array<double, 4>> w2;
  const ThrustFit t = fit_thrust(d, u, w, dt, base.max_rotor_speed, mass, w2);
  const double rms_res = std::sqrt(t.residual / double(w.to - w.from));
  r.params.thrust_constant = t.k;
  r.params.motor_tau_up = t.tau_up;
  r.params.motor_tau_down = t.tau_down;
  const std::string thrust_how = fmt::format("specific force z residual {:.3f} m/s^2 RMS (its variation {:.3f})", rms_res, t.rms_az);
  r.estimates.push_back({"thrust_constant", "N s^2", t.k, base.thrust_constant, t.k > 0, thrust_how});
  r.estimates.push_back({"motor_tau_up", "s", t.tau_up, base.motor_tau_up, true, thrust_how});
  r.estimates.push_back({"motor_tau_down", "s", t.tau_down, base.motor_tau_down, true, thrust_how});

  // Inertia: rotor torques (the fitted motors) against the rates' derivative.
  {
    std::array<std::vector<double>, 3> tau, rate;
    for (auto& v : tau) v.assign(w.to - w.from, 0.0);
    for (auto& v : rate) v.assign(w.to - w.from, 0.0);
    for (std::size_t i = w.from; i < w.to; ++i) {
      Eigen::Vector3d torque(0, 0, 0);
      for (std::size_t k = 0; k < 4; ++k) {
        const double thrust = t.k * w2[i][k];
        const Eigen::Vector3d& p = base.rotors[k].position;
        torque += Eigen::Vector3d(-p.y() * thrust, p.x() * thrust, base.rotors[k].direction * base.moment_constant * thrust);
      }
      for (int a = 0; a < 3; ++a) {
        tau[std::size_t(a)][i - w.from] = torque[a];
        rate[std::size_t(a)][i - w.from] = d.imu[i][std::size_t(a)];
      }
    }
    const char* names[3] = {"inertia_x", "inertia_y", "inertia_z"};
    for (int a = 0; a < 3; ++a) {
      const std::vector<double> ts = smooth(tau[std::size_t(a)], 11), ws = smooth(rate[std::size_t(a)], 11);
      // dw/dt by central differences; regress dw/dt = tau / I + b.
      double st = 0, sd = 0, stt = 0, std_ = 0, sdd = 0;
      std::size_t n = 0;
      for (std::size_t i = 6; i + 6 < ws.size(); ++i) {
        const double dw = (ws[i + 1] - ws[i - 1]) / (2 * dt), tq = ts[i];
        st += tq, sd += dw, stt += tq * tq, std_ += tq * dw, sdd += dw * dw;
        ++n;
      }
      const double nn = double(n);
      const double ctt = stt - st * st / nn, ctd = std_ - st * sd / nn, cdd = sdd - sd * sd / nn;
      const double inv_i = ctt > 0 ? ctd / ctt : 0;
      const double r2 = (ctt > 0 && cdd > 0) ? ctd * ctd / (ctt * cdd) : 0;
      const bool ok = inv_i > 0 && r2 >= 0.5;
      const double value = ok ? 1.0 / inv_i : base.inertia[a];
      if (ok) r.params.inertia[a] = value;
      std::string how = fmt::format("torque explains {:.0f}% of the rate derivative's variance", 100 * r2);
      if (a == 2) how += " (through the base's moment constant)";
      r.estimates.push_back({names[a], "kg m^2", value, base.inertia[a], ok, how});
    }
  }

  // Noise densities and the imbalance line, from the air time's spectra.
  {
    const auto channel = [&](int c) {
      std::vector<double> x(w.to - w.from);
      for (std::size_t i = w.from; i < w.to; ++i) x[i - w.from] = d.imu[i][std::size_t(c)];
      return x;
    };
    std::array<std::vector<double>, 6> p;
    for (int c = 0; c < 6; ++c) p[std::size_t(c)] = psd(channel(c), fs);
    const double df = fs / 512.0;
    double gyro = 0, accel = 0;
    for (int c = 0; c < 3; ++c) gyro += std::sqrt(median_above(p[std::size_t(c)], df, 20.0) / 2) / 3;
    for (int c = 3; c < 6; ++c) accel += std::sqrt(median_above(p[std::size_t(c)], df, 20.0) / 2) / 3;
    r.params.imu.gyro_noise_density = gyro;
    r.params.imu.accel_noise_density = accel;
    const std::string noise_how = "median PSD above 20 Hz, the three axes averaged";
    r.estimates.push_back({"gyro_noise_density", "rad/s/sqrt(Hz)", gyro, base.imu.gyro_noise_density, gyro > 0, noise_how});
    r.estimates.push_back({"accel_noise_density", "m/s^2/sqrt(Hz)", accel, base.imu.accel_noise_density, accel > 0, noise_how});

    // In-plane specific force: x + y. The line near the hover rotor frequency.
    const double w_hover = t.k > 0 ? std::sqrt(mass * kGravity / 4 / t.k) : 0;
    r.expected_line_hz = w_hover / (2 * kPi);
    std::vector<double> xy(p[3].size());
    for (std::size_t k = 0; k < xy.size(); ++k) xy[k] = p[3][k] + p[4][k];
    const double floor = median_above(xy, df, 20.0);
    std::size_t peak = 0;
    for (std::size_t k = 1; k < xy.size(); ++k) {
      const double hz = double(k) * df;
      if (hz >= 0.6 * r.expected_line_hz && hz <= 1.4 * r.expected_line_hz && (peak == 0 || xy[k] > xy[peak])) peak = k;
    }
    bool ok = false;
    double rms = base.rotors[0].imbalance;
    std::string how;
    if (r.expected_line_hz >= fs / 2) {
      how = fmt::format("the hover rotor frequency {:.0f} Hz is above the IMU's Nyquist frequency", r.expected_line_hz);
    } else if (peak == 0 || xy[peak] < 10 * floor) {
      how = "no line stands above the noise near the hover rotor frequency";
    } else {
      r.hover_line_hz = double(peak) * df;
      double power = 0;  // mean square of the line, x and y together
      for (std::size_t k = 0; k < xy.size(); ++k) {
        const double hz = double(k) * df;
        if (std::abs(hz - r.hover_line_hz) <= 0.1 * r.hover_line_hz) power += std::max(0.0, xy[k] - floor) * df;
      }
      rms = mass * std::sqrt(power / 4);
      ok = true;
      for (auto& rotor : r.params.rotors) rotor.imbalance = rms;
      how = fmt::format("the line at {:.1f} Hz, {:.1f}x the noise floor; the RMS of the four rotors, which it cannot tell apart",
                        r.hover_line_hz, xy[peak] / floor);
    }
    r.estimates.push_back({"imbalance", "N", rms, base.rotors[0].imbalance, ok, how});
  }
  return r;
}

}  // namespace rotorguard::fit
