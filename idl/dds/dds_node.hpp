#pragma once
/// Thin helpers over Fast DDS 2.9 shared by the world and agent nodes: XML profiles,
/// a participant that owns its entities, and an inbox reader whose listener only copies
/// samples out. The step logic of a node runs on its own thread and waits on a Waker.
#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <vector>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

namespace swarm::dds {

/// The QoS file to use: `explicit_path` if not empty, else $SWARM_QOS_FILE, else the
/// profiles shipped in deploy/qos/.
std::string profiles_path(const std::string& explicit_path = "");

/// Loads the XML profiles (must run before any participant or default QoS is read,
/// or Fast DDS silently uses its built-in defaults).
/// @throws std::runtime_error if the file is missing or invalid.
void load_profiles(const std::string& path);

/// Silences Fast DDS's own console log below errors.
void quiet_fastdds_log();

/// Wakes the node's step thread when any of its readers got data.
class Waker {
 public:
  void notify() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      ++generation_;
    }
    cv_.notify_all();
  }
  std::uint64_t generation() {
    std::lock_guard<std::mutex> lock(mutex_);
    return generation_;
  }
  /// Blocks until notify() was called after `seen`, `deadline` passed, or 100 ms went
  /// by (so that callers notice a stop request from a signal handler).
  /// @returns false if nothing was notified.
  bool wait_after(std::uint64_t seen, std::chrono::steady_clock::time_point deadline) {
    std::unique_lock<std::mutex> lock(mutex_);
    const auto slice = std::chrono::steady_clock::now() + std::chrono::milliseconds(100);
    return cv_.wait_until(lock, std::min(deadline, slice), [&] { return generation_ != seen; });
  }

 private:
  std::mutex mutex_;
  std::condition_variable cv_;
  std::uint64_t generation_ = 0;
};

/// A reader's listener that takes every valid sample into a queue (T: generated type).
template <class T>
class Inbox : public eprosima::fastdds::dds::DataReaderListener {
 public:
  explicit Inbox(Waker& waker) : waker_(waker) {}

  void on_data_available(eprosima::fastdds::dds::DataReader* reader) override {
    T sample;
    eprosima::fastdds::dds::SampleInfo info;
    bool got = false;
    while (reader->take_next_sample(&sample, &info) == eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      std::lock_guard<std::mutex> lock(mutex_);
      queue_.push_back(sample);
      got = true;
    }
    if (got) waker_.notify();
  }

  void on_liveliness_changed(eprosima::fastdds::dds::DataReader*,
                             const eprosima::fastdds::dds::LivelinessChangedStatus&) override {
    waker_.notify();
  }

  /// Everything received since the last drain, in arrival order.
  std::vector<T> drain() {
    std::lock_guard<std::mutex> lock(mutex_);
    std::vector<T> out;
    out.swap(queue_);
    return out;
  }

 private:
  Waker& waker_;
  std::mutex mutex_;
  std::vector<T> queue_;
};

/// A participant with one publisher and one subscriber; owns every entity it creates
/// and deletes them in its destructor.
class Participant {
 public:
  /// @param participant_id fixes the RTPS participant id (and so its ports); processes
  ///        started at once may otherwise pick the same id over shared memory and steal
  ///        each other's samples. -1 lets Fast DDS choose.
  /// @throws std::runtime_error if the participant cannot be created.
  Participant(int domain_id, const std::string& name, int participant_id = -1);
  ~Participant();
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  /// The topic `name` of type PubSubType (registered on first use).
  /// @throws std::runtime_error on failure.
  template <class PubSubType>
  eprosima::fastdds::dds::Topic* topic(const std::string& name) {
    eprosima::fastdds::dds::TypeSupport type(new PubSubType());
    return make_topic(name, type);
  }

  /// @throws std::runtime_error if the writer cannot be created (e.g. unknown profile).
  eprosima::fastdds::dds::DataWriter* writer(eprosima::fastdds::dds::Topic* topic, const std::string& profile);
  /// @throws std::runtime_error if the reader cannot be created.
  eprosima::fastdds::dds::DataReader* reader(eprosima::fastdds::dds::Topic* topic, const std::string& profile,
                                             eprosima::fastdds::dds::DataReaderListener* listener);

 private:
  eprosima::fastdds::dds::Topic* make_topic(const std::string& name, eprosima::fastdds::dds::TypeSupport type);

  eprosima::fastdds::dds::DomainParticipant* participant_ = nullptr;
  eprosima::fastdds::dds::Publisher* publisher_ = nullptr;
  eprosima::fastdds::dds::Subscriber* subscriber_ = nullptr;
  std::map<std::string, eprosima::fastdds::dds::Topic*> topics_;
};

/// Matched remote endpoints of a writer / reader.
int matched_readers(eprosima::fastdds::dds::DataWriter* writer);
int matched_writers(eprosima::fastdds::dds::DataReader* reader);

/// Participant ids of a lockstep run on one host: the world 0, agent i i+1 (the RTPS
/// port scheme allows 0..119 per domain); -1 (automatic) beyond.
inline int world_participant_id() { return 0; }
inline int agent_participant_id(int robot_id) { return robot_id + 1 <= 119 ? robot_id + 1 : -1; }

/// Topic names.
inline std::string sensing_topic(int robot_id) { return "swarm/sensing/" + std::to_string(robot_id); }
inline constexpr const char* kTickTopic = "swarm/tick";
inline constexpr const char* kCommandTopic = "swarm/command";
inline constexpr const char* kRobotStateTopic = "swarm/robot_state";
inline constexpr const char* kCoverageTopic = "swarm/coverage";
inline constexpr const char* kTargetsTopic = "swarm/targets";
inline constexpr const char* kEventsTopic = "swarm/events";

/// Run phase carried by tick and sensing.
enum class Phase : std::uint8_t { kRunning = 0, kFinished = 1, kAborted = 2 };

}  // namespace swarm::dds
