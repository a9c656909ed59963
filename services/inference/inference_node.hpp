// rotorguard-inference's DDS side. Fast DDS's listener thread takes each
// rotorguard/imu sample (or, with imu_batch, each rotorguard/imu/batch sample
// and in it the samples of its own vehicles) and pushes it, with its source
// timestamp, into a
// lock-free single-producer single-consumer ring (inference/imu_ring.hpp:
// boost::lockfree::spsc_queue, its capacity fixed at start); nothing else
// happens on that thread. The
// inference thread pops, runs the Engine (streaming CNN per vehicle, checks,
// debounce) and publishes rotorguard/detection; once a second it also forgets
// silent vehicles and publishes rotorguard/inference_health (counters, ring
// high-water mark, latency p50/p99), the only place where it logs.
//
// A full ring drops the sample and counts it (dropped_ring_full): the DDS
// thread never waits. The inference thread sleeps on the ring's wake-up only
// when the ring is empty.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>

#include "dds/participant.hpp"
#include "inference/engine.hpp"

namespace rotorguard::inference {

struct InferenceOptions {
  std::string model;             // model file (.rgm)
  EngineOptions engine;
  int ring_capacity = 65536;     // IMU samples between the DDS thread and the inference thread
  bool imu_best_effort = false;  // subscribe to the IMU best effort (sensor-data QoS) instead of reliable
  bool imu_batch = false;        // read rotorguard/imu/batch (one sample per plant step) instead of rotorguard/imu
  bool wait_when_full = false;   // a full ring makes the DDS thread wait for room (lossless, for lockstep runs:
                                 // the plant's keep-all writer then waits too) instead of dropping the sample;
                                 // needs the reliable reader (not with imu_best_effort)
  double forget_after_s = 5.0;   // a vehicle silent this long [wall s] is forgotten
  double health_period_s = 1.0;  // between two InferenceHealth samples [wall s]
  std::uint32_t instance_id = 1;
  dds::VehicleSet vehicles;      // the share of the vehicles it classifies (content-filtered IMU, or picked
                                 // out of each batch)
  int wait_detection_readers = 0;  // subscribe to the IMU only once this many readers of the detections matched
  double wait_timeout_s = 30.0;
  dds::ParticipantOptions dds;
};

struct InferenceStats {
  EngineCounters counters;
  std::uint64_t samples_in = 0, dropped_ring_full = 0, ring_full_waits = 0, ring_high_water = 0, published = 0, write_failures = 0;
};

class InferenceNode {
 public:
  // Throws std::invalid_argument for options that cannot work together
  // (wait_when_full with imu_best_effort), before anything is built;
  // std::runtime_error when the model cannot serve the stream (the message
  // names the file) or a DDS entity cannot be made.
  explicit InferenceNode(const InferenceOptions& options);
  ~InferenceNode();
  InferenceNode(const InferenceNode&) = delete;
  InferenceNode& operator=(const InferenceNode&) = delete;

  // Runs the inference thread's loop on the calling thread until *stop.
  InferenceStats run(const std::atomic<bool>& stop);
  const Engine& engine() const noexcept;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace rotorguard::inference
