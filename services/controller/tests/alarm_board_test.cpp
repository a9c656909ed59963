// The alarm board on its own: the words by stamp that a lockstep controller
// acts on, and a reader beside a writer that runs ahead of it.
#include <gtest/gtest.h>

#include <atomic>
#include <thread>

#include "allocation_counter.hpp"
#include "controller/alarm_board.hpp"

namespace rotorguard::controller {
namespace {

std::uint64_t word_of(std::uint64_t stamp) { return stamp * 7 + 1; }

TEST(AlarmBoard, AWordIsTheNewestStampedAtOrBeforeTheAskedTime) {
  AlarmBoard board(8);
  std::uint64_t newest = 0;
  EXPECT_EQ(board.latest(3), 0u);
  EXPECT_FALSE(board.newest_stamp(3, newest));
  EXPECT_EQ(board.word_at(3, 100), 0u) << "nothing posted";
  for (std::uint64_t t = 10; t <= 100; t += 10) ASSERT_TRUE(board.post(3, t, word_of(t)));
  ASSERT_TRUE(board.post(4, 55, 99));
  EXPECT_EQ(board.latest(3), word_of(100));
  ASSERT_TRUE(board.newest_stamp(3, newest));
  EXPECT_EQ(newest, 100u);
  EXPECT_EQ(board.word_at(3, 100), word_of(100));
  EXPECT_EQ(board.word_at(3, 1000), word_of(100)) << "ahead of every detection: the newest";
  EXPECT_EQ(board.word_at(3, 59), word_of(50)) << "between two: the earlier";
  EXPECT_EQ(board.word_at(3, 10), word_of(10));
  EXPECT_EQ(board.word_at(3, 9), 0u) << "before the first";
  EXPECT_EQ(board.word_at(4, 60), 99u) << "another vehicle's slot";
  for (std::uint64_t t = 110; t < 110 + 10 * AlarmBoard::kHistory; t += 10) board.post(3, t, word_of(t));
  EXPECT_EQ(board.word_at(3, 100), 0u) << "older than the history holds";
  EXPECT_EQ(board.word_at(3, 260), word_of(260));
  EXPECT_EQ(board.word_at(3, 125), word_of(120)) << "the oldest it holds";
  EXPECT_EQ(board.word_at(3, 115), 0u) << "the entry the next post overwrites is not read";
}

TEST(AlarmBoard, AFullTableRefusesANewVehicleAndCountsIt) {
  AlarmBoard board(2);
  EXPECT_TRUE(board.post(1, 1, 1));
  EXPECT_TRUE(board.post(2, 1, 2));
  EXPECT_FALSE(board.post(3, 1, 3));
  EXPECT_EQ(board.dropped(), 1u);
  EXPECT_EQ(board.latest(3), 0u);
  EXPECT_EQ(board.latest(2), 2u);
}

TEST(AlarmBoard, AReaderBesideAWriterNeverSeesAWordOfAnotherStamp) {
  AlarmBoard board(16);
  constexpr std::uint64_t kPosts = 400000, kBurst = 1000;
  std::atomic<bool> done{false};
  std::atomic<std::uint64_t> checked{0};
  // The writer posts in bursts and lets the reader check once between two,
  // so that they interleave however the machine schedules them.
  std::thread writer([&] {
    for (std::uint64_t t = 1; t <= kPosts; ++t) {
      board.post(5, t, word_of(t));
      if (t % kBurst == 0) {
        while (checked.load() < t / kBurst) std::this_thread::yield();
      }
    }
    done.store(true);
  });
  std::uint64_t wrong = 0;
  while (!done.load()) {
    std::uint64_t newest = 0;
    if (!board.newest_stamp(5, newest) || newest < 4) continue;
    const std::uint64_t target = newest - 3;  // within the history unless the writer laps it meanwhile
    const std::uint64_t w = board.word_at(5, target);
    if (w == 0) continue;  // overwritten meanwhile: too old now
    wrong += w != word_of(target);  // stamps are 1, 2, 3...: the entry stamped at target itself
    checked.fetch_add(1);
  }
  writer.join();
  EXPECT_EQ(wrong, 0u) << "of " << checked.load();
  EXPECT_GE(checked.load(), kPosts / kBurst);
  EXPECT_EQ(board.word_at(5, kPosts - 3), word_of(kPosts - 3));
}

TEST(AlarmBoard, PostingAndReadingAllocateNothing) {
  if (!ROTORGUARD_COUNT_ALLOCATIONS) GTEST_SKIP() << "sanitizer build";
  AlarmBoard board(64);
  board.post(9, 1, 1);
  std::uint64_t sum = 0;
  const long allocations = testing::allocations_in([&] {
    for (std::uint64_t t = 2; t < 200; ++t) {
      board.post(9, t, word_of(t));
      sum += board.word_at(9, t - 2) + board.latest(9);
    }
  });
  EXPECT_EQ(allocations, 0);
  EXPECT_GT(sum, 0u);
}

}  // namespace
}  // namespace rotorguard::controller
