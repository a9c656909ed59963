// Other systems' IMU streams as the engine's samples, without DDS: PX4's
// sensor_combined and vehicle_imu (its uXRCE-DDS client's topics) and
// ROS 2's sensor_msgs/Imu as ArduPilot's AP_DDS writes it. The DDS adapter
// (inference_node.cpp) copies a sample's fields into the plain structs here;
// everything that interprets them (units, frames, clocks, clipping flags)
// is in this file and its unit test.
//
// Also the choices made at start for such a stream: which DDS topic is which
// vehicle (namespaces), the stream's rate measured from its first stamps, and
// which shipped model fits that rate.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "inference/imu_ring.hpp"

namespace rotorguard::inference {

enum class Source {
  kRotorguard,  // rotorguard/imu (or imu/batch): rotorguard's own ImuSample, keyed by vehicle_id
  kPx4,         // rt/[<ns>/]fmu/out/sensor_combined (or vehicle_imu): PX4's uXRCE-DDS client
  kArdupilot,   // rt/[<ns>/]ap/imu/experimental/data: ArduPilot's AP_DDS
};
// "rotorguard", "px4", "ardupilot"; throws std::invalid_argument naming `origin`.
Source parse_source(const std::string& text, const std::string& origin = "--source");
const char* to_string(Source s) noexcept;

// ImuIn::clipped bits: the gyro's axes, then the accelerometer's.
inline constexpr std::uint8_t kGyroClippedShift = 0, kAccelClippedShift = 3;

// ---- Frames --------------------------------------------------------------

enum class BodyFrame {
  kFrd,  // x forward, y right, z down: rotorguard's, PX4's, ArduPilot's own
  kFlu,  // x forward, y left, z up: ROS REP 103's base_link
};

// REP 103's body frame FLU to rotorguard's FRD. The two share x and differ by
// half a turn about it: R = Rx(pi) = diag(1, -1, -1), so (x, y, z)_FLU maps
// to (x, -y, -z)_FRD. The same R serves both IMU vectors: specific force is a
// polar vector, angular velocity an axial one, and a proper rotation (det R =
// +1) maps either like any vector. So a yaw to the left (counter-clockwise
// seen from above) is +z in FLU and -z in FRD; a nose-up pitch is -y in FLU
// and +y in FRD; a roll to the right is +x in both; an accelerometer at rest
// reads +9.81 m/s^2 on z up (FLU), -9.81 on z down (FRD).
void flu_to_frd(const double flu[3], double frd[3]) noexcept;

// The body frame a sensor_msgs/Imu sample is in, from its header's frame_id:
// FRD for a name ending in "_ned" or "_frd" (ArduPilot's AP_DDS stamps its IMU
// "base_link_ned" and writes AP_InertialSensor's FRD values), else REP 103's
// FLU ("base_link" and every other ROS frame).
BodyFrame frame_of(std::string_view frame_id) noexcept;

// ---- Samples ---------------------------------------------------------------

// PX4 msg/SensorCombined.msg: the fields the engine reads.
struct Px4SensorCombined {
  std::uint64_t timestamp_us = 0;  // [us] since PX4 started (the gyro sample's time)
  float gyro_rad[3] = {};          // [rad/s] FRD
  float accelerometer_m_s2[3] = {};  // [m/s^2] specific force, FRD
  std::uint8_t gyro_clipping = 0, accelerometer_clipping = 0;  // CLIPPING_X 1 | Y 2 | Z 4
};

// PX4 msg/VehicleImu.msg: delta angle and delta velocity over their periods.
struct Px4VehicleImu {
  std::uint64_t timestamp_sample_us = 0;  // [us] since PX4 started: the end of the integration
  float delta_angle[3] = {};              // [rad] FRD
  float delta_velocity[3] = {};           // [m/s] FRD
  std::uint16_t delta_angle_dt_us = 0, delta_velocity_dt_us = 0;
  std::uint8_t delta_angle_clipping = 0, delta_velocity_clipping = 0;
};

// ROS 2 sensor_msgs/Imu (ArduPilot's AP_DDS).
struct RosImu {
  std::int32_t sec = 0;        // header.stamp: UTC, or /clock's simulation time
  std::uint32_t nanosec = 0;
  BodyFrame frame = BodyFrame::kFlu;  // frame_of(header.frame_id), or as configured
  double angular_velocity[3] = {};     // [rad/s]
  double linear_acceleration[3] = {};  // [m/s^2]: what the accelerometer reads (specific force; +9.81 up at rest)
};

// The engine's sample of each: stamp_ns, gyro, force and clipped (vehicle_id,
// seq and source_wall_ns are the adapter's). PX4's microseconds become
// nanoseconds (x 1000) and stay on PX4's clock; a PX4 vehicle_imu rate is its
// delta over its period (a period of 0 gives NaN, which the engine drops as
// non-finite); a ROS stamp before 1970 (negative sec) becomes 0.
void to_imu(const Px4SensorCombined& in, ImuIn& out) noexcept;
void to_imu(const Px4VehicleImu& in, ImuIn& out) noexcept;
void to_imu(const RosImu& in, ImuIn& out) noexcept;

// ---- Topics and vehicles ---------------------------------------------------

// The DDS topic of a ROS 2 / uXRCE-DDS topic in a namespace: "rt/" + suffix,
// or "rt/<ns>/" + suffix.
std::string foreign_topic(const std::string& ns, const std::string& suffix);
// The namespace of `topic` if it is foreign_topic(ns, suffix) for some ns
// ("" for none), else nullopt.
std::optional<std::string> topic_namespace(const std::string& topic, const std::string& suffix);

// Which vehicle id each namespace's stream is. Listed (--namespaces
// uav_1=1,uav_2=2; "" = the topic without namespace): those only. Else every
// namespace gets one as it is discovered: its trailing integer (uav_1 and
// px4_1 are 1, fleet/uav_3 is 3), `default_id` for the topic without a
// namespace, and when that id is taken already (or the name ends in no
// digits), the smallest free id from 1.
class VehicleNamespaces {
 public:
  explicit VehicleNamespaces(std::uint32_t default_id = 1) : default_id_(default_id) {}
  // "ns=id,ns=id"; throws std::invalid_argument naming `origin` for a bad
  // entry, a namespace or an id given twice.
  static VehicleNamespaces parse(const std::string& list, std::uint32_t default_id,
                                 const std::string& origin = "--namespaces");

  struct Assignment {
    std::uint32_t id = 0;
    bool fresh = false;     // assigned by this call (the caller logs it once)
    bool preferred = true;  // it is the id the name asked for (trailing integer or default_id)
  };
  // The vehicle of `ns`: always the same for the same ns; nullopt when the
  // namespaces are listed and ns is not among them.
  std::optional<Assignment> assign(const std::string& ns);
  bool listed() const noexcept { return listed_; }
  const std::map<std::string, std::uint32_t>& assigned() const noexcept { return ids_; }

 private:
  std::uint32_t default_id_;
  bool listed_ = false;
  std::map<std::string, std::uint32_t> ids_;
  std::set<std::uint32_t> taken_;
};

// ---- Rate and model --------------------------------------------------------

// A stream's nominal rate from its first stamps (--imu-rate auto): the median
// spacing over spans of four steps, divided by four. A median because a lost
// sample's double step or a late one must not move it; over four steps
// because PX4's uXRCE-DDS rate limit forwards the newest 250 Hz sample every
// 10 ms, so its steps alternate 8 and 12 ms, and a median of single steps
// would say 8 or 12 (125 or 83 Hz) where four steps say 10 (100 Hz).
// Except for a stream that loses samples: when nine steps in ten are within
// a quarter period of a whole multiple of the short step (the lower
// quartile), some of them multiples, the short step is the period and the
// rate its inverse (the mean of those steps over their multiples). So PX4 SITL's sensor_combined, logged at 250 Hz with one sample
// in three lost (steps of 4 and 8 ms: the four-step median says 200 Hz), is
// 250 Hz, while the 8-and-12 ms steps of the 100 Hz limit, 1.5 periods apart,
// are no lattice and stay 100 Hz.
class RateEstimator {
 public:
  explicit RateEstimator(std::size_t stamps = 65) : want_(stamps) { stamps_.reserve(stamps); }
  // A stamp not after the previous one is ignored.
  void add(std::uint64_t stamp_ns);
  bool ready() const noexcept { return stamps_.size() >= want_; }
  std::size_t count() const noexcept { return stamps_.size(); }
  // [Hz]; 0 with fewer than 5 stamps.
  double rate_hz() const;

 private:
  std::size_t want_;
  std::vector<std::uint64_t> stamps_;
};

struct ModelCandidate {
  std::string path;
  double imu_rate_hz = 0;
};

// Relative tolerance of a foreign stream's rate against a model's: stamps
// that jitter (AP_DDS's 6 ms gate on a 1 ms loop) or a clock a little off
// still pick the model trained for the pipeline.
inline constexpr double kRateTolerance = 0.15;
bool rates_match(double model_hz, double stream_hz, double tolerance = kRateTolerance) noexcept;
// The candidate nearest the stream's rate within the tolerance; -1 if none.
int choose_model(const std::vector<ModelCandidate>& candidates, double stream_hz,
                 double tolerance = kRateTolerance) noexcept;
// The shipped models of a source in `dir` (config/models): <source>.rgm and
// <source>-*.rgm ("px4-250.rgm", "px4-100.rgm", "ardupilot.rgm"), with their
// IMU rates, in name order. Throws std::runtime_error for a file that does
// not load.
std::vector<ModelCandidate> shipped_models(Source source, const std::string& dir);
// The rate a source's stream has in its standard set-up (--imu-rate's
// default when it is not measured): rotorguard 500, PX4 250 (sensor_combined
// at IMU_INTEG_RATE 250, forwarded at 250), ArduPilot 166.67 (AP_DDS's 6 ms).
double default_rate_hz(Source source) noexcept;
// What to run instead for a stream at stream_hz: a shipped model of that
// rate, else the campaign and training commands that make one.
std::string model_remedy(Source source, double stream_hz, const std::vector<ModelCandidate>& shipped,
                         double tolerance = kRateTolerance);

}  // namespace rotorguard::inference
