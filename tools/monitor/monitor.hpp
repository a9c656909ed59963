// rotorguard-monitor's bookkeeping, without DDS: what each vehicle's truth
// (rotorguard/ground_truth) and detections (rotorguard/detection) say, the
// latest fault status's PX4 motor_failure_mask (rotorguard/fault_status), its
// sample rates and lost samples (rotorguard/imu), and the events a user
// watches for:
//   fault      the truth turns to a fault (condition, rotor, severity, onset stamp)
//   alarm      the debounced state turns to ALARM (or the alarm's label changes)
//   clear      the alarm ends
//   caught     the first alarm that names a fault's condition and rotor; its
//              latency is the alarm's stamp minus the onset's (simulation time,
//              the hold included: what a flight stack would act on)
//   false_alarm an alarm raised while the truth is hover
//   misnamed   an alarm raised during a fault that names another label (the
//              summary lists them, and counts those naming another rotor)
//   health     an inference instance's counters (rotorguard/inference_health)
//   silent     nothing from a vehicle for the silence timeout
//   not_alive  a writer of a watched topic missed its liveliness lease (its
//              process died or stopped): the topic and the writer's participant
//   alive_again that writer asserted its liveliness again
//   deadline   a vehicle had no new sample on a watched topic for its deadline
//              (once, until its next sample there)
//   resumed    that vehicle's next sample on the topic, after a deadline
//   ended      a vehicle's flight ended (rotorguard/vehicle_event: finished,
//              or crashed), with its stamp; after it, that vehicle's silence
//              and missed deadlines are the end of its streams, not a fault,
//              and are counted, not said
//   run_ended  every vehicle seen has ended; a writer that then goes (its
//              process stops with the run) is counted, not said
// An alarm is judged against the truth at its own stamp: it waits until the
// truth of that stamp has arrived (the two topics come by different paths).
#pragma once

#include <nlohmann/json.hpp>

#include <array>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <set>
#include <string>
#include <utility>
#include <vector>

namespace rotorguard::monitor {

struct TruthIn {
  std::uint32_t vehicle = 0;
  std::uint64_t stamp_ns = 0;
  int condition = 0, rotor = 0;
  double severity = 0;
};

struct DetectionIn {
  std::uint32_t vehicle = 0;
  std::uint64_t stamp_ns = 0, seq = 0;
  int condition = 0, rotor = 0;  // the window's label
  float margin = 0;
  int state = 0;                 // 0 warming up, 1 nominal, 2 alarm, 3 grounded (DetectionState)
  int alarm_condition = 0, alarm_rotor = 0;
  std::uint64_t latency_ns = 0;
  // Every rotor's condition and remaining effectiveness (Detection.idl; NaN
  // where not estimated).
  std::array<int, 4> rotor_conditions{};
  std::array<float, 4> rotor_effectiveness{1, 1, 1, 1};
};

struct HealthIn {
  std::uint32_t instance = 0;
  std::uint64_t samples_in = 0, detections = 0, dropped_ring_full = 0, dropped_non_finite = 0,
                dropped_implausible = 0, dropped_duplicate = 0, dropped_out_of_order = 0, dropped_no_slot = 0,
                window_resets = 0, lost_upstream = 0;
  std::uint32_t vehicles = 0, ring_capacity = 0, ring_high_water = 0;
  double latency_p50_us = 0, latency_p99_us = 0, cnn_us_per_sample = 0;
  std::uint64_t dropped() const noexcept {
    return dropped_ring_full + dropped_non_finite + dropped_implausible + dropped_duplicate + dropped_out_of_order +
           dropped_no_slot;
  }
};

// One fault of one vehicle, from its onset to the truth's return to hover.
struct Fault {
  int condition = 0, rotor = 0;
  double severity = 0;
  std::uint64_t onset_ns = 0, end_ns = 0;  // end 0: still on
  bool caught = false;
  std::uint64_t caught_ns = 0;  // the catching alarm's stamp
  double latency_ms() const noexcept { return 1e-6 * double(caught_ns - onset_ns); }
};

struct Vehicle {
  std::uint32_t id = 0;
  // Truth: its changes, in stamp order (the first one at the first truth sample).
  std::vector<TruthIn> truth_changes;
  std::uint64_t truth_stamp_ns = 0;  // newest truth stamp
  bool any_truth = false;
  std::vector<Fault> faults;
  // Detections.
  DetectionIn last{};
  bool any_detection = false;
  bool in_alarm = false;
  int alarm_condition = 0, alarm_rotor = 0;
  std::deque<DetectionIn> pending;  // alarm raises waiting for their stamp's truth
  std::uint64_t detections = 0, alarms = 0, false_alarms = 0, misnamed = 0;
  double latency_sum_ms = 0, latency_max_ms = 0;
  // Fault status: the latest one's motor_failure_mask (bit i: motor i+1).
  std::uint16_t px4_mask = 0;
  bool any_fault_status = false;
  // IMU.
  std::uint64_t imu = 0, imu_lost = 0, last_imu_seq = 0;
  bool any_imu = false;
  // Rates over the last refresh interval [Hz].
  double imu_hz = 0, detection_hz = 0;
  std::uint64_t imu_mark = 0, detection_mark = 0;
  std::int64_t last_heard_ns = 0;  // wall (steady) clock
  bool silent = false;
  // The flight's end (rotorguard/vehicle_event): "finished", "crashed" or "sim failed".
  bool ended = false;
  std::string how_ended;
  std::uint64_t ended_ns = 0;
  // The controller's fault reaction (rotorguard/vehicle_event): the first
  // that lands the vehicle (a lost rotor, a damaged propeller) and when; from
  // then on the vehicle flies what no detector was trained on (spinning on
  // three rotors, descending) and the controller holds that mode to
  // touchdown: its later alarms are counted, not judged.
  std::uint64_t landing_reaction_ns = 0;
  std::uint64_t alarms_after_reaction = 0;
  bool landed_after_reaction = false;
};

// rotorguard::VehicleEventKind's numbers (idl/VehicleEvent.idl) that end a flight.
inline constexpr int kEventLanded = 2, kEventCrashed = 3, kEventFinished = 4, kEventSimFailed = 7;
// ... and those a controller writes when it reacts to an alarm and when it releases.
inline constexpr int kEventReaction = 8, kEventReactionReleased = 9;

class Monitor {
 public:
  using Sink = std::function<void(const nlohmann::json&)>;
  // Events go to `sink` (one JSON object each, with "event" naming the kind).
  explicit Monitor(Sink sink, double silence_s = 3.0) : sink_(std::move(sink)), silence_ns_(std::int64_t(silence_s * 1e9)) {}

  void on_truth(const TruthIn& t, std::int64_t now_ns);
  void on_detection(const DetectionIn& d, std::int64_t now_ns);
  void on_imu(std::uint32_t vehicle, std::uint64_t seq, std::int64_t now_ns);
  void on_fault_status(std::uint32_t vehicle, std::uint16_t motor_failure_mask, std::int64_t now_ns);
  void on_health(const HealthIn& h);
  // A vehicle event (its kind as rotorguard::VehicleEventKind's number):
  // crashed, finished or sim failed ends the vehicle's flight; a controller's
  // reaction and its release are said ("reaction", with the event's detail).
  void on_vehicle_event(std::uint32_t vehicle, int kind, std::uint64_t stamp_ns, std::int64_t now_ns,
                        const std::string& detail = {});
  // Every vehicle seen has ended its flight.
  bool run_ended() const noexcept { return run_ended_; }
  // QoS contracts: a liveliness change of one of `topic`'s writers (the
  // counts' changes as DDS reports them), a deadline missed by `vehicle` on
  // `topic`. Data of a topic whose vehicle had missed its deadline there
  // ends it (call on_sample).
  void on_liveliness(const std::string& topic, const std::string& writer, int alive_change, int not_alive_change,
                     int alive, int not_alive);
  void on_deadline(const std::string& topic, std::uint32_t vehicle);
  void on_sample(const std::string& topic, std::uint32_t vehicle) {
    if (!stalled_.empty()) resume(topic, vehicle);
  }
  // Rates since the previous tick, silent vehicles, and alarms whose truth
  // has since arrived. `final`: judge every pending alarm on the truth known.
  void tick(std::int64_t now_ns, bool final = false);

  const std::map<std::uint32_t, Vehicle>& vehicles() const noexcept { return vehicles_; }
  const std::map<std::uint32_t, HealthIn>& health() const noexcept { return health_; }
  // Totals over every vehicle, faults with their latency, and the health.
  nlohmann::json summary() const;

 private:
  Vehicle& vehicle(std::uint32_t id, std::int64_t now_ns);
  static const TruthIn* truth_at(const Vehicle& v, std::uint64_t stamp_ns);
  void judge(Vehicle& v, const DetectionIn& raise);
  void emit(nlohmann::json e) { if (sink_) sink_(e); }
  void resume(const std::string& topic, std::uint32_t vehicle);

  Sink sink_;
  std::int64_t silence_ns_;
  std::int64_t last_tick_ns_ = 0;
  std::map<std::uint32_t, Vehicle> vehicles_;
  std::map<std::uint32_t, HealthIn> health_;
  nlohmann::json misnamed_ = nlohmann::json::array();  // every misnamed alarm, for the summary
  nlohmann::json reactions_ = nlohmann::json::array();  // every reaction and release, for the summary
  std::set<std::pair<std::string, std::uint32_t>> stalled_;  // (topic, vehicle) past its deadline
  std::uint64_t not_alive_ = 0, alive_again_ = 0, deadlines_ = 0;
  // After the flights' end: writers gone, deadlines missed, vehicles gone silent.
  std::uint64_t gone_after_end_ = 0, deadlines_after_end_ = 0, silent_after_end_ = 0;
  bool run_ended_ = false;
};

// "rotor 3 abrupt", "hover".
std::string label_text(int condition, int rotor);
// Each rotor's state in a few characters: its remaining effectiveness in
// percent ("?" where not estimated), followed by the letter of its condition
// when it is not nominal (s stabilize, a abrupt, d destabilize, l loss
// signal, f failure): "100 58a 100 0f" is rotor 2 abrupt at 58% and rotor 4
// failed.
std::string rotors_text(const std::array<int, 4>& conditions, const std::array<float, 4>& effectiveness);

}  // namespace rotorguard::monitor
