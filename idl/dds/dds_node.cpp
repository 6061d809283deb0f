#include "idl/dds/dds_node.hpp"

#include <sys/resource.h>

#include <fstream>
#include <sstream>

#include "swarm.h"

#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/log/Log.hpp>
#include <fastdds/rtps/attributes/ServerAttributes.h>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>

#include "common/discovery_timing.hpp"
#include "idl/dds/dds_setup.hpp"
#include "idl/dds/security.hpp"
#include "idl/dds/static_discovery.hpp"

namespace swarm::dds {

using eprosima::fastdds::dds::DomainParticipantFactory;
using eprosima::fastrtps::types::ReturnCode_t;
namespace fdds = eprosima::fastdds::dds;

std::string profiles_path(const std::string& explicit_path) {
  if (!explicit_path.empty()) return explicit_path;
  if (const char* env = std::getenv("SWARM_QOS_FILE"); env != nullptr && *env != '\0') return env;
  // Installed (deploy/packaging.cmake): <prefix>/share/swarm-bc/qos beside <prefix>/bin.
  std::error_code ec;
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const auto installed = exe.parent_path().parent_path() / "share" / "swarm-bc" / "qos" / "swarm_profiles.xml";
    if (std::filesystem::is_regular_file(installed, ec)) return installed.string();
  }
  return SWARM_DEFAULT_QOS_FILE;
}

void load_profiles(const std::string& path) {
  if (!std::filesystem::is_regular_file(path)) {
    throw std::runtime_error("QoS profiles file not found: " + path);
  }
  auto* factory = DomainParticipantFactory::get_instance();
  if (factory->load_XML_profiles_file(path) != ReturnCode_t::RETCODE_OK) {
    throw std::runtime_error("QoS profiles file rejected by Fast DDS (invalid XML or profile): " + path);
  }
}

void quiet_fastdds_log() { fdds::Log::SetVerbosity(fdds::Log::Kind::Error); }

void exit_without_teardown(int code) {
  spdlog::default_logger()->flush();
  fdds::Log::Flush();
  std::fflush(stdout);
  std::fflush(stderr);
  std::_Exit(code);
}

namespace {

using eprosima::fastrtps::rtps::IPLocator;
using eprosima::fastrtps::rtps::Locator_t;

/// "ADDR" or "ADDR:PORT" as a UDPv4 locator (port 0: every participant id of the
/// transport's maxInitialPeersRange). The text was checked by set_network.
Locator_t udp_locator(const std::string& text) {
  Locator_t loc;
  const auto colon = text.find(':');
  IPLocator::setIPv4(loc, text.substr(0, colon));
  loc.port = colon == std::string::npos ? 0 : static_cast<std::uint32_t>(std::stoul(text.substr(colon + 1)));
  return loc;
}

/// Loopback: the discovery ports of the mission's participant ids past 119 as initial
/// peers too (the profile's 127.0.0.1 reaches 0..119 only), so that those participants
/// also find each other. Ports past 65535 (a domain the launcher refuses) are left out.
void add_loopback_peers_past_unicast_range(fdds::DomainParticipantQos& qos, int domain_id, int participants) {
  const ParticipantIdRange past = ids_past_unicast_range(participants);
  for (int id = past.first; id <= past.last; ++id) {
    const int port = discovery_unicast_port(domain_id, id);
    if (port > kHighestUdpPort) break;
    qos.wire_protocol().builtin.initialPeersList.push_back(udp_locator("127.0.0.1:" + std::to_string(port)));
  }
}

/// Fills in what deploy/qos's profile for network().discovery leaves to the host: the
/// address to listen on, the peers (past id 119 on loopback), the servers.
void apply_network(fdds::DomainParticipantQos& qos, int domain_id, int participant_id, int participants) {
  const NetworkOptions& net = network();
  auto& builtin = qos.wire_protocol().builtin;
  if (net.discovery == DiscoveryProfile::kLoopback) {
    add_loopback_peers_past_unicast_range(qos, domain_id, participants);
    return;
  }
  if (!net.address.empty()) {
    // Only this address, on the transport the profile made.
    for (auto& transport : qos.transport().user_transports) {
      if (auto udp = std::dynamic_pointer_cast<eprosima::fastdds::rtps::UDPv4TransportDescriptor>(transport)) {
        udp->interfaceWhiteList = {net.address};
      }
    }
    // Unicast listening locators given: Fast DDS then makes no multicast ones, so no
    // discovery traffic goes to multicast (unreliable on Wi-Fi).
    if (participant_id >= 0) {
      Locator_t meta = udp_locator(net.address);
      meta.port = static_cast<std::uint32_t>(discovery_unicast_port(domain_id, participant_id));
      Locator_t user = udp_locator(net.address);
      user.port = static_cast<std::uint32_t>(user_unicast_port(domain_id, participant_id));
      builtin.metatrafficUnicastLocatorList.clear();
      builtin.metatrafficUnicastLocatorList.push_back(meta);
      qos.wire_protocol().default_unicast_locator_list.clear();
      qos.wire_protocol().default_unicast_locator_list.push_back(user);
    }
  }
  if (net.discovery == DiscoveryProfile::kLan) {
    builtin.initialPeersList.clear();
    for (const auto& peer : net.peers) builtin.initialPeersList.push_back(udp_locator(peer));
    return;
  }
  builtin.discovery_config.m_DiscoveryServers.clear();
  for (std::size_t i = 0; i < net.servers.size(); ++i) {
    eprosima::fastdds::rtps::RemoteServerAttributes server;
    eprosima::fastdds::rtps::get_server_client_default_guidPrefix(static_cast<int>(i), server.guidPrefix);
    server.metatrafficUnicastLocatorList.push_back(udp_locator(net.servers[i]));
    builtin.discovery_config.m_DiscoveryServers.push_back(server);
  }
}

}  // namespace

namespace {

/// Fast DDS's static endpoint discovery with `plan` for participant `name` (what it must
/// be given: idl/dds/static_discovery.hpp). The endpoints announce themselves in the
/// participant data in the short format (v1_Reduced), to keep those announcements small.
void use_static_discovery(fdds::DomainParticipantQos& qos, const EndpointPlan& plan, const std::string& name) {
  auto& discovery = qos.wire_protocol().builtin.discovery_config;
  discovery.use_SIMPLE_EndpointDiscoveryProtocol = false;
  discovery.use_STATIC_EndpointDiscoveryProtocol = true;
  discovery.static_edp_xml_config(("data://" + plan.static_edp_xml(name)).c_str());
  qos.properties().properties().emplace_back("dds.discovery.static_edp.exchange_format", "v1_Reduced");
}

}  // namespace

Participant::Participant(int domain_id, const std::string& name, int participant_id, int participants,
                         ParticipantRoster* roster, const EndpointPlan* plan)
    : name_(name), roster_(roster) {
  // The listener hears of discoveries only (Fast DDS calls on_participant_discovery
  // whatever the mask). With any entity status in the mask, statuses of the readers
  // would reach it too, and its on_data_on_readers would swallow their data_available.
  const fdds::StatusMask kListenerMask = fdds::StatusMask::none();
  if (plan != nullptr) {
    for (const auto& e : plan->endpoints()) {
      if (e.participant == name) planned_[{e.topic, e.writer}] = {e.user_id, e.profile};
    }
    if (planned_.empty()) {
      throw std::runtime_error(name + ": static endpoint discovery has no endpoints planned for this participant");
    }
    static_discovery_ = true;
  }
  if (participant_id >= 0) {
    if (const std::string why = participant_ports_problem(domain_id, participant_id); !why.empty()) {
      throw std::runtime_error(name + ": " + why);
    }
  }
  auto* factory = DomainParticipantFactory::get_instance();
  fdds::DomainParticipantQos qos;
  const std::string profile = participant_profile(network().discovery);
  if (factory->get_participant_qos_from_profile(profile, qos) != ReturnCode_t::RETCODE_OK) {
    throw std::runtime_error("QoS profile '" + profile + "' not found: was load_profiles() called with " +
                             "deploy/qos/swarm_profiles.xml or a copy of it?");
  }
  qos.name(name);
  if (participant_id >= 0) qos.wire_protocol().participant_id = participant_id;
  apply_network(qos, domain_id, participant_id, participants);
  if (plan != nullptr) use_static_discovery(qos, *plan, name);
  std::optional<Enclave> enclave;
  if (security_enabled()) {
    // Fast DDS refuses a bad enclave with no reason given: check it first, naming the file.
    enclave = find_enclave(security_keystore(), enclave_of_participant(name));
    if (security_checks_enclaves()) check_enclave(*enclave, domain_id, std::time(nullptr));
    for (auto& [key, value] : security_properties(*enclave)) qos.properties().properties().emplace_back(key, value);
    if (roster == nullptr) own_roster_ = std::make_unique<ParticipantRoster>();
    spdlog::info("{}: DDS-Security on, enclave {}", name, enclave->folder);
  }
  ParticipantRoster* listener = roster != nullptr ? roster : own_roster_.get();
  if (participants > kMaxParticipantsForShortLease || (enclave && participants > 0)) {
    const DiscoveryTiming timing = discovery_timing_for(participants, enclave.has_value());
    auto& discovery = qos.wire_protocol().builtin.discovery_config;
    discovery.leaseDuration = eprosima::fastrtps::Duration_t(timing.lease_s);
    discovery.leaseDuration_announcementperiod = eprosima::fastrtps::Duration_t(timing.announcement_s);
    spdlog::debug("{}: participant lease {:.0f} s, announcements every {:.0f} s ({} participants)", name,
                  timing.lease_s, timing.announcement_s, participants);
  }
  if (plan != nullptr) {
    // Disabled until enable(): the factory's setting holds for the participants it makes
    // next, so it is set back at once.
    fdds::DomainParticipantFactoryQos factory_qos;
    factory->get_qos(factory_qos);
    factory_qos.entity_factory().autoenable_created_entities = false;
    factory->set_qos(factory_qos);
    participant_ = factory->create_participant(static_cast<fdds::DomainId_t>(domain_id), qos, listener, kListenerMask);
    factory_qos.entity_factory().autoenable_created_entities = true;
    factory->set_qos(factory_qos);
  } else {
    participant_ = factory->create_participant(static_cast<fdds::DomainId_t>(domain_id), qos, listener, kListenerMask);
  }
  if (participant_ == nullptr) {
    throw std::runtime_error("cannot create a DDS participant on domain " + std::to_string(domain_id) +
                             (enclave ? " with the DDS-Security enclave " + enclave->folder + " (Fast DDS's error above says why)"
                                      : std::string()));
  }
  fdds::PublisherQos publisher_qos = fdds::PUBLISHER_QOS_DEFAULT;
  fdds::SubscriberQos subscriber_qos = fdds::SUBSCRIBER_QOS_DEFAULT;
  if (enclave) {
    // Writers publish in the partition their permissions allow (its enclave's name);
    // readers hear every partition.
    publisher_qos.partition().push_back(enclave->name.c_str());
    subscriber_qos.partition().push_back("*");
    note_local_participant(participant_->guid().guidPrefix, enclave->name);
  }
  publisher_ = participant_->create_publisher(publisher_qos);
  subscriber_ = participant_->create_subscriber(subscriber_qos);
  if (publisher_ == nullptr || subscriber_ == nullptr) {
    throw std::runtime_error("cannot create a DDS publisher or subscriber");
  }
  if (roster_ != nullptr) {
    roster_->listen_as(name_);
    answering_ = std::thread([this] { answer_asks(); });
  }
}

Participant::~Participant() {
  if (answering_.joinable()) {
    roster_->stop_waiting();
    answering_.join();
  }
  if (participant_ == nullptr) return;
  participant_->delete_contained_entities();
  DomainParticipantFactory::get_instance()->delete_participant(participant_);
}

void ParticipantRoster::on_participant_discovery(fdds::DomainParticipant* participant,
                                                 eprosima::fastrtps::rtps::ParticipantDiscoveryInfo&& info) {
  using Status = eprosima::fastrtps::rtps::ParticipantDiscoveryInfo;
  const std::string name = info.info.m_participantName.to_string();
  std::lock_guard<std::mutex> lock(mutex_);
  if (info.status == Status::DISCOVERED_PARTICIPANT && security_enabled() && info.info.identity_token_.is_nil()) {
    // Fast DDS reports it, then ignores it (its security attributes do not match ours).
    ++refused_;
    spdlog::warn("{}: refused participant '{}': it has no DDS-Security identity", participant->get_qos().name().to_string(),
                 name);
    return;
  }
  switch (info.status) {
    case Status::DISCOVERED_PARTICIPANT:
      known_.insert(name);
      last_change_ = std::chrono::steady_clock::now();
      break;
    case Status::DROPPED_PARTICIPANT:
      ++dropped_;
      spdlog::info("{}: lost participant {}: its lease expired", participant->get_qos().name().to_string(), name);
      [[fallthrough]];
    case Status::REMOVED_PARTICIPANT:
      if (auto it = known_.find(name); it != known_.end()) known_.erase(it);
      last_change_ = std::chrono::steady_clock::now();
      return;
    default:
      break;
  }
  // DISCOVERED or CHANGED_QOS: a request that names this participant, once per generation.
  if (own_name_.empty()) return;
  const auto& data = info.info.m_userData.data_vec();
  const auto request = decode_repair_request(std::vector<std::uint8_t>(data.begin(), data.end()));
  if (!request || !names(*request, own_name_)) return;
  const auto [it, first] = answered_.try_emplace(name, request->generation);
  if (!first && it->second == request->generation) return;
  it->second = request->generation;
  ++asks_;
  asked_ = true;
  spdlog::info("{}: {} asked it to announce itself anew", own_name_, name);
  asked_cv_.notify_all();
}

void ParticipantRoster::on_publisher_discovery(fdds::DomainParticipant*,
                                               eprosima::fastrtps::rtps::WriterDiscoveryInfo&& info) {
  note_remote_writer(info.info.guid(), info.info.m_qos.m_partition.getNames(), info.status);
}

void ParticipantRoster::onParticipantAuthentication(fdds::DomainParticipant* participant,
                                                    eprosima::fastrtps::rtps::ParticipantAuthenticationInfo&& info) {
  if (info.status != eprosima::fastrtps::rtps::ParticipantAuthenticationInfo::UNAUTHORIZED_PARTICIPANT) return;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    ++refused_;
  }
  std::ostringstream guid;
  guid << info.guid;
  spdlog::warn("{}: refused participant {}: its authentication failed (no certificate of the mission's identity CA, "
               "or one not valid now)",
               participant->get_qos().name().to_string(), guid.str());
}

std::size_t ParticipantRoster::refused_by_authentication() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return refused_;
}

std::size_t ParticipantRoster::known() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return known_.size();
}

std::vector<std::string> ParticipantRoster::unknown_of(const std::vector<std::string>& names) const {
  std::lock_guard<std::mutex> lock(mutex_);
  std::vector<std::string> unknown;
  for (const auto& name : names) {
    if (known_.count(name) == 0) unknown.push_back(name);
  }
  return unknown;
}

std::size_t ParticipantRoster::dropped_by_lease() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return dropped_;
}

void ParticipantRoster::listen_as(const std::string& own_name) {
  std::lock_guard<std::mutex> lock(mutex_);
  own_name_ = own_name;
}

double ParticipantRoster::quiet_for_s() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - last_change_).count();
}

bool ParticipantRoster::wait_for_ask(std::chrono::milliseconds timeout) {
  std::unique_lock<std::mutex> lock(mutex_);
  asked_cv_.wait_for(lock, timeout, [&] { return asked_ || stopping_; });
  const bool asked = asked_ && !stopping_;
  asked_ = false;
  return asked;
}

void ParticipantRoster::stop_waiting() {
  std::lock_guard<std::mutex> lock(mutex_);
  stopping_ = true;
  asked_cv_.notify_all();
}

bool ParticipantRoster::stopped() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return stopping_;
}

std::size_t ParticipantRoster::asks() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return asks_;
}

void Participant::announce_anew() {
  fdds::DomainParticipantQos qos = participant_->get_qos();
  ++request_.generation;
  const auto data = encode_repair_request(request_);
  qos.user_data().data_vec(std::vector<eprosima::fastrtps::rtps::octet>(data.begin(), data.end()));
  if (participant_->set_qos(qos) != ReturnCode_t::RETCODE_OK) {
    throw std::runtime_error(name_ + ": Fast DDS refused new user data for a repair request");
  }
  ++announced_anew_;
}

void Participant::answer_asks() {
  while (!roster_->stopped()) {
    if (!roster_->wait_for_ask(std::chrono::seconds(60))) continue;
    try {
      std::lock_guard<std::mutex> lock(repair_mutex_);
      // Known by now: not to be asked for again (two that lacked each other would
      // otherwise answer each other's answers).
      request_.lacking = roster_->unknown_of(request_.lacking);
      announce_anew();
    } catch (const std::exception& e) {
      spdlog::error("{}: {}", name_, e.what());
    }
    // Asks that come meanwhile share the next answer.
    const auto next = std::chrono::steady_clock::now() + kRepairAnswerGap;
    while (!roster_->stopped() && std::chrono::steady_clock::now() < next) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
  }
}

std::vector<std::string> Participant::mend_discovery(const std::vector<std::string>& expected,
                                                     const RepairTiming& timing) {
  if (roster_ == nullptr) return {};
  const auto now = std::chrono::steady_clock::now();
  std::lock_guard<std::mutex> lock(repair_mutex_);
  if (roster_->quiet_for_s() < std::chrono::duration<double>(timing.quiet).count() ||
      (announced_anew_ > 0 && now - last_asked_ < timing.period)) {
    return {};
  }
  std::vector<std::string> lacking = roster_->unknown_of(expected);
  if (lacking.empty()) return {};
  if (lacking.size() > kMaxRepairNames) lacking.resize(kMaxRepairNames);
  request_.lacking = lacking;
  announce_anew();
  last_asked_ = now;
  return lacking;
}

void Participant::discovery_complete() {
  std::lock_guard<std::mutex> lock(repair_mutex_);
  if (request_.lacking.empty()) return;
  request_.lacking.clear();
  announce_anew();
}

std::size_t Participant::announced_anew() const {
  std::lock_guard<std::mutex> lock(repair_mutex_);
  return announced_anew_;
}

bool Participant::owns(const eprosima::fastrtps::rtps::InstanceHandle_t& handle) const {
  const auto& prefix = participant_->guid().guidPrefix;
  for (std::size_t i = 0; i < prefix.size; ++i) {
    if (prefix.value[i] != handle.value[i]) return false;
  }
  return true;
}

void Participant::enable() {
  if (participant_->is_enabled()) return;
  if (participant_->enable() != ReturnCode_t::RETCODE_OK) throw std::runtime_error(name_ + ": cannot enable its DDS participant");
}

fdds::Topic* Participant::make_topic(const std::string& name, fdds::TypeSupport type) {
  if (auto it = topics_.find(name); it != topics_.end()) return it->second;
  if (participant_->find_type(type.get_type_name()).get() == nullptr &&
      type.register_type(participant_) != ReturnCode_t::RETCODE_OK) {
    throw std::runtime_error("cannot register DDS type " + type.get_type_name());
  }
  fdds::Topic* topic = participant_->create_topic(name, type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
  if (topic == nullptr) throw std::runtime_error("cannot create DDS topic " + name);
  topics_[name] = topic;
  return topic;
}

std::int16_t Participant::planned_user_id(const std::string& topic, bool writer, const std::string& profile) const {
  if (!static_discovery_) return -1;
  const char* kind = writer ? "writer" : "reader";
  const auto it = planned_.find({topic, writer});
  if (it == planned_.end()) {
    throw std::runtime_error(name_ + ": a " + std::string(kind) + " on " + topic +
                             " is not in the static discovery plan (idl/dds/static_discovery.cpp)");
  }
  if (it->second.second != profile) {
    throw std::runtime_error(name_ + ": the " + std::string(kind) + " on " + topic + " has profile '" + profile +
                             "', the static discovery plan says '" + it->second.second + "'");
  }
  return it->second.first;
}

fdds::DataWriter* Participant::writer(fdds::Topic* topic, const std::string& profile) {
  fdds::DataWriterQos qos;
  if (publisher_->get_datawriter_qos_from_profile(profile, qos) != ReturnCode_t::RETCODE_OK) {
    throw std::runtime_error("no data_writer profile '" + profile + "' for a writer on " + topic->get_name());
  }
  qos.endpoint().user_defined_id = planned_user_id(topic->get_name(), true, profile);
  fdds::DataWriter* w = publisher_->create_datawriter(topic, qos);
  if (w == nullptr) {
    throw std::runtime_error("cannot create a DDS writer on " + topic->get_name() + " with profile '" + profile + "'" +
                             (security_enabled() ? std::string(" (under --security: does this participant's grant in "
                                                               "permissions.p7s let it publish this topic?)")
                                                 : std::string()));
  }
  return w;
}

fdds::DataReader* Participant::reader(fdds::Topic* topic, const std::string& profile,
                                      fdds::DataReaderListener* listener) {
  fdds::DataReaderQos qos;
  if (subscriber_->get_datareader_qos_from_profile(profile, qos) != ReturnCode_t::RETCODE_OK) {
    throw std::runtime_error("no data_reader profile '" + profile + "' for a reader on " + topic->get_name());
  }
  qos.endpoint().user_defined_id = planned_user_id(topic->get_name(), false, profile);
  // Only data_available, liveliness and matching: a data_on_readers bit would swallow
  // data_available.
  fdds::StatusMask mask = fdds::StatusMask::data_available() << fdds::StatusMask::liveliness_changed()
                          << fdds::StatusMask::subscription_matched();
  fdds::DataReader* r = subscriber_->create_datareader(topic, qos, listener, mask);
  if (r == nullptr) {
    throw std::runtime_error("cannot create a DDS reader on " + topic->get_name() + " with profile '" + profile + "'");
  }
  return r;
}

void Participant::delete_reader(fdds::DataReader* reader) {
  if (subscriber_->delete_datareader(reader) != eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
    throw std::runtime_error("cannot delete the DDS reader on " + reader->get_topicdescription()->get_name());
  }
}

ProcessUsage ProcessUsage::now() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  const auto seconds = [](const timeval& t) { return static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_usec); };
  return {seconds(u.ru_utime) + seconds(u.ru_stime), static_cast<double>(u.ru_nvcsw + u.ru_nivcsw)};
}

std::map<std::string, double> steps_usage(const ProcessUsage& start, const ProcessUsage& end) {
  return {{"steps_cpu_s", end.cpu_s - start.cpu_s}, {"steps_context_switches", end.context_switches - start.context_switches}};
}

bool write_process_stats(const std::string& path, const std::string& process, const TakenByTopic& taken,
                         const std::map<std::string, double>& extra, const TakenByTopic& bytes) {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  const auto seconds = [](const timeval& t) { return static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_usec); };
  nlohmann::json stats{{"process", process},
                             {"samples_taken", taken},
                             {"voluntary_context_switches", usage.ru_nvcsw},
                             {"involuntary_context_switches", usage.ru_nivcsw},
                             {"user_s", seconds(usage.ru_utime)},
                             {"system_s", seconds(usage.ru_stime)},
                             {"max_rss_kb", usage.ru_maxrss}};
  if (!bytes.empty()) stats["bytes_taken"] = bytes;
  for (const auto& [key, value] : extra) stats[key] = value;
  std::ofstream out(path, std::ios::trunc);
  out << stats.dump() << '\n';
  out.flush();
  if (!out) spdlog::error("cannot write the process statistics to {}", path);
  return static_cast<bool>(out);
}

int matched_readers(fdds::DataWriter* writer) {
  fdds::PublicationMatchedStatus status;
  writer->get_publication_matched_status(status);
  return status.current_count;
}

int matched_writers(fdds::DataReader* reader) {
  fdds::SubscriptionMatchedStatus status;
  reader->get_subscription_matched_status(status);
  return status.current_count;
}

namespace {
/// Announcements a LivelinessWatch keeps between two drains (a flood beyond is dropped).
constexpr std::size_t kMaxKeptAnnouncements = 4096;
}  // namespace

void LivelinessWatch::on_data_available(fdds::DataReader* reader) {
  swarm_dds::RobotState sample;
  fdds::SampleInfo info;
  while (reader->take_next_sample(&sample, &info) == eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
    if (info.valid_data) ++taken_;
    if (!info.valid_data || sample.robot_id() >= robots_) continue;
    std::lock_guard<std::mutex> lock(mutex_);
    // The first writer of a robot speaks for it (a forged sample from another writer
    // must not make that writer's departure the robot's).
    if (binding_.claim(info.publication_handle, sample.robot_id()).empty()) {
      robot_of_writer_[info.publication_handle] = sample.robot_id();
      present_.insert(info.publication_handle);
      auto [it, first] = announced_.try_emplace(info.publication_handle, sample.step());
      if (!first) it->second = std::max(it->second, sample.step());
      if (keep_samples_ && samples_.size() < kMaxKeptAnnouncements) {
        samples_.push_back(Announcement{sample.robot_id(), sample.step(), sample.x(), sample.y(), sample.theta(),
                                        sample.mode(), info.publication_handle});
      }
    }
  }
  if (waker_ != nullptr) waker_->notify_now();
}

void LivelinessWatch::on_subscription_matched(fdds::DataReader*, const fdds::SubscriptionMatchedStatus& status) {
  if (status.current_count_change >= 0) return;
  std::lock_guard<std::mutex> lock(mutex_);
  announced_.erase(status.last_publication_handle);
  present_.erase(status.last_publication_handle);
  binding_.release(status.last_publication_handle);
}

std::optional<std::uint32_t> LivelinessWatch::announced_step(int robot) const {
  std::lock_guard<std::mutex> lock(mutex_);
  std::optional<std::uint32_t> latest;
  for (const auto& [writer, step] : announced_) {
    const auto it = robot_of_writer_.find(writer);
    if (it != robot_of_writer_.end() && it->second == robot) latest = std::max(latest.value_or(0), step);
  }
  return latest;
}

void LivelinessWatch::on_liveliness_changed(fdds::DataReader*, const fdds::LivelinessChangedStatus& status) {
  // A lease that expired (a killed or stopped process), or a writer that left while
  // alive (a process that ended and deleted its entities): either way it is gone.
  const bool expired = status.not_alive_count_change > 0;
  const bool left = status.alive_count_change < 0 && status.not_alive_count_change == 0;
  // Alive again: its lease runs again, or it was matched anew (a stopped process whose
  // participant was dropped meanwhile and is discovered again once it goes on).
  const bool back = status.alive_count_change > 0;
  const double now = std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (expired || left) {
      expired_.emplace_back(status.last_publication_handle, now);
      expired_now_.emplace(status.last_publication_handle, now);
    } else if (back) {
      expired_now_.erase(status.last_publication_handle);
    }
  }
  if ((expired || left) && waker_ != nullptr) waker_->notify_now();
}

std::map<int, double> LivelinessWatch::lost_now() const {
  std::lock_guard<std::mutex> lock(mutex_);
  std::map<int, double> lost = by_robot(expired_now_);
  // A robot with a present writer whose lease runs (a restarted agent) is alive.
  for (const auto& writer : present_) {
    const auto it = robot_of_writer_.find(writer);
    if (it != robot_of_writer_.end() && expired_now_.count(writer) == 0) lost.erase(it->second);
  }
  return lost;
}

std::set<int> LivelinessWatch::alive_now() const {
  std::lock_guard<std::mutex> lock(mutex_);
  std::set<int> alive;
  for (const auto& writer : present_) {
    const auto it = robot_of_writer_.find(writer);
    if (it != robot_of_writer_.end() && expired_now_.count(writer) == 0) alive.insert(it->second);
  }
  return alive;
}

std::map<int, double> LivelinessWatch::lost_at_s() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return by_robot(expired_);  // the first expiry of a robot counts
}

template <class Expiries>
std::map<int, double> LivelinessWatch::by_robot(const Expiries& expiries) const {
  std::map<int, double> out;
  for (const auto& [writer, t] : expiries) {
    const auto it = robot_of_writer_.find(writer);
    if (it != robot_of_writer_.end()) out.emplace(it->second, t);
  }
  return out;
}

std::atomic<std::uint64_t>& undecodable_payloads() {
  static std::atomic<std::uint64_t> count{0};
  return count;
}

}  // namespace swarm::dds
