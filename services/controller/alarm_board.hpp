// Each vehicle's recent debounced alarms (control::pack), from the detection
// reader's thread to the state listener's, without a lock: a fixed table of
// slots claimed by vehicle id (open addressing, made once), each holding the
// last kHistory - 1 words posted for its vehicle with their detections' stamps.
// The detection reader posts every sample; the state listener reads its
// vehicle's word at each step and hands the core what changed: in real time
// the newest, in lockstep the one stamped at a given time (word_at), so that
// a run acts on the same detection whatever the machine's load.
//
// One writer per vehicle (a DataReader's listener calls are serialised); any
// number of readers. A reader that finds its entry overwritten while it read
// (the writer ran kHistory posts ahead) reads again.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>

namespace rotorguard::controller {

class AlarmBoard {
 public:
  static constexpr std::size_t kHistory = 16;

  explicit AlarmBoard(std::size_t capacity = 4096)
      : capacity_(capacity), slots_(std::make_unique<Slot[]>(capacity)) {}

  // The vehicle's word of the detection stamped stamp_ns (in stamp order per
  // vehicle); false (and counted) when every slot is another vehicle's.
  // Allocates nothing, takes no lock.
  bool post(std::uint32_t vehicle_id, std::uint64_t stamp_ns, std::uint64_t word) noexcept {
    Slot* s = claim(vehicle_id);
    if (!s) {
      dropped_.fetch_add(1, std::memory_order_relaxed);
      return false;
    }
    const std::uint64_t n = s->posts.load(std::memory_order_relaxed);
    Entry& e = s->history[n % kHistory];
    e.stamp.store(stamp_ns, std::memory_order_relaxed);
    e.word.store(word, std::memory_order_relaxed);
    s->posts.store(n + 1, std::memory_order_release);
    return true;
  }

  // The vehicle's latest word, 0 when none came.
  std::uint64_t latest(std::uint32_t vehicle_id) const noexcept {
    std::uint64_t stamp = 0, word = 0;
    return newest(vehicle_id, stamp, word) ? word : 0;
  }

  // The stamp of the vehicle's newest detection; nothing posted: false.
  bool newest_stamp(std::uint32_t vehicle_id, std::uint64_t& stamp_ns) const noexcept {
    std::uint64_t word = 0;
    return newest(vehicle_id, stamp_ns, word);
  }

  // The word of the vehicle's newest detection stamped at or before stamp_ns
  // (0 when none is, or it is older than the history holds: the last
  // kHistory - 1 posts; the oldest entry is the one the next post overwrites).
  std::uint64_t word_at(std::uint32_t vehicle_id, std::uint64_t stamp_ns) const noexcept {
    const Slot* s = find(vehicle_id);
    if (!s) return 0;
    for (;;) {
      const std::uint64_t n = s->posts.load(std::memory_order_acquire);
      std::uint64_t word = 0, at = n;
      for (std::uint64_t i = n; i > 0 && n - i < kHistory - 1; --i) {
        const Entry& e = s->history[(i - 1) % kHistory];
        if (e.stamp.load(std::memory_order_acquire) <= stamp_ns) {
          word = e.word.load(std::memory_order_acquire);
          at = i - 1;
          break;
        }
      }
      if (at == n) return 0;
      if (s->posts.load(std::memory_order_seq_cst) < at + kHistory) return word;
    }
  }

  std::uint64_t dropped() const noexcept { return dropped_.load(std::memory_order_relaxed); }

 private:
  struct Entry {
    std::atomic<std::uint64_t> stamp{0};
    std::atomic<std::uint64_t> word{0};
  };
  struct Slot {
    std::atomic<std::uint64_t> key{0};
    std::atomic<std::uint64_t> posts{0};
    Entry history[kHistory];
  };
  std::size_t index(std::uint32_t id) const noexcept { return (std::size_t(id) * 2654435761u) % capacity_; }

  // The newest entry, read again if a post overwrote it meanwhile.
  bool newest(std::uint32_t vehicle_id, std::uint64_t& stamp, std::uint64_t& word) const noexcept {
    const Slot* s = find(vehicle_id);
    if (!s) return false;
    for (;;) {
      const std::uint64_t n = s->posts.load(std::memory_order_acquire);
      if (n == 0) return false;
      const Entry& e = s->history[(n - 1) % kHistory];
      stamp = e.stamp.load(std::memory_order_acquire);
      word = e.word.load(std::memory_order_acquire);
      if (s->posts.load(std::memory_order_seq_cst) < n - 1 + kHistory) return true;
    }
  }

  Slot* claim(std::uint32_t vehicle_id) noexcept {
    const std::uint64_t key = std::uint64_t(vehicle_id) + 1;  // 0: free
    for (std::size_t probe = 0, i = index(vehicle_id); probe < capacity_; ++probe, i = (i + 1) % capacity_) {
      std::uint64_t seen = slots_[i].key.load(std::memory_order_acquire);
      if (seen == 0 && slots_[i].key.compare_exchange_strong(seen, key, std::memory_order_acq_rel)) seen = key;
      if (seen == key) return &slots_[i];
    }
    return nullptr;
  }
  const Slot* find(std::uint32_t vehicle_id) const noexcept {
    const std::uint64_t key = std::uint64_t(vehicle_id) + 1;
    for (std::size_t probe = 0, i = index(vehicle_id); probe < capacity_; ++probe, i = (i + 1) % capacity_) {
      const std::uint64_t seen = slots_[i].key.load(std::memory_order_acquire);
      if (seen == 0) return nullptr;
      if (seen == key) return &slots_[i];
    }
    return nullptr;
  }

  std::size_t capacity_;
  std::unique_ptr<Slot[]> slots_;
  std::atomic<std::uint64_t> dropped_{0};
};

}  // namespace rotorguard::controller
