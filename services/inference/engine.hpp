// The inference service's consumer side, without DDS: IMU samples in, one
// Detection per sample (or per stride) out, for many vehicles at once.
//
// Per vehicle a slot, made at start (--max-vehicles of them): the stream's
// history for the streaming CNN (cnn/streaming.hpp), the previous sample (for
// the stamp checks and the vibration products), and the debounced state.
// Vehicles are found through an open-addressing table keyed by vehicle_id.
//
// A sample is dropped, counted by reason, and never reaches the CNN when its
// gyro or specific force is NaN or infinite or beyond the IMU's range, when
// its stamp equals (duplicate) or precedes (out of order) the vehicle's
// previous one, or when every slot is taken. Up to fill_max samples missing
// between two (lost on a lossy network, best effort) are filled in on the
// straight line between them, so that the window keeps its time axis and one
// lost packet does not cost a warm-up; a longer step in the stamps, beyond
// gap_factor sample periods, restarts the vehicle's window (warming up again).
// So does a stream that has gone back in time: restart_after samples in a row
// behind the previous stamp, each later than the one before (a restarted plant
// or vehicle numbering from 0 again; or, after one forged sample stamped far
// in the future, the real stream going on): the window restarts at the last
// of them instead of dropping the vehicle's samples as out of order until it
// is forgotten.
//
// Streams of other systems (inference/foreign.hpp: PX4, ArduPilot) are served
// as they come, not only as a perfect grid of the model's period:
// - stamps on any clock and from any start (PX4's microseconds since boot,
//   ArduPilot's UTC): only differences between a vehicle's stamps count;
// - irregular spacing: a step is rounded to whole periods, so any step under
//   1.5 periods is one step (PX4's 100 Hz uXRCE-DDS limit forwards the newest
//   250 Hz sample every 10 ms: steps of 8 and 12 ms are one 10 ms step each;
//   AP_DDS's 6-7 ms are one 6 ms step); 1.5-2.5 periods is one sample
//   missing, and so on (a 250 Hz stream's occasional 8 ms step);
// - lost samples: fill_max of them are filled in (the node enables 2 for
//   foreign sources by default), more beyond gap_factor restart the window;
// - a clipped sample (flagged by its source, ImuIn::clipped) sits at the
//   sensor's range, as the autopilot's own estimator gets it: it is kept and
//   classified as it is, and counted (EngineCounters::clipped); a value
//   beyond max_rate_rad_s / max_force is still dropped as implausible.
//
// Arm gate, per vehicle (labels::ArmGate, the same as rotorguard-eval's):
// with flight-phase reports (flight_phase(): rotorguard's took_off/landed
// events, PX4's land detector), the windows on the ground and in the first
// arm_after_takeoff_ms after a take-off are classified and published as
// DETECTION_GROUNDED, with no alarm; the debounced state starts afresh once
// armed. Without reports a vehicle is always armed.
//
// Debounced state, per vehicle, the same rule as rotorguard-eval's alarms
// (tools/evaluate/metrics.hpp): a run of windows not labelled hover becomes an
// ALARM once one window of it has been followed by hold_ms[its condition] of
// the run; the alarm names the label the run's windows gave most often (so
// far: it can change while the alarm lasts) and holds until release_ms of
// hover windows in a row. rotorguard-eval counts a detection's latency at the
// first window of the held run; the live alarm comes hold_ms after it.
//
// Fault status, per vehicle (FaultStatus.idl): one whenever the debounced
// state (warming up, nominal, alarm and what it names) changes, and one every
// status_period_ms of stream time otherwise; fault_status() hands it out
// after the process() that made it.
//
// Motor commands, for a model whose channels include u1..u4 (trained with
// input.motor_commands): each IMU sample is classified with the newest
// command stamped at or before it, as the training windows pair them
// (dataset.cpp); the command answering a sample is stamped with that sample's
// stamp (rotorguard's controller answers each state; PX4's actuator_motors
// carries the gyro sample it answers as timestamp_sample), so it comes after
// the sample. A sample therefore waits, in its vehicle's slot, until a
// command stamped at or after it has come (command()), then release() hands
// it to the CNN; when command_wait samples of the vehicle wait, the oldest
// goes on with the newest command held and is counted (commands_late). So
// with commands the CNN sees the same inputs as in training, one command's
// delay later. Before a vehicle's first command its commands are 0, as in
// training.
//
// process(), command() and release() allocate nothing, lock nothing and log
// nothing.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "inference/records.hpp"
#include "cnn/streaming.hpp"
#include "dataset/dataset.hpp"
#include "labels/holds.hpp"
#include "inference/foreign.hpp"
#include "inference/imu_ring.hpp"
#include "model/model_file.hpp"

namespace rotorguard::inference {

struct EngineOptions {
  int max_vehicles = 256;
  double imu_rate_hz = 500;    // the stream's rate: the model's must be the same
  double gap_factor = 2.5;     // stamp step [sample periods] that restarts a window (beyond fill_max)
  int fill_max = 0;            // missing samples filled in (interpolated) instead of a restart; 0: none
  int restart_after = 8;       // samples in a row behind the last stamp, in order, that restart the stream
  int stride = 1;              // publish every stride-th window of a vehicle (the CNN sees every sample)
  labels::HoldTable hold_ms = labels::kDefaultHoldMs;  // debounce, per fault condition [ms]
  double release_ms = 500;     // hover windows in a row that end an alarm [ms]
  // A fault label below this probability is hover (labels::decide_label);
  // negative: the model file's own rule.
  double min_fault_probability = -1.0;
  // Per fault condition its own threshold (labels::decide_label); negative
  // entries: the model file's own, or none when min_fault_probability is given.
  labels::ConditionThresholds min_fault_probability_for = labels::kNoConditionThresholds;
  // Per fault condition the weight on its labels' probabilities
  // (labels::ConditionWeights); 0 entries: the model file's own.
  labels::ConditionWeights condition_weight{0, 0, 0, 0, 0};
  double max_rate_rad_s = 35;  // gyro range (2000 deg/s)
  double max_force = 160;      // accelerometer range (16 g) [m/s^2]
  double status_period_ms = 100;  // between two FaultStatus of a vehicle whose state holds [stream ms]
  // The arm gate (labels::ArmGate): alarms only in the air, from
  // arm_after_takeoff_ms after a take-off reported by flight_phase() until a
  // landing; false: always armed.
  bool arm_in_air_only = true;
  double arm_after_takeoff_ms = labels::ArmGate::kDefaultAfterTakeoffMs;
  // Only for the message that refuses a model of another rate: the source
  // (which campaign preset makes a model for it), where the stream's rate came
  // from, and what to run instead (empty: the campaign and training commands).
  // Commands models: IMU samples of a vehicle that wait for their command
  // (release()) before the oldest goes on with the newest one held; at most
  // kMaxCommandWait. 0: never wait.
  int command_wait = 8;
  Source source = Source::kRotorguard;
  std::string rate_origin = "--imu-rate";
  std::string rate_remedy;
};

struct EngineCounters {
  std::uint64_t samples = 0, detections = 0, non_finite = 0, implausible = 0, duplicate = 0, out_of_order = 0,
                no_slot = 0, resets = 0, forgotten = 0;
  std::uint64_t stream_restarts = 0;  // of resets: a stream gone back in time (restart_after)
  std::uint64_t filled = 0;           // missing samples filled in (fill_max)
  // Samples that never reached the engine: the jumps in a known vehicle's seq.
  // Lost by DDS on the way (a best-effort subscription), or dropped by a full
  // ring (InferenceStats::dropped_ring_full counts those too). Every sample
  // that reaches the engine counts, dropped or not; a seq that restarts lower
  // counts nothing until it passes the old one.
  std::uint64_t lost_upstream = 0;
  std::uint64_t clipped = 0;  // samples that reached the window flagged clipped by their source (kept)
  std::uint64_t grounded = 0;       // windows classified while the arm gate held alarms off (DETECTION_GROUNDED)
  std::uint64_t phase_reports = 0;  // flight-phase reports taken (flight_phase)
  // Commands models: commands taken, samples classified before a command at
  // or after their stamp came (with the newest held), commands older than
  // their vehicle's newest (dropped).
  std::uint64_t commands = 0, commands_late = 0, commands_stale = 0;
  std::uint64_t command_restarts = 0;  // a vehicle's commands gone back in time (restart_after), its history restarted
  // Of commands_late: classified by flush(), at the end of their vehicle's stream.
  std::uint64_t commands_flushed = 0;
};

// The debounced state of one vehicle (the rule above), fed one window label at a time.
class Debouncer {
 public:
  // hold_ms per fault condition, release_ms of hover to end an alarm.
  void configure(const labels::HoldTable& hold_ms, double release_ms) noexcept;
  // The label of the window ending at `stamp` and its condition (0: hover).
  void update(std::uint64_t stamp_ns, int label, int condition) noexcept;
  void reset() noexcept;
  bool alarm() const noexcept { return alarm_; }
  // While alarm(): the label most windows of the run gave since the alarm's
  // run began (the one that fired the alarm on a tie).
  int alarm_label() const noexcept { return alarm_label_; }

 private:
  std::array<std::uint64_t, 6> hold_ns_{};
  std::array<std::uint32_t, 21> votes_{};  // per label over the alarm's run
  std::uint64_t release_ns_ = 0;
  bool in_run_ = false, alarm_ = false, hover_run_ = false;
  std::uint64_t due_ns_ = 0, hover_since_ns_ = 0;
  int due_label_ = 0, alarm_label_ = 0;
};

class Engine {
 public:
  // Throws std::runtime_error "model_path: ..." when the model cannot serve
  // this stream: not an IMU-window model, another IMU rate, unknown channels
  // or classes, or a network that cannot stream exactly.
  Engine(const model::ModelFile& m, const std::string& model_path, const EngineOptions& options);

  static constexpr int kMaxCommandWait = 32;
  static constexpr int kCommandHistory = 64;  // a vehicle's newest commands kept

  // One IMU sample; true when `out` holds a detection to publish (latency_ns
  // is left for the publisher to set). A commands model keeps the sample
  // waiting for its command and returns false: call release() after it.
  bool process(const ImuIn& s, std::int64_t now_ns, DetectionRecord& out) noexcept;
  // Commands models: a motor command of a vehicle (a vehicle not yet known
  // gets its slot: false, counted no_slot, when every slot is taken). Call
  // release() after it.
  bool command(const CommandIn& c, std::int64_t now_ns) noexcept;
  // Commands models, after process() or command(): true when a sample of
  // that vehicle was classified (its command came, or command_wait samples
  // wait); `published` then says whether `out` holds a detection, and
  // fault_status() may hold a FaultStatus either way. Call it until false.
  // Without commands: always false.
  bool release(std::int64_t now_ns, DetectionRecord& out, bool& published) noexcept;
  // Commands models: classifies one sample still waiting for a command that
  // will not come, with the newest command held (counted commands_late): a
  // sample of a vehicle whose IMU has been silent for silent_ns or more (its
  // stream ended: a crash, the end of a run; before forget_silent() drops
  // it), or of any vehicle for silent_ns 0 (the service stops); counted
  // commands_flushed too. `published` as release(). Call it until false;
  // without commands always false.
  bool flush(std::int64_t now_ns, std::int64_t silent_ns, DetectionRecord& out, bool& published) noexcept;
  // Commands models: true when command(c) now could push out of its
  // vehicle's history a command that a sample still to come needs: the
  // vehicle holds kCommandHistory - 1 commands stamped after its newest IMU
  // sample (or, before its first, after its slot was made), and that sample
  // came (the slot was made) within the last 200 ms: its stream is alive,
  // its next samples on their way or queued (a sample the IMU's reliable
  // reader had repaired, an IMU backlog). The caller then takes IMU samples
  // first. A stream silent for longer holds no command back.
  bool command_ahead(const CommandIn& c, std::int64_t now_ns) const noexcept;
  // After release() returned true: the sample it classified.
  const ImuIn& released() const noexcept { return released_; }
  // The model reads the motor commands (u1..u4).
  bool reads_commands() const noexcept { return commands_; }
  // The channels a model's input has (IMU, vibration products, motor
  // commands); throws std::runtime_error "path: ..." for unknown ones.
  static dataset::WindowSpec channels_of(const model::ModelFile& m, const std::string& path);
  // A report of the vehicle's flight phase (airborne or on the ground) at
  // stamp_ns, on its IMU's clock: the arm gate's input. A vehicle not yet
  // known gets its slot now (false, counted no_slot, when every slot is taken).
  bool flight_phase(std::uint32_t vehicle_id, std::uint64_t stamp_ns, bool airborne, std::int64_t now_ns) noexcept;
  // After process(): true when that sample's vehicle owes a FaultStatus (its
  // state changed, or status_period_ms passed), which `out` then holds; false
  // once it was handed out, and after a dropped sample.
  bool fault_status(StatusRecord& out) noexcept;
  // The sample after this one is of `vehicle_id`: start loading its window
  // into cache (StreamingNetwork::prefetch) while this one runs.
  void prefetch(std::uint32_t vehicle_id) const noexcept;
  // Forgets vehicles whose last sample came before now_ns - silent_ns; returns how many.
  int forget_silent(std::int64_t now_ns, std::int64_t silent_ns) noexcept;

  const EngineCounters& counters() const noexcept { return counters_; }
  int vehicles() const noexcept { return vehicles_; }
  int receptive_field() const noexcept { return stream_.receptive_field(); }
  int classes() const noexcept { return stream_.classes(); }
  const cnn::StreamingNetwork& network() const noexcept { return stream_; }
  // The decision rule in force: a fault label below it is hover.
  double min_fault_probability() const noexcept { return min_fault_probability_; }
  const labels::ConditionThresholds& min_fault_probability_for() const noexcept { return min_fault_probability_for_; }
  const labels::ConditionWeights& condition_weight() const noexcept { return condition_weight_; }

 private:
  struct Slot {
    std::uint32_t id = 0;
    bool used = false;
    std::uint64_t last_stamp = 0, last_seq = 0;
    std::int64_t last_seen_ns = 0;
    float prev[6] = {};
    int behind = 0;                     // samples in a row before last_stamp, each after the one before
    std::uint64_t behind_stamp = 0;     // the newest of them
    cnn::StreamingNetwork::State state;
    Debouncer debounce;
    // With per-rotor heads, each rotor's own condition debounced as the
    // labels are (its condition held for that condition's hold): the rotors
    // FaultStatus reports, two at once included.
    std::array<Debouncer, 4> rotor_debounce;
    labels::ArmGate gate;             // kept across window restarts: the phase is the vehicle's, not the window's
    bool streaming = false;             // an IMU sample came (a slot a phase report made has none yet)
    int status_key = -1;              // the state of the last FaultStatus (-1: none yet)
    std::uint64_t status_stamp = 0;   // its stamp
    // Commands models: the vehicle's newest commands (a ring, newest at
    // command_next - 1) and the IMU samples waiting for theirs (a ring).
    struct Held {
      std::uint64_t stamp_ns = 0;
      float u[4] = {};
    };
    std::array<Held, kCommandHistory> held{};
    int held_count = 0, held_next = 0;
    bool held_wrapped = false;  // commands older than the kept ones came
    int stale_run = 0;          // commands in a row not after the newest, each later than the one before
    std::uint64_t stale_stamp = 0;  // the last of them
    std::uint64_t newest_imu_stamp = 0;  // of the samples process() took (0: none yet)
    std::int64_t imu_wall_ns = 0;         // when the newest of them came, or the slot was made
    std::array<ImuIn, kMaxCommandWait + 1> waiting{};
    int waiting_head = 0, waiting_count = 0;
  };

  int find(std::uint32_t id) const noexcept;  // slot index or -1
  int insert(std::uint32_t id) noexcept;      // slot index or -1 when full
  void erase(std::uint32_t id) noexcept;
  void restart(Slot& v) noexcept;
  // Notes the sample's debounced state for the FaultStatus (`held`: the
  // alarm's label, -1 for none; p: the probabilities, nullptr while warming up;
  // the rotors' own debounced states, with per-rotor heads).
  void note_status(Slot& v, const ImuIn& s, DetectionState state, int held, const float* p) noexcept;
  // The vehicle's normalised input column of raw sample x (after `prev`),
  // with motor commands u (commands models only).
  const float* column(const float* x, const float* prev, const float* u) noexcept;
  // One IMU sample into its vehicle's window (process() without commands;
  // release() with, u its command).
  bool classify(const ImuIn& s, const float* u, std::int64_t now_ns, DetectionRecord& out) noexcept;
  // release() and flush(): the oldest waiting sample of release_slot_, its
  // command or (no_more_commands, or command_wait exceeded) the newest held.
  bool release_waiting(std::int64_t now_ns, DetectionRecord& out, bool& published, bool no_more_commands) noexcept;
  // The newest command of v stamped at or before stamp_ns (0s before the first).
  void command_at(const Slot& v, std::uint64_t stamp_ns, float* u) const noexcept;

  // Every slot's CNN state in one mapping, on transparent huge pages where the
  // kernel allows (madvise): a fleet's states (146 kB each for the shipped
  // model) span hundreds of 4 kB pages, and a TLB miss per layer and sample
  // cost more than the layer's arithmetic.
  class StateArena {
   public:
    StateArena(std::size_t slots, std::size_t floats_per_slot);
    ~StateArena();
    StateArena(const StateArena&) = delete;
    StateArena& operator=(const StateArena&) = delete;
    float* slot(std::size_t i) const noexcept { return base_ + i * stride_; }

   private:
    float* base_ = nullptr;
    std::size_t bytes_ = 0, stride_ = 0;  // stride_ in floats, a multiple of 16 (64 bytes)
  };

  cnn::StreamingNetwork stream_;
  EngineOptions options_;
  StateArena arena_;
  bool products_ = false, commands_ = false;
  int release_slot_ = -1;  // the vehicle process() or command() touched last (release())
  ImuIn released_;
  std::vector<float> mean_, inv_std_;
  std::vector<int> condition_of_, rotor_of_;  // per class
  // Detection::rotor_conditions and rotor_effectiveness from the outputs p
  // (the heads', or without heads the label `top`'s).
  void rotor_states(const float* p, int top, DetectionRecord& out) const noexcept;
  std::uint64_t gap_ns_ = 0, period_ns_ = 0, status_period_ns_ = 0;
  double min_fault_probability_ = 0.0;
  labels::ConditionThresholds min_fault_probability_for_ = labels::kNoConditionThresholds;
  labels::ConditionWeights condition_weight_ = labels::kNoConditionWeights;
  StatusRecord status_;
  bool status_pending_ = false;
  std::vector<Slot> slots_;
  std::vector<int> free_;               // free slot indices (a stack)
  std::vector<std::int32_t> table_;     // open addressing: slot index + 1, 0 empty
  std::size_t mask_ = 0;
  int vehicles_ = 0;
  std::vector<float> column_, probabilities_;
  EngineCounters counters_;
};

}  // namespace rotorguard::inference
