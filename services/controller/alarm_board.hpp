// Each vehicle's latest debounced alarm (control::pack), from the detection
// reader's thread to the state listener's, without a lock: a fixed table of
// slots claimed by vehicle id (open addressing, made once), each holding the
// last word posted for its vehicle. The detection reader posts every sample;
// the state listener reads its vehicle's word at each step and hands the
// core what changed.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>

namespace rotorguard::controller {

class AlarmBoard {
 public:
  explicit AlarmBoard(std::size_t capacity = 4096)
      : capacity_(capacity), slots_(std::make_unique<Slot[]>(capacity)) {}

  // The vehicle's latest word; false (and counted) when every slot is
  // another vehicle's. Allocates nothing, takes no lock.
  bool post(std::uint32_t vehicle_id, std::uint64_t word) noexcept {
    const std::uint64_t key = std::uint64_t(vehicle_id) + 1;  // 0: free
    for (std::size_t probe = 0, i = index(vehicle_id); probe < capacity_; ++probe, i = (i + 1) % capacity_) {
      std::uint64_t seen = slots_[i].key.load(std::memory_order_acquire);
      if (seen == 0 && slots_[i].key.compare_exchange_strong(seen, key, std::memory_order_acq_rel)) seen = key;
      if (seen == key) {
        slots_[i].word.store(word, std::memory_order_release);
        return true;
      }
    }
    dropped_.fetch_add(1, std::memory_order_relaxed);
    return false;
  }

  // The vehicle's latest word, 0 when none came.
  std::uint64_t latest(std::uint32_t vehicle_id) const noexcept {
    const std::uint64_t key = std::uint64_t(vehicle_id) + 1;
    for (std::size_t probe = 0, i = index(vehicle_id); probe < capacity_; ++probe, i = (i + 1) % capacity_) {
      const std::uint64_t seen = slots_[i].key.load(std::memory_order_acquire);
      if (seen == 0) return 0;
      if (seen == key) return slots_[i].word.load(std::memory_order_acquire);
    }
    return 0;
  }

  std::uint64_t dropped() const noexcept { return dropped_.load(std::memory_order_relaxed); }

 private:
  struct Slot {
    std::atomic<std::uint64_t> key{0};
    std::atomic<std::uint64_t> word{0};
  };
  std::size_t index(std::uint32_t id) const noexcept { return (std::size_t(id) * 2654435761u) % capacity_; }

  std::size_t capacity_;
  std::unique_ptr<Slot[]> slots_;
  std::atomic<std::uint64_t> dropped_{0};
};

}  // namespace rotorguard::controller
