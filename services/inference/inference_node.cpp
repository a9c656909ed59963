#include "inference/inference_node.hpp"

#include <spdlog/spdlog.h>

#include <array>
#include <chrono>
#include <cmath>
#include <thread>

#include "dds/types.hpp"
#include "model/model_file.hpp"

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
  return o;
}

}  // namespace

struct InferenceNode::Impl {
  explicit Impl(const InferenceOptions& options)
      : o(checked(options)),
        vehicles_text(options.vehicles.text()),
        model(model::load(options.model)),
        engine(model, options.model, options.engine),
        ring(static_cast<std::size_t>(options.ring_capacity)) {
    participant = std::make_unique<dds::Participant>(o.dds);
    detections = participant->writer<rotorguard::Detection>(dds::stream::kDetection, dds::profile::kDetectionWriter);
    health = participant->writer<rotorguard::InferenceHealth>(dds::stream::kInferenceHealth, dds::profile::kHealthWriter);
    // In lockstep the plant starts once the IMU has its readers: the detections'
    // readers (a recorder) must be there before the first IMU sample is taken.
    if (o.wait_detection_readers > 0 &&
        !dds::wait_until([&] { return detections.matched() >= o.wait_detection_readers; },
                         std::chrono::milliseconds(static_cast<long>(o.wait_timeout_s * 1000)))) {
      throw std::runtime_error("expected " + std::to_string(o.wait_detection_readers) + " reader(s) of " +
                               dds::topic_name(dds::stream::kDetection) + " on DDS domain " +
                               std::to_string(participant->domain_id()) + ", found " +
                               std::to_string(detections.matched()) + " within " + std::to_string(o.wait_timeout_s) +
                               " s");
    }
    const char* imu_profile =
        o.imu_best_effort ? dds::profile::kStreamReaderBestEffort : dds::profile::kStreamReaderReliable;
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
    closing.store(true);  // a DDS thread waiting for room (--when-full wait) goes, also if run() never ran
    participant.reset();  // no callback after this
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
      ring.push(in);
      return;
    }
    // Lossless: wait for the inference thread to make room, unless it has
    // stopped (then the sample is dropped and counted, so that the
    // participant's deletion is not held up by this callback).
    while (!ring.try_push(in)) {
      if (closing.load(std::memory_order_relaxed)) {
        ring.push(in);
        return;
      }
      ring_full_waits.fetch_add(1, std::memory_order_relaxed);
      std::this_thread::sleep_for(std::chrono::microseconds(50));
    }
  }

  void publish_health(std::int64_t now) {
    const EngineCounters& c = engine.counters();
    rotorguard::InferenceHealth h;
    h.instance_id(o.instance_id);
    h.vehicle_ids(vehicles_text);
    h.wall_ns(static_cast<std::uint64_t>(wall_ns()));
    h.samples_in(samples_in.load(std::memory_order_relaxed));
    h.detections(published);
    h.dropped_ring_full(ring.dropped_full());
    h.dropped_non_finite(c.non_finite);
    h.dropped_implausible(c.implausible);
    h.dropped_duplicate(c.duplicate);
    h.dropped_out_of_order(c.out_of_order);
    h.dropped_no_slot(c.no_slot);
    h.window_resets(c.resets);
    h.lost_upstream(c.lost_upstream);
    h.vehicles_forgotten(c.forgotten);
    h.vehicles(static_cast<std::uint32_t>(engine.vehicles()));
    h.ring_capacity(static_cast<std::uint32_t>(o.ring_capacity));
    h.ring_high_water(static_cast<std::uint32_t>(ring.high_water()));
    // Over the last interval that had them (an idle interval keeps the figures before it).
    if (latency.count() > 0) last_p50_us = latency.quantile(0.5), last_p99_us = latency.quantile(0.99);
    if (interval_samples > 0) last_cnn_us = 1e-3 * double(interval_cnn_ns) / double(interval_samples);
    h.latency_p50_us(last_p50_us);
    h.latency_p99_us(last_p99_us);
    h.cnn_us_per_sample(last_cnn_us);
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
    engine.forget_silent(now, static_cast<std::int64_t>(o.forget_after_s * 1e9));
    publish_health(now);
  }

  InferenceStats run(const std::atomic<bool>& stop) {
    next_health_ns = steady_ns();
    ImuIn s;
    while (!stop.load()) {
      int n = 0;
      // A process that is behind still stops: the backlog is not worked off.
      while (!stop.load(std::memory_order_relaxed) && ring.pop(s)) {
        if (const ImuIn* next = ring.peek()) engine.prefetch(next->vehicle_id);
        const std::int64_t t0 = steady_ns();
        const bool out = engine.process(s, t0, det);
        interval_cnn_ns += steady_ns() - t0;
        ++interval_samples;
        if (out) {
          const std::int64_t latency_ns = std::max<std::int64_t>(0, wall_ns() - s.source_wall_ns);
          det.latency_ns(static_cast<std::uint64_t>(latency_ns));
          if (detections.write(det)) {
            ++published;
            latency.add(1e-3 * double(latency_ns));
          } else {
            ++write_failures;
          }
        }
        if ((++n & 1023) == 0) periodic();
      }
      periodic();
      for (int i = 0; i < 100 && ring.empty(); ++i) std::this_thread::yield();
      if (ring.empty()) ring.wait(std::chrono::milliseconds(10));
    }
    closing.store(true);  // a DDS thread waiting for room (--when-full wait) goes
    publish_health(steady_ns());
    // Reliable readers (a recorder) still owed detections get them before the
    // writer goes: deleting it drops what was not acknowledged.
    detections.raw()->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(5, 0));
    InferenceStats st;
    st.counters = engine.counters();
    st.samples_in = samples_in.load();
    st.dropped_ring_full = ring.dropped_full();
    st.ring_full_waits = ring_full_waits.load();
    st.ring_high_water = ring.high_water();
    st.published = published;
    st.write_failures = write_failures;
    return st;
  }

  InferenceOptions o;
  std::string vehicles_text;  // health's copy: made once, not per publish
  model::ModelFile model;
  Engine engine;
  ImuRing ring;
  std::atomic<std::uint64_t> samples_in{0}, ring_full_waits{0};
  std::atomic<bool> closing{false};
  // The inference thread's own.
  rotorguard::Detection det;
  LatencyHistogram latency;
  std::uint64_t published = 0, write_failures = 0, last_dropped = 0;
  std::int64_t interval_cnn_ns = 0, next_health_ns = 0;
  std::uint64_t interval_samples = 0;
  double last_p50_us = 0, last_p99_us = 0, last_cnn_us = 0;
  // DDS last: the participant goes first (its callbacks use everything above).
  std::unique_ptr<dds::Reader<rotorguard::ImuSample>> imu;
  std::unique_ptr<dds::Reader<rotorguard::ImuBatch>> imu_batches;
  std::unique_ptr<dds::Participant> participant;
  dds::Writer<rotorguard::Detection> detections;
  dds::Writer<rotorguard::InferenceHealth> health;
};

InferenceNode::InferenceNode(const InferenceOptions& options) : impl_(std::make_unique<Impl>(options)) {}
InferenceNode::~InferenceNode() = default;
InferenceStats InferenceNode::run(const std::atomic<bool>& stop) { return impl_->run(stop); }
const Engine& InferenceNode::engine() const noexcept { return impl_->engine; }

}  // namespace rotorguard::inference
