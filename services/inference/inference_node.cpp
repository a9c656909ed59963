#include "inference/inference_node.hpp"

#include <type_traits>

#include <spdlog/spdlog.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <optional>
#include <set>
#include <thread>
#include <utility>

#include "dataset/dataset.hpp"
#include "dds/types.hpp"
#include "dds/foreign_types.hpp"
#include "inference/mpsc_ring.hpp"
#include "model/model_file.hpp"
#include "util/app.hpp"

namespace rotorguard::inference {
namespace {

std::int64_t steady_ns() noexcept {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}
std::int64_t wall_ns() noexcept {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

// Latencies in buckets 5% wide from 1 us to about 250 s: percentiles within 5%
// without keeping the samples.
class LatencyHistogram {
 public:
  void add(double us) noexcept {
    const int b = us < 1.0 ? 0 : std::min(kBuckets - 1, 1 + static_cast<int>(std::log(us) / kLogStep));
    ++n_[std::size_t(b)];
    ++total_;
  }
  // The upper edge of the bucket that holds quantile q; 0 when empty.
  double quantile(double q) const noexcept {
    if (total_ == 0) return 0;
    const auto want = static_cast<std::uint64_t>(std::ceil(q * double(total_)));
    std::uint64_t seen = 0;
    for (int b = 0; b < kBuckets; ++b) {
      seen += n_[std::size_t(b)];
      if (seen >= want) return std::exp(kLogStep * b);
    }
    return std::exp(kLogStep * (kBuckets - 1));
  }
  void clear() noexcept { n_.fill(0), total_ = 0; }
  std::uint64_t count() const noexcept { return total_; }

 private:
  static constexpr int kBuckets = 400;
  static constexpr double kLogStep = 0.04879016416943205;  // log(1.05)
  std::array<std::uint64_t, kBuckets> n_{};
  std::uint64_t total_ = 0;
};

// Options that cannot work together, refused before anything is built.
const InferenceOptions& checked(const InferenceOptions& o) {
  if (o.wait_when_full && o.imu_best_effort) {
    throw std::invalid_argument("--when-full wait needs the reliable IMU reader: a best-effort writer (--best-effort) "
                                "does not wait for this process, so waiting would only move the loss into DDS");
  }
  if (o.source != Source::kRotorguard) {
    if (o.wait_when_full) {
      throw std::invalid_argument(std::string("--when-full wait needs a reliable IMU writer; --source ") +
                                  to_string(o.source) + " writes best effort, so waiting would only move the loss "
                                  "into DDS");
    }
    if (o.imu_batch) throw std::invalid_argument("--imu-batch reads rotorguard's own batches: only with --source rotorguard");
    if (o.source == Source::kPx4 && o.px4_topic != "sensor_combined" && o.px4_topic != "vehicle_imu") {
      throw std::invalid_argument("--px4-topic: '" + o.px4_topic + "' is neither sensor_combined nor vehicle_imu");
    }
    if (o.ardupilot_frame != "auto" && o.ardupilot_frame != "flu" && o.ardupilot_frame != "frd") {
      throw std::invalid_argument("--ardupilot-frame: '" + o.ardupilot_frame + "' is not auto, flu or frd");
    }
  }
  if (o.model.empty() && o.shipped.empty()) {
    throw std::invalid_argument(std::string("no model: --source ") + to_string(o.source) +
                                " ships none yet (config/models/" + to_string(o.source) +
                                "[-*].rgm); pass --model, or " +
                                model_remedy(o.source, o.imu_rate_auto ? default_rate_hz(o.source) : o.engine.imu_rate_hz,
                                             {}));
  }
  return o;
}

// Foreign sources: readers (vehicle topics) at most, each with its own lane of
// the ring. Not --max-vehicles: readers stay when the engine forgets their
// vehicle, and a vehicle beyond that is counted (no slot), not left unread.
constexpr std::size_t kMaxForeignReaders = 1024;
constexpr std::size_t kPhaseLane = 256;  // phase reports a reader's lane holds (PX4: about one a second)
constexpr const char* kLandDetectedSuffix = "fmu/out/vehicle_land_detected";
constexpr const char* kActuatorMotorsSuffix = "fmu/out/actuator_motors";

// The model's channels include the motor commands (u1..u4); unknown
// channels: no (the engine refuses them, naming the file).
bool reads_commands(const model::ModelFile& m) {
  try {
    return Engine::channels_of(m, "model").motor_commands;
  } catch (const std::exception&) {
    return false;
  }
}

// The foreign topic a source reads, after "rt/[<ns>/]", and its DDS type.
struct ForeignStream {
  std::string suffix, type;
};
ForeignStream foreign_stream(const InferenceOptions& o) {
  if (o.source == Source::kArdupilot) return {"ap/imu/experimental/data", "sensor_msgs::msg::dds_::Imu_"};
  if (o.px4_topic == "vehicle_imu") return {"fmu/out/vehicle_imu", "px4_msgs::msg::dds_::VehicleImu_"};
  return {"fmu/out/sensor_combined", "px4_msgs::msg::dds_::SensorCombined_"};
}

// The core's records as the wire's samples (copies of fixed-size fields).
template <class E, class D, std::size_t N>
void copy_enums(const std::array<E, N>& from, std::array<D, N>& to) noexcept {
  for (std::size_t i = 0; i < N; ++i) to[i] = static_cast<D>(from[i]);
}

void copy_to_idl(const DetectionRecord& r, rotorguard::Detection& d) noexcept {
  d.vehicle_id(r.vehicle_id);
  d.stamp_ns(r.stamp_ns);
  d.seq(r.seq);
  d.condition(static_cast<rotorguard::FaultCondition>(r.condition));
  d.rotor(r.rotor);
  d.classes(r.classes);
  d.probabilities() = r.probabilities;
  d.margin(r.margin);
  d.state(static_cast<rotorguard::DetectionState>(r.state));
  d.alarm_condition(static_cast<rotorguard::FaultCondition>(r.alarm_condition));
  d.alarm_rotor(r.alarm_rotor);
  d.latency_ns(r.latency_ns);
  copy_enums(r.rotor_conditions, d.rotor_conditions());
  d.rotor_effectiveness() = r.rotor_effectiveness;
}

void copy_to_idl(const StatusRecord& r, rotorguard::FaultStatus& f) noexcept {
  f.vehicle_id(r.vehicle_id);
  f.timestamp(r.timestamp);
  f.stamp_ns(r.stamp_ns);
  f.seq(r.seq);
  f.motor_failure_mask(r.motor_failure_mask);
  copy_enums(r.rotor_condition, f.rotor_condition());
  f.rotor_confidence() = r.rotor_confidence;
  f.state(static_cast<rotorguard::DetectionState>(r.state));
  f.alarm_condition(static_cast<rotorguard::FaultCondition>(r.alarm_condition));
  f.alarm_rotor(r.alarm_rotor);
  f.changed(r.changed);
}

}  // namespace

struct InferenceNode::Impl {
  explicit Impl(const InferenceOptions& options)
      : o(checked(options)),
        prefix(dds::resolve_topic_prefix(options.dds.topic_prefix)),
        vehicles_text(options.vehicles.text()),
        stream(foreign_stream(options)),
        namespaces(options.namespaces.empty()
                       ? VehicleNamespaces(options.vehicle_id)
                       : VehicleNamespaces::parse(options.namespaces, options.vehicle_id)),
        rate(static_cast<std::size_t>(options.rate_samples)) {
    // One ring, one producer (rotorguard's reader); or one lane per foreign
    // reader, each with the ring's capacity (mpsc_ring.hpp).
    if (foreign()) {
      lanes.emplace(static_cast<std::size_t>(o.ring_capacity), kMaxForeignReaders);
    } else {
      ring.emplace(static_cast<std::size_t>(o.ring_capacity));
    }
    // Flight-phase reports (the arm gate's) on a ring of their own: a lane
    // per reader of them.
    if (o.engine.arm_in_air_only) phases.emplace(kPhaseLane, kMaxForeignReaders);
    if (!o.model.empty()) model = model::load(o.model);  // a missing or broken file fails now, not at the first sample
    // A model that reads the motor commands: a lane per reader of them (AP_DDS
    // publishes none: make_engine refuses the model).
    if (model && reads_commands(*model) && o.source != Source::kArdupilot) {
      commands.emplace(static_cast<std::size_t>(o.ring_capacity), foreign() ? kMaxForeignReaders : 1);
    }
    if (!o.imu_rate_auto) {
      make_engine(o.engine.imu_rate_hz, "--imu-rate");
    } else {
      pending.reserve(static_cast<std::size_t>(o.ring_capacity));
    }
    dds::ParticipantOptions po = o.dds;
    po.topic_prefix = prefix;
    if (foreign()) po.on_writer_discovered = [this](const dds::DiscoveredWriter& w) { on_writer(w); };
    participant = std::make_unique<dds::Participant>(po);
    detections = participant->writer<rotorguard::Detection>(dds::stream::kDetection, dds::profile::kDetectionWriter);
    health = participant->writer<rotorguard::InferenceHealth>(dds::stream::kInferenceHealth, dds::profile::kHealthWriter);
    if (o.fault_status) {
      statuses = participant->writer<rotorguard::FaultStatus>(dds::stream::kFaultStatus, dds::profile::kLatchedWriter);
    }
    // In lockstep the plant starts once the IMU has its readers: the detections'
    // readers (a recorder) must be there before the first IMU sample is taken.
    // Each wait ends early on SIGINT or SIGTERM: run() then stops at once.
    if (o.wait_detection_readers > 0 &&
        !dds::wait_until([&] { return util::stop_requested() || detections.matched() >= o.wait_detection_readers; },
                         std::chrono::milliseconds(static_cast<long>(o.wait_timeout_s * 1000)))) {
      throw std::runtime_error("expected " + std::to_string(o.wait_detection_readers) + " reader(s) of " +
                               topic(dds::stream::kDetection) + " on DDS domain " +
                               std::to_string(participant->domain_id()) + ", found " +
                               std::to_string(detections.matched()) + " within " + std::to_string(o.wait_timeout_s) +
                               " s");
    }
    if (!o.engine.arm_in_air_only) {
      spdlog::info("armed always (--arm always): alarms on the ground and in take-offs too");
    } else if (o.source == Source::kArdupilot) {
      spdlog::info("armed always: AP_DDS publishes no land state (--arm in-air needs one)");
    } else {
      spdlog::info("armed in the air: {} ms after a take-off until a landing, by {}; a vehicle never reported is armed",
                   o.engine.arm_after_takeoff_ms,
                   foreign() ? foreign_topic("[<ns>]", kLandDetectedSuffix) + " (px4_msgs::msg::dds_::VehicleLandDetected_)"
                             : topic(dds::stream::kVehicleEvent) + " (took_off, landed)");
    }
    if (o.engine.arm_in_air_only && !foreign()) {
      MpscRing::Producer lane = phases->add_lane();
      vehicle_events = participant->reader<rotorguard::VehicleEvent>(
          dds::stream::kVehicleEvent, dds::profile::kLatchedReader,
          [this, lane](const rotorguard::VehicleEvent& e, const dds::fdds::SampleInfo&) { on_vehicle_event(e, lane); },
          o.vehicles);
    }
    if (foreign()) {
      spdlog::info("source {}: {} ({}), best effort; vehicles {}", to_string(o.source),
                   foreign_topic(namespaces.listed() ? "<ns>" : "[<ns>]", stream.suffix), stream.type,
                   namespaces.listed() ? "as listed (--namespaces " + o.namespaces + ")"
                                       : "as their writers are discovered (id: the namespace's trailing integer; "
                                         "without a namespace " + std::to_string(o.vehicle_id) + ")");
      if (commands) {
        spdlog::info("motor commands from {} (px4_msgs::msg::dds_::ActuatorMotors_, motors 1-4, by timestamp_sample; "
                     "the model reads u1..u4): each IMU sample waits for its command, at most {} samples",
                     foreign_topic("[<ns>]", kActuatorMotorsSuffix), o.engine.command_wait);
      }
      if (namespaces.listed()) {
        for (const auto& [ns, id] : namespaces.assigned()) subscribe(foreign_topic(ns, stream.suffix), ns, id);
      }
      // Discovered writers queued so far, and all later ones, are this thread's.
      follower = std::thread([this] { follow(); });
      return;
    }
    const char* imu_profile =
        o.imu_best_effort ? dds::profile::kStreamReaderBestEffort : dds::profile::kStreamReaderReliable;
    if (commands) {
      // The commands before the IMU: a sample's command is there to meet it.
      const CommandLanes::Producer lane = commands->add_lane();
      motor_commands = participant->reader<rotorguard::MotorCommand>(
          dds::stream::kMotorCommand, o.imu_best_effort ? dds::profile::kStreamReaderBestEffort : dds::profile::kStreamReaderReliable,
          [this, lane](const rotorguard::MotorCommand& m, const dds::fdds::SampleInfo&) { on_command(m, lane); },
          o.vehicles);
      spdlog::info("motor commands from {} (the model reads u1..u4): each IMU sample waits for the command of its "
                   "stamp, at most {} samples",
                   topic(dds::stream::kMotorCommand), o.engine.command_wait);
      // The IMU once the commands' writer (the controller) is matched: in
      // lockstep the plant starts on the IMU's readers, and the first steps'
      // commands are then not lost to discovery.
      if (!dds::wait_until([&] { return util::stop_requested() || motor_commands->matched() > 0; },
                           std::chrono::milliseconds(static_cast<long>(o.wait_timeout_s * 1000)))) {
        spdlog::warn("no writer of {} within {} s (--wait-timeout): subscribing to the IMU without one; its "
                     "samples go on after --command-wait samples with the newest command held",
                     topic(dds::stream::kMotorCommand), o.wait_timeout_s);
      }
    }
    if (o.imu_batch) {
      // A batch holds every vehicle of its plant: no DDS filter on it; this
      // process's share is picked out in the callback.
      imu_batches = participant->reader<rotorguard::ImuBatch>(
          dds::stream::kImuBatch, imu_profile,
          [this](const rotorguard::ImuBatch& b, const dds::fdds::SampleInfo& info) { on_imu_batch(b, info); });
    } else {
      imu = participant->reader<rotorguard::ImuSample>(
          dds::stream::kImu, imu_profile,
          [this](const rotorguard::ImuSample& s, const dds::fdds::SampleInfo& info) { on_imu(s, info); }, o.vehicles);
    }
  }
  ~Impl() {
    {
      std::lock_guard<std::mutex> lock(follow_mu);
      follow_stop = true;
    }
    follow_cv.notify_one();
    if (follower.joinable()) follower.join();  // no reader is made after this
    closing.store(true);  // a DDS thread waiting for room (--when-full wait) goes, also if run() never ran
    participant.reset();  // no callback after this
  }

  bool foreign() const noexcept { return o.source != Source::kRotorguard; }
  // A stream's topic under this node's prefix (known before its participant is).
  std::string topic(const char* stream_name) const { return dds::topic_name(prefix, stream_name); }

  // The model for a stream at stream_hz and the engine that runs it: at start,
  // or (imu_rate_auto) once the rate is measured, before any sample is
  // classified. Throws std::runtime_error when no model fits.
  void make_engine(double stream_hz, const std::string& origin) {
    std::string path = o.model;
    if (path.empty()) {
      const int fit = choose_model(o.shipped, stream_hz);
      if (fit < 0) {
        throw std::runtime_error(std::string("--source ") + to_string(o.source) + ": the stream is at " +
                                 std::to_string(stream_hz) + " Hz (" + origin + "): " +
                                 model_remedy(o.source, stream_hz, o.shipped));
      }
      path = o.shipped[std::size_t(fit)].path;
      model = model::load(path);
    }
    if (foreign() || o.imu_rate_auto) {
      spdlog::info("the stream is at {:.2f} Hz ({}): {}{}, trained at {:.2f} Hz", stream_hz, origin,
                   o.model.empty() ? "the shipped model " : "", path, model->imu_rate_hz);
    }
    EngineOptions e = o.engine;
    e.source = o.source;
    e.rate_origin = origin;
    e.imu_rate_hz = stream_hz;
    // A foreign stream's rate is nominal (jittery stamps, a measured median):
    // within 15% it is the model's, whose period then rounds the steps.
    if (foreign() && rates_match(model->imu_rate_hz, stream_hz)) e.imu_rate_hz = model->imu_rate_hz;
    e.rate_remedy = model_remedy(o.source, stream_hz, o.shipped);
    engine.emplace(*model, path, e);
    if (engine->reads_commands() && !commands) {
      engine.reset();
      throw std::runtime_error(path + ": its channels include the motor commands u1..u4; --source " +
                               to_string(o.source) + " gives none (" +
                               (o.source == Source::kArdupilot ? "AP_DDS publishes no motor outputs"
                                                               : "the model was not known when the readers were made") +
                               "): run a model of the IMU alone");
    }
    model_path = path;
    const std::string from =
        foreign() ? foreign_topic(namespaces.listed() ? "<ns>" : "[<ns>]", stream.suffix)
                  : topic(o.imu_batch ? dds::stream::kImuBatch : dds::stream::kImu);
    spdlog::info("{}: {} classes{}, {} network(s), receptive field {} samples, {} multiply-adds per sample{}; up to {} "
                 "vehicles at once, vehicle ids {} from {}; instance {}",
                 path, engine->classes(),
                 engine->network().heads().rotors > 0 ? " and per-rotor condition and effectiveness heads" : "",
                 engine->network().members(), engine->receptive_field(),
                 engine->network().multiply_adds_per_sample(),
                 [&] {
                   std::string rule = engine->min_fault_probability() > 0.0
                                          ? fmt::format(", a fault label below p {:.2f} is hover", engine->min_fault_probability())
                                          : std::string();
                   for (std::size_t c = 0; c < 5; ++c) {
                     const double own = engine->min_fault_probability_for()[c];
                     if (own >= 0.0) rule += fmt::format(", {} below p {:.2f} is hover", labels::kFaultConditionKeys[c], own);
                   }
                   for (std::size_t c = 0; c < 5; ++c) {
                     const double w = engine->condition_weight()[c];
                     if (w != 1.0) rule += fmt::format(", {} probabilities weighted x{:g}", labels::kFaultConditionKeys[c], w);
                   }
                   return rule;
                 }(),
                 o.engine.max_vehicles, o.vehicles.text(), from, o.instance_id);
  }

  // ---- Foreign topics: discovery (Fast DDS's thread) and the follower thread.

  // Fast DDS's discovery thread: queue it, nothing else.
  void on_writer(const dds::DiscoveredWriter& w) {
    if (!topic_namespace(w.topic, stream.suffix)) return;
    {
      std::lock_guard<std::mutex> lock(follow_mu);
      discovered.push_back(w);
    }
    follow_cv.notify_one();
  }

  // The follower thread: a reader per new topic of a discovered writer.
  void follow() {
    std::set<std::string> refused;  // topics said once not to be read
    for (;;) {
      dds::DiscoveredWriter w;
      {
        std::unique_lock<std::mutex> lock(follow_mu);
        follow_cv.wait(lock, [&] { return follow_stop || !discovered.empty(); });
        if (follow_stop) return;
        w = std::move(discovered.front());
        discovered.pop_front();
      }
      if (subscribed.count(w.topic)) continue;
      const auto refuse = [&](const std::string& why) {
        if (refused.insert(w.topic + "\n" + w.type).second) spdlog::warn("{} ({}): not read: {}", w.topic, w.type, why);
      };
      if (w.type != stream.type) {
        refuse("its type is not " + stream.type);
        continue;
      }
      const std::string ns = *topic_namespace(w.topic, stream.suffix);
      const auto a = namespaces.assign(ns);
      if (!a) {
        refuse("namespace '" + ns + "' is not in --namespaces " + o.namespaces);
        continue;
      }
      if (a->fresh && !a->preferred) {
        spdlog::warn("{}: its namespace names no free vehicle id (no trailing integer, or one taken): vehicle {}",
                     w.topic, a->id);
      }
      try {
        subscribe(w.topic, ns, a->id);
      } catch (const std::exception& e) {
        refuse(e.what());
      }
    }
  }

  // A reader of one vehicle's topic (the constructor, or the follower thread).
  void subscribe(const std::string& topic, const std::string& ns, std::uint32_t id) {
    if (!o.vehicles.contains(id)) {
      spdlog::info("{}: vehicle {}, not among --vehicles {}: not read", topic, id, vehicles_text);
      subscribed.insert(topic);
      return;
    }
    // The reader's own lane, before its first callback; one a failed reader
    // took waits for the next.
    MpscRing::Producer lane = std::exchange(spare_lane, {});
    if (!lane) lane = lanes->add_lane();
    if (!lane) {
      throw std::runtime_error(topic + ": vehicle " + std::to_string(id) + " not read: " +
                               std::to_string(lanes->max_lanes()) + " topics are read already");
    }
    spare_lane = lane;  // until the reader is made
    const char* qos = dds::profile::kStreamReaderBestEffort;
    if (o.source == Source::kArdupilot) {
      ap_readers.push_back(participant->reader_absolute<sensor_msgs::msg::dds_::Imu_>(
          topic, qos, [this, id, lane](const sensor_msgs::msg::dds_::Imu_& m, const dds::fdds::SampleInfo& info) {
            on_ros_imu(m, info, id, lane);
          }));
    } else if (o.px4_topic == "vehicle_imu") {
      vehicle_imu_readers.push_back(participant->reader_absolute<px4_msgs::msg::dds_::VehicleImu_>(
          topic, qos, [this, id, lane](const px4_msgs::msg::dds_::VehicleImu_& m, const dds::fdds::SampleInfo& info) {
            on_vehicle_imu(m, info, id, lane);
          }));
    } else {
      sensor_combined_readers.push_back(participant->reader_absolute<px4_msgs::msg::dds_::SensorCombined_>(
          topic, qos,
          [this, id, lane](const px4_msgs::msg::dds_::SensorCombined_& m, const dds::fdds::SampleInfo& info) {
            on_sensor_combined(m, info, id, lane);
          }));
    }
    spare_lane = {};
    subscribed.insert(topic);
    if (commands) {
      // Its motor commands, beside its IMU (the namespace's own).
      const CommandLanes::Producer command_lane = commands->add_lane();
      if (!command_lane) {
        spdlog::warn("vehicle {}: its actuator_motors not read ({} topics read already): its samples go on after "
                     "--command-wait with no command", id, commands->max_lanes());
      } else {
        actuator_readers.push_back(participant->reader_absolute<px4_msgs::msg::dds_::ActuatorMotors_>(
            foreign_topic(ns, kActuatorMotorsSuffix), qos,
            [this, id, command_lane](const px4_msgs::msg::dds_::ActuatorMotors_& m, const dds::fdds::SampleInfo&) {
              on_actuator_motors(m, id, command_lane);
            }));
      }
    }
    if (o.source == Source::kPx4 && phases) {
      // Its land detector, beside its IMU (the namespace's own).
      MpscRing::Producer phase_lane = phases->add_lane();
      if (!phase_lane) {
        spdlog::warn("vehicle {}: its land detector not read ({} topics read already): always armed", id,
                     phases->max_lanes());
      } else {
        land_readers.push_back(participant->reader_absolute<px4_msgs::msg::dds_::VehicleLandDetected_>(
            foreign_topic(ns, kLandDetectedSuffix), qos,
            [this, id, phase_lane](const px4_msgs::msg::dds_::VehicleLandDetected_& m, const dds::fdds::SampleInfo&) {
              push_phase(phase_lane, id, m.timestamp() * 1000, !m.landed());
            }));
      }
    }
    spdlog::info("vehicle {}: {}{}", id, topic, ns.empty() ? " (no namespace)" : " (namespace " + ns + ")");
  }

  // ---- Fast DDS's listener threads: into the ring, nothing else.

  static std::uint64_t writer_seq(const dds::fdds::SampleInfo& info) noexcept {
    return static_cast<std::uint64_t>(info.sample_identity.sequence_number().to64long());
  }
  void on_sensor_combined(const px4_msgs::msg::dds_::SensorCombined_& m, const dds::fdds::SampleInfo& info,
                          std::uint32_t id, MpscRing::Producer lane) noexcept {
    Px4SensorCombined x;
    x.timestamp_us = m.timestamp();
    for (int i = 0; i < 3; ++i) {
      x.gyro_rad[i] = m.gyro_rad()[std::size_t(i)];
      x.accelerometer_m_s2[i] = m.accelerometer_m_s2()[std::size_t(i)];
    }
    x.gyro_clipping = m.gyro_clipping();
    x.accelerometer_clipping = m.accelerometer_clipping();
    ImuIn in;
    to_imu(x, in);
    push_foreign(in, info, id, lane);
  }
  void on_vehicle_imu(const px4_msgs::msg::dds_::VehicleImu_& m, const dds::fdds::SampleInfo& info,
                      std::uint32_t id, MpscRing::Producer lane) noexcept {
    Px4VehicleImu x;
    x.timestamp_sample_us = m.timestamp_sample();
    for (int i = 0; i < 3; ++i) {
      x.delta_angle[i] = m.delta_angle()[std::size_t(i)];
      x.delta_velocity[i] = m.delta_velocity()[std::size_t(i)];
    }
    x.delta_angle_dt_us = m.delta_angle_dt();
    x.delta_velocity_dt_us = m.delta_velocity_dt();
    x.delta_angle_clipping = m.delta_angle_clipping();
    x.delta_velocity_clipping = m.delta_velocity_clipping();
    ImuIn in;
    to_imu(x, in);
    push_foreign(in, info, id, lane);
  }
  void on_ros_imu(const sensor_msgs::msg::dds_::Imu_& m, const dds::fdds::SampleInfo& info, std::uint32_t id,
                  MpscRing::Producer lane) noexcept {
    RosImu x;
    x.sec = m.header().stamp().sec();
    x.nanosec = m.header().stamp().nanosec();
    x.frame = o.ardupilot_frame == "flu"   ? BodyFrame::kFlu
              : o.ardupilot_frame == "frd" ? BodyFrame::kFrd
                                           : frame_of(m.header().frame_id());
    const auto& w = m.angular_velocity();
    const auto& a = m.linear_acceleration();
    x.angular_velocity[0] = w.x(), x.angular_velocity[1] = w.y(), x.angular_velocity[2] = w.z();
    x.linear_acceleration[0] = a.x(), x.linear_acceleration[1] = a.y(), x.linear_acceleration[2] = a.z();
    ImuIn in;
    to_imu(x, in);
    push_foreign(in, info, id, lane);
  }
  // Readers of several topics, on one or more Fast DDS threads: each pushes
  // into its own lane, never waiting for another reader (a full lane drops
  // the sample and counts it).
  void push_foreign(ImuIn& in, const dds::fdds::SampleInfo& info, std::uint32_t id, MpscRing::Producer lane) noexcept {
    in.vehicle_id = id;
    in.seq = writer_seq(info);
    in.source_wall_ns = info.source_timestamp.to_ns();
    samples_in.fetch_add(1, std::memory_order_relaxed);
    lanes->push(lane, in);
  }

  // rotorguard's vehicle events as flight phases: where it spawned, took off,
  // landed or crashed (the others say nothing of it).
  void on_vehicle_event(const rotorguard::VehicleEvent& e, MpscRing::Producer lane) noexcept {
    switch (e.kind()) {
      case rotorguard::EVENT_SPAWNED:
        if (e.detail() == "landed" || e.detail() == "airborne") push_phase(lane, e.vehicle_id(), e.stamp_ns(), e.detail() == "airborne");
        break;
      case rotorguard::EVENT_TOOK_OFF: push_phase(lane, e.vehicle_id(), e.stamp_ns(), true); break;
      case rotorguard::EVENT_LANDED:
      case rotorguard::EVENT_CRASHED: push_phase(lane, e.vehicle_id(), e.stamp_ns(), false); break;
      default: break;
    }
  }
  void push_phase(MpscRing::Producer lane, std::uint32_t id, std::uint64_t stamp_ns, bool airborne) noexcept {
    ImuIn p;
    p.vehicle_id = id;
    p.stamp_ns = stamp_ns;
    p.phase = airborne ? 1 : 0;
    phases->push(lane, p);  // a full lane drops it (counted): the next report says the same
  }
  // The inference thread: the phase reports so far into the engine.
  void take_phases() noexcept {
    if (!phases || !engine) return;
    ImuIn p;
    while (phases->pop(p)) engine->flight_phase(p.vehicle_id, p.stamp_ns, p.phase == 1, steady_ns());
  }

  // Fast DDS's listener thread (the command reader's): into the commands'
  // lane, nothing else; lossless like the IMU's with --when-full wait.
  void on_command(const rotorguard::MotorCommand& m, CommandLanes::Producer lane) noexcept {
    CommandIn c;
    c.vehicle_id = m.vehicle_id();
    c.stamp_ns = m.stamp_ns();
    for (std::size_t k = 0; k < 4; ++k) c.u[k] = static_cast<float>(m.command()[k]);
    while (!commands->try_push(lane, c)) {
      if (!o.wait_when_full || closing.load(std::memory_order_relaxed)) {
        commands->push(lane, c);  // counted
        break;
      }
      std::this_thread::sleep_for(std::chrono::microseconds(50));
    }
    ring->wake();
  }
  // PX4's actuator_motors of vehicle `id`: motors 1-4, stamped with the
  // gyro sample they answer (timestamp_sample; timestamp when that is 0), a
  // NaN (disarmed) as 0.
  void on_actuator_motors(const px4_msgs::msg::dds_::ActuatorMotors_& m, std::uint32_t id,
                          CommandLanes::Producer lane) noexcept {
    CommandIn c;
    c.vehicle_id = id;
    c.stamp_ns = (m.timestamp_sample() != 0 ? m.timestamp_sample() : m.timestamp()) * 1000;
    for (std::size_t k = 0; k < 4; ++k) c.u[k] = std::isfinite(m.control()[k]) ? m.control()[k] : 0.0f;
    commands->push(lane, c);  // a full lane drops it (counted)
    lanes->wake();
  }
  // Fast DDS's listener thread: into the ring, nothing else.
  void on_imu(const rotorguard::ImuSample& s, const dds::fdds::SampleInfo& info) noexcept {
    samples_in.fetch_add(1, std::memory_order_relaxed);
    push(s, info.source_timestamp.to_ns());
  }
  // The same for the samples of this share in a plant's step; the others are
  // not this process's and not counted.
  void on_imu_batch(const rotorguard::ImuBatch& b, const dds::fdds::SampleInfo& info) noexcept {
    const std::int64_t source_ns = info.source_timestamp.to_ns();
    std::uint64_t n = 0;
    for (const rotorguard::ImuSample& s : b.imu()) {
      if (!o.vehicles.contains(s.vehicle_id())) continue;
      push(s, source_ns);
      ++n;
    }
    samples_in.fetch_add(n, std::memory_order_relaxed);
  }
  void push(const rotorguard::ImuSample& s, std::int64_t source_wall_ns) noexcept {
    ImuIn in;  // a full ring counts it: the DDS thread never waits
    in.vehicle_id = s.vehicle_id();
    in.seq = s.seq();
    in.stamp_ns = s.stamp_ns();
    for (int i = 0; i < 3; ++i) in.gyro[i] = s.gyro()[std::size_t(i)], in.force[i] = s.specific_force()[std::size_t(i)];
    in.source_wall_ns = source_wall_ns;
    if (!o.wait_when_full) {
      ring->push(in);
      return;
    }
    // Lossless: wait for the inference thread to make room, unless it has
    // stopped (then the sample is dropped and counted, so that the
    // participant's deletion is not held up by this callback).
    while (!ring->try_push(in)) {
      if (closing.load(std::memory_order_relaxed)) {
        ring->push(in);
        return;
      }
      ring_full_waits.fetch_add(1, std::memory_order_relaxed);
      std::this_thread::sleep_for(std::chrono::microseconds(50));
    }
  }

  void publish_health(std::int64_t now) {
    static const EngineCounters none;
    const EngineCounters& c = engine ? engine->counters() : none;
    rotorguard::InferenceHealth h;
    h.instance_id(o.instance_id);
    h.vehicle_ids(vehicles_text);
    h.wall_ns(static_cast<std::uint64_t>(wall_ns()));
    h.samples_in(samples_in.load(std::memory_order_relaxed));
    h.detections(published);
    h.dropped_ring_full(dropped_ring_full());
    h.dropped_non_finite(c.non_finite);
    h.dropped_implausible(c.implausible);
    h.dropped_duplicate(c.duplicate);
    h.dropped_out_of_order(c.out_of_order);
    h.dropped_no_slot(c.no_slot);
    h.window_resets(c.resets);
    h.lost_upstream(c.lost_upstream);
    h.vehicles_forgotten(c.forgotten);
    h.vehicles(static_cast<std::uint32_t>(engine ? engine->vehicles() : 0));
    h.ring_capacity(static_cast<std::uint32_t>(o.ring_capacity));
    h.ring_high_water(static_cast<std::uint32_t>(ring_high_water()));
    // Over the last interval that had them (an idle interval keeps the figures before it).
    if (latency.count() > 0) last_p50_us = latency.quantile(0.5), last_p99_us = latency.quantile(0.99);
    if (interval_samples > 0) last_cnn_us = 1e-3 * double(interval_cnn_ns) / double(interval_samples);
    h.latency_p50_us(last_p50_us);
    h.latency_p99_us(last_p99_us);
    h.cnn_us_per_sample(last_cnn_us);
    h.clipped(c.clipped);
    h.motor_commands(c.commands);
    h.commands_late(c.commands_late);
    h.commands_dropped(c.commands_stale + (commands ? commands->dropped_full() : 0));
    health.write(h);
    const std::uint64_t dropped = h.dropped_ring_full() + c.non_finite + c.implausible + c.duplicate + c.out_of_order +
                                  c.no_slot;
    if (dropped > last_dropped) {
      spdlog::warn("{} samples dropped since the last report (ring full {}, non-finite {}, implausible {}, "
                   "duplicate {}, out of order {}, no slot {})",
                   dropped - last_dropped, h.dropped_ring_full(), c.non_finite, c.implausible, c.duplicate,
                   c.out_of_order, c.no_slot);
      last_dropped = dropped;
    }
    if (const std::uint64_t late = c.commands_late - c.commands_flushed; late > last_commands_late) {
      // A model that reads the motor commands classifies a sample whose
      // command did not come with the newest one held (0 before any): said
      // once per report, so that a stream without commands is not mistaken
      // for a detector that works. The samples of a stream's end (flush())
      // are not such a sign: the final log line counts them.
      spdlog::warn("{} samples classified without their motor command since the last report ({} commands taken in "
                   "all): the model reads u1..u4 from {}",
                   late - last_commands_late, c.commands,
                   o.source == Source::kRotorguard ? std::string("rotorguard/motor_command (is the controller running?)")
                                                   : std::string("the autopilot's actuator_motors"));
      last_commands_late = late;
    }
    spdlog::debug("{} vehicles, {} samples in, {} detections, latency p50 {:.0f} us p99 {:.0f} us, CNN {:.2f} us/sample",
                  h.vehicles(), h.samples_in(), h.detections(), h.latency_p50_us(), h.latency_p99_us(),
                  h.cnn_us_per_sample());
    latency.clear();
    interval_samples = 0;
    interval_cnn_ns = 0;
    next_health_ns = now + static_cast<std::int64_t>(o.health_period_s * 1e9);
  }

  void periodic() {
    const std::int64_t now = steady_ns();
    if (now < next_health_ns) return;
    if (engine) {
      const auto silent_ns = static_cast<std::int64_t>(o.forget_after_s * 1e9);
      flush(silent_ns);  // the samples a forgotten vehicle's commands will not answer now
      engine->forget_silent(now, silent_ns);
    }
    publish_health(now);
  }
  // A commands model's samples still waiting for a command that will not
  // come (their vehicle silent for silent_ns; 0: all, at the end), classified
  // with the newest command held and published.
  void flush(std::int64_t silent_ns) {
    if (!engine) return;
    bool out = false;
    for (std::int64_t t0 = steady_ns(); engine->flush(t0, silent_ns, det, out); t0 = steady_ns()) {
      ++interval_samples;
      interval_cnn_ns += steady_ns() - t0;
      // Its latency (up to --forget-after) is the stream's end, not the
      // service's: published with the detection, kept out of the histogram.
      publish(out, engine->released().source_wall_ns, false);
    }
  }

  // One sample through the engine; its detection and fault status out (a
  // commands model's: those of the samples whose command came).
  void handle(const ImuIn& s) {
    const std::int64_t t0 = steady_ns();
    const bool out = engine->process(s, t0, det);
    interval_cnn_ns += steady_ns() - t0;
    if (!engine->reads_commands()) ++interval_samples;
    publish(out, s.source_wall_ns);
    release();
  }
  // The motor commands so far into the engine, and the samples they answer
  // out; a command that would run too far ahead of its vehicle's IMU
  // (Engine::command_ahead: a repaired or queued IMU sample) waits for it,
  // unless the commands' ring is half full.
  void take_commands() {
    if (!commands || !engine) return;
    CommandIn c;
    commands_held = false;
    while (const CommandIn* next = commands->peek()) {
      if (engine->command_ahead(*next, steady_ns()) && commands->read_available() < commands->capacity() / 2) {
        commands_held = true;  // until an IMU sample comes (or the 10 ms wait's end)
        return;
      }
      commands->pop(c);
      engine->command(c, steady_ns());
      release();
    }
  }
  void release() {
    bool out = false;
    for (std::int64_t t0 = steady_ns(); engine->release(t0, det, out); t0 = steady_ns()) {
      interval_cnn_ns += steady_ns() - t0;
      ++interval_samples;
      publish(out, engine->released().source_wall_ns);
    }
  }
  void publish(bool out, std::int64_t source_wall_ns, bool measured = true) {
    if (out) {
      const std::int64_t latency_ns = std::max<std::int64_t>(0, wall_ns() - source_wall_ns);
      det.latency_ns = static_cast<std::uint64_t>(latency_ns);
      copy_to_idl(det, det_sample);
      if (detections.write(det_sample)) {
        ++published;
        if (measured) latency.add(1e-3 * double(latency_ns));
      } else {
        ++write_failures;
      }
    }
    if (statuses && engine->fault_status(status)) {
      copy_to_idl(status, status_sample);
      if (statuses.write(status_sample)) ++fault_statuses;
      else ++write_failures;
    }
  }

  // --imu-rate auto: keeps the sample until the first vehicle's stamps have
  // measured the rate, then builds the engine and works off what it kept.
  void measure(const ImuIn& s) {
    if (!first_vehicle) first_vehicle = s.vehicle_id;
    if (s.vehicle_id == *first_vehicle) rate.add(s.stamp_ns);
    pending.push_back(s);  // reserved for a full ring's worth
    if (!rate.ready() && pending.size() < pending.capacity()) return;
    if (rate.count() < 5) {
      throw std::runtime_error("--imu-rate auto: " + std::to_string(pending.size()) + " samples held, only " +
                               std::to_string(rate.count()) + " of them vehicle " + std::to_string(*first_vehicle) +
                               "'s in stamp order: no rate to measure; give --imu-rate");
    }
    make_engine(rate.rate_hz(), "measured over the first " + std::to_string(rate.count()) + " samples of vehicle " +
                                    std::to_string(*first_vehicle));
    take_phases();
    for (const ImuIn& held : pending) handle(held);
    pending.clear();
    pending.shrink_to_fit();
  }

  // Either ring's counters (a sample a lane refused as contended is dropped
  // too, and counted with the full ones; none with Fast DDS's readers).
  std::uint64_t dropped_ring_full() const noexcept {
    return ring ? ring->dropped_full() : lanes->dropped_full() + lanes->dropped_contended();
  }
  std::uint64_t ring_high_water() const noexcept { return ring ? ring->high_water() : lanes->high_water(); }

  // The inference thread's loop, on either ring (ImuRing or MpscRing: the same calls).
  template <class Ring>
  void drain(Ring& r, const std::atomic<bool>& stop) {
    ImuIn s;
    while (!stop.load()) {
      int n = 0;
      take_phases();
      // A process that is behind still stops: the backlog is not worked off.
      take_commands();
      while (!stop.load(std::memory_order_relaxed) && r.pop(s)) {
        if (!engine) {
          measure(s);
          continue;
        }
        if (const ImuIn* next = r.peek()) engine->prefetch(next->vehicle_id);
        handle(s);
        take_commands();
        if ((++n & 63) == 0) take_phases();
        if ((n & 1023) == 0) periodic();
      }
      periodic();
      for (int i = 0; i < 100 && r.empty(); ++i) std::this_thread::yield();
      if (r.empty())
        r.wait(std::chrono::milliseconds(10), [this] { return !commands || commands_held || commands->empty(); });
    }
  }

  InferenceStats run(const std::atomic<bool>& stop) {
    next_health_ns = steady_ns();
    if (ring) drain(*ring, stop);
    else drain(*lanes, stop);
    // No command answers a sample still waiting now: each is classified with
    // its vehicle's newest command, so that every sample the engine holds has
    // its detection.
    take_commands();
    flush(0);
    closing.store(true);  // a DDS thread waiting for room (--when-full wait) goes
    publish_health(steady_ns());
    // Reliable readers (a recorder) still owed detections get them before the
    // writer goes: deleting it drops what was not acknowledged.
    detections.raw()->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(5, 0));
    if (statuses) statuses.raw()->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(1, 0));
    InferenceStats st;
    if (engine) st.counters = engine->counters();
    st.samples_in = samples_in.load();
    st.dropped_ring_full = dropped_ring_full();
    st.ring_full_waits = ring_full_waits.load();
    st.ring_high_water = ring_high_water();
    st.published = published;
    st.write_failures = write_failures;
    st.fault_statuses = fault_statuses;
    st.commands_dropped_full = commands ? commands->dropped_full() : 0;
    return st;
  }

  InferenceOptions o;
  std::string prefix;         // the topics' (o.dds.topic_prefix or the default)
  std::string vehicles_text;  // health's copy: made once, not per publish
  ForeignStream stream;
  VehicleNamespaces namespaces;  // the follower thread's (and the constructor's)
  std::optional<model::ModelFile> model;
  std::string model_path;
  std::optional<Engine> engine;  // made once, before the first sample is classified
  RateEstimator rate;
  std::optional<std::uint32_t> first_vehicle;
  std::vector<ImuIn> pending;    // held while the rate is measured
  std::optional<ImuRing> ring;     // source rotorguard: its one reader's
  std::optional<MpscRing> lanes;   // foreign sources: a lane per reader
  std::optional<MpscRing> phases;  // --arm in-air: flight-phase reports, a lane per reader
  // A commands model's: a lane per reader of them (rotorguard/motor_command's, or each PX4 vehicle's actuator_motors).
  std::optional<CommandLanes> commands;
  bool commands_held = false;           // the inference thread's: its front waits for the IMU (take_commands)
  MpscRing::Producer spare_lane;   // the follower thread's (and the constructor's): a lane no reader has
  std::atomic<std::uint64_t> samples_in{0}, ring_full_waits{0};
  std::atomic<bool> closing{false};
  // Discovered writers, from Fast DDS's discovery thread to the follower thread.
  std::mutex follow_mu;
  std::condition_variable follow_cv;
  std::deque<dds::DiscoveredWriter> discovered;
  bool follow_stop = false;
  std::set<std::string> subscribed;  // the follower thread's: topics with a reader
  std::thread follower;
  // The inference thread's own.
  DetectionRecord det;
  StatusRecord status;
  rotorguard::Detection det_sample;  // det and status as written
  rotorguard::FaultStatus status_sample;
  std::uint64_t fault_statuses = 0;
  LatencyHistogram latency;
  std::uint64_t published = 0, write_failures = 0, last_dropped = 0, last_commands_late = 0;
  std::int64_t interval_cnn_ns = 0, next_health_ns = 0;
  std::uint64_t interval_samples = 0;
  double last_p50_us = 0, last_p99_us = 0, last_cnn_us = 0;
  // DDS last: the participant goes first (its callbacks use everything above).
  std::unique_ptr<dds::Reader<rotorguard::ImuSample>> imu;
  std::unique_ptr<dds::Reader<rotorguard::ImuBatch>> imu_batches;
  std::vector<std::unique_ptr<dds::Reader<px4_msgs::msg::dds_::SensorCombined_>>> sensor_combined_readers;
  std::vector<std::unique_ptr<dds::Reader<px4_msgs::msg::dds_::VehicleImu_>>> vehicle_imu_readers;
  std::vector<std::unique_ptr<dds::Reader<sensor_msgs::msg::dds_::Imu_>>> ap_readers;
  std::vector<std::unique_ptr<dds::Reader<px4_msgs::msg::dds_::VehicleLandDetected_>>> land_readers;
  std::unique_ptr<dds::Reader<rotorguard::VehicleEvent>> vehicle_events;
  std::unique_ptr<dds::Reader<rotorguard::MotorCommand>> motor_commands;
  std::vector<std::unique_ptr<dds::Reader<px4_msgs::msg::dds_::ActuatorMotors_>>> actuator_readers;
  std::unique_ptr<dds::Participant> participant;
  dds::Writer<rotorguard::Detection> detections;
  dds::Writer<rotorguard::InferenceHealth> health;
  dds::Writer<rotorguard::FaultStatus> statuses;
};

InferenceNode::InferenceNode(const InferenceOptions& options) : impl_(std::make_unique<Impl>(options)) {}
InferenceNode::~InferenceNode() = default;
InferenceStats InferenceNode::run(const std::atomic<bool>& stop) { return impl_->run(stop); }
const Engine* InferenceNode::engine() const noexcept { return impl_->engine ? &*impl_->engine : nullptr; }

}  // namespace rotorguard::inference
