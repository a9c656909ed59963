// What comes into the plant from outside and the rules that decide what it
// does with it, without DDS (the adapter, plant_node.hpp, converts the
// samples and forwards them here):
//  - CommandBoard: each vehicle's newest motor command; the lockstep barrier
//    (step k+1 only once every flying vehicle's command for step k came in);
//    the realtime failsafe (a command older than command_hold is replaced by
//    motors off, once per silence, until commands come again);
//  - ScenarioInbox: which fault and wind events are accepted (each event once,
//    for a vehicle of this plant, a rotor 1-4 and a severity in [0, 1]), when
//    they act (faults between steps, wind changes from the first step at or
//    after their time), and when a fault injector's scenario is complete.
// Both are called from DDS listener threads and from the plant's thread: each
// keeps its own lock, taken once per command batch, per event or per step.
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "dynamics/rotor_fault.hpp"
#include "dynamics/state.hpp"
#include "dynamics/wind.hpp"

namespace rotorguard::plant {

class CommandBoard {
 public:
  using Clock = std::chrono::steady_clock;

  explicit CommandBoard(std::size_t vehicles) : slots_(vehicles) {}

  // One command batch's commands, under one lock; wakes a waiting plant once,
  // when the last command it waited for is in.
  class Batch {
   public:
    explicit Batch(CommandBoard& board) : board_(board), lock_(board.mu_), now_(Clock::now()) {}
    ~Batch() {
      lock_.unlock();
      if (wake_) board_.cv_.notify_one();
    }
    Batch(const Batch&) = delete;
    Batch& operator=(const Batch&) = delete;
    // False for a command no newer than the slot's (stale or a duplicate).
    bool put(std::size_t slot, std::uint64_t stamp_ns, const dynamics::MotorCommands& u) {
      Slot& s = board_.slots_[slot];
      if (s.valid && stamp_ns <= s.stamp_ns) return false;
      s.stamp_ns = stamp_ns;
      s.valid = true;
      s.received = now_;
      s.u = u;
      if (board_.outstanding_ > 0 && stamp_ns == board_.awaited_stamp_ns_) wake_ = --board_.outstanding_ == 0;
      return true;
    }

   private:
    CommandBoard& board_;
    std::unique_lock<std::mutex> lock_;
    Clock::time_point now_;
    bool wake_ = false;
  };

  enum class Wait { kReady, kStopped, kTimedOut };
  // Lockstep: until every slot for which owes(slot) holds has its command
  // stamped stamp_ns, *stop, or `timeout`. owes(slot): the vehicle flies.
  // On kTimedOut, *owing (when given) lists the slots still owing.
  template <class Flying, class Stop>
  Wait wait_for(std::uint64_t stamp_ns, Flying flying, const Stop& stop, std::chrono::duration<double> timeout,
                std::vector<std::size_t>* owing = nullptr) {
    const auto deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(timeout);
    std::unique_lock<std::mutex> lock(mu_);
    const auto owes = [&](std::size_t i) {
      return flying(i) && !(slots_[i].valid && slots_[i].stamp_ns == stamp_ns);
    };
    awaited_stamp_ns_ = stamp_ns;
    outstanding_ = 0;
    for (std::size_t i = 0; i < slots_.size(); ++i) outstanding_ += owes(i) ? 1 : 0;
    while (outstanding_ > 0) {
      if (stop.load()) return Wait::kStopped;
      if (Clock::now() >= deadline) {
        if (owing) {
          owing->clear();
          for (std::size_t i = 0; i < slots_.size(); ++i) {
            if (owes(i)) owing->push_back(i);
          }
        }
        return Wait::kTimedOut;
      }
      cv_.wait_for(lock, std::chrono::milliseconds(50));
    }
    return Wait::kReady;
  }

  // A vehicle entering (on) or leaving the failsafe, and how long it had been silent.
  struct FailsafeChange {
    std::size_t slot;
    bool on;
    double silent_s;
  };
  // Every slot with a command: use(slot, command, flying) with the newest
  // command, or with realtime's failsafe (hold > 0) motors off for a flying
  // vehicle whose newest is older than `hold` at `now`. The failsafe's
  // entries and exits are appended to *changes (reserved by the caller).
  template <class Flying, class Use>
  void apply(Flying flying, Use use, std::optional<std::chrono::duration<double>> hold, Clock::time_point now,
             std::vector<FailsafeChange>& changes) {
    static const dynamics::MotorCommands kMotorsOff{};
    std::lock_guard<std::mutex> lock(mu_);
    for (std::size_t i = 0; i < slots_.size(); ++i) {
      Slot& c = slots_[i];
      if (!c.valid) continue;
      const bool f = flying(i);
      const dynamics::MotorCommands* u = &c.u;
      if (hold && f) {
        const bool stale = now - c.received > *hold;
        if (stale != c.failsafe) {
          c.failsafe = stale;
          changes.push_back({i, stale, std::chrono::duration<double>(now - c.received).count()});
        }
        if (stale) u = &kMotorsOff;
      }
      use(i, *u, f);
    }
  }

 private:
  struct Slot {
    std::uint64_t stamp_ns = 0;
    bool valid = false;
    dynamics::MotorCommands u{};
    Clock::time_point received{};  // when the newest arrived
    bool failsafe = false;         // realtime: held too long, motors cut
  };
  std::mutex mu_;
  std::condition_variable cv_;
  std::vector<Slot> slots_;
  // Lockstep: the stamp the plant waits for and how many flying vehicles still
  // owe a command for it: the listener wakes the plant once, when the last
  // one arrives, not once per command.
  std::uint64_t awaited_stamp_ns_ = 0;
  std::size_t outstanding_ = 0;
};

class ScenarioInbox {
 public:
  struct Fault {
    std::uint32_t vehicle_id, event_id;
    dynamics::RotorFault fault;
  };
  struct Wind {
    std::uint32_t vehicle_id, event_id;
    std::uint64_t at_ns;
    dynamics::WindParams wind;
  };
  struct Manifest {
    std::string name;
    std::uint32_t fault_events = 0, wind_events = 0;
  };

  // An event is counted once (by vehicle and event id) whatever its vehicle,
  // and kept when `ours` (a vehicle of this plant). False for a repeat.
  bool offer(const Fault& f, bool ours);
  bool offer(const Wind& w, bool ours);
  void set_manifest(Manifest m);

  // Every event of the manifest counted (before the first step with --wait-injector).
  bool complete() const;
  // "scenario 'x' incomplete: 1 of 2 fault and 0 of 0 wind events", or
  // that no manifest came; for the error of a wait that timed out.
  std::string progress() const;

  // The faults received since the last call, in arrival order.
  std::vector<Fault> take_faults();
  // The wind changes due at now_ns (at_ns <= now_ns), in arrival order.
  std::vector<Wind> take_due_winds(std::uint64_t now_ns);

  // Empty for a fault the plant can fly, else why not.
  static std::string refusal(const dynamics::RotorFault& f);

 private:
  mutable std::mutex mu_;
  std::set<std::pair<std::uint32_t, std::uint32_t>> seen_faults_, seen_winds_;  // (vehicle, event)
  std::vector<Fault> faults_;
  std::vector<Wind> winds_;
  std::optional<Manifest> manifest_;
};

}  // namespace rotorguard::plant
