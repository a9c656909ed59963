// The recorder service: subscribes to a run's record topics (one RecordBatch per
// plant and step, flights, vehicle events, the injector's faults, gain switches,
// wind changes and manifest) and writes them into one SQLite recording
// (common/recording). DDS listener threads only copy samples into a bounded
// queue; one writer thread inserts them and commits every commit_interval. A
// full queue blocks the listener, so reliable keep-all DDS pushes back on the
// plant: in lockstep nothing is lost, the run just slows down.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <thread>
#include <variant>

#include "dds/types.hpp"
#include "recorder/step_ledger.hpp"
#include "recording/recording.hpp"

namespace rotorguard::recorder {

struct RecorderOptions {
  dds::ParticipantOptions dds;
  std::string out;                  // the recording to create
  bool resume = false;              // append to `out` if it exists (a restart), marking each flight's gap
  recording::Encoding encoding = recording::Encoding::kCompact;  // of a new file (a resumed one keeps its own)
  double chunk_hold_s = 5.0;        // compact: the longest a flight's samples wait for a chunk (RecordingWriter)
  double commit_interval_s = 0.5;   // wall time between commits
  std::size_t max_queue = 1024;     // samples waiting for the writer before DDS is held back
  double drain_quiet_s = 0.3;       // at stop: how long no sample must arrive before closing
  // rotorguard/detection: every sample, only those whose debounced state or
  // alarm differs from the vehicle's previous one (a campaign's 500 Hz
  // detections of hundreds of flights would outweigh its IMU), or none.
  enum class Detections { kAll, kChanges, kNone };
  Detections detections = Detections::kAll;
  dds::VehicleSet vehicles;         // the vehicles it records (content-filtered topics; the plants'
                                    // step batches, one per plant, are filtered on arrival)
};

struct RecorderStats {
  std::uint64_t batches = 0;        // RecordBatch samples written
  std::uint64_t step_gaps = 0;      // steps missing between consecutive batches of a plant
  std::size_t plants = 0;           // plants recorded
  std::size_t unfinished_plants = 0;  // of which the final batch never arrived (stopped early or lost)
  recording::RowCounts rows{};
  std::uint64_t commits = 0;
  bool resumed = false;             // appended to an existing recording
  std::uint64_t gaps = 0;           // flights whose samples since the previous recorder's last commit are missing
  std::size_t max_queue = 0;        // deepest the queue got
  double blocked_s = 0;             // time DDS listeners waited for room in the queue
};

class RecorderNode {
 public:
  explicit RecorderNode(const RecorderOptions& options);
  ~RecorderNode();

  // Records until *stop, then drains what DDS still delivers, commits and closes.
  RecorderStats run(const std::atomic<bool>& stop);

 private:
  using Item = std::variant<rotorguard::RecordBatch, rotorguard::FlightInfo, rotorguard::VehicleEvent,
                            rotorguard::FaultCommand, rotorguard::GainCommand, rotorguard::WindCommand,
                            rotorguard::ScenarioManifest, rotorguard::Detection>;
  template <class T>
  void enqueue(const T& sample);
  void subscribe();
  void write_loop();
  void write_batches();

  RecorderOptions options_;
  recording::RecordingWriter writer_;
  std::mutex mu_;
  std::condition_variable has_items_, has_room_;
  std::deque<Item> queue_;          // guarded by mu_
  bool closing_ = false;            // guarded by mu_: listeners stop blocking
  int in_enqueue_ = 0;              // guarded by mu_: listeners inside enqueue()
  bool done_ = false;               // guarded by mu_: the writer thread may finish
  std::atomic<std::int64_t> last_arrival_ns_{0};
  std::atomic<bool> failed_{false};  // the writer thread hit an error (error_, under mu_)
  std::string error_;
  RecorderStats stats_;             // writer thread; blocked_s and max_queue under mu_
  StepLedger steps_;  // writer thread
  std::thread thread_;

  std::unique_ptr<dds::Participant> participant_;
  std::unique_ptr<dds::Reader<rotorguard::RecordBatch>> step_reader_;
  std::unique_ptr<dds::Reader<rotorguard::FlightInfo>> flight_reader_;
  std::unique_ptr<dds::Reader<rotorguard::VehicleEvent>> event_reader_;
  std::unique_ptr<dds::Reader<rotorguard::FaultCommand>> fault_reader_;
  std::unique_ptr<dds::Reader<rotorguard::GainCommand>> gain_reader_;
  std::unique_ptr<dds::Reader<rotorguard::WindCommand>> wind_reader_;
  std::unique_ptr<dds::Reader<rotorguard::ScenarioManifest>> manifest_reader_;
  std::unique_ptr<dds::Reader<rotorguard::Detection>> detection_reader_;
  std::map<std::uint32_t, std::uint64_t> detection_state_;  // Detections::kChanges: the detection reader's alone
};

}  // namespace rotorguard::recorder
