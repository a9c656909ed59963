// The IMU ring between the DDS thread and the inference thread, on two real
// threads: every sample pushed arrives once, in order, whether the consumer
// spins or sleeps on the ring's wake-up; a full ring drops only what it counts.
// The same of the foreign sources' ring (MpscRing: a lane per reader) with
// several producer threads against one consumer.
// deploy/test.sh also runs this binary built with ThreadSanitizer.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <thread>
#include <utility>
#include <vector>

#include "inference/imu_ring.hpp"
#include "inference/mpsc_ring.hpp"

using rotorguard::inference::ImuIn;
using rotorguard::inference::ImuRing;
using rotorguard::inference::MpscRing;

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

// ---- MpscRing: several producers, one consumer.

namespace {

// Producer p's i-th sample: vehicle p, seq i (the payload as sample(i)).
ImuIn lane_sample(std::uint32_t p, std::uint64_t i) {
  ImuIn s = sample(i);
  s.vehicle_id = p;
  return s;
}
bool lane_intact(const ImuIn& s) {
  ImuIn want = sample(s.seq);
  want.vehicle_id = s.vehicle_id;
  if (s.stamp_ns != want.stamp_ns) return false;
  for (int k = 0; k < 3; ++k)
    if (s.gyro[k] != want.gyro[k] || s.force[k] != want.force[k]) return false;
  return true;
}

// What the consumer saw of each producer: each producer's samples in order
// (so none twice), intact; the longest single wait on the ring.
struct PerProducer {
  explicit PerProducer(std::size_t producers) : count(producers), next(producers), out_of_order(producers) {}
  std::vector<std::uint64_t> count, next, out_of_order;
  std::uint64_t torn = 0, foreign = 0, total = 0;
  std::chrono::nanoseconds longest_wait{0};
  void take(const ImuIn& s) {
    ++total;
    if (s.vehicle_id >= count.size()) {
      ++foreign;
      return;
    }
    const std::size_t p = s.vehicle_id;
    if (s.seq < next[p]) ++out_of_order[p];
    next[p] = s.seq + 1;
    if (!lane_intact(s)) ++torn;
    ++count[p];
  }
};

// Pops until `n` samples (or every producer's end and empty lanes), sleeping
// on the ring's wake-up with `timeout` whenever the lanes are empty.
PerProducer consume_lanes(MpscRing& ring, std::size_t producers, const std::atomic<std::size_t>& producers_done,
                          std::uint64_t n, std::chrono::nanoseconds timeout) {
  PerProducer r(producers);
  ImuIn s;
  for (;;) {
    bool got = false;
    while (ring.pop(s)) {
      got = true;
      r.take(s);
    }
    if (r.total >= n) break;
    if (!got && producers_done.load() == producers && ring.empty()) break;
    if (ring.empty()) {
      const auto t0 = std::chrono::steady_clock::now();
      ring.wait(timeout);
      r.longest_wait = std::max<std::chrono::nanoseconds>(r.longest_wait, std::chrono::steady_clock::now() - t0);
    }
  }
  return r;
}

constexpr std::size_t kProducers = 3;

}  // namespace

TEST(MpscRing, ProducersOnTheirOwnLanesLoseAndDuplicateNothingWhenTheyRetry) {
  // Three producers, each on its own lane, retry a full lane (the test's; the
  // DDS threads never do); the consumer sleeps on the wake-up with a timeout
  // far longer than the whole run: every sample arrives once, in its
  // producer's order, and no wait lasts its timeout (a lost wake-up would).
  // Lanes are added while the consumer already scans them.
  constexpr std::uint64_t per = kSamples / kProducers;
  constexpr auto kTimeout = std::chrono::seconds(30);
  MpscRing ring(256, 8);
  std::atomic<std::size_t> done{0};
  PerProducer r(kProducers);
  std::thread consumer([&] { r = consume_lanes(ring, kProducers, done, per * kProducers, kTimeout); });
  std::vector<MpscRing::Producer> lanes;
  for (std::size_t p = 0; p < kProducers; ++p) lanes.push_back(ring.add_lane());
  std::vector<std::uint64_t> retries(kProducers, 0);
  std::vector<std::thread> producers;
  const auto t0 = std::chrono::steady_clock::now();
  for (std::size_t p = 0; p < kProducers; ++p) {
    producers.emplace_back([&, p] {
      for (std::uint64_t i = 0; i < per; ++i) {
        while (!ring.push(lanes[p], lane_sample(std::uint32_t(p), i))) ++retries[p];
        if (i % 4096 == 0) std::this_thread::yield();
      }
      done.fetch_add(1);
    });
  }
  for (auto& t : producers) t.join();
  consumer.join();
  const auto took = std::chrono::steady_clock::now() - t0;
  std::uint64_t all_retries = 0;
  for (std::size_t p = 0; p < kProducers; ++p) {
    EXPECT_EQ(r.count[p], per) << "producer " << p;
    EXPECT_EQ(r.next[p], per) << "producer " << p;
    EXPECT_EQ(r.out_of_order[p], 0u) << "producer " << p;
    all_retries += retries[p];
  }
  EXPECT_EQ(r.torn, 0u);
  EXPECT_EQ(r.foreign, 0u);
  EXPECT_EQ(ring.dropped_full(), all_retries) << "every refused push is counted";
  EXPECT_EQ(ring.dropped_contended(), 0u);
  EXPECT_LT(r.longest_wait, std::chrono::seconds(5)) << "a wait ran into its timeout: a wake-up was lost";
  EXPECT_LT(took, kTimeout);
  EXPECT_LE(ring.high_water(), 256u);
  EXPECT_GT(ring.high_water(), 0u);
  EXPECT_EQ(ring.lanes(), kProducers);
  EXPECT_TRUE(ring.empty());
}

TEST(MpscRing, FullLanesDropOnlyWhatTheyCount) {
  // Producers that never wait (the DDS threads) against a consumer slowed
  // down: what arrives is in order and intact, and per producer arrived +
  // refused = pushed. The consumer starts once every producer has pushed 200
  // (lanes of 64): each lane has filled at least once.
  constexpr std::uint64_t per = kSamples / 10 / kProducers;
  MpscRing ring(64, kProducers);
  std::vector<MpscRing::Producer> lanes;
  for (std::size_t p = 0; p < kProducers; ++p) lanes.push_back(ring.add_lane());
  std::atomic<std::size_t> done{0}, ready{0};
  std::vector<std::uint64_t> refused(kProducers, 0);
  std::vector<std::thread> producers;
  for (std::size_t p = 0; p < kProducers; ++p) {
    producers.emplace_back([&, p] {
      for (std::uint64_t i = 0; i < per; ++i) {
        if (!ring.push(lanes[p], lane_sample(std::uint32_t(p), i))) ++refused[p];
        if (i == 200) ready.fetch_add(1);
        if (i % 4096 == 0) std::this_thread::yield();
      }
      done.fetch_add(1);
    });
  }
  while (ready.load() < kProducers) std::this_thread::yield();
  PerProducer r(kProducers);
  ImuIn s;
  for (;;) {
    if (ring.pop(s)) {
      r.take(s);
      for (volatile int spin = 0; spin < 200; ++spin) {
      }
      continue;
    }
    if (done.load() == kProducers && ring.empty()) break;
    ring.wait(std::chrono::milliseconds(1));
  }
  for (auto& t : producers) t.join();
  std::uint64_t all_refused = 0;
  for (std::size_t p = 0; p < kProducers; ++p) {
    EXPECT_EQ(r.count[p] + refused[p], per) << "producer " << p;
    EXPECT_GT(refused[p], 0u) << "producer " << p << ": its lane should have filled";
    EXPECT_EQ(r.out_of_order[p], 0u) << "producer " << p;
    all_refused += refused[p];
  }
  EXPECT_EQ(ring.dropped_full(), all_refused);
  EXPECT_EQ(ring.dropped_contended(), 0u);
  EXPECT_EQ(r.torn, 0u);
  EXPECT_EQ(ring.high_water(), 64u);
}

TEST(MpscRing, ASleepingConsumerWakesOnEachProducersPush) {
  // Three producers push one sample each at the same time, then wait until
  // the consumer has seen theirs, 200 rounds; the consumer sleeps with a 10 s
  // timeout. A push whose wake-up is left to another producer's (that read
  // the consumer's announcement first) must still be seen before the
  // consumer sleeps again: the whole exchange ends long before one timeout.
  constexpr std::uint64_t kRounds = 200;
  MpscRing ring(16, kProducers);
  std::vector<MpscRing::Producer> lanes;
  for (std::size_t p = 0; p < kProducers; ++p) lanes.push_back(ring.add_lane());
  std::vector<std::atomic<std::uint64_t>> seen(kProducers);
  std::atomic<std::uint64_t> round{0};
  std::thread consumer([&] {
    ImuIn s;
    std::uint64_t total = 0;
    while (total < kRounds * kProducers) {
      if (ring.pop(s)) {
        seen[s.vehicle_id].store(s.seq + 1);
        ++total;
        continue;
      }
      ring.wait(std::chrono::seconds(10));
    }
  });
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<std::thread> producers;
  std::atomic<std::size_t> at_round{0};
  for (std::size_t p = 0; p < kProducers; ++p) {
    producers.emplace_back([&, p] {
      for (std::uint64_t i = 0; i < kRounds; ++i) {
        // The producers start each round together (the last to arrive opens it).
        if (at_round.fetch_add(1) + 1 == (i + 1) * kProducers) round.store(i + 1);
        while (round.load() <= i) std::this_thread::yield();
        ASSERT_TRUE(ring.push(lanes[p], lane_sample(std::uint32_t(p), i)));
        while (seen[p].load() <= i) std::this_thread::yield();
      }
    });
  }
  for (auto& t : producers) t.join();
  consumer.join();
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(10));
}

TEST(MpscRing, OverlappingPushesOnOneLaneAreCountedNotRaced) {
  // A broken contract (two threads on one lane at once): a push that finds
  // its lane claimed drops its sample and counts it, so that every sample
  // still arrives once or is counted, intact (and ThreadSanitizer finds no
  // race in the queue).
  constexpr std::uint64_t per = kSamples / 20;
  MpscRing ring(1024, 1);
  const MpscRing::Producer lane = ring.add_lane();
  std::atomic<std::size_t> done{0};
  std::vector<std::uint64_t> refused(2, 0);
  std::vector<std::thread> producers;
  for (std::uint32_t p = 0; p < 2; ++p) {
    producers.emplace_back([&, p] {
      for (std::uint64_t i = 0; i < per; ++i) {
        if (!ring.push(lane, lane_sample(p, i))) ++refused[p];
      }
      done.fetch_add(1);
    });
  }
  const PerProducer r = consume_lanes(ring, 2, done, 2 * per, std::chrono::milliseconds(1));
  for (auto& t : producers) t.join();
  for (std::uint32_t p = 0; p < 2; ++p) {
    EXPECT_EQ(r.count[p] + refused[p], per) << "producer " << p;
    EXPECT_EQ(r.out_of_order[p], 0u) << "producer " << p;
  }
  EXPECT_EQ(ring.dropped_full() + ring.dropped_contended(), refused[0] + refused[1]);
  EXPECT_EQ(r.torn, 0u);
}

TEST(MpscRing, PeekShowsWhatPopReturnsTheLanesInTurn) {
  MpscRing ring(4, 3);
  EXPECT_EQ(ring.peek(), nullptr);
  EXPECT_TRUE(ring.empty());
  ImuIn s;
  EXPECT_FALSE(ring.pop(s)) << "no lane yet";
  const MpscRing::Producer a = ring.add_lane(), b = ring.add_lane(), c = ring.add_lane();
  EXPECT_FALSE(ring.add_lane()) << "max_lanes taken";
  for (std::uint64_t i = 0; i < 3; ++i) ASSERT_TRUE(ring.push(a, lane_sample(0, i)));
  ASSERT_TRUE(ring.push(c, lane_sample(2, 0)));
  ASSERT_TRUE(ring.try_push(c, lane_sample(2, 1)));
  // One sample per lane per turn: a0 c0 a1 c1 a2 (b is empty).
  const std::pair<std::uint32_t, std::uint64_t> want[] = {{0, 0}, {2, 0}, {0, 1}, {2, 1}, {0, 2}};
  for (const auto& [vehicle, seq] : want) {
    const ImuIn* next = ring.peek();
    ASSERT_NE(next, nullptr);
    EXPECT_EQ(next->vehicle_id, vehicle);
    EXPECT_EQ(next->seq, seq);
    ASSERT_TRUE(ring.pop(s));
    EXPECT_EQ(s.vehicle_id, vehicle);
    EXPECT_EQ(s.seq, seq);
  }
  EXPECT_FALSE(ring.pop(s));
  EXPECT_EQ(ring.peek(), nullptr);
  EXPECT_TRUE(ring.empty());
  // A full lane refuses the rest: push counts it, try_push does not; the others still take theirs.
  for (std::uint64_t i = 0; i < 4; ++i) ASSERT_TRUE(ring.push(b, lane_sample(1, i)));
  EXPECT_FALSE(ring.push(b, lane_sample(1, 4)));
  EXPECT_FALSE(ring.try_push(b, lane_sample(1, 5)));
  EXPECT_TRUE(ring.push(a, lane_sample(0, 3)));
  EXPECT_EQ(ring.dropped_full(), 1u);
  EXPECT_EQ(ring.high_water(), 4u);
  EXPECT_EQ(ring.capacity(), 4u);
  EXPECT_FALSE(ring.empty());
}
