// The hand-over between Fast DDS's listener thread (one producer) and the
// inference thread (one consumer): boost::lockfree::spsc_queue, its capacity
// fixed at start, plus a wake-up so that the consumer can sleep while the ring
// is empty without the producer ever waiting or taking a lock.
//
// Wake-up protocol (Dekker's): the consumer announces `sleeping`, then checks
// the ring once more before it sleeps on a semaphore; the producer pushes,
// then posts the semaphore only if the consumer announced it. Each side's
// access to `sleeping_` is a sequentially consistent read-modify-write (a full
// barrier: the queue's own stores are only release, and ThreadSanitizer does
// not model standalone fences), so either the consumer sees the new sample or
// the producer sees the announcement: no sample waits for the timeout.
// The timeout runs on CLOCK_MONOTONIC (sem_clockwait): a step of the wall
// clock does not stretch it.
//
// A model that reads the motor commands gets them on lanes of their own
// (mpsc_ring.hpp's CommandLanes: the command reader's listener may run on
// another thread than the IMU's), whose producer wakes this ring's consumer (wake()); the
// consumer's last look before it sleeps covers both rings (wait's
// also_empty), and every write of `sleeping_` is a read-modify-write, so the
// two producers' wake-ups are ordered as MpscRing's lanes' are.
//
// A full ring drops the newest sample and counts it: the producer never waits
// (push). try_push leaves the choice to the caller: the node's lossless mode
// (--when-full wait, lockstep runs) retries it, so that back-pressure reaches
// the plant's keep-all writer instead of a sample being lost.
// services/inference/tests/ring_test.cpp runs both sides on two threads (also
// under ThreadSanitizer in CI: deploy/test.sh).
#pragma once

#include <boost/lockfree/spsc_queue.hpp>
#include <semaphore.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdint>
#include <ctime>
#include <stdexcept>

namespace rotorguard::inference {

// Waits on `sem` until it is posted or `max` has passed on the monotonic
// clock (a signal's EINTR waits on): the rings' consumer side.
inline void sleep_on(sem_t& sem, std::chrono::nanoseconds max) noexcept {
  timespec until{};
  clock_gettime(CLOCK_MONOTONIC, &until);
  const auto ns = static_cast<long>(max.count());
  until.tv_sec += ns / 1'000'000'000;
  until.tv_nsec += ns % 1'000'000'000;
  if (until.tv_nsec >= 1'000'000'000) until.tv_sec += 1, until.tv_nsec -= 1'000'000'000;
  while (sem_clockwait(&sem, CLOCK_MONOTONIC, &until) != 0 && errno == EINTR) {
  }
}

// A motor command of one vehicle for a model that reads them (u1..u4): its
// four normalised commands (0-1), stamped on the vehicle's IMU clock with the
// stamp of the IMU sample (state) it answers.
struct CommandIn {
  std::uint32_t vehicle_id = 0;
  std::uint64_t stamp_ns = 0;
  float u[4] = {};
};

struct ImuIn {
  std::uint32_t vehicle_id = 0;
  std::uint64_t seq = 0, stamp_ns = 0;
  double gyro[3] = {}, force[3] = {};
  std::int64_t source_wall_ns = 0;  // the writer's DDS source timestamp (wall clock)
  std::uint8_t clipped = 0;         // axes its source flagged clipped: gyro x, y, z in bits 0-2, accelerometer 3-5
  // -1: an IMU sample. 0 or 1: instead a report of the vehicle's flight phase
  // at stamp_ns (on the ground, airborne), on the phase ring (Engine::flight_phase).
  std::int8_t phase = -1;
};

template <class T>
class SpscRing {
 public:
  explicit SpscRing(std::size_t capacity) : capacity_(capacity), queue_(capacity) {
    if (sem_init(&wake_, 0, 0) != 0) throw std::runtime_error("inference ring: sem_init failed");
  }
  ~SpscRing() { sem_destroy(&wake_); }
  SpscRing(const SpscRing&) = delete;
  SpscRing& operator=(const SpscRing&) = delete;

  // Producer. False (and counted) when the ring is full.
  bool push(const T& s) noexcept {
    if (try_push(s)) return true;
    full_.fetch_add(1, std::memory_order_relaxed);
    return false;
  }
  // Producer. False, and not counted, when the ring is full.
  bool try_push(const T& s) noexcept {
    if (!queue_.push(s)) return false;
    const std::uint64_t queued = capacity_ - queue_.write_available();
    if (queued > high_water_.load(std::memory_order_relaxed)) high_water_.store(queued, std::memory_order_relaxed);
    wake();
    return true;
  }
  // A producer of another ring whose samples this ring's consumer takes too
  // (wait's also_empty): wakes the consumer if it announced its sleep.
  void wake() noexcept {
    if (sleeping_.exchange(false)) sem_post(&wake_);
  }

  // Consumer.
  bool pop(T& s) noexcept { return queue_.pop(s); }
  // The sample the next pop() returns, or nullptr when there is none yet.
  const T* peek() noexcept { return queue_.read_available() > 0 ? &queue_.front() : nullptr; }
  bool empty() const noexcept { return queue_.read_available() == 0; }
  std::size_t read_available() const noexcept { return queue_.read_available(); }
  // Sleeps until the producer pushes or `max` passes; returns at once if the
  // ring is not empty.
  void wait(std::chrono::nanoseconds max) noexcept {
    wait(max, [] { return true; });
  }
  // The same, sleeping only when also_empty() too: the look at another ring
  // whose producer calls wake() (Dekker's protocol covers both).
  template <class AlsoEmpty>
  void wait(std::chrono::nanoseconds max, AlsoEmpty&& also_empty) noexcept {
    sleeping_.exchange(true);  // before the last look at the rings
    if (empty() && also_empty()) {
      sleep_on(wake_, max);
    }
    sleeping_.exchange(false);
  }

  // Either side.
  std::size_t capacity() const noexcept { return capacity_; }
  std::uint64_t dropped_full() const noexcept { return full_.load(std::memory_order_relaxed); }
  std::uint64_t high_water() const noexcept { return high_water_.load(std::memory_order_relaxed); }

 private:
  std::size_t capacity_;
  boost::lockfree::spsc_queue<T> queue_;
  std::atomic<std::uint64_t> full_{0}, high_water_{0};
  std::atomic<bool> sleeping_{false};
  sem_t wake_{};
};

using ImuRing = SpscRing<ImuIn>;

}  // namespace rotorguard::inference
