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
//
// Other sources (source px4, ardupilot; inference/foreign.hpp): one
// best-effort reader per vehicle's topic (rt/<ns>/fmu/out/sensor_combined,
// rt/<ns>/ap/imu/experimental/data), its vehicle id from its namespace. The
// topics are listed, or followed as discovery reports their writers: Fast
// DDS's discovery thread only queues each writer's topic, and a thread of
// this node's own makes the reader (entity creation never runs in a Fast DDS
// callback, nor on the inference thread). Several readers' callbacks may run
// on different Fast DDS threads (a shared-memory and a UDP receive thread):
// each reader has a lane of its own (inference/mpsc_ring.hpp: a
// single-producer single-consumer ring per reader, made with the reader, off
// the real-time path), so that no reader ever waits for another; the
// inference thread drains the lanes in turn, one sample each. Each lane holds
// ring_capacity samples (88 bytes each: 5.8 MB per vehicle at the default); a
// full one drops the sample and counts it (dropped_ring_full), and
// ring_high_water is the fullest lane's. At most 1024 readers. A sample's seq
// is its writer's DDS sequence number, so that samples best effort lost count
// as lost_upstream.
//
// With imu_rate_auto the inference thread first keeps the samples (nothing
// is lost) until the first vehicle's first rate_samples stamps measure the
// stream's rate (foreign.hpp's RateEstimator), then loads the model for that
// rate (`model`, or the nearest of `shipped` within 15%), builds the engine
// and works off what it kept: the model is chosen once, before any sample is
// classified.
//
// Every source also gets rotorguard/fault_status (FaultStatus.idl): a
// vehicle's sample whenever its debounced state changes, and every 100 ms of
// stream time otherwise.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "dds/participant.hpp"
#include "inference/engine.hpp"
#include "inference/foreign.hpp"

namespace rotorguard::inference {


struct InferenceOptions {
  std::string model;             // model file (.rgm); empty: the nearest in rate of `shipped`
  EngineOptions engine;          // engine.imu_rate_hz: the stream's rate, unless imu_rate_auto
  Source source = Source::kRotorguard;
  std::string px4_topic = "sensor_combined";  // source px4: sensor_combined or vehicle_imu
  std::string namespaces;        // foreign sources: "ns=id,..." read those only; empty: every discovered one
  std::uint32_t vehicle_id = 1;  // foreign sources: the vehicle of the topic without a namespace
  std::string ardupilot_frame = "auto";  // auto (the header's frame_id), flu or frd
  bool imu_rate_auto = false;    // measure the stream's rate from its first samples (foreign.hpp)
  int rate_samples = 65;         // stamps of the first vehicle that measure it
  std::vector<ModelCandidate> shipped;  // the shipped models of this source (config/models/<source>[-*].rgm)
  int ring_capacity = 65536;     // IMU samples between the DDS thread and the inference thread
                                 // (foreign sources: each vehicle's reader's lane holds as many)
  bool imu_best_effort = false;  // subscribe to the IMU best effort (sensor-data QoS) instead of reliable
  bool imu_batch = false;        // read rotorguard/imu/batch (one sample per plant step) instead of rotorguard/imu
  bool wait_when_full = false;   // a full ring makes the DDS thread wait for room (lossless, for lockstep runs:
                                 // the plant's keep-all writer then waits too) instead of dropping the sample;
                                 // needs the reliable reader (not with imu_best_effort)
  double forget_after_s = 5.0;   // a vehicle silent this long [wall s] is forgotten
  double health_period_s = 1.0;  // between two InferenceHealth samples [wall s]
  bool fault_status = true;      // publish rotorguard/fault_status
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
  std::uint64_t fault_statuses = 0;  // FaultStatus samples published
  std::uint64_t commands_dropped_full = 0;  // motor commands the full commands' ring dropped
};

class InferenceNode {
 public:
  // Throws std::invalid_argument for options that cannot work together
  // (wait_when_full with imu_best_effort or a foreign source, imu_batch with a
  // foreign source, a bad namespace list), before anything is built;
  // std::runtime_error when the model cannot serve the stream (the message
  // names the file) or a DDS entity cannot be made.
  explicit InferenceNode(const InferenceOptions& options);
  ~InferenceNode();
  InferenceNode(const InferenceNode&) = delete;
  InferenceNode& operator=(const InferenceNode&) = delete;

  // Runs the inference thread's loop on the calling thread until *stop.
  // With imu_rate_auto, throws std::runtime_error when the measured rate fits
  // no model (the message names both rates and what to run instead).
  InferenceStats run(const std::atomic<bool>& stop);
  // Null until the engine is built (with imu_rate_auto: once the rate is measured).
  const Engine* engine() const noexcept;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace rotorguard::inference
