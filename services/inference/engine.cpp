#include "inference/engine.hpp"

#include <sys/mman.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>

#include "dataset/dataset.hpp"
#include "labels/labels.hpp"
#include "model/network_json.hpp"

namespace rotorguard::inference {
namespace {

// The model's network as it streams, once the model is known to fit the stream.
cnn::StreamingNetwork checked_stream(const model::ModelFile& m, const std::string& path, const EngineOptions& o) {
  const auto fail = [&](const std::string& what) { throw std::runtime_error(path + ": " + what); };
  if (m.input_kind != model::kImuWindow)
    fail("a '" + m.input_kind + "' model; the inference service runs IMU-window models (input_kind imu_window)");
  if (std::abs(m.imu_rate_hz - o.imu_rate_hz) > 1e-6 * o.imu_rate_hz) {
    // Both rates, where the stream's came from, and what to run instead: a
    // CNN's filters are tuned to a sample period, so another rate is another
    // model (and another campaign to train it on).
    fail("trained on IMU samples at " + std::to_string(m.imu_rate_hz) + " Hz; the stream is at " +
         std::to_string(o.imu_rate_hz) + " Hz (" + o.rate_origin + "): " +
         (o.rate_remedy.empty() ? model_remedy(o.source, o.imu_rate_hz, {}) : o.rate_remedy));
  }
  const dataset::WindowSpec spec = Engine::channels_of(m, path);
  if (spec.motor_commands && (o.command_wait < 0 || o.command_wait > Engine::kMaxCommandWait))
    fail("--command-wait " + std::to_string(o.command_wait) + " is not 0-" + std::to_string(Engine::kMaxCommandWait) +
         " samples");
  if (m.class_names != labels::label_names() && m.class_names != labels::condition_names())
    fail("its classes are neither the 21 labels nor the 6 conditions");
  if (o.max_vehicles < 1) fail("--max-vehicles must be at least 1");
  try {
    const auto nets = model::networks_of(m, path);        // one, or an ensemble's members
    return cnn::StreamingNetwork(model::pointers(nets), m.rotor_heads);  // copies the weights it needs
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(path + ": the network cannot run sample by sample: " + e.what());
  }
}

std::uint64_t ns_of_ms(double ms) { return static_cast<std::uint64_t>(std::llround(ms * 1e6)); }

std::size_t hash(std::uint32_t id) noexcept { return std::size_t(id) * 0x9E3779B97F4A7C15ull >> 17; }

}  // namespace

Engine::StateArena::StateArena(std::size_t slots, std::size_t floats_per_slot)
    : stride_((std::max<std::size_t>(floats_per_slot, 1) + 15) / 16 * 16) {
  constexpr std::size_t kHuge = std::size_t(2) << 20;
  bytes_ = (slots * stride_ * sizeof(float) + kHuge - 1) / kHuge * kHuge;
  void* p = ::mmap(nullptr, bytes_, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  if (p == MAP_FAILED) {
    throw std::runtime_error("inference: cannot map " + std::to_string(bytes_ >> 20) + " MiB for " +
                             std::to_string(slots) + " vehicles' windows (--max-vehicles): " + std::strerror(errno));
  }
  ::madvise(p, bytes_, MADV_HUGEPAGE);  // a hint: without THP it stays on 4 kB pages
  base_ = static_cast<float*>(p);
}

Engine::StateArena::~StateArena() {
  if (base_) ::munmap(base_, bytes_);
}

Engine::Engine(const model::ModelFile& m, const std::string& model_path, const EngineOptions& options)
    : stream_(checked_stream(m, model_path, options)),
      options_(options),
      arena_(std::size_t(options.max_vehicles), stream_.ring_floats()) {
  // Six IMU channels, then the four vibration products and the four motor
  // commands when the model reads them.
  const dataset::WindowSpec spec = channels_of(m, model_path);
  products_ = spec.vibration_products;
  commands_ = spec.motor_commands;
  mean_ = m.mean;
  for (float s : m.stddev) inv_std_.push_back(1.0f / s);
  const bool six = m.class_names == labels::condition_names();
  for (int k = 0; k < stream_.classes(); ++k) {
    condition_of_.push_back(six ? k : labels::condition_of(k));
    rotor_of_.push_back(six ? 0 : labels::rotor_of(k));
  }
  gap_ns_ = static_cast<std::uint64_t>(std::llround(options.gap_factor * 1e9 / options.imu_rate_hz));
  period_ns_ = static_cast<std::uint64_t>(std::llround(1e9 / options.imu_rate_hz));
  status_period_ns_ = ns_of_ms(options.status_period_ms);
  min_fault_probability_ = options.min_fault_probability >= 0.0 ? options.min_fault_probability : m.min_fault_probability;
  for (std::size_t c = 0; c < min_fault_probability_for_.size(); ++c) {
    const double own = options.min_fault_probability_for[c];
    min_fault_probability_for_[c] = own >= 0.0 ? own : options.min_fault_probability >= 0.0 ? -1.0 : m.min_fault_probability_for[c];
    condition_weight_[c] = options.condition_weight[c] > 0.0 ? options.condition_weight[c] : m.condition_weight[c];
  }
  slots_.resize(std::size_t(options.max_vehicles));
  for (std::size_t i = 0; i < slots_.size(); ++i) {
    Slot& s = slots_[i];
    s.state = stream_.make_state(arena_.slot(i));
    s.debounce.configure(options.hold_ms, options.release_ms);
    for (Debouncer& d : s.rotor_debounce) d.configure(options.hold_ms, options.release_ms);
    s.gate.configure(options.arm_in_air_only, options.arm_after_takeoff_ms);
  }
  for (int i = options.max_vehicles - 1; i >= 0; --i) free_.push_back(i);
  std::size_t size = 1;
  while (size < 2 * std::size_t(options.max_vehicles)) size <<= 1;
  table_.assign(size, 0);
  mask_ = size - 1;
  column_.assign(std::size_t(stream_.in_channels()), 0.0f);
  probabilities_.assign(std::size_t(stream_.outputs()), 0.0f);
}

dataset::WindowSpec Engine::channels_of(const model::ModelFile& m, const std::string& path) {
  dataset::WindowSpec spec;
  dataset::set_channels_from_names(spec, m.channel_names, path);
  return spec;
}

int Engine::find(std::uint32_t id) const noexcept {
  for (std::size_t i = hash(id) & mask_;; i = (i + 1) & mask_) {
    const std::int32_t e = table_[i];
    if (e == 0) return -1;
    if (slots_[std::size_t(e - 1)].id == id) return e - 1;
  }
}

int Engine::insert(std::uint32_t id) noexcept {
  if (free_.empty()) return -1;
  const int slot = free_.back();
  free_.pop_back();
  std::size_t i = hash(id) & mask_;
  while (table_[i] != 0) i = (i + 1) & mask_;
  table_[i] = slot + 1;
  Slot& v = slots_[std::size_t(slot)];
  v.id = id;
  v.used = true;
  v.streaming = false;
  v.gate.reset();
  v.status_key = -1;
  v.held_count = v.held_next = 0;
  v.held_wrapped = false;
  v.stale_run = 0;
  v.waiting_head = v.waiting_count = 0;
  v.newest_imu_stamp = 0;
  v.imu_wall_ns = std::numeric_limits<std::int64_t>::min();  // set by the caller that made it
  ++vehicles_;
  return slot;
}

// Linear probing's deletion: shift back the entries that probed past the hole.
void Engine::erase(std::uint32_t id) noexcept {
  std::size_t i = hash(id) & mask_;
  while (table_[i] != 0 && slots_[std::size_t(table_[i] - 1)].id != id) i = (i + 1) & mask_;
  if (table_[i] == 0) return;
  const int slot = table_[i] - 1;
  table_[i] = 0;
  for (std::size_t j = (i + 1) & mask_; table_[j] != 0; j = (j + 1) & mask_) {
    const std::size_t home = hash(slots_[std::size_t(table_[j] - 1)].id) & mask_;
    // Move j into the hole at i unless its home lies cyclically in (i, j].
    const bool stays = i <= j ? (home > i && home <= j) : (home > i || home <= j);
    if (!stays) {
      table_[i] = table_[j];
      table_[j] = 0;
      i = j;
    }
  }
  slots_[std::size_t(slot)].used = false;
  free_.push_back(slot);  // capacity reserved: max_vehicles entries
  --vehicles_;
}

const float* Engine::column(const float* x, const float* prev, const float* u) noexcept {
  float* col = column_.data();
  std::copy(x, x + 6, col);
  if (products_) dataset::vibration_products(x, prev, col + 6);
  if (commands_) std::copy(u, u + 4, col + (products_ ? 10 : 6));
  for (std::size_t c = 0; c < column_.size(); ++c) col[c] = (col[c] - mean_[c]) * inv_std_[c];
  return col;
}

void Engine::restart(Slot& v) noexcept {
  stream_.reset(v.state);
  v.debounce.reset();
  for (Debouncer& d : v.rotor_debounce) d.reset();
}

void Debouncer::configure(const labels::HoldTable& hold_ms, double release_ms) noexcept {
  hold_ns_[0] = 0;
  for (std::size_t c = 1; c < 6; ++c) hold_ns_[c] = ns_of_ms(hold_ms[c - 1]);
  release_ns_ = ns_of_ms(release_ms);
  reset();
}

void Debouncer::reset() noexcept {
  in_run_ = alarm_ = hover_run_ = false;
  due_label_ = alarm_label_ = 0;
  votes_.fill(0);
}

void Debouncer::update(std::uint64_t stamp, int label, int condition) noexcept {
  if (condition != 0) {
    hover_run_ = false;
    if (!in_run_) {
      in_run_ = true;
      due_ns_ = std::numeric_limits<std::uint64_t>::max();
      if (!alarm_) votes_.fill(0);  // a new run; during an alarm the votes go on
    }
    if (label >= 0 && label < static_cast<int>(votes_.size())) ++votes_[std::size_t(label)];
    // The window that will have held first: the earliest stamp + hold of its condition.
    const std::uint64_t due = stamp + hold_ns_[std::size_t(condition)];
    if (due < due_ns_) {
      due_ns_ = due;
      due_label_ = label;
    }
    if (!alarm_ && stamp >= due_ns_) {
      alarm_ = true;
      alarm_label_ = due_label_;
    }
    if (alarm_ && votes_[std::size_t(label)] > votes_[std::size_t(alarm_label_)]) alarm_label_ = label;
    return;
  }
  in_run_ = false;
  if (!alarm_) return;
  if (!hover_run_) {
    hover_run_ = true;
    hover_since_ns_ = stamp;
  }
  if (stamp - hover_since_ns_ >= release_ns_) alarm_ = false;
}

void Engine::prefetch(std::uint32_t vehicle_id) const noexcept {
  const int slot = find(vehicle_id);
  if (slot < 0) return;
  const Slot& v = slots_[std::size_t(slot)];
  __builtin_prefetch(&v);
  stream_.prefetch(v.state);
}

void Engine::note_status(Slot& v, const ImuIn& s, DetectionState state, int held, const float* p) noexcept {
  // The rotors' own alarms (per-rotor heads), each its held condition.
  std::array<int, 4> rotor_alarm{};
  int rotor_key = 0;
  for (std::size_t r = 0; r < 4; ++r) {
    const Debouncer& d = v.rotor_debounce[r];
    const bool on = state != DetectionState::kGrounded && state != DetectionState::kWarmingUp && d.alarm();
    rotor_alarm[r] = on ? labels::condition_of(d.alarm_label()) : 0;
    rotor_key = rotor_key * 6 + rotor_alarm[r];
  }
  const int key = (int(state) * 64 + held + 1) * 1296 + rotor_key;
  const bool changed = key != v.status_key;
  // Periodic in stream time; a stream gone back in time is due at once.
  if (!changed && s.stamp_ns >= v.status_stamp && s.stamp_ns - v.status_stamp < status_period_ns_) return;
  v.status_key = key;
  v.status_stamp = s.stamp_ns;
  StatusRecord& f = status_;
  f.vehicle_id = s.vehicle_id;
  f.timestamp = s.stamp_ns / 1000;
  f.stamp_ns = s.stamp_ns;
  f.seq = s.seq;
  f.state = state;
  f.changed = changed;
  const int rotor = held >= 0 ? rotor_of_[std::size_t(held)] : 0;
  const int condition = held >= 0 ? condition_of_[std::size_t(held)] : 0;
  f.alarm_condition = static_cast<FaultCondition>(condition);
  f.alarm_rotor = static_cast<std::uint8_t>(rotor);
  unsigned mask = rotor >= 1 && rotor <= 4 ? 1u << (rotor - 1) : 0u;
  f.rotor_condition.fill(FaultCondition::kHover);
  if (rotor >= 1 && rotor <= 4) f.rotor_condition[std::size_t(rotor - 1)] = static_cast<FaultCondition>(condition);
  for (std::size_t r = 0; r < 4; ++r) {
    if (rotor_alarm[r] == 0) continue;
    mask |= 1u << r;
    f.rotor_condition[r] = static_cast<FaultCondition>(rotor_alarm[r]);  // its own, where it has one
  }
  f.motor_failure_mask = static_cast<std::uint16_t>(mask);
  f.rotor_confidence.fill(0.0f);
  if (p) {
    for (int k = 0; k < stream_.classes(); ++k) {
      const int r = rotor_of_[std::size_t(k)];
      if (r >= 1 && r <= 4) f.rotor_confidence[std::size_t(r - 1)] += p[k];
    }
  }
  status_pending_ = true;
}

bool Engine::flight_phase(std::uint32_t vehicle_id, std::uint64_t stamp_ns, bool airborne, std::int64_t now_ns) noexcept {
  int slot = find(vehicle_id);
  if (slot < 0) {
    slot = insert(vehicle_id);
    if (slot < 0) return ++counters_.no_slot, false;
    slots_[std::size_t(slot)].last_seen_ns = now_ns;  // forgotten like a silent vehicle if no sample follows
  }
  slots_[std::size_t(slot)].gate.report(stamp_ns, airborne);
  ++counters_.phase_reports;
  return true;
}

bool Engine::fault_status(StatusRecord& out) noexcept {
  if (!status_pending_) return false;
  out = status_;
  status_pending_ = false;
  return true;
}

bool Engine::process(const ImuIn& s, std::int64_t now_ns, DetectionRecord& out) noexcept {
  if (!commands_) return classify(s, nullptr, now_ns, out);
  status_pending_ = false;
  release_slot_ = -1;
  int slot = find(s.vehicle_id);
  if (slot < 0) {
    slot = insert(s.vehicle_id);
    if (slot < 0) return ++counters_.samples, ++counters_.no_slot, false;
  }
  Slot& v = slots_[std::size_t(slot)];
  v.last_seen_ns = v.imu_wall_ns = now_ns;
  v.newest_imu_stamp = std::max(v.newest_imu_stamp, s.stamp_ns);
  if (v.waiting_count == int(v.waiting.size())) {
    // Only when release() was not called after each process(): the oldest goes, counted.
    v.waiting_head = (v.waiting_head + 1) % int(v.waiting.size());
    --v.waiting_count;
    ++counters_.samples;
    ++counters_.commands_late;
  }
  const int at = (v.waiting_head + v.waiting_count) % int(v.waiting.size());
  v.waiting[std::size_t(at)] = s;
  ++v.waiting_count;  // at most command_wait + 1: release() takes the oldest beyond command_wait
  release_slot_ = slot;
  return false;
}

bool Engine::command(const CommandIn& c, std::int64_t now_ns) noexcept {
  release_slot_ = -1;
  if (!commands_) return false;
  int slot = find(c.vehicle_id);
  if (slot < 0) {
    slot = insert(c.vehicle_id);
    if (slot < 0) return ++counters_.no_slot, false;
    Slot& made = slots_[std::size_t(slot)];
    made.last_seen_ns = made.imu_wall_ns = now_ns;  // forgotten like a silent vehicle if no sample follows
  }
  Slot& v = slots_[std::size_t(slot)];
  release_slot_ = slot;
  const int newest = (v.held_next + kCommandHistory - 1) % kCommandHistory;
  if (v.held_count > 0 && c.stamp_ns <= v.held[std::size_t(newest)].stamp_ns) {
    // Not after the newest: stale, unless restart_after of them in a row,
    // each later than the one before, say the commands went back in time (a
    // restarted plant or vehicle, as the IMU's restart rule): the history
    // starts afresh from this one.
    v.stale_run = v.stale_run > 0 && c.stamp_ns > v.stale_stamp ? v.stale_run + 1 : 1;
    v.stale_stamp = c.stamp_ns;
    if (v.stale_run < options_.restart_after) return ++counters_.commands_stale, true;
    v.held_count = v.held_next = 0;
    v.held_wrapped = false;
    ++counters_.command_restarts;
  }
  v.stale_run = 0;
  Slot::Held& h = v.held[std::size_t(v.held_next)];
  h.stamp_ns = c.stamp_ns;
  std::copy(c.u, c.u + 4, h.u);
  v.held_next = (v.held_next + 1) % kCommandHistory;
  if (v.held_count == kCommandHistory) v.held_wrapped = true;
  else ++v.held_count;
  ++counters_.commands;
  return true;
}

bool Engine::command_ahead(const CommandIn& c, std::int64_t now_ns) const noexcept {
  if (!commands_) return false;
  const int slot = find(c.vehicle_id);
  if (slot < 0) return false;
  const Slot& v = slots_[std::size_t(slot)];
  constexpr std::int64_t kAlive = 200'000'000;
  if (v.imu_wall_ns == std::numeric_limits<std::int64_t>::min() || now_ns - v.imu_wall_ns > kAlive) return false;
  int ahead = 0;
  for (int k = 0; k < v.held_count; ++k) ahead += v.held[std::size_t(k)].stamp_ns > v.newest_imu_stamp;
  return ahead >= kCommandHistory - 1;
}

void Engine::command_at(const Slot& v, std::uint64_t stamp_ns, float* u) const noexcept {
  for (int k = 1; k <= v.held_count; ++k) {
    const Slot::Held& h = v.held[std::size_t((v.held_next + kCommandHistory - k) % kCommandHistory)];
    if (h.stamp_ns <= stamp_ns) return void(std::copy(h.u, h.u + 4, u));
  }
  // Before every command kept: 0 before the vehicle's first (as in training),
  // else the oldest kept.
  if (v.held_wrapped) {
    const Slot::Held& oldest = v.held[std::size_t(v.held_next)];
    return void(std::copy(oldest.u, oldest.u + 4, u));
  }
  std::fill(u, u + 4, 0.0f);
}

bool Engine::release(std::int64_t now_ns, DetectionRecord& out, bool& published) noexcept {
  return release_waiting(now_ns, out, published, false);
}

bool Engine::flush(std::int64_t now_ns, std::int64_t silent_ns, DetectionRecord& out, bool& published) noexcept {
  published = false;
  if (!commands_) return false;
  for (std::size_t i = 0; i < slots_.size(); ++i) {
    const Slot& v = slots_[i];
    if (!v.used || v.waiting_count == 0 || now_ns - v.imu_wall_ns < silent_ns) continue;
    release_slot_ = static_cast<int>(i);
    const std::int64_t seen = v.last_seen_ns;
    const bool classified = release_waiting(now_ns, out, published, true);
    counters_.commands_flushed += classified;
    slots_[i].last_seen_ns = seen;  // as silent as before: forget_silent still forgets it
    release_slot_ = -1;
    return classified;
  }
  return false;
}

bool Engine::release_waiting(std::int64_t now_ns, DetectionRecord& out, bool& published, bool no_more_commands) noexcept {
  published = false;
  if (release_slot_ < 0) return false;
  Slot& v = slots_[std::size_t(release_slot_)];
  if (!v.used || v.waiting_count == 0) return release_slot_ = -1, false;
  released_ = v.waiting[std::size_t(v.waiting_head)];
  const ImuIn& s = released_;
  const int newest = (v.held_next + kCommandHistory - 1) % kCommandHistory;
  const bool answered = v.held_count > 0 && v.held[std::size_t(newest)].stamp_ns >= s.stamp_ns;
  if (!answered && !no_more_commands && v.waiting_count <= options_.command_wait) return release_slot_ = -1, false;
  float u[4];
  command_at(v, s.stamp_ns, u);
  if (!answered) ++counters_.commands_late;
  v.waiting_head = (v.waiting_head + 1) % int(v.waiting.size());
  --v.waiting_count;
  const int slot = release_slot_;
  published = classify(s, u, now_ns, out);
  release_slot_ = slot;  // classify() found the same slot: more of its samples may be ready
  return true;
}

bool Engine::classify(const ImuIn& s, const float* u, std::int64_t now_ns, DetectionRecord& out) noexcept {
  status_pending_ = false;
  ++counters_.samples;
  bool finite = true, plausible = true;
  for (int i = 0; i < 3; ++i) {
    finite = finite && std::isfinite(s.gyro[i]) && std::isfinite(s.force[i]);
    plausible = plausible && std::abs(s.gyro[i]) <= options_.max_rate_rad_s && std::abs(s.force[i]) <= options_.max_force;
  }
  int slot = find(s.vehicle_id);
  if (slot >= 0 && slots_[std::size_t(slot)].streaming) {
    Slot& known = slots_[std::size_t(slot)];
    if (s.seq > known.last_seq + 1) counters_.lost_upstream += s.seq - known.last_seq - 1;
    if (s.seq > known.last_seq) known.last_seq = s.seq;
  }
  if (!finite) return ++counters_.non_finite, false;
  if (!plausible) return ++counters_.implausible, false;
  bool fresh = false;
  if (slot < 0) {
    slot = insert(s.vehicle_id);
    if (slot < 0) return ++counters_.no_slot, false;
    fresh = true;
  }
  Slot& v = slots_[std::size_t(slot)];
  if (!v.streaming) {  // the first sample of a vehicle (its slot perhaps made by a phase report)
    v.streaming = true;
    fresh = true;
  }
  if (fresh) {
    v.last_seq = s.seq;
    restart(v);
  } else if (s.stamp_ns == v.last_stamp) {
    return ++counters_.duplicate, false;
  } else if (s.stamp_ns < v.last_stamp) {
    v.behind = v.behind > 0 && s.stamp_ns > v.behind_stamp ? v.behind + 1 : 1;
    v.behind_stamp = s.stamp_ns;
    if (v.behind < options_.restart_after) return ++counters_.out_of_order, false;
    // The stream went back in time and goes on from there: a new stream.
    ++counters_.resets;
    ++counters_.stream_restarts;
    v.last_seq = s.seq;
    restart(v);
    fresh = true;
  }
  if (s.clipped != 0) ++counters_.clipped;
  float x[6];
  for (int i = 0; i < 3; ++i) x[i] = static_cast<float>(s.gyro[i]), x[3 + i] = static_cast<float>(s.force[i]);
  if (!fresh) {
    // Samples missing in between: a few are filled in on the straight line
    // from the last sample to this one (so the differences the vibration
    // products see stay those of one period), more beyond gap_factor
    // restart the window.
    const std::uint64_t step = s.stamp_ns - v.last_stamp;
    const std::uint64_t periods = (step + period_ns_ / 2) / period_ns_;  // the step in whole periods
    const std::uint64_t missing = periods > 1 ? periods - 1 : 0;
    if (missing >= 1 && missing <= std::uint64_t(options_.fill_max)) {
      float* p = probabilities_.data();
      float prev[6], mid[6];
      std::copy(v.prev, v.prev + 6, prev);
      for (std::uint64_t k = 1; k <= missing; ++k) {
        const float f = float(k) / float(missing + 1);
        for (int i = 0; i < 6; ++i) mid[i] = v.prev[i] + f * (x[i] - v.prev[i]);
        stream_.push(v.state, column(mid, prev, u), p);
        std::copy(mid, mid + 6, prev);
      }
      std::copy(prev, prev + 6, v.prev);
      counters_.filled += missing;
    } else if (step > gap_ns_) {
      ++counters_.resets;
      restart(v);
      fresh = true;
    }
  }
  v.last_stamp = s.stamp_ns;
  v.last_seen_ns = now_ns;
  v.behind = 0;

  // The differences start at 0 with the window, as at a recording's first sample.
  const float* col = column(x, fresh ? x : v.prev, u);
  std::copy(x, x + 6, v.prev);

  float* p = probabilities_.data();
  const bool ready = stream_.push(v.state, col, p);
  out.vehicle_id = s.vehicle_id;
  out.stamp_ns = s.stamp_ns;
  out.seq = s.seq;
  // Every stride-th sample since the window (re)started, warming up or not
  // (so that a monitor sees the vehicle from its first sample).
  const bool publish = (v.state.samples() - 1) % options_.stride == 0;
  if (!ready) {
    note_status(v, s, DetectionState::kWarmingUp, -1, nullptr);
    if (!publish) return false;
    out.condition = FaultCondition::kHover;
    out.rotor = 0;
    out.classes = static_cast<std::uint8_t>(stream_.classes());
    out.probabilities.fill(0.0f);
    out.margin = 0.0f;
    out.state = DetectionState::kWarmingUp;
    out.alarm_condition = FaultCondition::kHover;
    out.alarm_rotor = 0;
    out.rotor_conditions.fill(FaultCondition::kHover);
    out.rotor_effectiveness.fill(std::numeric_limits<float>::quiet_NaN());
    ++counters_.detections;
    return true;
  }
  int top = 0, second = -1;
  for (int k = 1; k < stream_.classes(); ++k) {
    if (p[k] > p[top]) {
      second = top;
      top = k;
    } else if (second < 0 || p[k] > p[second]) {
      second = k;
    }
  }
  const float margin = p[top] - (second >= 0 ? p[second] : 0.0f);
  // The model's decision rule (labels::decide_label: its weights, then a
  // fault label below its condition's threshold is hover). The margin is the
  // network's, of the probabilities published.
  top = labels::decide_label(p, stream_.classes(), min_fault_probability_, min_fault_probability_for_, condition_weight_);
  const bool armed = v.gate.armed(s.stamp_ns);
  if (armed) {
    v.debounce.update(s.stamp_ns, top, condition_of_[std::size_t(top)]);
    for (int r = 0; r < stream_.heads().rotors; ++r) {
      const int condition = cnn::rotor_condition_of(p, stream_.heads(), r, condition_weight_.data());
      v.rotor_debounce[std::size_t(r)].update(s.stamp_ns, labels::label_of(r + 1, condition), condition);
    }
  } else {
    v.debounce.reset();  // on the ground: no run carries over into the flight
    for (Debouncer& d : v.rotor_debounce) d.reset();
    ++counters_.grounded;
  }
  const bool alarm = armed && v.debounce.alarm();
  const auto held = std::size_t(v.debounce.alarm_label());
  const DetectionState state = !armed ? DetectionState::kGrounded : alarm ? DetectionState::kAlarm : DetectionState::kNominal;
  note_status(v, s, state, alarm ? int(held) : -1, p);
  if (!publish) return false;
  out.condition = static_cast<FaultCondition>(condition_of_[std::size_t(top)]);
  out.rotor = static_cast<std::uint8_t>(rotor_of_[std::size_t(top)]);
  out.classes = static_cast<std::uint8_t>(stream_.classes());
  std::copy(p, p + stream_.classes(), out.probabilities.begin());
  std::fill(out.probabilities.begin() + stream_.classes(), out.probabilities.end(), 0.0f);
  out.margin = margin;
  out.state = state;
  out.alarm_condition = static_cast<FaultCondition>(alarm ? condition_of_[held] : 0);
  out.alarm_rotor = static_cast<std::uint8_t>(alarm ? rotor_of_[held] : 0);
  rotor_states(p, top, out);
  ++counters_.detections;
  return true;
}

void Engine::rotor_states(const float* p, int top, DetectionRecord& out) const noexcept {
  const cnn::Heads& h = stream_.heads();
  constexpr float kUnknown = std::numeric_limits<float>::quiet_NaN();
  for (int r = 0; r < 4; ++r) {
    int condition = 0;
    float effectiveness = kUnknown;
    if (r < h.rotors) {
      condition = cnn::rotor_condition_of(p, h, r, condition_weight_.data());
      effectiveness = p[h.effectiveness(r)];
    } else {
      // No heads: the label's rotor has its condition, the others none; a
      // 6-condition model's fault names no rotor, so no rotor's state is known.
      const bool unnamed = condition_of_[std::size_t(top)] != 0 && rotor_of_[std::size_t(top)] == 0;
      if (rotor_of_[std::size_t(top)] == r + 1) condition = condition_of_[std::size_t(top)];
      if (condition == int(FaultCondition::kHover) && !unnamed) effectiveness = 1.0f;
      if (condition == int(FaultCondition::kFailure)) effectiveness = 0.0f;
    }
    out.rotor_conditions[std::size_t(r)] = static_cast<FaultCondition>(condition);
    out.rotor_effectiveness[std::size_t(r)] = effectiveness;
  }
}

int Engine::forget_silent(std::int64_t now_ns, std::int64_t silent_ns) noexcept {
  int n = 0;
  for (Slot& v : slots_) {
    if (v.used && now_ns - v.last_seen_ns > silent_ns) {
      erase(v.id);
      ++n;
    }
  }
  counters_.forgotten += std::uint64_t(n);
  return n;
}

}  // namespace rotorguard::inference
