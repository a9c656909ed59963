#include "recorder/recorder_node.hpp"

#include <spdlog/spdlog.h>

#include <chrono>
#include <filesystem>

namespace rotorguard::recorder {
namespace {
// The batch with only the samples of `vehicles`.
rotorguard::RecordBatch only_vehicles(const rotorguard::RecordBatch& in, const dds::VehicleSet& vehicles) {
  rotorguard::RecordBatch out;
  out.plant_id(in.plant_id());
  out.step(in.step());
  out.stamp_ns(in.stamp_ns());
  out.last(in.last());
  const auto keep = [&](const auto& from, auto& to) {
    for (const auto& x : from)
      if (vehicles.contains(x.vehicle_id())) to.push_back(x);
  };
  keep(in.imu(), out.imu());
  keep(in.truth(), out.truth());
  keep(in.states(), out.states());
  keep(in.commands(), out.commands());
  return out;
}

std::int64_t steady_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}
}  // namespace

RecorderNode::RecorderNode(const RecorderOptions& options)
    : options_(options), writer_(options.out, "rotorguard-recorder", options.resume, options.encoding) {
  writer_.set_chunk_hold(options.chunk_hold_s);
  writer_.set_meta("vehicles", options.vehicles.text());
  try {
    subscribe();
  } catch (...) {
    participant_.reset();
    writer_.abandon();
    // Nothing was recorded: leave no file behind that would refuse a retry
    // (a resumed recording keeps what it had).
    if (!writer_.resumed()) {
      for (const char* suffix : {"", "-wal", "-shm", "-journal"}) std::filesystem::remove(options.out + suffix);
    }
    throw;
  }
  // Samples that arrived meanwhile wait in the queue.
  thread_ = std::thread([this] { write_loop(); });
}

void RecorderNode::subscribe() {
  participant_ = std::make_unique<dds::Participant>(options_.dds);
  auto on = [this](auto tag) {
    using T = decltype(tag);
    return [this](const T& s, const dds::fdds::SampleInfo&) { enqueue(s); };
  };
  const dds::VehicleSet& v = options_.vehicles;
  // A step batch carries all of its plant's vehicles (its key is the plant):
  // this recorder's are kept, the step itself always (gaps and the plant's
  // final step are counted per plant).
  step_reader_ = participant_->reader<rotorguard::RecordBatch>(
      dds::stream::kRecordStep, dds::profile::kStreamReaderReliable,
      [this](const rotorguard::RecordBatch& s, const dds::fdds::SampleInfo&) {
        if (options_.vehicles.all()) return enqueue(s);
        enqueue(only_vehicles(s, options_.vehicles));
      });
  flight_reader_ = participant_->reader<rotorguard::FlightInfo>(dds::stream::kRecordFlight, dds::profile::kLatchedReader,
                                                                on(rotorguard::FlightInfo{}), v);
  event_reader_ = participant_->reader<rotorguard::VehicleEvent>(dds::stream::kVehicleEvent,
                                                                 dds::profile::kLatchedReader, on(rotorguard::VehicleEvent{}), v);
  fault_reader_ = participant_->reader<rotorguard::FaultCommand>(dds::stream::kFaultCommand,
                                                                 dds::profile::kLatchedReader, on(rotorguard::FaultCommand{}), v);
  gain_reader_ = participant_->reader<rotorguard::GainCommand>(dds::stream::kGainCommand, dds::profile::kLatchedReader,
                                                               on(rotorguard::GainCommand{}), v);
  wind_reader_ = participant_->reader<rotorguard::WindCommand>(dds::stream::kWindCommand, dds::profile::kLatchedReader,
                                                               on(rotorguard::WindCommand{}), v);
  manifest_reader_ = participant_->reader<rotorguard::ScenarioManifest>(
      dds::stream::kScenario, dds::profile::kLatchedReader, on(rotorguard::ScenarioManifest{}));
  if (options_.detections == RecorderOptions::Detections::kAll) {
    detection_reader_ = participant_->reader<rotorguard::Detection>(
        dds::stream::kDetection, dds::profile::kStreamReaderReliable, on(rotorguard::Detection{}), v);
  } else if (options_.detections == RecorderOptions::Detections::kChanges) {
    detection_reader_ = participant_->reader<rotorguard::Detection>(
        dds::stream::kDetection, dds::profile::kStreamReaderReliable,
        [this](const rotorguard::Detection& d, const dds::fdds::SampleInfo&) {
          const std::uint64_t key = (std::uint64_t(d.state()) << 16) | (std::uint64_t(d.alarm_condition()) << 8) |
                                    std::uint64_t(d.alarm_rotor());
          auto [it, fresh] = detection_state_.try_emplace(d.vehicle_id(), key);
          if (!fresh && it->second == key) return;
          it->second = key;
          enqueue(d);
        },
        v);
  }
}

RecorderNode::~RecorderNode() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    closing_ = true;
    done_ = true;
  }
  has_room_.notify_all();
  has_items_.notify_all();
  participant_.reset();
  if (thread_.joinable()) thread_.join();
}

template <class T>
void RecorderNode::enqueue(const T& sample) {
  if (failed_.load(std::memory_order_relaxed)) return;  // nothing is written any more
  std::unique_lock<std::mutex> lock(mu_);
  ++in_enqueue_;  // the drain at stop waits for listeners still inside
  if (queue_.size() >= options_.max_queue && !closing_) {
    const auto t0 = std::chrono::steady_clock::now();
    has_room_.wait(lock, [&] { return queue_.size() < options_.max_queue || closing_; });
    stats_.blocked_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  queue_.emplace_back(std::in_place_type<T>, sample);
  stats_.max_queue = std::max(stats_.max_queue, queue_.size());
  --in_enqueue_;
  last_arrival_ns_.store(steady_ns(), std::memory_order_relaxed);
  lock.unlock();
  has_items_.notify_one();
}

void RecorderNode::write_loop() {
  try {
    write_batches();
  } catch (const std::exception& e) {
    // The file keeps every transaction committed so far; the open one (maybe a
    // part of a batch) is rolled back, and recording stops.
    writer_.abandon();
    std::lock_guard<std::mutex> lock(mu_);
    error_ = e.what();
    closing_ = true;
    queue_.clear();
    failed_.store(true);
  }
  has_room_.notify_all();
}

void RecorderNode::write_batches() {
  using clock = std::chrono::steady_clock;
  const auto interval = std::chrono::duration_cast<clock::duration>(
      std::chrono::duration<double>(options_.commit_interval_s));
  auto next_commit = clock::now() + interval;
  std::deque<Item> work;
  for (;;) {
    bool finished = false;
    {
      std::unique_lock<std::mutex> lock(mu_);
      has_items_.wait_until(lock, next_commit, [&] { return !queue_.empty() || done_; });
      work.swap(queue_);
      finished = done_ && work.empty();
    }
    has_room_.notify_all();
    for (Item& item : work) {
      std::visit(
          [&](auto& s) {
            using T = std::decay_t<decltype(s)>;
            if constexpr (std::is_same_v<T, rotorguard::RecordBatch>) {
              steps_.on_batch(s.plant_id(), s.step(), s.last());
            }
            writer_.add(s);
          },
          item);
    }
    work.clear();
    if (clock::now() >= next_commit || finished) {
      writer_.commit();
      next_commit = clock::now() + interval;
    }
    if (finished) return;
  }
}

RecorderStats RecorderNode::run(const std::atomic<bool>& stop) {
  spdlog::info("recording DDS domain {}, vehicles {}, into {}{}", participant_->domain_id(), options_.vehicles.text(),
               writer_.path(), writer_.resumed() ? " (resumed: appending after its last commit)" : "");
  while (!stop.load() && !failed_.load()) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  // Stopped: keep taking what DDS still holds (acknowledged samples sit in the
  // readers' histories until taken) until nothing arrived for drain_quiet_s.
  const auto quiet_ns = static_cast<std::int64_t>(options_.drain_quiet_s * 1e9);
  for (;;) {
    bool empty;
    {
      std::lock_guard<std::mutex> lock(mu_);
      empty = queue_.empty() && in_enqueue_ == 0;
    }
    if (failed_.load() || (empty && steady_ns() - last_arrival_ns_.load(std::memory_order_relaxed) > quiet_ns)) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  {
    std::lock_guard<std::mutex> lock(mu_);
    closing_ = true;
  }
  has_room_.notify_all();
  participant_.reset();  // no callback runs after this
  {
    std::lock_guard<std::mutex> lock(mu_);
    done_ = true;
  }
  has_items_.notify_all();
  thread_.join();
  if (failed_.load()) {
    throw std::runtime_error(fmt::format("{}: recording stopped at {} committed transactions: {}", writer_.path(),
                                         writer_.commits(), error_));
  }
  writer_.close();
  RecorderStats s = stats_;
  s.batches = steps_.batches();
  s.step_gaps = steps_.step_gaps();
  s.plants = steps_.plants();
  s.unfinished_plants = steps_.unfinished_plants();
  s.rows = writer_.rows();
  s.commits = writer_.commits();
  s.resumed = writer_.resumed();
  s.gaps = writer_.gaps();
  return s;
}

}  // namespace rotorguard::recorder
