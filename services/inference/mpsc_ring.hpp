// The hand-over between several producers (the foreign sources' readers, one
// per vehicle namespace, whose callbacks may run on different Fast DDS
// threads: a shared-memory and a UDP receive thread) and the inference thread
// (one consumer): one lane per producer, each lane a single-producer
// single-consumer boost::lockfree::spsc_queue like ImuRing's (its capacity
// fixed when the lane is added), which the consumer drains in turn, one sample
// per lane per turn. Behind ImuRing's interface (push counting drops, try_push,
// pop, peek, empty, wait, high-water mark), with the producer's lane as the
// first argument of push and try_push.
//
// Producers never wait for each other: a push touches only its own lane
// (wait-free: two loads, the copy, one store) and the shared wake-up flag.
// A producer is whatever calls push for a lane, and a lane's pushes must not
// overlap (one Fast DDS reader per lane: its listener runs on one thread at a
// time, which dds::Reader's take-on-loan buffers rely on too). Each push
// checks that contract with a claim on its lane (an exchange, never waited
// on): a push that finds the lane claimed by an overlapping push drops its
// sample and counts it (dropped_contended) instead of racing in the queue;
// a lane's pushes that run one after the other on different threads are
// ordered by that claim, whether or not the caller orders them.
//
// Lanes are added (add_lane) off the real-time path, while the producers and
// the consumer run: the lane is made, then published by a release store of
// the lane count that the consumer's scans load with acquire. A lane is never
// removed before the ring goes.
//
// Wake-up protocol (Dekker's, as ImuRing's): the consumer announces
// `sleeping`, then checks every lane once more before it sleeps on a
// semaphore; a producer pushes, then posts the semaphore only if the consumer
// announced it. Every write of `sleeping_` is a sequentially consistent
// read-modify-write, the consumer's reset after its sleep too (a plain store
// would end the release sequences of the producers' exchanges before it):
// so any producer's exchange that comes before the consumer's announcement
// in the flag's modification order synchronizes with the announcement (the
// consumer's last look at the lanes sees that push), and the first exchange
// after the announcement reads `true` and posts. With several producers, a
// producer whose exchange follows another producer's reads `false` and does
// not post: the consumer was already woken, and its next announcement comes
// after that exchange, so it sees the sample before it sleeps again. No
// sample waits for the timeout. The timeout runs on CLOCK_MONOTONIC.
//
// A full lane drops the newest sample and counts it: the producer never waits
// (push). try_push leaves the choice to the caller.
// services/inference/tests/ring_test.cpp runs several producers against one
// consumer (also under ThreadSanitizer in CI: deploy/test.sh).
#pragma once

#include <boost/lockfree/spsc_queue.hpp>
#include <semaphore.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdint>
#include <ctime>
#include <memory>
#include <stdexcept>
#include <type_traits>
#include <vector>

#include "inference/imu_ring.hpp"

namespace rotorguard::inference {

// T: ImuIn (the foreign IMU readers' lanes), CommandIn (their motor commands').
template <class T>
class BasicMpscRing {
  static_assert(std::is_trivially_copyable_v<T>, "a push copies the sample: no allocation, no exception");

  struct Lane;

 public:
  // A producer's handle on its lane (add_lane); pass it to push and try_push.
  class Producer {
   public:
    Producer() = default;
    explicit operator bool() const noexcept { return lane_ != nullptr; }

   private:
    friend class BasicMpscRing;
    explicit Producer(Lane* lane) noexcept : lane_(lane) {}
    Lane* lane_ = nullptr;
  };

  // Room for `max_lanes` lanes of `lane_capacity` samples each; no lane yet
  // (each is allocated by add_lane).
  BasicMpscRing(std::size_t lane_capacity, std::size_t max_lanes) : capacity_(lane_capacity), lanes_(max_lanes) {
    if (lane_capacity == 0) throw std::invalid_argument("inference ring: a lane needs room for a sample");
    if (sem_init(&wake_, 0, 0) != 0) throw std::runtime_error("inference ring: sem_init failed");
  }
  ~BasicMpscRing() { sem_destroy(&wake_); }
  BasicMpscRing(const BasicMpscRing&) = delete;
  BasicMpscRing& operator=(const BasicMpscRing&) = delete;

  // Setup: one thread at a time (not a Fast DDS callback, not the real-time
  // path: it allocates), while producers and the consumer run. A new lane for
  // one more producer, or an empty handle when max_lanes are taken. Throws
  // std::bad_alloc.
  Producer add_lane() {
    const std::size_t n = count_.load(std::memory_order_relaxed);  // only this thread writes it
    if (n == lanes_.size()) return {};
    lanes_[n] = std::make_unique<Lane>(capacity_);
    count_.store(n + 1, std::memory_order_release);  // the lane, then its publication
    return Producer(lanes_[n].get());
  }

  // Producer of `p`'s lane (its pushes one at a time). False, and counted,
  // when the lane is full or (a broken contract) another push on it overlaps.
  bool push(Producer p, const T& s) noexcept {
    const Pushed r = claim_and_push(*p.lane_, s);
    if (r == Pushed::kFull) p.lane_->full.fetch_add(1, std::memory_order_relaxed);
    return r == Pushed::kIn;
  }
  // Producer of `p`'s lane. False, and not counted, when the lane is full;
  // false and counted (dropped_contended) when another push on it overlaps.
  bool try_push(Producer p, const T& s) noexcept { return claim_and_push(*p.lane_, s) == Pushed::kIn; }

  // Consumer. The next sample of the next lane in turn that has one.
  bool pop(T& s) noexcept {
    const std::size_t n = count_.load(std::memory_order_acquire);
    for (std::size_t k = 0; k < n; ++k) {
      const std::size_t i = cursor_ + k < n ? cursor_ + k : cursor_ + k - n;
      if (lanes_[i]->queue.pop(s)) {
        cursor_ = i + 1 < n ? i + 1 : 0;
        return true;
      }
    }
    return false;
  }
  // Consumer. The sample the next pop() returns, or nullptr when there is none
  // yet (a lane before it in turn may fill in between: pop then returns that
  // lane's sample; it is a hint, for prefetching).
  const T* peek() noexcept {
    const std::size_t n = count_.load(std::memory_order_acquire);
    for (std::size_t k = 0; k < n; ++k) {
      const std::size_t i = cursor_ + k < n ? cursor_ + k : cursor_ + k - n;
      if (lanes_[i]->queue.read_available() > 0) return &lanes_[i]->queue.front();
    }
    return nullptr;
  }
  // Consumer.
  bool empty() const noexcept {
    const std::size_t n = count_.load(std::memory_order_acquire);
    for (std::size_t i = 0; i < n; ++i) {
      if (lanes_[i]->queue.read_available() > 0) return false;
    }
    return true;
  }
  // Consumer. Sleeps until a producer pushes or `max` passes; returns at once
  // if a lane is not empty.
  void wait(std::chrono::nanoseconds max) noexcept {
    wait(max, [] { return true; });
  }
  // The same, sleeping only when also_empty() too: the look at another ring
  // whose producers call wake() (the motor commands' lanes).
  template <class AlsoEmpty>
  void wait(std::chrono::nanoseconds max, AlsoEmpty&& also_empty) noexcept {
    sleeping_.exchange(true);  // before the last look at the lanes
    if (empty() && also_empty()) {
      sleep_on(wake_, max);
    }
    sleeping_.exchange(false);  // a read-modify-write: see the protocol above
  }
  // A producer of another ring whose samples this ring's consumer takes too
  // (wait's also_empty): wakes the consumer if it announced its sleep.
  void wake() noexcept {
    if (sleeping_.exchange(false)) sem_post(&wake_);
  }
  // Consumer: samples queued over all lanes.
  std::size_t read_available() const noexcept {
    std::size_t total = 0;
    const std::size_t n = count_.load(std::memory_order_acquire);
    for (std::size_t i = 0; i < n; ++i) total += lanes_[i]->queue.read_available();
    return total;
  }

  // Either side (and the setup thread).
  std::size_t capacity() const noexcept { return capacity_; }  // of each lane
  std::size_t max_lanes() const noexcept { return lanes_.size(); }
  std::size_t lanes() const noexcept { return count_.load(std::memory_order_acquire); }
  // Samples refused by full lanes, over all lanes.
  std::uint64_t dropped_full() const noexcept { return sum(&Lane::full); }
  // Samples refused because another push on their lane overlapped (producers
  // that broke the one-at-a-time contract); 0 with Fast DDS's readers.
  std::uint64_t dropped_contended() const noexcept { return sum(&Lane::contended); }
  // The most samples any one lane has held.
  std::uint64_t high_water() const noexcept {
    std::uint64_t most = 0;
    const std::size_t n = count_.load(std::memory_order_acquire);
    for (std::size_t i = 0; i < n; ++i) most = std::max(most, lanes_[i]->high_water.load(std::memory_order_relaxed));
    return most;
  }

 private:
  struct Lane {
    explicit Lane(std::size_t capacity) : queue(capacity) {}
    boost::lockfree::spsc_queue<T> queue;  // its indices on cache lines of their own
    // The producer's (written by no other thread, but for overlapping pushes).
    alignas(64) std::atomic<bool> claimed{false};
    std::atomic<std::uint64_t> full{0}, contended{0}, high_water{0};
  };

  // The lane's producer, holding its claim.
  enum class Pushed { kIn, kFull, kContended };
  // Claims the lane for one push (a claim already held is counted in
  // `contended`), pushes, releases it, and wakes the consumer on success.
  Pushed claim_and_push(Lane& lane, const T& s) noexcept {
    if (lane.claimed.exchange(true, std::memory_order_acquire)) {
      lane.contended.fetch_add(1, std::memory_order_relaxed);
      return Pushed::kContended;
    }
    const bool in = push_claimed(lane, s);
    lane.claimed.store(false, std::memory_order_release);
    if (!in) return Pushed::kFull;
    wake();
    return Pushed::kIn;
  }
  bool push_claimed(Lane& lane, const T& s) noexcept {
    if (!lane.queue.push(s)) return false;
    const std::uint64_t queued = capacity_ - lane.queue.write_available();
    if (queued > lane.high_water.load(std::memory_order_relaxed)) {
      lane.high_water.store(queued, std::memory_order_relaxed);
    }
    return true;
  }
  std::uint64_t sum(std::atomic<std::uint64_t> Lane::*counter) const noexcept {
    std::uint64_t total = 0;
    const std::size_t n = count_.load(std::memory_order_acquire);
    for (std::size_t i = 0; i < n; ++i) total += ((*lanes_[i]).*counter).load(std::memory_order_relaxed);
    return total;
  }

  std::size_t capacity_;
  std::vector<std::unique_ptr<Lane>> lanes_;  // [0, count_) published; the rest null
  std::atomic<std::size_t> count_{0};
  std::size_t cursor_ = 0;                    // the consumer's: the lane whose turn is next
  alignas(64) std::atomic<bool> sleeping_{false};
  sem_t wake_{};
};

using MpscRing = BasicMpscRing<ImuIn>;
using CommandLanes = BasicMpscRing<CommandIn>;

}  // namespace rotorguard::inference
