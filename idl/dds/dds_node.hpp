#pragma once
/// Thin helpers over Fast DDS 2.9 shared by the world and agent nodes: XML profiles,
/// a participant that owns its entities, and an inbox reader whose listener only copies
/// samples out. The step logic of a node runs on its own thread and waits on a Waker.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "common/discovery_timing.hpp"
#include "common/participant_ids.hpp"
#include "common/topic_names.hpp"
#include "idl/dds/discovery_repair.hpp"
#include "idl/dds/writer_binding.hpp"

#include <fastcdr/exceptions/Exception.h>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

namespace swarm::dds {

class EndpointPlan;
struct PlannedEndpoint;

/// The QoS file to use: `explicit_path` if not empty, else $SWARM_QOS_FILE, else the
/// profiles shipped in deploy/qos/.
std::string profiles_path(const std::string& explicit_path = "");

/// Loads the XML profiles (must run before any participant or default QoS is read,
/// or Fast DDS silently uses its built-in defaults).
/// @throws std::runtime_error if the file is missing or invalid.
void load_profiles(const std::string& path);

/// Silences Fast DDS's own console log below errors.
void quiet_fastdds_log();

/// Ends the process with `code` after a finished run without deleting its DDS entities:
/// flushes stdout, stderr and the logs, then std::_Exit. In Fast DDS 2.9.1 a participant
/// that processes the departure of a peer while that peer's lease check runs can abort
/// (assertion in PDP::check_remote_participant_liveliness); at the end of a run all
/// processes leave at once, and a 30-robot run here lost an agent that way.
/// Peers that are still up drop this one by its lease; the launcher removes the shared
/// memory files it leaves.
[[noreturn]] void exit_without_teardown(int code);

/// Wakes the node's step thread when its readers got data. The waiter says how many
/// samples it needs at least, so a thread that waits for 29 peers is woken once, not
/// 29 times: each wake-up is a context switch, and on this kind of machine those are
/// most of the cost of a lockstep step.
class Waker {
 public:
  /// `samples` more arrived; wakes the waiter once it has as many as it asked for.
  void notify(std::uint64_t samples = 1) {
    bool wake = false;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      generation_ += samples;
      wake = generation_ >= wake_at_;
    }
    if (wake) cv_.notify_all();
  }
  /// Wakes the waiter whatever it asked for (a status change, not a sample).
  void notify_now() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      ++generation_;
      forced_ = true;
    }
    cv_.notify_all();
  }
  /// Samples counted so far (read before draining, pass to wait_after).
  std::uint64_t generation() {
    std::lock_guard<std::mutex> lock(mutex_);
    return generation_;
  }
  /// Blocks until at least `samples` arrived after `seen` (or notify_now() was called),
  /// `deadline` passed, or 100 ms went by (so that callers notice a stop request from
  /// a signal handler). Ask only for samples that must come: a waiter that asks for
  /// more than will arrive sleeps until the 100 ms slice ends.
  /// @returns false if fewer arrived.
  bool wait_after(std::uint64_t seen, std::chrono::steady_clock::time_point deadline, std::uint64_t samples = 1) {
    std::unique_lock<std::mutex> lock(mutex_);
    const auto slice = std::chrono::steady_clock::now() + std::chrono::milliseconds(100);
    wake_at_ = seen + std::max<std::uint64_t>(samples, 1);
    const bool woken = cv_.wait_until(lock, std::min(deadline, slice), [&] { return forced_ || generation_ >= wake_at_; });
    wake_at_ = 0;
    forced_ = false;
    return woken;
  }

 private:
  std::mutex mutex_;
  std::condition_variable cv_;
  std::uint64_t generation_ = 0;
  /// generation_ at which the waiter wants to wake (0: no waiter, wake at once).
  std::uint64_t wake_at_ = 0;
  bool forced_ = false;
};

// The participant id scheme (world 0, agent i i+1, bridges after them) is in
// common/participant_ids.hpp, where the launcher reads it too.
using swarm::world_participant_id;
using swarm::agent_participant_id;
using swarm::bridge_participant_id;
using swarm::observer_participant_id;
using swarm::kFirstBridgeParticipantId;

/// One robot_state sample as a LivelinessWatch keeps it (keep_samples), with its writer.
struct Announcement {
  int robot = 0;
  std::uint32_t step = 0;
  double x = 0.0, y = 0.0, theta = 0.0;
  std::uint8_t mode = 0;
  eprosima::fastrtps::rtps::InstanceHandle_t writer;
};

/// A participant's listener that keeps the names of the remote participants it knows now,
/// and counts those it lost because their lease expired (DROPPED in Fast DDS; each logged
/// at info level), so that a long discovery can say whom it still lacks. It also hears the
/// peers' repair requests (idl/dds/discovery_repair.hpp) that name its participant, for
/// Participant to answer. Thread-safe.
class ParticipantRoster : public eprosima::fastdds::dds::DomainParticipantListener {
 public:
  void on_participant_discovery(eprosima::fastdds::dds::DomainParticipant* participant,
                                eprosima::fastrtps::rtps::ParticipantDiscoveryInfo&& info) override;
  /// Notes the partition each remote writer publishes in (note_remote_writer): under
  /// DDS-Security it says whom the writer speaks for. Fast DDS calls this before it
  /// matches the writer with any reader, so before any of its samples arrive.
  void on_publisher_discovery(eprosima::fastdds::dds::DomainParticipant* participant,
                              eprosima::fastrtps::rtps::WriterDiscoveryInfo&& info) override;
  /// Under DDS-Security: logs (warning) and counts each remote participant whose
  /// authentication failed (another CA's certificate, an expired one). One without
  /// security at all is logged and counted by on_participant_discovery, which Fast DDS
  /// calls before it ignores such a participant.
  void onParticipantAuthentication(eprosima::fastdds::dds::DomainParticipant* participant,
                                   eprosima::fastrtps::rtps::ParticipantAuthenticationInfo&& info) override;
  /// Remote participants refused by authentication so far.
  std::size_t refused_by_authentication() const;
  /// How many remote participants are known now.
  std::size_t known() const;
  /// Which of `names` are not known now.
  std::vector<std::string> unknown_of(const std::vector<std::string>& names) const;
  /// Remote participants dropped because their lease expired, so far.
  std::size_t dropped_by_lease() const;
  /// The participant it listens for is `own_name` (set by Participant): requests naming it
  /// are asks to announce anew.
  void listen_as(const std::string& own_name);
  /// Seconds (steady clock) since a participant was last discovered or lost, or since
  /// this roster was made.
  double quiet_for_s() const;
  /// Waits until a peer's new repair request names this participant, at most `timeout`,
  /// or until stop_waiting(). @returns true if one did (and clears it).
  bool wait_for_ask(std::chrono::milliseconds timeout);
  /// Ends every wait_for_ask, now and later.
  void stop_waiting();
  /// Whether stop_waiting() was called.
  bool stopped() const;
  /// Peers' requests that named this participant, so far (each generation once).
  std::size_t asks() const;

 private:
  mutable std::mutex mutex_;
  std::condition_variable asked_cv_;
  std::multiset<std::string> known_;  // a restarted process is known twice until the old one's lease ends
  std::size_t dropped_ = 0;
  std::size_t refused_ = 0;
  std::string own_name_;
  /// Peer name -> the generation of its last request that named this participant.
  std::map<std::string, std::uint32_t> answered_;
  bool asked_ = false;
  bool stopping_ = false;
  std::size_t asks_ = 0;
  std::chrono::steady_clock::time_point last_change_ = std::chrono::steady_clock::now();
};

/// A robot_state reader's listener for observers: which writer is which robot (from its
/// samples) and when each writer's liveliness lease expired (steady clock). It only
/// copies data out; ids are checked against `robots`.
class LivelinessWatch : public eprosima::fastdds::dds::DataReaderListener {
 public:
  /// `waker` (optional) is woken when a lease expires; with `keep_samples` the samples
  /// wait for drain() (a wall-clock agent reads its peers' starts from them).
  explicit LivelinessWatch(int robots, Waker* waker = nullptr, bool keep_samples = false)
      : robots_(robots), waker_(waker), keep_samples_(keep_samples) {}
  /// The samples received since the last call (keep_samples only): those of valid ids
  /// from the writer that speaks for the robot (WriterBinding, released when it leaves).
  std::vector<Announcement> drain() {
    std::lock_guard<std::mutex> lock(mutex_);
    std::vector<Announcement> out;
    out.swap(samples_);
    return out;
  }
  /// Robots with a present writer whose lease runs now.
  std::set<int> alive_now() const;
  void on_data_available(eprosima::fastdds::dds::DataReader* reader) override;
  void on_liveliness_changed(eprosima::fastdds::dds::DataReader*,
                             const eprosima::fastdds::dds::LivelinessChangedStatus& status) override;
  /// Robot -> the first time its writer was seen gone: its lease expired, or it left while
  /// alive (s on the steady clock).
  std::map<int, double> lost_at_s() const;
  /// Robot -> since when (s, steady clock) its lease is expired, for the robots whose
  /// lease is expired now (a writer that asserts itself again is alive again).
  std::map<int, double> lost_now() const;
  /// A writer that left lets its robot's id go: a restarted agent's writer may claim it.
  void on_subscription_matched(eprosima::fastdds::dds::DataReader*,
                               const eprosima::fastdds::dds::SubscriptionMatchedStatus& status) override;
  /// The latest step a present writer of robot `robot` announced (a restarted agent
  /// announces the step it is back from once it is ready), if any.
  std::optional<std::uint32_t> announced_step(int robot) const;
  /// robot_state samples with data taken so far.
  std::uint64_t taken() const { return taken_; }

 private:
  int robots_;
  Waker* waker_;
  bool keep_samples_;
  std::atomic<std::uint64_t> taken_{0};
  mutable std::mutex mutex_;
  std::vector<Announcement> samples_;
  std::map<eprosima::fastrtps::rtps::InstanceHandle_t, int> robot_of_writer_;
  std::vector<std::pair<eprosima::fastrtps::rtps::InstanceHandle_t, double>> expired_;
  /// Writers whose lease is expired now, and since when.
  std::map<eprosima::fastrtps::rtps::InstanceHandle_t, double> expired_now_;
  WriterBinding binding_;
  /// Writers that spoke for a robot and are still matched.
  std::set<eprosima::fastrtps::rtps::InstanceHandle_t> present_;
  /// The latest step each present writer announced.
  std::map<eprosima::fastrtps::rtps::InstanceHandle_t, std::uint32_t> announced_;
  /// (writer, time) pairs keyed by the robots those writers speak for (mutex_ held).
  template <class Expiries>
  std::map<int, double> by_robot(const Expiries& expiries) const;
};

/// A sample as received, with the writer that sent it, its source timestamp (s since the
/// epoch of the writer's system clock: when the writer says the sample holds) and when it
/// came (s on this process's steady clock: a simulated link delays it from then).
template <class T>
struct Received {
  T sample;
  eprosima::fastrtps::rtps::InstanceHandle_t writer;
  double source_time_s = 0.0;
  double arrived_s = 0.0;
};

/// A reader's listener that takes every valid sample into a queue (T: generated type).
template <class T>
class Inbox : public eprosima::fastdds::dds::DataReaderListener {
 public:
  explicit Inbox(Waker& waker) : waker_(waker) {}

  void on_data_available(eprosima::fastdds::dds::DataReader* reader) override {
    T sample;
    eprosima::fastdds::dds::SampleInfo info;
    std::uint64_t got = 0;
    std::uint64_t bytes = 0;
    const double arrived = std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
    while (reader->take_next_sample(&sample, &info) == eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      std::lock_guard<std::mutex> lock(mutex_);
      queue_.push_back(Received<T>{sample, info.publication_handle,
                                   1e-9 * static_cast<double>(info.source_timestamp.to_ns()), arrived});
      ++got;
      bytes += T::getCdrSerializedSize(sample);
    }
    taken_ += got;
    bytes_taken_ += bytes;
    if (got > 0) waker_.notify(got);
  }

  void on_liveliness_changed(eprosima::fastdds::dds::DataReader*,
                             const eprosima::fastdds::dds::LivelinessChangedStatus&) override {
    waker_.notify_now();
  }

  void on_subscription_matched(eprosima::fastdds::dds::DataReader*,
                               const eprosima::fastdds::dds::SubscriptionMatchedStatus& status) override {
    if (status.current_count_change >= 0) return;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      gone_.push_back(status.last_publication_handle);
    }
    waker_.notify_now();
  }

  /// Writers unmatched since the last call (their process ended or its lease ran out).
  std::vector<eprosima::fastrtps::rtps::InstanceHandle_t> drain_gone() {
    std::lock_guard<std::mutex> lock(mutex_);
    std::vector<eprosima::fastrtps::rtps::InstanceHandle_t> out;
    out.swap(gone_);
    return out;
  }

  /// Samples with data this reader took so far (valid or not by the node's checks): the
  /// deliveries the benchmarks count.
  std::uint64_t taken() const { return taken_; }
  /// The CDR size of the samples counted by taken(), summed (bytes; the benchmarks size
  /// the bare middleware's samples by it, tools/dds_floor).
  std::uint64_t bytes_taken() const { return bytes_taken_; }

  /// Everything received since the last drain, in arrival order.
  std::vector<Received<T>> drain() {
    std::lock_guard<std::mutex> lock(mutex_);
    std::vector<Received<T>> out;
    out.swap(queue_);
    return out;
  }

 private:
  Waker& waker_;
  std::atomic<std::uint64_t> taken_{0};
  std::atomic<std::uint64_t> bytes_taken_{0};
  std::mutex mutex_;
  std::vector<Received<T>> queue_;
  std::vector<eprosima::fastrtps::rtps::InstanceHandle_t> gone_;
};

/// Samples taken per topic name, of one process.
using TakenByTopic = std::map<std::string, std::uint64_t>;

/// Writes what one process took per topic and what it cost, as JSON, to `path` (for
/// swarm_launch --process-stats): {"process": ..., "samples_taken": {topic: count},
/// "voluntary_context_switches", "involuntary_context_switches", "user_s", "system_s",
/// "max_rss_kb"}, the latter of all the process's threads so far (getrusage), and
/// "bytes_taken": {topic: CDR bytes of those samples} for the topics in `bytes`.
/// @returns false (and logs) if the file cannot be written.
bool write_process_stats(const std::string& path, const std::string& process, const TakenByTopic& taken,
                         const std::map<std::string, double>& extra = {}, const TakenByTopic& bytes = {});

/// This process's CPU time (s) and context switches so far, of all its threads (getrusage).
struct ProcessUsage {
  double cpu_s = 0.0;
  double context_switches = 0.0;
  static ProcessUsage now();
};

/// What a process spent from `start` to `end`, as write_process_stats' extra entries
/// "steps_cpu_s" and "steps_context_switches": the steps alone, without start-up and
/// discovery (scripts/bench speed compares them with the bare DDS floor's).
std::map<std::string, double> steps_usage(const ProcessUsage& start, const ProcessUsage& end);

/// A participant with one publisher and one subscriber; owns every entity it creates
/// and deletes them in its destructor.
/// Payloads that could not be decoded (GuardedPubSubType), in this process.
std::atomic<std::uint64_t>& undecodable_payloads();

/// The generated type support with a deserialize() that turns every Fast CDR exception
/// into an undecodable payload (dropped and counted). fastddsgen 2.3.0's code catches
/// only NotEnoughMemoryException: a payload with a bad encapsulation byte threw
/// BadParamException out of the reader's take and ended the process (found by
/// tests/fuzz/fuzz_samples).
template <class PubSub>
class GuardedPubSubType : public PubSub {
 public:
  bool deserialize(eprosima::fastrtps::rtps::SerializedPayload_t* payload, void* data) override {
    try {
      if (PubSub::deserialize(payload, data)) return true;
    } catch (const eprosima::fastcdr::exception::Exception&) {
    }
    ++undecodable_payloads();
    return false;
  }
};

class Participant {
 public:
  /// @param participant_id fixes the RTPS participant id (and so its ports); processes
  ///        started at once may otherwise pick the same id over shared memory and steal
  ///        each other's samples. -1 lets Fast DDS choose.
  /// @param participants processes of the mission on this domain (0: not known): past
  ///        kMaxParticipantsForShortLease it sets the lease and announcement period
  ///        (common/discovery_timing.hpp) over the profile's; on loopback, past 120 it
  ///        adds the ids past 119 as initial peers (common/participant_ids.hpp).
  /// @param roster hears of the participant's discoveries (it must outlive this), or null;
  ///        with one, a thread answers the peers' repair requests that name `name` (a
  ///        new announcement, at most every kRepairAnswerGap).
  /// @param plan non-null: static endpoint discovery (idl/dds/static_discovery.hpp) with
  ///        this plan, which must hold `name`; each writer() and reader() then must be in it.
  ///        The participant then starts disabled: it neither announces itself nor hears
  ///        others until enable(), so that its first announcement holds the endpoints
  ///        made meanwhile (one announcement to every peer instead of one per endpoint).
  /// @throws std::runtime_error if the participant cannot be created, its id's ports pass
  ///         65535 on this domain, or `plan` does not hold `name`.
  Participant(int domain_id, const std::string& name, int participant_id = -1, int participants = 0,
              ParticipantRoster* roster = nullptr, const EndpointPlan* plan = nullptr);
  ~Participant();
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  /// Starts discovery and every endpoint made so far (a participant with a plan starts
  /// disabled); nothing to do if it is enabled already. Endpoints made after it are
  /// enabled at once.
  /// @throws std::runtime_error if Fast DDS cannot enable it.
  void enable();
  /// Whether `handle` (a writer's or a reader's) belongs to this participant.
  bool owns(const eprosima::fastrtps::rtps::InstanceHandle_t& handle) const;

  /// For a node waiting for its peers: when discovery has been quiet for
  /// `timing.quiet` and it last asked `timing.period` ago or more, announces this participant
  /// anew and asks the peers among `expected` that the roster does not know to do so too
  /// (idl/dds/discovery_repair.hpp). Needs a roster.
  /// @returns the peers asked for now (empty: none asked now).
  /// @throws std::runtime_error if Fast DDS refuses the new user data.
  std::vector<std::string> mend_discovery(const std::vector<std::string>& expected, const RepairTiming& timing = {});
  /// For a node whose peers are all matched: withdraws its request, if it made one.
  /// @throws std::runtime_error if Fast DDS refuses the new user data.
  void discovery_complete();
  /// Announcements made anew so far: to ask, and to answer.
  std::size_t announced_anew() const;

  /// The topic `name` of type PubSubType (registered on first use).
  /// @throws std::runtime_error on failure.
  template <class PubSubType>
  eprosima::fastdds::dds::Topic* topic(const std::string& name) {
    eprosima::fastdds::dds::TypeSupport type(new GuardedPubSubType<PubSubType>());
    return make_topic(name, type);
  }

  /// @throws std::runtime_error if the writer cannot be created (e.g. unknown profile), or
  ///         with static discovery, if it is not in the plan with this profile.
  eprosima::fastdds::dds::DataWriter* writer(eprosima::fastdds::dds::Topic* topic, const std::string& profile);
  /// @throws std::runtime_error if the reader cannot be created, or with static discovery,
  ///         if it is not in the plan with this profile.
  eprosima::fastdds::dds::DataReader* reader(eprosima::fastdds::dds::Topic* topic, const std::string& profile,
                                             eprosima::fastdds::dds::DataReaderListener* listener);
  /// Deletes `reader` (one of this participant's); its remote writers unmatch it and stop
  /// sending to it.
  /// @throws std::runtime_error if Fast DDS refuses.
  void delete_reader(eprosima::fastdds::dds::DataReader* reader);

 private:
  eprosima::fastdds::dds::Topic* make_topic(const std::string& name, eprosima::fastdds::dds::TypeSupport type);
  /// The planned user id of this participant's writer / reader on `topic` (static
  /// discovery), or -1 without a plan.
  /// @throws std::runtime_error if the endpoint is not planned, or with another profile.
  std::int16_t planned_user_id(const std::string& topic, bool writer, const std::string& profile) const;

  /// A new participant announcement with `request_` (generation raised) as user data.
  /// @throws std::runtime_error if Fast DDS refuses it.
  void announce_anew();
  /// The answering thread: announces anew when a peer asked (ParticipantRoster).
  void answer_asks();

  std::string name_;
  ParticipantRoster* roster_ = nullptr;
  /// Under DDS-Security without a roster given: one of its own, to hear of the writers'
  /// partitions (writer_partition).
  std::unique_ptr<ParticipantRoster> own_roster_;
  /// What this participant asks of its peers now, and when it last asked.
  mutable std::mutex repair_mutex_;
  RepairRequest request_;
  std::chrono::steady_clock::time_point last_asked_{};
  std::size_t announced_anew_ = 0;
  std::thread answering_;
  /// Static discovery: this participant's planned endpoints by (topic, writer).
  std::map<std::pair<std::string, bool>, std::pair<std::int16_t, std::string>> planned_;
  bool static_discovery_ = false;
  eprosima::fastdds::dds::DomainParticipant* participant_ = nullptr;
  eprosima::fastdds::dds::Publisher* publisher_ = nullptr;
  eprosima::fastdds::dds::Subscriber* subscriber_ = nullptr;
  std::map<std::string, eprosima::fastdds::dds::Topic*> topics_;
};

/// Writes `sample` on `writer`, for lockstep samples the run cannot go on without (a
/// lost one would stall the step or split the replicas).
/// @throws std::runtime_error naming `what` and the topic if Fast DDS refuses the write.
template <class T>
void write_or_throw(eprosima::fastdds::dds::DataWriter* writer, T& sample, const std::string& what) {
  if (!writer->write(&sample)) {
    throw std::runtime_error("cannot write " + what + " on " + writer->get_topic()->get_name());
  }
}

/// Matched remote endpoints of a writer / reader.
int matched_readers(eprosima::fastdds::dds::DataWriter* writer);
int matched_writers(eprosima::fastdds::dds::DataReader* reader);


// Topic names: common/topic_names.hpp.

/// The XML profiles of the robot_state writer (an agent's) and readers, whose liveliness
/// lease is robot_liveliness_for(robots).lease_s (common/discovery_timing.hpp).
inline std::string alive_writer_profile(int robots) {
  return robots <= kMaxRobotsForShortLiveliness ? "agent_alive_writer" : "agent_alive_writer_large";
}
inline std::string alive_reader_profile(int robots) {
  return robots <= kMaxRobotsForShortLiveliness ? "agent_alive_reader" : "agent_alive_reader_large";
}

/// Run phase carried by tick and sensing.
/// kDeclaredDead: the last frame a robot gets once the world declared it dead (its
/// scheduled failure); its agent ends.
/// kAdmitted: to a robot declared lost that asked to come back: it is back at step + 1,
/// with a peer's snapshot of exchange step `step`.
enum class Phase : std::uint8_t { kRunning = 0, kFinished = 1, kAborted = 2, kDeclaredDead = 3, kAdmitted = 4 };

}  // namespace swarm::dds
