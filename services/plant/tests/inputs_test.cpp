// The plant's rules for what comes in (inputs.hpp), driven with plain structs
// and threads, no DDS: the lockstep barrier, the realtime failsafe, which
// fault and wind events are accepted and when a scenario is complete.
#include <gtest/gtest.h>

#include <atomic>
#include <thread>

#include "plant/inputs.hpp"

namespace rotorguard::plant {
namespace {

using namespace std::chrono_literals;

dynamics::MotorCommands u(double x) { return {x, x, x, x}; }

TEST(CommandBoard, TheBarrierOpensWhenTheLastFlyingVehiclesCommandForTheStampIsIn) {
  CommandBoard board(3);
  std::atomic<bool> stop{false};
  const auto flying = [](std::size_t slot) { return slot != 2; };  // slot 2 has crashed: owes nothing
  std::atomic<int> sent{0};
  std::thread controller([&] {
    std::this_thread::sleep_for(20ms);
    {
      CommandBoard::Batch in(board);
      EXPECT_TRUE(in.put(0, 4'000'000, u(0.5)));
      EXPECT_FALSE(in.put(0, 4'000'000, u(0.9))) << "a duplicate";
      EXPECT_TRUE(in.put(1, 0, u(0.1))) << "an older stamp is taken but does not pay for this one";
    }
    sent = 1;
    std::this_thread::sleep_for(20ms);
    sent = 2;
    CommandBoard::Batch in(board);
    in.put(1, 4'000'000, u(0.6));
  });
  EXPECT_EQ(board.wait_for(4'000'000, flying, stop, 10s), CommandBoard::Wait::kReady);
  EXPECT_EQ(sent.load(), 2) << "opened before vehicle 1's command";
  controller.join();
  std::vector<dynamics::MotorCommands> used(3, u(-1));
  std::vector<CommandBoard::FailsafeChange> changes;
  board.apply(flying, [&](std::size_t i, const dynamics::MotorCommands& c, bool) { used[i] = c; }, std::nullopt,
              CommandBoard::Clock::now(), changes);
  EXPECT_EQ(used[0], u(0.5)) << "the first of two commands of one stamp";
  EXPECT_EQ(used[1], u(0.6));
  EXPECT_EQ(used[2], u(-1)) << "a slot without a command is left alone";
  EXPECT_TRUE(changes.empty());
}

TEST(CommandBoard, ATimeoutNamesTheVehiclesThatOweAndAStopEndsTheWait) {
  CommandBoard board(4);
  std::atomic<bool> stop{false};
  {
    CommandBoard::Batch in(board);
    in.put(1, 8, u(0.2));
  }
  std::vector<std::size_t> owing;
  EXPECT_EQ(board.wait_for(8, [](std::size_t) { return true; }, stop, 60ms, &owing), CommandBoard::Wait::kTimedOut);
  EXPECT_EQ(owing, (std::vector<std::size_t>{0, 2, 3}));
  std::thread stopper([&] {
    std::this_thread::sleep_for(30ms);
    stop = true;
  });
  EXPECT_EQ(board.wait_for(8, [](std::size_t) { return true; }, stop, 10s), CommandBoard::Wait::kStopped);
  stopper.join();
  EXPECT_EQ(board.wait_for(8, [](std::size_t s) { return s == 1; }, stop, 0s), CommandBoard::Wait::kReady)
      << "nothing owed: ready at once";
}

TEST(CommandBoard, TheFailsafeCutsASilentFlyingVehicleOnceAndLetsItGoWhenCommandsReturn) {
  CommandBoard board(2);
  {
    CommandBoard::Batch in(board);
    in.put(0, 4, u(0.7));
    in.put(1, 4, u(0.7));
  }
  const auto t0 = CommandBoard::Clock::now();
  const auto hold = std::chrono::duration<double>(0.5);
  std::vector<dynamics::MotorCommands> used(2);
  std::vector<CommandBoard::FailsafeChange> changes;
  const auto use = [&](std::size_t i, const dynamics::MotorCommands& c, bool) { used[i] = c; };
  const auto flying = [](std::size_t slot) { return slot == 0; };  // slot 1 landed: never cut
  board.apply(flying, use, hold, t0 + 400ms, changes);
  EXPECT_EQ(used[0], u(0.7));
  EXPECT_TRUE(changes.empty());
  board.apply(flying, use, hold, t0 + 600ms, changes);
  EXPECT_EQ(used[0], u(0.0)) << "held past command_hold: motors off";
  EXPECT_EQ(used[1], u(0.7));
  ASSERT_EQ(changes.size(), 1u);
  EXPECT_EQ(changes[0].slot, 0u);
  EXPECT_TRUE(changes[0].on);
  EXPECT_NEAR(changes[0].silent_s, 0.6, 0.05);
  changes.clear();
  board.apply(flying, use, hold, t0 + 900ms, changes);
  EXPECT_TRUE(changes.empty()) << "said once per silence";
  {
    CommandBoard::Batch in(board);
    in.put(0, 8, u(0.4));
  }
  board.apply(flying, use, hold, CommandBoard::Clock::now(), changes);
  EXPECT_EQ(used[0], u(0.4));
  ASSERT_EQ(changes.size(), 1u);
  EXPECT_FALSE(changes[0].on);
  changes.clear();
  board.apply(flying, use, std::nullopt, t0 + 1h, changes);
  EXPECT_EQ(used[0], u(0.4)) << "lockstep has no failsafe";
  EXPECT_TRUE(changes.empty());
}

ScenarioInbox::Fault fault(std::uint32_t vehicle, std::uint32_t event, int rotor, double severity) {
  ScenarioInbox::Fault f{vehicle, event, {}};
  f.fault.condition = dynamics::FaultCondition::kAbrupt;
  f.fault.rotor = rotor;
  f.fault.severity = severity;
  return f;
}

ScenarioInbox::Wind wind(std::uint32_t vehicle, std::uint32_t event, std::uint64_t at_ns, double speed) {
  ScenarioInbox::Wind w{vehicle, event, at_ns, {}};
  w.wind.speed = speed;
  return w;
}

TEST(ScenarioInbox, EachEventCountsOnceAndOnlyThisPlantsVehiclesAreKept) {
  ScenarioInbox in;
  EXPECT_FALSE(in.complete());
  EXPECT_EQ(in.progress(), "no fault injector's manifest");
  in.set_manifest({"family-0007", 3, 1});
  EXPECT_TRUE(in.offer(fault(1, 10, 2, 0.3), true));
  EXPECT_FALSE(in.offer(fault(1, 10, 2, 0.3), true)) << "a repeat (latched samples come again)";
  EXPECT_TRUE(in.offer(fault(9, 11, 1, 0.5), false)) << "another plant's vehicle: counted, not kept";
  EXPECT_FALSE(in.complete());
  EXPECT_EQ(in.progress(), "scenario 'family-0007' incomplete: 2 of 3 fault and 0 of 1 wind events");
  EXPECT_TRUE(in.offer(fault(1, 12, 7, 0.3), true));
  EXPECT_TRUE(in.offer(wind(1, 13, 5'000'000'000, 4.0), true));
  EXPECT_TRUE(in.complete());
  const auto faults = in.take_faults();
  ASSERT_EQ(faults.size(), 2u);
  EXPECT_EQ(faults[0].event_id, 10u);
  EXPECT_EQ(faults[1].event_id, 12u);
  EXPECT_TRUE(in.take_faults().empty()) << "taken once";
}

TEST(ScenarioInbox, AFaultOutsideRotorsOneToFourOrSeverityZeroToOneIsRefusedWithTheReason) {
  EXPECT_EQ(ScenarioInbox::refusal(fault(1, 1, 1, 0.0).fault), "");
  EXPECT_EQ(ScenarioInbox::refusal(fault(1, 1, 4, 1.0).fault), "");
  EXPECT_EQ(ScenarioInbox::refusal(fault(1, 1, 0, 0.5).fault), "rotor 0 is not 1-4");
  EXPECT_EQ(ScenarioInbox::refusal(fault(1, 1, 5, 0.5).fault), "rotor 5 is not 1-4");
  EXPECT_EQ(ScenarioInbox::refusal(fault(1, 1, 2, 1.5).fault), "severity 1.5 is not in [0, 1]");
  EXPECT_NE(ScenarioInbox::refusal(fault(1, 1, 2, std::nan("")).fault), "");
}

TEST(ScenarioInbox, AWindChangeIsDueFromTheFirstStepAtOrAfterItsTime) {
  ScenarioInbox in;
  in.offer(wind(1, 1, 2'000'000'000, 3.0), true);
  in.offer(wind(2, 2, 1'000'000'000, 6.0), true);
  in.offer(wind(3, 3, 1'000'000'000, 9.0), false);
  EXPECT_TRUE(in.take_due_winds(999'999'999).empty());
  auto due = in.take_due_winds(1'000'000'000);
  ASSERT_EQ(due.size(), 1u);
  EXPECT_EQ(due[0].vehicle_id, 2u);
  EXPECT_TRUE(in.take_due_winds(1'500'000'000).empty());
  due = in.take_due_winds(3'000'000'000);
  ASSERT_EQ(due.size(), 1u);
  EXPECT_DOUBLE_EQ(due[0].wind.speed, 3.0);
}

}  // namespace
}  // namespace rotorguard::plant
