// Thin RAII layer over Fast DDS 2.x: one DomainParticipant per process (or per
// service object), QoS taken from named profiles in config/dds/rotorguard.xml, typed
// writers and readers. Entity creation fails loudly (exceptions at start-up only);
// write() and the reader callbacks are the per-sample path.
#pragma once

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/core/LoanableSequence.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/ContentFilteredTopic.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include <CLI/CLI.hpp>

#include <atomic>
#include <chrono>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "dds/ros2_names.hpp"
#include "dds/topics.hpp"
#include "dds/vehicle_set.hpp"

namespace rotorguard::dds {

namespace fdds = eprosima::fastdds::dds;

// QoS profile names in config/dds/rotorguard.xml.
namespace profile {
inline constexpr const char* kParticipant = "rotorguard_participant";
inline constexpr const char* kStreamWriter = "stream_writer";        // lockstep: reliable keep-all, back-pressure
inline constexpr const char* kStreamWriterRealtime = "stream_writer_realtime";  // reliable keep-last, never blocks
inline constexpr const char* kStreamReaderReliable = "stream_reader_reliable";
inline constexpr const char* kDetectionWriter = "detection_writer";  // reliable keep-last 4000 per vehicle, never blocks
inline constexpr const char* kStreamReaderBestEffort = "stream_reader_best_effort";
inline constexpr const char* kDetectionReaderLockstep = "detection_reader_lockstep";  // reliable, keep-last 1000
inline constexpr const char* kCommandWriter = "command_writer";      // reliable
inline constexpr const char* kCommandReader = "command_reader";
inline constexpr const char* kLatchedWriter = "latched_writer";      // reliable, transient-local
inline constexpr const char* kHealthWriter = "health_writer";        // latched, its liveliness asserted by each sample
inline constexpr const char* kLatchedReader = "latched_reader";
inline constexpr const char* kReplayPx4Writer = "replay_px4_writer";  // best effort, as PX4's uXRCE-DDS agent writes
// Request the writers' liveliness lease and deadline (ReaderStatus events).
inline constexpr const char* kMonitorStreamReader = "monitor_stream_reader";    // best effort
inline constexpr const char* kMonitorLatchedReader = "monitor_latched_reader";  // reliable, transient-local
}  // namespace profile

// A writer of another participant, as discovery announced it: for services
// that follow topics they cannot name in advance (rotorguard-inference
// --source px4: a reader per discovered rt/<ns>/fmu/out/sensor_combined).
struct DiscoveredWriter {
  std::string topic;
  std::string type;
};

struct ParticipantOptions {
  int domain_id = 0;             // DDS domain; fleets on one network use different ids
  std::string name = "rotorguard";
  std::string profiles_file;     // besides $FASTRTPS_DEFAULT_PROFILES_FILE: a file with the participant profile
  std::string topic_prefix;      // empty: default_topic_prefix()
  // Called on Fast DDS's discovery thread for each remote writer discovered
  // (not when it changes or goes): only hand it on, to a thread of your own
  // that makes any entity. Empty: not called.
  std::function<void(const DiscoveredWriter&)> on_writer_discovered;
  // DDS Security (authentication PKI-DH, access control with signed
  // governance and permissions, AES-GCM-GMAC encryption) with the files of a
  // directory made by deploy/security/make_pki.sh; empty: $ROTORGUARD_SECURITY_DIR,
  // and off when that is empty too.
  std::string security_dir;
  std::string identity;          // its NAME.cert.pem, NAME.key.pem, NAME.permissions.p7s; empty: `name`
                                 // without "rotorguard-" (plant, inference, ...)
  // ROS 2 names of the topics (ros2_names.hpp): "off", "also" or "only";
  // empty: $ROTORGUARD_ROS2_NAMES, and off when that is empty too.
  std::string ros2_names;
};

inline constexpr const char* kSecurityDirVariable = "ROTORGUARD_SECURITY_DIR";

// The participant properties that turn DDS Security on for `identity` with
// the files in `dir`. Throws std::runtime_error naming the first file missing.
std::vector<std::pair<std::string, std::string>> security_properties(const std::string& dir,
                                                                     const std::string& identity);

// Domain id default: $ROTORGUARD_DOMAIN_ID, else 0.
int default_domain_id();

// Adds --domain, --topic-prefix, --dds-profiles, --security, --identity and
// --ros2-names (every DDS binary has them) to app, writing into options; call
// resolve_domain() after parsing to fill in the defaults (the topic prefix too)
// (it throws std::invalid_argument for ROS 2 names the prefix cannot have).
void add_dds_options(CLI::App& app, ParticipantOptions& options);
void resolve_domain(ParticipantOptions& options);

// A service's share of the vehicles on its command line: --vehicles LIST and
// --share I/N (the I-th of N parts of that list).
struct VehicleShareOptions {
  std::string vehicles = "all";
  std::string share;
};
void add_vehicle_options(CLI::App& app, VehicleShareOptions& options, const std::string& what);
// Throws std::invalid_argument naming the option.
VehicleSet resolve_vehicles(const VehicleShareOptions& options);

class Participant;

template <class T>
struct TypeTraits;  // specialised in types.hpp: PubSubType

// Counts matched readers as discovery reports them, so that the per-sample path
// can ask "is anyone listening?" with one atomic load. It may listen to
// several writers (a stream and its ROS-named twin): it sums their readers.
class MatchCounter : public fdds::DataWriterListener {
 public:
  void on_publication_matched(fdds::DataWriter*, const fdds::PublicationMatchedStatus& st) override {
    readers_.fetch_add(st.current_count_change, std::memory_order_relaxed);
  }
  int readers() const noexcept { return readers_.load(std::memory_order_relaxed); }

 private:
  std::atomic<int> readers_{0};
};

// One stream's writer: one DataWriter, or with --ros2-names also two, the
// stream's and its ROS-named twin's, both written with the same sample.
template <class T>
class Writer {
 public:
  Writer() = default;
  explicit Writer(fdds::DataWriter* w, fdds::DataWriter* twin = nullptr) : w_(w), twin_(twin) {}
  // Per-sample path: no exceptions, no allocation or lock of its own (each
  // DataWriter::write takes its writer's); false when DDS refused the sample
  // under either name.
  bool write(const T& sample) noexcept {
    bool ok = w_->write(const_cast<T*>(&sample));
    if (twin_ != nullptr) ok = twin_->write(const_cast<T*>(&sample)) && ok;
    return ok;
  }
  // The readers of the stream under either name.
  int matched() const { return matched(w_) + (twin_ != nullptr ? matched(twin_) : 0); }
  // Both writers': OK when every reader of either acknowledged everything.
  ReturnCode_t wait_for_acknowledgments(const eprosima::fastrtps::Duration_t& max_wait) {
    const ReturnCode_t rc = w_->wait_for_acknowledgments(max_wait);
    if (twin_ == nullptr) return rc;
    const ReturnCode_t twin_rc = twin_->wait_for_acknowledgments(max_wait);
    return rc == ReturnCode_t::RETCODE_OK ? twin_rc : rc;
  }
  // Both writers' histories; `removed` counts the samples of both.
  ReturnCode_t clear_history(std::size_t* removed) {
    const ReturnCode_t rc = w_->clear_history(removed);
    if (twin_ == nullptr) return rc;
    std::size_t twin_removed = 0;
    const ReturnCode_t twin_rc = twin_->clear_history(&twin_removed);
    if (removed != nullptr) *removed += twin_removed;
    return rc == ReturnCode_t::RETCODE_OK ? twin_rc : rc;
  }
  // The stream's own DataWriter (with --ros2-names only: the ROS-named one).
  fdds::DataWriter* raw() const noexcept { return w_; }
  // With --ros2-names also: the ROS-named twin; else null.
  fdds::DataWriter* raw_twin() const noexcept { return twin_; }
  explicit operator bool() const noexcept { return w_ != nullptr; }

 private:
  static int matched(fdds::DataWriter* w) {
    fdds::PublicationMatchedStatus st;
    w->get_publication_matched_status(st);
    return st.current_count;
  }
  fdds::DataWriter* w_ = nullptr;
  fdds::DataWriter* twin_ = nullptr;
};

// A reader whose callback runs on Fast DDS's listener thread for every valid sample.
// What a reader's QoS contracts report, when its profile requests them (a
// finite liveliness lease, a deadline: monitor_stream_reader,
// monitor_latched_reader). Called on Fast DDS's listener thread.
struct ReaderStatus {
  // A matched writer turned alive or not alive; `writer` is its handle
  // (SampleInfo::publication_handle of its samples).
  std::function<void(const fdds::LivelinessChangedStatus&, const fdds::InstanceHandle_t& writer)> liveliness;
  // An instance had no new sample for the deadline: its handle (the
  // SampleInfo::instance_handle of its samples; a hash of the key when DDS
  // Security protects it, so the caller maps handles to vehicles itself).
  std::function<void(const fdds::RequestedDeadlineMissedStatus&, const fdds::InstanceHandle_t& instance)> deadline;
};

template <class T>
class Reader : public fdds::DataReaderListener {
 public:
  using Callback = std::function<void(const T&, const fdds::SampleInfo&)>;
  explicit Reader(Callback cb, ReaderStatus status = {}) : cb_(std::move(cb)), status_(std::move(status)) {}

  // Takes everything available in batches on loan. take_next_sample() looks for
  // the next sample from the start of the reader's history each time, which is
  // quadratic in the backlog: a reader that fell behind never caught up.
  void on_data_available(fdds::DataReader* reader) override {
    while (reader->take(data_, infos_, kBatch) == ReturnCode_t::RETCODE_OK) {
      for (fdds::LoanableCollection::size_type i = 0; i < data_.length(); ++i) {
        if (infos_[i].valid_data) cb_(data_[i], infos_[i]);
      }
      reader->return_loan(data_, infos_);
    }
  }
  void on_subscription_matched(fdds::DataReader*, const fdds::SubscriptionMatchedStatus& st) override {
    matched_.store(st.current_count, std::memory_order_relaxed);
  }
  void on_liveliness_changed(fdds::DataReader*, const fdds::LivelinessChangedStatus& st) override {
    if (status_.liveliness) status_.liveliness(st, st.last_publication_handle);
  }
  void on_requested_deadline_missed(fdds::DataReader*, const fdds::RequestedDeadlineMissedStatus& st) override {
    if (status_.deadline) status_.deadline(st, st.last_instance_handle);
  }
  int matched() const noexcept { return matched_.load(std::memory_order_relaxed); }
  fdds::DataReader* raw() const noexcept { return r_; }
  void attach(fdds::DataReader* r) noexcept { r_ = r; }

 private:
  static constexpr std::int32_t kBatch = 256;
  Callback cb_;
  ReaderStatus status_;
  fdds::LoanableSequence<T> data_;
  fdds::SampleInfoSeq infos_;
  std::atomic<int> matched_{0};
  fdds::DataReader* r_ = nullptr;
};

class Participant {
 public:
  explicit Participant(const ParticipantOptions& options);
  ~Participant();
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  // With --ros2-names also, the writer writes each sample under both names,
  // and `listener` hears both DataWriters (a MatchCounter sums their
  // readers); with only, under the ROS 2 name alone.
  template <class T>
  Writer<T> writer(const char* stream_name, const char* qos_profile, fdds::DataWriterListener* listener = nullptr) {
    if (ros2_names_ == Ros2Names::kOnly) {
      return Writer<T>(create_writer(ros2_topic<T>(stream_name), qos_profile, listener, true));
    }
    fdds::DataWriter* w = create_writer(topic<T>(stream_name), qos_profile, listener, false);
    if (ros2_names_ == Ros2Names::kOff) return Writer<T>(w);
    return Writer<T>(w, create_writer(ros2_topic<T>(stream_name), qos_profile, listener, true));
  }

  // The reader object must outlive this participant's entities; keep it in a
  // unique_ptr owned next to the participant and destroy the participant first.
  // With a set of vehicles other than all, the reader subscribes to a
  // content-filtered topic on the type's vehicle_id key (vehicle_filter.hpp):
  // the writers send it only those vehicles' samples.
  // It reads one name, so that no sample comes twice: rotorguard's own, or
  // with --ros2-names only the ROS 2 name (its SampleInfo then has no
  // instance handle: the ROS-named topics are keyless).
  template <class T>
  std::unique_ptr<Reader<T>> reader(const char* stream_name, const char* qos_profile,
                                    typename Reader<T>::Callback cb, const VehicleSet& vehicles = {},
                                    ReaderStatus status = {}) {
    auto r = std::make_unique<Reader<T>>(std::move(cb), std::move(status));
    const bool ros2 = ros2_names_ == Ros2Names::kOnly;
    fdds::Topic* t = ros2 ? ros2_topic<T>(stream_name) : topic<T>(stream_name);
    r->attach(create_reader(filtered(t, vehicles, ros2), qos_profile, r.get(), ros2));
    return r;
  }

  // A new reader of `stream_name` in place of `r`, with the same callback
  // kind: a new late joiner of every latched writer. Fast DDS 2.9 now and
  // then never delivers a reliable transient-local writer's history to a
  // late-joining reader (about one start in a hundred in a campaign; an open
  // upstream report, eProsima/Fast-DDS#3822), and waits for it forever; a
  // second reader has been matched afresh. The old reader is kept in
  // `retired` (its DataReader still holds it as listener and may still call
  // it), so the callback must take a repeat (all latched streams are keyed
  // and their receivers drop repeats). An empty `r`: the first reader, none
  // retired.
  template <class T>
  void renew(std::unique_ptr<Reader<T>>& r, std::vector<std::unique_ptr<Reader<T>>>& retired, const char* stream_name,
             const char* qos_profile, typename Reader<T>::Callback cb, const VehicleSet& vehicles = {}) {
    auto fresh = reader<T>(stream_name, qos_profile, std::move(cb), vehicles);
    if (r) retired.push_back(std::move(r));
    r = std::move(fresh);
  }

  // Which names this participant's topics go by.
  Ros2Names ros2_names() const noexcept { return ros2_names_; }

  // A reader or writer of a topic named as given, not under topic_prefix()
  // nor renamed for ROS 2: another system's topic ("rt/fmu/out/sensor_combined",
  // type px4_msgs::msg::dds_::SensorCombined_). No content filter.
  template <class T>
  std::unique_ptr<Reader<T>> reader_absolute(const std::string& topic_name, const char* qos_profile,
                                             typename Reader<T>::Callback cb) {
    auto r = std::make_unique<Reader<T>>(std::move(cb));
    r->attach(create_absolute_reader(absolute_topic<T>(topic_name), qos_profile, r.get()));
    return r;
  }
  template <class T>
  Writer<T> writer_absolute(const std::string& topic_name, const char* qos_profile) {
    return Writer<T>(create_absolute_writer(absolute_topic<T>(topic_name), qos_profile));
  }

  // This participant's topic prefix (its options', else default_topic_prefix()),
  // and a stream's topic under it: "rotorguard/imu".
  const std::string& topic_prefix() const noexcept { return prefix_; }
  std::string topic_name(const char* stream_name) const { return dds::topic_name(prefix_, stream_name); }

  fdds::DomainParticipant* raw() const noexcept { return participant_; }
  int domain_id() const noexcept { return domain_id_; }
  // The name of the participant a writer belongs to (its handle, e.g. from
  // ReaderStatus::liveliness), as discovered: "rotorguard-plant"; "?" if unknown.
  std::string peer_name(const fdds::InstanceHandle_t& writer) const;

 private:
  template <class T>
  fdds::Topic* topic(const char* stream_name) {
    const std::string name = topic_name(stream_name);
    auto it = topics_.find(name);
    if (it != topics_.end()) return it->second;
    fdds::TypeSupport type(new typename TypeTraits<T>::PubSub());
    return register_topic(name, type);
  }
  // The stream's ROS-named twin: topic "rt/<prefix><stream>", keyless type
  // rotorguard_msgs::msg::dds_::<Name>_.
  template <class T>
  fdds::Topic* ros2_topic(const char* stream_name) {
    const std::string name = ros2_topic_checked(stream_name);
    auto it = topics_.find(name);
    if (it != topics_.end()) return it->second;
    fdds::TypeSupport type(new Ros2TwinType<typename TypeTraits<T>::PubSub>());
    return register_topic(name, type);
  }
  std::string ros2_topic_checked(const char* stream_name) const;  // throws for a name ROS 2 cannot have
  fdds::Topic* register_topic(const std::string& name, fdds::TypeSupport type);
  fdds::TopicDescription* filtered(fdds::Topic* topic, const VehicleSet& vehicles, bool keyless_twin);
  fdds::DataWriter* create_writer(fdds::Topic* topic, const char* qos_profile, fdds::DataWriterListener* listener,
                                  bool keyless_twin);
  fdds::DataReader* create_reader(fdds::TopicDescription* topic, const char* qos_profile,
                                  fdds::DataReaderListener* listener, bool keyless_twin);

  template <class T>
  fdds::Topic* absolute_topic(const std::string& name) {
    auto it = topics_.find(name);
    if (it != topics_.end()) return it->second;
    fdds::TypeSupport type(new typename TypeTraits<T>::PubSub());
    return register_topic(name, type);
  }
  fdds::DataReader* create_absolute_reader(fdds::Topic* topic, const char* qos_profile,
                                           fdds::DataReaderListener* listener);
  fdds::DataWriter* create_absolute_writer(fdds::Topic* topic, const char* qos_profile);

  // Discovered participants' names by GUID prefix (and, when asked, their writers).
  class Peers : public fdds::DomainParticipantListener {
   public:
    void on_participant_discovery(fdds::DomainParticipant*, eprosima::fastrtps::rtps::ParticipantDiscoveryInfo&& info) override;
    std::string name(const eprosima::fastrtps::rtps::GuidPrefix_t& prefix) const;
    void on_publisher_discovery(fdds::DomainParticipant*, eprosima::fastrtps::rtps::WriterDiscoveryInfo&& info) override;
    // Before the participant exists: Fast DDS calls the listener from then on.
    void follow_writers(std::function<void(const DiscoveredWriter&)> f) { on_writer_ = std::move(f); }

   private:
    mutable std::mutex mu_;
    std::map<eprosima::fastrtps::rtps::GuidPrefix_t, std::string> names_;
    std::function<void(const DiscoveredWriter&)> on_writer_;
  };

  int domain_id_;
  std::string prefix_;
  Ros2Names ros2_names_;
  Peers peers_;  // before the participant: it outlives its callbacks
  fdds::DomainParticipant* participant_ = nullptr;
  fdds::Publisher* publisher_ = nullptr;
  fdds::Subscriber* subscriber_ = nullptr;
  std::map<std::string, fdds::Topic*> topics_;
  int filtered_topics_ = 0;
  bool shm_ = true;  // false: /dev/shm had no room; UDP only, no data sharing
};

// Waits until pred() or timeout; polls every 5 ms. True if pred() held.
bool wait_until(const std::function<bool()>& pred, std::chrono::milliseconds timeout,
                const std::atomic<bool>* abort = nullptr);

// wait_until in slices: after each slice that passes without pred() it says
// what it still waits for ("still waiting for <what> after 10 s", a warning)
// and calls on_slice() if given. A service that gives up names what it waited
// for, and on_slice can subscribe again (Participant::renew). True if pred()
// held; false on timeout or stop.
bool wait_saying(const char* what, const std::function<bool()>& pred, std::chrono::milliseconds timeout,
                 const std::atomic<bool>& stop, const std::function<void()>& on_slice = {},
                 std::chrono::milliseconds slice = std::chrono::seconds(10));

}  // namespace rotorguard::dds
