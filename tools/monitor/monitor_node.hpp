// rotorguard-monitor's DDS side: subscribes to the topics a user watches as
// any other DDS tool would, converts each sample to the bookkeeping's plain
// structs and forwards it to the Monitor, under the caller's mutex. The
// readers request their writers' liveliness lease and deadlines, which reach
// the Monitor as QoS events.
#pragma once

#include <memory>
#include <mutex>

#include "dds/participant.hpp"
#include "monitor/monitor.hpp"

namespace rotorguard::monitor {

class MonitorNode {
 public:
  // Subscribes at once; `monitor` is only called with `mu` held. `imu`: also
  // rotorguard/imu (its rates and lost samples).
  MonitorNode(const dds::ParticipantOptions& options, Monitor& monitor, std::mutex& mu, bool imu);
  // No callback reaches the Monitor after this.
  ~MonitorNode();
  MonitorNode(const MonitorNode&) = delete;
  MonitorNode& operator=(const MonitorNode&) = delete;

  // Deletes the readers: no callback reaches the Monitor after it returns.
  void stop();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The steady clock in nanoseconds: the Monitor's `now`.
std::int64_t steady_ns();

}  // namespace rotorguard::monitor
