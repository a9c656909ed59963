// IMU windows from a recording, for training and evaluating the CNN.
//
// A window is the W newest IMU samples of one flight up to and including sample
// s (channel-major: gyro x, y, z, specific force x, y, z, then optionally the
// four motor commands held at each sample), labelled with sample s's ground
// truth: the model sees only the past, as it will live. Windows start every
// `stride` samples; with `hover_stride` > stride the nominal windows are
// thinned (they are most of any recording). With onset_stride > 0, the
// onset_span samples from a flight's fault onset on (its first sample whose
// truth is not hover) end windows every onset_stride samples as well: what a
// fault does in its first few hundred milliseconds decides detection latency,
// and a stride of tens of samples leaves one or two such windows per flight.
//
// Splits are by flight, never by window: the flights of each flight label are
// shuffled with the seed and dealt into train, validation and test in the given
// fractions, so that every label is in every split and no flight is in two.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "cnn/heads.hpp"
#include "labels/labels.hpp"

namespace rotorguard::dataset {

// Label indices and names: common/labels/labels.hpp.
using namespace rotorguard::labels;

struct WindowSpec {
  int window = 64;            // samples per window
  int stride = 8;             // samples between window ends
  int hover_stride = 8;       // ... for windows labelled hover
  int onset_stride = 0;       // > 0: also every onset_stride samples ...
  int onset_span = 0;         // ... in the onset_span samples from the fault's onset on
  // Add the vibration products (after the IMU channels, before any motor
  // commands): per sample, with d(x) = x(s) - x(s-1) (0 at a flight's first
  // sample), d(gyro_z)*d(accel_x), d(gyro_z)*d(accel_y), d(gyro_x)*d(accel_z),
  // d(gyro_y)*d(accel_z). A force rotating with a propeller at r on the
  // airframe turns it about z with r x F, so over a window the means of the
  // first two carry the sign pattern of r (which rotor vibrates); a thrust
  // ripple at r does the same through roll and pitch with the last two. The
  // difference is a high-pass that keeps the propeller lines and drops the
  // manoeuvres; it shifts both factors' phase alike, so the signs survive.
  bool vibration_products = false;
  bool motor_commands = false;  // add u1..u4 as channels
  // Row-level mode (the paper's set-up): one item per IMU row of the paper's
  // export columns, its features laid along the convolution axis (1 x F);
  // `window` is then unused. Recording::channels is F.
  bool rows = false;
  int channels() const { return 6 + (vibration_products ? 4 : 0) + (motor_commands ? 4 : 0); }
};

// The four vibration products of one sample from its six IMU channels (gyro,
// then specific force, as float) and the previous sample's: the windows and
// the live service compute them with this one function.
inline void vibration_products(const float* x, const float* prev, float* out) noexcept {
  const float dgx = x[0] - prev[0], dgy = x[1] - prev[1], dgz = x[2] - prev[2];
  const float dax = x[3] - prev[3], day = x[4] - prev[4], daz = x[5] - prev[5];
  out[0] = dgz * dax, out[1] = dgz * day, out[2] = dgx * daz, out[3] = dgy * daz;
}

// The channel names of a window spec, in order (gyro_x .. accel_z, then
// d_gyro_z*d_accel_x .., then u1 .. u4); the model file stores them.
std::vector<std::string> channel_names(const WindowSpec& spec);
// The window spec's channel options read back from such names; throws
// std::runtime_error (naming `what`) if they are not a list channel_names() makes.
void set_channels_from_names(WindowSpec& spec, const std::vector<std::string>& names, const std::string& what);

struct SplitSpec {
  double train = 0.7, validation = 0.15;  // the rest is test
  std::uint64_t seed = 1;
};

enum class Split { kTrain, kValidation, kTest };

struct Flight {
  std::uint32_t id = 0;
  int label = 0;              // the flight's fault label (flights.label)
  double onset_s = 0;         // first fault's onset; NaN for nominal flights
  double severity = 0;
  double turbulence_w20 = 0;
  double flown_s = 0;
  bool crashed = false;
  // false: imported without a label (rotorguard-import's meta "flight N
  // labelled" = no): its ground truth is hover by default, not by knowledge.
  bool labelled = true;
  // Its flight phase as the recording's events report it, in time order
  // (stamp_ns, airborne): spawned (landed/airborne), took_off, landed,
  // crashed; rotorguard-import writes them from a log's land detector. The
  // arm gate's input (labels::ArmGate); empty when nothing reported it.
  std::vector<std::pair<std::uint64_t, bool>> phases;
  Split split = Split::kTrain;
  // The flight's samples, channel-major by sample: channels floats per sample.
  std::vector<float> samples;
  std::vector<std::uint64_t> stamp_ns;
  std::vector<std::uint8_t> truth;  // label index per sample
  // Per sample, every rotor's own condition and remaining effectiveness (the
  // recording's per-rotor ground truth; cnn/heads.hpp's byte form).
  std::vector<cnn::RotorTruth> rotors;
};

struct Recording {
  std::string path;
  double imu_rate_hz = 500;
  int channels = 6;
  std::vector<Flight> flights;
};

// Reads every flight with IMU samples; throws std::runtime_error naming the file.
Recording load(const std::string& path, const WindowSpec& spec);
// Only the flights' metadata (label, onset, severity, turbulence, outcome) and
// the IMU rate, no samples: for loaders of other row sources.
Recording load_flights(const std::string& path);
// The 21-label index of a label name; throws naming the file and flight.
int label_of_name(const std::string& path, std::uint32_t flight, const std::string& name);
// Assigns Flight::split in every flight.
void split(Recording& r, const SplitSpec& spec);

// Per-channel mean and standard deviation over the samples of the train flights
// (non-finite values, missing in a row, are left out).
struct Normalisation {
  std::vector<float> mean, stddev;
};
Normalisation normalisation(const Recording& r);

// Windows materialised for the trainer: x is N x channels x window (sample-major,
// then channel-major, normalised), y the labels; `flight`, `stamp_ns` say where
// each one ends. In row mode each item is one row, 1 x F, normalised per
// feature, a missing (non-finite) value set to the mean (0).
struct Windows {
  int channels = 0, window = 0;
  std::vector<float> x;
  std::vector<int> y;
  std::vector<cnn::RotorTruth> rotors;  // each window's newest sample's per-rotor truth
  std::vector<std::uint32_t> flight;
  std::vector<std::uint64_t> stamp_ns;
  std::size_t size() const { return y.size(); }
};
Windows windows(const Recording& r, Split which, const WindowSpec& spec, const Normalisation& norm);

// Where windows() ends its windows, without their data: the flight (index
// into r.flights) and the sample (index into the flight's samples) of each,
// in windows()' order.
struct WindowEnd {
  std::size_t flight = 0, sample = 0;
};
std::vector<WindowEnd> window_ends(const Recording& r, Split which, const WindowSpec& spec);
// windows() without x: the labels, per-rotor truth, flights and stamps, and
// in `ends` where each window ends, so that window_at() makes window i when
// it is needed (cnn::Dataset::fill: the same values as windows()' x).
// Not for row mode.
Windows window_index(const Recording& r, Split which, const WindowSpec& spec, std::vector<WindowEnd>& ends);
// The normalised window of `window` samples ending at sample s of f, [c][t],
// as windows() stores it; s >= window - 1.
void window_at(const Recording& r, const Flight& f, std::size_t s, int window, const Normalisation& norm, float* out);

// A digest of the recording's content (flights and IMU samples) for the model
// file: the same data gives the same fingerprint.
std::string fingerprint(const Recording& r);

}  // namespace rotorguard::dataset
