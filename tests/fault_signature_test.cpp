// Each rotor fault is physically visible in the IMU stream of a closed-loop flight.
//
// The Iris hovers at 5 m under the cascaded controller (250 Hz control, 500 Hz IMU
// with its noise, fixed seed); at kOnset one fault starts on one rotor, each of
// the four in turn (the signs below depend on which). Every faulty flight has a
// nominal twin with the same seed: the IMU noise and bias draws are then the
// same numbers in both, the streams are bit-identical up to the onset, and
// faulty - twin is the fault's signature alone. That difference is judged
// against the twin's own sample noise (what a detector must beat on a single
// stream), and only IMU samples (gyro, specific force) are read.
//
// Sign conventions (body FRD, docs/architecture.md; vehicle.hpp, quadrotor.cpp):
//  - rotor i at (x_i, y_i) pushes T_i along -z, a torque (-y_i T_i, x_i T_i, 0);
//    losing dT of it adds (+y_i dT, -x_i dT): roll rate takes the sign of y_i
//    (right-hand rotor: roll right, p > 0), pitch rate the sign of -x_i (a front
//    rotor: nose down, q < 0). Rotor 1 (front-right): p > 0, q < 0; 2 (rear-left):
//    p < 0, q > 0; 3 (front-left): p < 0, q < 0; 4 (rear-right): p > 0, q > 0.
//    The airframe is symmetric about its x-z plane: rotor 3's signature is
//    rotor 1's mirrored (p, r and specific force y change sign), 4's is 2's.
//  - drag reaction dir_i km T_i about +z (CCW seen from above, dir +1, pushes
//    the body clockwise seen from above: +r in FRD). Losing a CCW rotor (1, 2) takes
//    that away: r < 0, the nose turns left; losing a CW rotor (3, 4): r > 0.
//  - specific force z is -sum(T)/m: a thrust loss makes it less negative (> 0 in
//    faulty - twin); at the onset sample, before any motor has moved, a loss of
//    effectiveness e steps it by exactly e (g / 4).
// Hover rotor speed w_h = sqrt(m g / 4 / k_t) = 793.5 rad/s, 126.3 Hz: below the
// 250 Hz Nyquist frequency of the 500 Hz IMU, so a once-per-revolution line
// shows at its own frequency, not aliased.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <map>
#include <utility>
#include <vector>

#include "control/cascade.hpp"
#include "plant/plant.hpp"

namespace rotorguard {
namespace {

using dynamics::FaultCondition;

constexpr double kPi = 3.14159265358979323846;
constexpr double kOnset = 4.0;    // [s]
constexpr double kFlight = 9.0;   // [s]: onset + stabilize ramp (3 s) + 2 s
constexpr double kRamp = 3.0;     // stabilize ramp [s]
constexpr double kImuRate = 500.0;
constexpr std::uint64_t kOnsetNs = 4'000'000'000ull;

// IMU channels: gyro x, y, z [rad/s], specific force x, y, z [m/s^2].
enum Channel { kP, kQ, kR, kFx, kFy, kFz };

struct Sample {
  std::uint64_t ns;
  std::array<double, 6> v;
  dynamics::FaultLabel label;
  double t() const { return static_cast<double>(ns) * 1e-9; }
};

struct Flight : plant::PlantOutput {
  std::vector<Sample> imu;
  dynamics::RigidBodyState state;  // latest, for the controller only
  void on_imu(std::uint32_t, std::uint64_t ns, std::uint64_t, const dynamics::ImuReading& r,
              const dynamics::FaultLabel& label) override {
    imu.push_back({ns,
                   {r.gyro.x(), r.gyro.y(), r.gyro.z(), r.specific_force.x(), r.specific_force.y(),
                    r.specific_force.z()},
                   label});
  }
  void on_state(std::uint32_t, std::uint64_t, const dynamics::RigidBodyState& s) override { state = s; }
  void on_event(std::uint32_t, std::uint64_t, plant::EventKind, double, const std::string&) override {}
};

// Position hold at 5 m from an airborne spawn, until kFlight or a crash.
Flight fly(const std::vector<dynamics::RotorFault>& faults) {
  plant::PlantConfig cfg;
  cfg.duration_s = kFlight;
  cfg.seed = 7;
  cfg.imu_rate_hz = kImuRate;
  plant::VehicleSpec v;
  v.start_position = {0, 0, -5};
  v.faults = faults;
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

dynamics::RotorFault fault_of(FaultCondition c, int rotor) {
  dynamics::RotorFault f;
  f.condition = c;
  f.rotor = rotor;
  f.severity = c == FaultCondition::kDestabilize ? 0.5 : 0.3;
  f.onset_s = kOnset;
  f.ramp_s = kRamp;
  f.dropout_mean_s = 0.05;
  return f;
}

// Flights are deterministic: each is flown once and shared by the tests.
const Flight& flight(FaultCondition c, int rotor) {
  static std::map<std::pair<FaultCondition, int>, Flight> cache;
  auto it = cache.find({c, rotor});
  if (it == cache.end()) {
    std::vector<dynamics::RotorFault> faults;
    if (c != FaultCondition::kHover) faults.push_back(fault_of(c, rotor));
    it = cache.emplace(std::make_pair(c, rotor), fly(faults)).first;
  }
  return it->second;
}
const Flight& twin() { return flight(FaultCondition::kHover, 0); }

// Index of the first sample at or after t.
std::size_t at(const Flight& f, double t) {
  std::size_t i = 0;
  while (i < f.imu.size() && f.imu[i].t() < t - 1e-9) ++i;
  return i;
}

// faulty - twin on channel ch at sample i.
double diff(const Flight& f, std::size_t i, Channel ch) { return f.imu[i].v[ch] - twin().imu[i].v[ch]; }

struct Stats {
  double mean = 0, sd = 0, min = 0, max = 0;
};
// Of g(i) over the samples in [t0, t1).
template <class G>
Stats stats(const Flight& f, double t0, double t1, G g) {
  Stats s;
  s.min = 1e300;
  s.max = -1e300;
  double sum = 0, sq = 0;
  int n = 0;
  for (std::size_t i = at(f, t0); i < f.imu.size() && f.imu[i].t() < t1 - 1e-9; ++i) {
    const double x = g(i);
    sum += x;
    sq += x * x;
    s.min = std::min(s.min, x);
    s.max = std::max(s.max, x);
    ++n;
  }
  s.mean = sum / n;
  s.sd = std::sqrt(std::max(0.0, sq / n - s.mean * s.mean));
  return s;
}
Stats diff_stats(const Flight& f, double t0, double t1, Channel ch) {
  return stats(f, t0, t1, [&](std::size_t i) { return diff(f, i, ch); });
}
// The twin's sample noise on a channel while it hovers before the onset.
double noise_sd(Channel ch) {
  return stats(twin(), 1.0, kOnset, [&](std::size_t i) { return twin().imu[i].v[ch]; }).sd;
}

dynamics::Rotor geometry(int rotor) { return dynamics::VehicleParams::iris().rotors[rotor - 1]; }
double sign(double x) { return x > 0 ? 1.0 : -1.0; }
// Expected sign of roll, pitch and yaw rate when rotor `rotor` loses thrust.
double roll_sign(int rotor) { return sign(geometry(rotor).position.y()); }
double pitch_sign(int rotor) { return -sign(geometry(rotor).position.x()); }
double yaw_sign(int rotor) { return -static_cast<double>(geometry(rotor).direction); }

class FaultSignature : public ::testing::TestWithParam<int> {};

constexpr FaultCondition kConditions[] = {FaultCondition::kStabilize, FaultCondition::kAbrupt,
                                          FaultCondition::kDestabilize, FaultCondition::kLossSignal,
                                          FaultCondition::kFailure};

// Ground truth and the twin: hover labels up to the onset, the fault's label from
// the first sample stamped at or after it, and the same IMU bits before it.
TEST_P(FaultSignature, LabelSwitchesOnTheOnsetSampleAndStreamsMatchBefore) {
  const int rotor = GetParam();
  for (FaultCondition c : kConditions) {
    SCOPED_TRACE(dynamics::condition_name(c));
    const Flight& f = flight(c, rotor);
    ASSERT_GT(f.imu.size(), at(f, kOnset + 1.0));
    std::size_t first = 0;
    while (first < f.imu.size() && f.imu[first].label.condition == FaultCondition::kHover) ++first;
    ASSERT_LT(first, f.imu.size());
    EXPECT_EQ(f.imu[first].ns, kOnsetNs);  // the onset is on a sample: that one is faulty
    EXPECT_EQ(first, at(f, kOnset));
    for (std::size_t i = first; i < f.imu.size(); ++i) {
      ASSERT_EQ(f.imu[i].label.condition, c) << "sample " << i;  // lasts to the end (duration 0)
      ASSERT_EQ(f.imu[i].label.rotor, rotor);
    }
    for (std::size_t i = 0; i < first; ++i) {
      ASSERT_EQ(f.imu[i].label.rotor, 0);
      ASSERT_EQ(f.imu[i].ns, twin().imu[i].ns);
      ASSERT_EQ(f.imu[i].v, twin().imu[i].v) << "sample " << i << " differs before the onset";
    }
  }
}

// Failure: no thrust, no drag on the rotor. The drag torques of the other three
// no longer cancel and the mixer's roll/pitch priority leaves yaw too little to
// fight them: the yaw rate runs away with the sign worked out above. The lost
// lift tips the vehicle about the rotor's arm, and the vehicle, flown by a
// controller that does not know, comes down (it hits the ground 1.45-1.52 s
// after the onset; the IMU stream then ends).
TEST_P(FaultSignature, FailureSpinsYawAwayFromTheLostDragAndTipsAboutTheRotorArm) {
  const int rotor = GetParam();
  const Flight& f = flight(FaultCondition::kFailure, rotor);
  const std::size_t k0 = at(f, kOnset);
  double t_spin = -1;
  for (std::size_t i = k0; i < f.imu.size() && t_spin < 0; ++i) {
    if (yaw_sign(rotor) * f.imu[i].v[kR] > 2.0) t_spin = f.imu[i].t() - kOnset;
  }
  // The lost drag alone gives km T_h / Izz = 4 rad/s^2, twice that once the
  // mixer has cut the opposite rotor to hold roll and pitch: measured 0.282-0.284
  // s to 2 rad/s. The issue asks for > 2 rad/s within 1 s.
  EXPECT_GT(t_spin, 0.0) << "yaw rate never passed 2 rad/s the expected way";
  EXPECT_LT(t_spin, 1.0);
  // Never the wrong way: measured exactly 0 at worst (the onset sample).
  const Stats r = diff_stats(f, kOnset, kOnset + 1.0, kR);
  EXPECT_GT(yaw_sign(rotor) == 1 ? r.min : -r.max, -3 * noise_sd(kR));

  // Tipping: in the first 20 ms, before the rate loop catches it, the angular
  // acceleration is the lost torque (y dT, -x dT) over Ixx = Iyy, so the rate
  // vector (p, q) points along (y, -x) of the rotor: measured within 0.01 deg
  // (-30.6 deg for rotor 1, -149.4 deg for rotor 3). 2 deg still tells rotors
  // apart (they are 61 deg apart or more).
  const Stats p20 = diff_stats(f, kOnset, kOnset + 0.02, kP);
  const Stats q20 = diff_stats(f, kOnset, kOnset + 0.02, kQ);
  const double tip = std::atan2(q20.mean, p20.mean);
  const double arm = std::atan2(-geometry(rotor).position.x(), geometry(rotor).position.y());
  EXPECT_NEAR(std::remainder(tip - arm, 2 * kPi), 0.0, 2.0 * kPi / 180);
  // Over 0.1 s: measured |p| 0.82-0.92, |q| 0.54-0.55 rad/s (> 100 x the 0.004
  // rad/s gyro noise); the bounds are about a third, with the arm's signs.
  EXPECT_GT(roll_sign(rotor) * diff_stats(f, kOnset, kOnset + 0.1, kP).mean, 0.3);
  EXPECT_GT(pitch_sign(rotor) * diff_stats(f, kOnset, kOnset + 0.1, kQ).mean, 0.18);
  // Specific force z at the onset sample: the rotor's whole share of the lift,
  // g / 4, before any motor has moved (measured 2.4517 vs 2.4517).
  EXPECT_NEAR(diff(f, k0, kFz), dynamics::kGravity / 4, 0.02 * dynamics::kGravity / 4);
}

// Abrupt 30% loss: the rates kick about the rotor's arm and the yaw rate turns
// with the lost drag, specific force z steps at the onset sample itself; then
// the integrators take the loss over and the IMU returns to the twin's.
TEST_P(FaultSignature, AbruptKicksTheRatesAndStepsSpecificForceThenRecovers) {
  const int rotor = GetParam();
  const Flight& f = flight(FaultCondition::kAbrupt, rotor);
  const double severity = fault_of(FaultCondition::kAbrupt, rotor).severity;
  // Peaks in the expected direction, and the worst excursion the wrong way.
  auto kick = [&](Channel ch, double expected_sign, double seconds) {
    const Stats s = diff_stats(f, kOnset, kOnset + seconds, ch);
    return std::make_pair(expected_sign > 0 ? s.max : -s.min, expected_sign > 0 ? s.min : -s.max);
  };
  const auto p = kick(kP, roll_sign(rotor), 0.1);
  const auto q = kick(kQ, pitch_sign(rotor), 0.1);
  const auto r = kick(kR, yaw_sign(rotor), 1.0);
  // Measured peaks: p 0.234-0.258 rad/s (56-61 x the twin's gyro noise), q 0.153
  // (38 x), r 0.132 (33 x); never the wrong way (0 at worst). 15 x the noise is
  // a clear transient for any detector and leaves a factor 2.2 or more.
  EXPECT_GT(p.first, 15 * noise_sd(kP));
  EXPECT_GT(q.first, 15 * noise_sd(kQ));
  EXPECT_GT(r.first, 15 * noise_sd(kR));
  EXPECT_GT(p.second, -3 * noise_sd(kP));
  EXPECT_GT(q.second, -3 * noise_sd(kQ));
  EXPECT_GT(r.second, -3 * noise_sd(kR));
  // The step in specific force z is there at the onset sample: severity g / 4
  // (measured 0.7355 vs 0.7355, 18 x the accelerometer noise).
  const double fz0 = diff(f, at(f, kOnset), kFz);
  EXPECT_NEAR(fz0, severity * dynamics::kGravity / 4, 0.02 * severity * dynamics::kGravity / 4);
  EXPECT_GT(fz0, 10 * noise_sd(kFz));
  // Recovered: over the last second (4-5 s after the onset) the difference is
  // measured at 1% of the kick for p and q, 2% for fz and 13% for r (the yaw
  // PID settles in ~8 s: wn 1 rad/s, zeta 0.5); a quarter of the kick bounds all.
  for (Channel ch : {kP, kQ, kR, kFz}) {
    const Stats kicked = diff_stats(f, kOnset, kOnset + 1.0, ch);
    const Stats last = diff_stats(f, kOnset + 4.0, kOnset + 5.0, ch);
    EXPECT_LT(std::max(-last.min, last.max), 0.25 * std::max(-kicked.min, kicked.max)) << "channel " << ch;
  }
}

// Stabilize, 30% over 3 s: the same loss as abrupt, but reached slowly. Early
// on it is a fraction of abrupt's transient; while it ramps, the yaw PID (the
// slowest loop) lags a ramp of drag torque and the yaw rate holds an offset of
// the lost drag's sign; once the ramp ends the loop winds the heading error it
// let build back, and the offset reverses. There is no lasting offset in the
// IMU after that: integral action gives the rotor back its hover thrust (by
// spinning it 20% faster), so the permanent trace of this fault is in the
// motor commands, not in the gyro or the accelerometer.
TEST_P(FaultSignature, StabilizeGrowsGraduallyThenHoldsAYawRateOffsetWhileItRamps) {
  const int rotor = GetParam();
  const Flight& f = flight(FaultCondition::kStabilize, rotor);
  const Flight& a = flight(FaultCondition::kAbrupt, rotor);
  auto peak = [](const Flight& g, Channel ch) {
    const Stats s = diff_stats(g, kOnset, kOnset + 0.5, ch);
    return std::max(-s.min, s.max);
  };
  // First 0.5 s, stabilize / abrupt: p 2%, q 2%, r 11%, fz 6% (the loss itself is
  // at most 1/6 of abrupt's by then). A quarter keeps a factor 2.3 on r.
  for (Channel ch : {kP, kQ, kR, kFz}) EXPECT_LT(peak(f, ch), 0.25 * peak(a, ch)) << "channel " << ch;
  const double s = yaw_sign(rotor);
  const Stats early = diff_stats(f, kOnset, kOnset + 0.3, kR);
  const Stats ramp = diff_stats(f, kOnset + 1.0, kOnset + kRamp, kR);
  const Stats after = diff_stats(f, kOnset + kRamp, kOnset + kRamp + 2.0, kR);
  // Mean yaw-rate difference: first 0.3 s 0.0033 rad/s, ramp (1-3 s after the
  // onset) 0.0243 rad/s the lost drag's way (7.4 x the first 0.3 s, 6.1 x the
  // gyro's per-sample noise), after the ramp 0.0229 rad/s the other way (5.7 x).
  // Bounds: 3 x, i.e. a factor 2 or more below the measurements.
  EXPECT_GT(s * ramp.mean, 3 * std::abs(early.mean));
  EXPECT_GT(s * ramp.mean, 3 * noise_sd(kR));
  EXPECT_LT(s * after.mean, -3 * noise_sd(kR));
}

// Goertzel: |DFT| of x at frequency hz (sampled at kImuRate), Hann window. A
// sine of amplitude A at hz gives A n / 4.
double line(const std::vector<double>& x, double hz) {
  const double w = 2 * kPi * hz / kImuRate;
  const double c = 2 * std::cos(w);
  double s1 = 0, s2 = 0;
  const std::size_t n = x.size();
  for (std::size_t k = 0; k < n; ++k) {
    const double hann = 0.5 - 0.5 * std::cos(2 * kPi * static_cast<double>(k) / static_cast<double>(n - 1));
    const double s0 = hann * x[k] + c * s1 - s2;
    s2 = s1;
    s1 = s0;
  }
  return std::sqrt(std::max(0.0, s1 * s1 + s2 * s2 - c * s1 * s2));
}

std::vector<double> channel(const Flight& f, double t0, double t1, Channel ch) {
  std::vector<double> x;
  for (std::size_t i = at(f, t0); i < f.imu.size() && f.imu[i].t() < t1 - 1e-9; ++i) x.push_back(f.imu[i].v[ch]);
  return x;
}

// Destabilize, severity 0.5: the imbalance force (0.5 x 2 N at hover speed)
// turns with the propeller in the rotor plane, so the accelerometer's x and y
// carry a line at the rotor's rotation frequency, 126.3 Hz (not aliased by the
// 500 Hz IMU), of amplitude F / m. The twin's propellers carry their residual
// imbalance (0.26-0.38 N) at the same frequencies, so the fault's own line is
// read from faulty - twin.
TEST_P(FaultSignature, DestabilizePutsALineAtTheRotorFrequencyInTheAccelerometer) {
  const int rotor = GetParam();
  const Flight& f = flight(FaultCondition::kDestabilize, rotor);
  const dynamics::RotorFault fault = fault_of(FaultCondition::kDestabilize, rotor);
  const auto params = dynamics::VehicleParams::iris();
  const double hz = std::sqrt(params.hover_thrust_per_rotor() / params.thrust_constant) / (2 * kPi);
  ASSERT_LT(hz, kImuRate / 2);
  const double amplitude = fault.severity * fault.vibration_force / params.mass;  // 0.667 m/s^2
  for (Channel ch : {kFx, kFy}) {
    SCOPED_TRACE(ch == kFx ? "specific force x" : "specific force y");
    // 2 s from 1 s after the onset: 1000 samples, 0.5 Hz bins.
    const auto x = channel(f, kOnset + 1, kOnset + 3, ch);
    const auto y = channel(twin(), kOnset + 1, kOnset + 3, ch);
    std::vector<double> d(x.size());
    for (std::size_t k = 0; k < x.size(); ++k) d[k] = x[k] - y[k];
    double best = 0, best_hz = 0;
    for (double h = 100; h < 150; h += 0.05) {
      const double m = line(d, h);
      if (m > best) best = m, best_hz = h;
    }
    // Strongest line in 100-150 Hz: measured at 126.30 Hz (f_h 126.296 Hz); half
    // a bin of tolerance.
    EXPECT_NEAR(best_hz, hz, 0.5);
    // Amplitude: measured 0.578-0.676 m/s^2 vs 0.667 expected (the ripple moves
    // the rotor's speed and phase a little, so its residual line does not cancel
    // exactly in the difference).
    EXPECT_NEAR(line(d, hz) / (d.size() / 4.0), amplitude, 0.2 * amplitude);
    // Against the difference 5 and 10 Hz away: a line that stands out.
    for (double dd : {-10.0, -5.0, 5.0, 10.0}) EXPECT_GT(line(d, hz), 30 * line(d, hz + dd)) << "offset " << dd;
  }
}

// Strongest accelerometer x line in [lo, hi) Hz, 0.05 Hz steps.
std::pair<double, double> strongest(const std::vector<double>& x, double lo, double hi) {
  double best = 0, best_hz = 0;
  for (double h = lo; h < hi; h += 0.05) {
    const double m = line(x, h);
    if (m > best) best = m, best_hz = h;
  }
  return {best_hz, best / (x.size() / 4.0)};
}

// Every propeller carries its residual imbalance (config/vehicles/iris.yaml), so
// the twin shows motor lines near 126 Hz. A 30% loss of effectiveness makes the
// controller spin that rotor 1/sqrt(0.7) = 1.195 x faster for the same thrust:
// its line moves to ~151 Hz, 1.43 x stronger (the square of the speed). After
// stabilize's ramp that is the only lasting trace; abrupt's struck blade adds
// its own imbalance (0.3 x 2 N) there, so its line is about twice as strong.
TEST_P(FaultSignature, ALossOfEffectivenessMovesThatRotorsLineAndAStruckBladeShakesIt) {
  const int rotor = GetParam();
  const auto params = dynamics::VehicleParams::iris();
  const double hz = std::sqrt(params.hover_thrust_per_rotor() / params.thrust_constant) / (2 * kPi);
  const double moved = hz / std::sqrt(1.0 - 0.3);  // 151.0 Hz
  const double residual = params.rotors[rotor - 1].imbalance / params.mass;
  const double t0 = kOnset + kRamp, t1 = kFlight;  // 2 s after stabilize's ramp
  const auto twin_x = channel(twin(), t0, t1, kFx);
  const auto stab_x = channel(flight(FaultCondition::kStabilize, rotor), t0, t1, kFx);
  const auto abr_x = channel(flight(FaultCondition::kAbrupt, rotor), t0, t1, kFx);
  // The twin: its strongest line is at the hover rotor speed, nothing at 151 Hz.
  const auto [twin_hz, twin_amp] = strongest(twin_x, 100, 170);
  EXPECT_NEAR(twin_hz, hz, 2.0);
  EXPECT_GT(twin_amp, 0.5 * residual);
  // Stabilize (after its ramp) and abrupt: a line within 2% of 151 Hz, of the
  // rotor's residual imbalance grown 1.43 x (stabilize) ...
  const auto [stab_hz, stab_amp] = strongest(stab_x, 140, 170);
  EXPECT_NEAR(stab_hz, moved, 0.02 * moved);
  EXPECT_NEAR(stab_amp, residual / 0.7, 0.25 * residual / 0.7);
  EXPECT_LT(line(twin_x, stab_hz), 0.2 * line(stab_x, stab_hz));
  // ... and, with the struck blade's imbalance a quarter turn from the residual
  // one, sqrt(1 + (0.6 N / residual)^2) = 1.87-2.51 x stronger (measured 1.97 on
  // rotor 2, the least); 1.5 x at least.
  const auto [abr_hz, abr_amp] = strongest(abr_x, 140, 170);
  EXPECT_NEAR(abr_hz, moved, 0.02 * moved);
  EXPECT_GT(abr_amp, 1.5 * stab_amp);
}

// Loss of signal, 30% of the time in drop-outs of 0.05 s on average: while the
// ESC gets nothing the motor winds down and the rotor's lift sags, so specific
// force z rises in short dips, over and over, by up to g / 2 (measured 5.0
// m/s^2: the mixer cuts the opposite rotor too, to hold roll and pitch); the
// twin never leaves -g by more than its noise.
TEST_P(FaultSignature, LossSignalMakesThrustSagInShortRepeatedDips) {
  const int rotor = GetParam();
  const Flight& f = flight(FaultCondition::kLossSignal, rotor);
  const auto fz = [](const Flight& g) {
    return stats(g, kOnset, kFlight, [&](std::size_t i) { return g.imu[i].v[kFz]; });
  };
  const Stats fs = fz(f), ts = fz(twin());
  // Variance over the 5 s after the onset: measured 4.3-8.2 (m/s^2)^2 against
  // the twin's 0.0018, ratios 2421 (rotor 2) to 4620 (rotor 1); 300 leaves a
  // factor 8.
  EXPECT_GT(fs.sd * fs.sd, 300 * ts.sd * ts.sd);
  // A dip: a run of samples with specific force z more than 1.5 m/s^2 (36 x the
  // noise) above -g: 60% of one rotor's lift (g / 4) missing. Measured 17-20 dips
  // (of ~30 drop-outs: the shortest do not sag that far), 0.051-0.071 s long on
  // average, the longest 0.33 s; the twin has none.
  const double level = -dynamics::kGravity + 1.5;
  int dips = 0, run = 0, sagging = 0, twin_sagging = 0;
  for (std::size_t i = at(f, kOnset); i < f.imu.size(); ++i) {
    const bool sag = f.imu[i].v[kFz] > level;
    dips += sag && run == 0;
    run = sag ? run + 1 : 0;
    sagging += sag;
    twin_sagging += twin().imu[i].v[kFz] > level;
  }
  EXPECT_EQ(twin_sagging, 0);
  EXPECT_GE(dips, 8);  // repeated: under half the measured count
  ASSERT_GT(dips, 0);
  // Short: the drop-out mean plus the motor's spin-down and spin-up (25 and
  // 12.5 ms) is ~0.09 s; 0.12 s bounds the measured 0.051-0.071 s.
  EXPECT_LT(sagging / kImuRate / dips, 0.12);
}

INSTANTIATE_TEST_SUITE_P(Rotors, FaultSignature, ::testing::Values(1, 2, 3, 4),
                         [](const ::testing::TestParamInfo<int>& i) { return "rotor" + std::to_string(i.param); });

}  // namespace
}  // namespace rotorguard
