// The IMU ring between the DDS thread and the inference thread, on two real
// threads: every sample pushed arrives once, in order, whether the consumer
// spins or sleeps on the ring's wake-up; a full ring drops only what it counts.
// deploy/test.sh also runs this binary built with ThreadSanitizer.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <thread>
#include <vector>

#include "inference/imu_ring.hpp"

using rotorguard::inference::ImuIn;
using rotorguard::inference::ImuRing;

namespace {

#if defined(__SANITIZE_THREAD__)
constexpr std::uint64_t kSamples = 200'000;  // ThreadSanitizer runs ~10x slower
#else
constexpr std::uint64_t kSamples = 2'000'000;
#endif

ImuIn sample(std::uint64_t i) {
  ImuIn s;
  s.vehicle_id = static_cast<std::uint32_t>(i % 100);
  s.seq = i;
  s.stamp_ns = i * 2'000'000;
  for (int k = 0; k < 3; ++k) s.gyro[k] = double(i) + k, s.force[k] = -double(i) - k;
  return s;
}

// The payload is the one pushed for that seq (no torn copies).
bool intact(const ImuIn& s) {
  const ImuIn want = sample(s.seq);
  if (s.vehicle_id != want.vehicle_id || s.stamp_ns != want.stamp_ns) return false;
  for (int k = 0; k < 3; ++k)
    if (s.gyro[k] != want.gyro[k] || s.force[k] != want.force[k]) return false;
  return true;
}

// Consumer: pops until `n` samples (or the producer's end and an empty ring);
// sleeps on the ring's wake-up when it is empty, as rotorguard-inference does.
struct Received {
  std::uint64_t count = 0, out_of_order = 0, torn = 0, last = 0;
  bool any = false;
  void take(const ImuIn& s) {
    if (any && s.seq <= last) ++out_of_order;
    if (!intact(s)) ++torn;
    last = s.seq, any = true;
    ++count;
  }
};
Received consume(ImuRing& ring, const std::atomic<bool>& producer_done, std::uint64_t n, bool sleep) {
  Received r;
  ImuIn s;
  for (;;) {
    bool got = false;
    while (ring.pop(s)) {
      got = true;
      r.take(s);
    }
    if (r.count == n) break;
    if (!got && producer_done.load() && ring.empty()) break;
    if (sleep && ring.empty()) ring.wait(std::chrono::milliseconds(50));
  }
  return r;
}

}  // namespace

TEST(ImuRing, TwoThreadsLoseAndDuplicateNothingWhenTheProducerRetries) {
  for (const bool sleep : {false, true}) {
    ImuRing ring(1024);
    std::atomic<bool> done{false};
    std::uint64_t retries = 0;
    std::thread producer([&] {
      for (std::uint64_t i = 0; i < kSamples; ++i) {
        while (!ring.push(sample(i))) ++retries;  // the test's producer waits; the DDS thread never does
      }
      done.store(true);
    });
    const Received r = consume(ring, done, kSamples, sleep);
    producer.join();
    EXPECT_EQ(r.count, kSamples) << "sleep " << sleep;
    EXPECT_EQ(r.last, kSamples - 1);
    EXPECT_EQ(r.out_of_order, 0u);
    EXPECT_EQ(r.torn, 0u);
    EXPECT_EQ(ring.dropped_full(), retries) << "every refused push is counted";
    EXPECT_LE(ring.high_water(), 1024u);
    EXPECT_GT(ring.high_water(), 0u);
    EXPECT_TRUE(ring.empty());
  }
}

TEST(ImuRing, AFullRingDropsOnlyWhatItCounts) {
  // A producer that never waits (the DDS thread) against a consumer slowed
  // down: what arrives is in order and intact, and arrived + dropped = pushed.
  // The consumer starts only after 200 pushes, so the ring has filled at least
  // once whatever the threads' timing (ThreadSanitizer changes it a lot).
  ImuRing ring(64);
  std::atomic<bool> done{false}, go{false};
  std::uint64_t refused = 0;
  constexpr std::uint64_t n = kSamples / 10;
  std::thread producer([&] {
    for (std::uint64_t i = 0; i < n; ++i) {
      if (!ring.push(sample(i))) ++refused;
      if (i == 200) go.store(true);
      if (i % 4096 == 0) std::this_thread::yield();
    }
    done.store(true);
  });
  Received r;
  ImuIn s;
  while (!go.load()) std::this_thread::yield();
  for (;;) {
    if (ring.pop(s)) {
      r.take(s);
      for (volatile int spin = 0; spin < 200; ++spin) {
      }
      continue;
    }
    if (done.load() && ring.empty()) break;
    ring.wait(std::chrono::milliseconds(1));
  }
  producer.join();
  EXPECT_EQ(r.count + refused, n);
  EXPECT_EQ(ring.dropped_full(), refused);
  EXPECT_GT(refused, 0u) << "the slowed consumer should have let the ring fill";
  EXPECT_EQ(r.out_of_order, 0u);
  EXPECT_EQ(r.torn, 0u);
  EXPECT_EQ(ring.high_water(), 64u);
}

TEST(ImuRing, ASleepingConsumerWakesOnAPushNotOnItsTimeout) {
  // The consumer sleeps with a 10 s timeout; each of 200 pushes, one at a
  // time, must wake it: the whole exchange ends long before one timeout.
  ImuRing ring(16);
  std::atomic<std::uint64_t> seen{0};
  std::thread consumer([&] {
    ImuIn s;
    while (seen.load() < 200) {
      if (ring.pop(s)) {
        seen.store(s.seq + 1);
        continue;
      }
      ring.wait(std::chrono::seconds(10));
    }
  });
  const auto t0 = std::chrono::steady_clock::now();
  for (std::uint64_t i = 0; i < 200; ++i) {
    ASSERT_TRUE(ring.push(sample(i)));
    while (seen.load() <= i) std::this_thread::yield();
  }
  consumer.join();
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(10));
}
