#include "monitor/monitor_node.hpp"

#include <array>
#include <chrono>
#include <cstring>
#include <map>
#include <string>

#include "dds/types.hpp"

namespace rotorguard::monitor {

namespace rgdds = rotorguard::dds;

std::int64_t steady_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

static_assert(kEventLanded == EVENT_LANDED && kEventCrashed == EVENT_CRASHED && kEventFinished == EVENT_FINISHED && kEventSimFailed == EVENT_SIM_FAILED &&
                  kEventReaction == EVENT_REACTION && kEventReactionReleased == EVENT_REACTION_RELEASED,
              "monitor.hpp's event numbers follow idl/VehicleEvent.idl");

namespace {

// A deadline names an instance by its handle: each topic's data tell which
// vehicle a handle is (under DDS Security it is a hash of the key).
using Handles = std::map<std::array<unsigned char, 16>, std::uint32_t>;

std::array<unsigned char, 16> key_of(const rgdds::fdds::InstanceHandle_t& h) {
  std::array<unsigned char, 16> k{};
  std::memcpy(k.data(), h.value, k.size());
  return k;
}

void note(Handles& hs, const rgdds::fdds::SampleInfo& info, std::uint32_t vehicle) {
  if (hs.size() < 100000) hs.emplace(key_of(info.instance_handle), vehicle);
}

TruthIn truth_in(const GroundTruth& g) {
  return {g.vehicle_id(), g.stamp_ns(), int(g.condition()), int(g.rotor()), g.severity()};
}

DetectionIn detection_in(const Detection& d) {
  DetectionIn x;
  x.vehicle = d.vehicle_id(), x.stamp_ns = d.stamp_ns(), x.seq = d.seq();
  x.condition = int(d.condition()), x.rotor = int(d.rotor()), x.margin = d.margin();
  x.state = int(d.state()), x.alarm_condition = int(d.alarm_condition()), x.alarm_rotor = int(d.alarm_rotor());
  x.latency_ns = d.latency_ns();
  for (std::size_t r = 0; r < 4; ++r) {
    x.rotor_conditions[r] = int(d.rotor_conditions()[r]);
    x.rotor_effectiveness[r] = d.rotor_effectiveness()[r];
  }
  return x;
}

HealthIn health_in(const InferenceHealth& h) {
  HealthIn x;
  x.instance = h.instance_id(), x.samples_in = h.samples_in(), x.detections = h.detections();
  x.dropped_ring_full = h.dropped_ring_full(), x.dropped_non_finite = h.dropped_non_finite();
  x.dropped_implausible = h.dropped_implausible(), x.dropped_duplicate = h.dropped_duplicate();
  x.dropped_out_of_order = h.dropped_out_of_order(), x.dropped_no_slot = h.dropped_no_slot();
  x.window_resets = h.window_resets(), x.lost_upstream = h.lost_upstream(), x.vehicles = h.vehicles();
  x.ring_capacity = h.ring_capacity(), x.ring_high_water = h.ring_high_water();
  x.latency_p50_us = h.latency_p50_us(), x.latency_p99_us = h.latency_p99_us();
  x.cnn_us_per_sample = h.cnn_us_per_sample();
  return x;
}

}  // namespace

struct MonitorNode::Impl {
  Monitor& m;
  std::mutex& mu;
  Handles truth_handles, det_handles, imu_handles, health_handles;  // guarded by mu
  // The readers outlive the participant (declared first, destroyed last): no
  // callback can reach a destroyed reader, on any path out of here.
  std::unique_ptr<rgdds::Reader<GroundTruth>> truth;
  std::unique_ptr<rgdds::Reader<Detection>> det;
  std::unique_ptr<rgdds::Reader<InferenceHealth>> health;
  std::unique_ptr<rgdds::Reader<FaultStatus>> status;
  std::unique_ptr<rgdds::Reader<VehicleEvent>> events;
  std::unique_ptr<rgdds::Reader<ImuSample>> imu;
  rgdds::Participant p;

  Impl(const rgdds::ParticipantOptions& options, Monitor& monitor, std::mutex& mutex)
      : m(monitor), mu(mutex), p(options) {}

  // Liveliness and deadlines of a watched topic: a dead or stopped writer's
  // process, a stalled vehicle (monitor_*_reader profiles).
  rgdds::ReaderStatus watch(const char* stream, Handles& handles) {
    const std::string topic = p.topic_name(stream);
    rgdds::ReaderStatus st;
    st.liveliness = [this, topic](const rgdds::fdds::LivelinessChangedStatus& s,
                                  const rgdds::fdds::InstanceHandle_t& writer) {
      const std::string name = p.peer_name(writer);
      std::lock_guard<std::mutex> l(mu);
      m.on_liveliness(topic, name, s.alive_count_change, s.not_alive_count_change, s.alive_count, s.not_alive_count);
    };
    st.deadline = [this, &handles, topic](const rgdds::fdds::RequestedDeadlineMissedStatus&,
                                          const rgdds::fdds::InstanceHandle_t& instance) {
      std::lock_guard<std::mutex> l(mu);
      const auto it = handles.find(key_of(instance));
      m.on_deadline(topic, it == handles.end() ? 0 : it->second);
    };
    return st;
  }

  // A stream's reader that watches its QoS: each sample notes its vehicle's
  // instance handle, ends a stall of that vehicle on the topic, then goes to
  // `forward`, all under `mu`.
  template <class T, class F>
  std::unique_ptr<rgdds::Reader<T>> stream_reader(const char* stream, Handles& handles, F forward) {
    const std::string topic = p.topic_name(stream);
    return p.reader<T>(
        stream, rgdds::profile::kMonitorStreamReader,
        [this, &handles, topic, forward](const T& sample, const rgdds::fdds::SampleInfo& info) {
          std::lock_guard<std::mutex> l(mu);
          note(handles, info, sample.vehicle_id());
          m.on_sample(topic, sample.vehicle_id());
          forward(sample);
        },
        {}, watch(stream, handles));
  }
};

MonitorNode::MonitorNode(const rgdds::ParticipantOptions& options, Monitor& monitor, std::mutex& mu, bool with_imu)
    : impl_(std::make_unique<Impl>(options, monitor, mu)) {
  Impl& i = *impl_;
  i.truth = i.stream_reader<GroundTruth>(rgdds::stream::kGroundTruth, i.truth_handles, [&i](const GroundTruth& g) {
    i.m.on_truth(truth_in(g), steady_ns());
  });
  i.det = i.stream_reader<Detection>(rgdds::stream::kDetection, i.det_handles, [&i](const Detection& d) {
    i.m.on_detection(detection_in(d), steady_ns());
  });
  i.health = i.p.reader<InferenceHealth>(
      rgdds::stream::kInferenceHealth, rgdds::profile::kMonitorLatchedReader,
      [&i](const InferenceHealth& h, const rgdds::fdds::SampleInfo&) {
        const HealthIn x = health_in(h);
        std::lock_guard<std::mutex> l(i.mu);
        i.m.on_health(x);
      },
      {}, i.watch(rgdds::stream::kInferenceHealth, i.health_handles));
  // The fault status, for its PX4 mask, and the vehicle events, for the
  // flights' end: the plain latched reader, since their writers
  // (latched_writer) offer no liveliness lease and a reader that requests one
  // (monitor_latched_reader) would not match them.
  i.status = i.p.reader<FaultStatus>(rgdds::stream::kFaultStatus, rgdds::profile::kLatchedReader,
                                     [&i](const FaultStatus& f, const rgdds::fdds::SampleInfo&) {
                                       std::lock_guard<std::mutex> l(i.mu);
                                       i.m.on_fault_status(f.vehicle_id(), f.motor_failure_mask(), steady_ns());
                                     });
  i.events = i.p.reader<VehicleEvent>(rgdds::stream::kVehicleEvent, rgdds::profile::kLatchedReader,
                                      [&i](const VehicleEvent& e, const rgdds::fdds::SampleInfo&) {
                                        std::lock_guard<std::mutex> l(i.mu);
                                        i.m.on_vehicle_event(e.vehicle_id(), int(e.kind()), e.stamp_ns(), steady_ns(), e.detail());
                                      });
  if (with_imu) {
    i.imu = i.stream_reader<ImuSample>(rgdds::stream::kImu, i.imu_handles, [&i](const ImuSample& s) {
      i.m.on_imu(s.vehicle_id(), s.seq(), steady_ns());
    });
  }
}

void MonitorNode::stop() {
  if (impl_) impl_->p.raw()->delete_contained_entities();
}

MonitorNode::~MonitorNode() { stop(); }

}  // namespace rotorguard::monitor
