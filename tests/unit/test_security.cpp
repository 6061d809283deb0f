// DDS-Security's files (idl/dds/security.hpp) as scripts/keystore makes them: the keystore
// verifies against its own CAs, and each usual mistake gets an error naming its file.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "common/participant_ids.hpp"
#include "idl/dds/dds_node.hpp"
#include "idl/dds/security.hpp"
#include "tests/unit/test_files.hpp"

namespace swarm::dds {
namespace {

namespace fs = std::filesystem;

constexpr int kDomain = 5;
const std::string kTool = std::string(SWARM_SOURCE_DIR) + "/scripts/keystore";

/// Runs scripts/keystore with `args`; @returns its exit code.
int keystore(const std::string& args) {
  const int status = std::system((kTool + " " + args + " > /dev/null").c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

/// Two keystores of two robots for domain 5 (the mission's and a foreign one), with the
/// rogue enclaves of the mission's tests in the first.
class KeystoreTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    root_ = new std::string(test::temp_path("keystores"));
    fs::remove_all(*root_);
    fs::create_directories(*root_);
    ASSERT_EQ(keystore("create " + mission() + " --robots 2 --domains 5"), 0);
    ASSERT_EQ(keystore("create " + foreign() + " --robots 2 --domains 5"), 0);
    ASSERT_EQ(keystore("enclave " + mission() +
                       " expired --valid-from 2020-01-01 --days 30 --permissions-of "
                       "swarm_agent_0"),
              0);
    ASSERT_EQ(keystore("enclave " + mission() + " misnamed --subject-cn somebody_else --permissions-of swarm_agent_0"),
              0);
  }
  static void TearDownTestSuite() {
    fs::remove_all(*root_);
    delete root_;
  }
  static std::string mission() { return *root_ + "/mission"; }
  static std::string foreign() { return *root_ + "/foreign"; }
  /// A copy of the mission's enclave `name` in a folder of its own, to tamper with.
  static std::string copy_of(const std::string& name) {
    const std::string to = *root_ + "/copy_" + name + "_" + std::to_string(++copies_);
    fs::copy(mission() + "/enclaves/" + name, to);
    return to;
  }
  /// The error check_enclave gives (empty: none).
  static std::string error_of(const Enclave& e, int domain = kDomain, std::time_t now = std::time(nullptr)) {
    try {
      check_enclave(e, domain, now);
    } catch (const std::exception& ex) {
      return ex.what();
    }
    return {};
  }
  static std::string* root_;
  static int copies_;
};
std::string* KeystoreTest::root_ = nullptr;
int KeystoreTest::copies_ = 0;

#define EXPECT_HAS(text, part) EXPECT_NE((text).find(part), std::string::npos) << (text)

TEST_F(KeystoreTest, VerifiesAgainstItsOwnCertificateAuthorities) {
  EXPECT_EQ(keystore("verify " + foreign()), 0);
  // The mission's keystore holds the tests' expired enclave: verify finds it.
  EXPECT_EQ(keystore("verify " + mission() + " 2> /dev/null"), 1);
  // openssl's own check, beside the tool's: every certificate against the identity CA,
  // every signed document against the permissions CA.
  const std::string ca = mission() + "/public/identity_ca.cert.pem";
  const std::string permissions_ca = mission() + "/public/permissions_ca.cert.pem";
  for (const char* name : {"swarm_world", "swarm_agent_1", "swarm_bridge_0", "swarm_observe", "swarm_launch"}) {
    const std::string folder = mission() + "/enclaves/" + name;
    EXPECT_EQ(std::system(("openssl verify -CAfile " + ca + " " + folder + "/cert.pem > /dev/null").c_str()), 0)
        << name;
    EXPECT_EQ(std::system(("openssl smime -verify -in " + folder + "/permissions.p7s -CAfile " + permissions_ca +
                           " -out /dev/null 2> /dev/null")
                              .c_str()),
              0)
        << name;
  }
  // A certificate of the other keystore does not verify against this one's CA.
  EXPECT_NE(std::system(("openssl verify -CAfile " + ca + " " + foreign() +
                         "/enclaves/swarm_agent_0/cert.pem > /dev/null "
                         "2>&1")
                            .c_str()),
            0);
}

TEST_F(KeystoreTest, CaKeysStayOutOfTheEnclaves) {
  EXPECT_TRUE(fs::exists(mission() + "/private/identity_ca.key.pem"));
  EXPECT_TRUE(fs::exists(mission() + "/private/permissions_ca.key.pem"));
  for (const auto& enclave : fs::directory_iterator(mission() + "/enclaves")) {
    for (const auto& file : fs::directory_iterator(enclave.path())) {
      EXPECT_EQ(file.path().filename().string().find("ca.key"), std::string::npos) << file.path();
    }
  }
}

TEST_F(KeystoreTest, AFreshEnclaveIsValid) {
  for (const std::string& name :
       {std::string(kWorldParticipantName), agent_participant_name(0), agent_participant_name(1),
        bridge_participant_name(1), std::string(kObserverParticipantName)}) {
    const Enclave e = find_enclave(mission(), name);
    EXPECT_EQ(e.name, name);
    EXPECT_EQ(error_of(e), "") << name;
  }
  // A robot's copy of its own enclave is a keystore of one.
  EXPECT_EQ(error_of(find_enclave(copy_of("swarm_agent_1"), "swarm_agent_1")), "");
}

TEST_F(KeystoreTest, SecurityPropertiesNameTheEnclavesFiles) {
  const Enclave e = find_enclave(mission(), "swarm_agent_1");
  const auto properties = security_properties(e);
  auto value = [&](const std::string& key) {
    for (const auto& [k, v] : properties) {
      if (k == key) return v;
    }
    return std::string();
  };
  EXPECT_EQ(value("dds.sec.auth.plugin"), "builtin.PKI-DH");
  EXPECT_EQ(value("dds.sec.access.plugin"), "builtin.Access-Permissions");
  EXPECT_EQ(value("dds.sec.crypto.plugin"), "builtin.AES-GCM-GMAC");
  EXPECT_EQ(value("dds.sec.auth.builtin.PKI-DH.identity_certificate"), "file://" + e.certificate);
  EXPECT_EQ(value("dds.sec.access.builtin.Access-Permissions.permissions"), "file://" + e.permissions);
}

TEST_F(KeystoreTest, AMissingEnclaveOrFileIsNamed) {
  EXPECT_THROW(find_enclave(*root_ + "/nothing_here", "swarm_world"), std::runtime_error);
  try {
    find_enclave(mission(), "swarm_agent_7");
    FAIL() << "no enclave for swarm_agent_7";
  } catch (const std::runtime_error& e) {
    EXPECT_HAS(std::string(e.what()), "enclaves/swarm_agent_7");
  }
  const std::string copy = copy_of("swarm_agent_0");
  fs::remove(copy + "/permissions.p7s");
  try {
    find_enclave(copy, "swarm_agent_0");
    FAIL() << "permissions.p7s is missing";
  } catch (const std::runtime_error& e) {
    EXPECT_HAS(std::string(e.what()), copy + "/permissions.p7s is missing");
  }
}

TEST_F(KeystoreTest, AnExpiredCertificateIsNamed) {
  const Enclave e = find_enclave(mission(), "expired");
  const std::string error = error_of(e);
  EXPECT_HAS(error, e.certificate);
  EXPECT_HAS(error, "expired at 2020-01-31");
}

TEST_F(KeystoreTest, AClockIn1970IsNamedAsSuch) {
  // A robot computer without a real-time clock boots in 1970.
  const Enclave e = find_enclave(mission(), "swarm_agent_0");
  const std::string error = error_of(e, kDomain, 42);
  EXPECT_HAS(error, e.certificate);
  EXPECT_HAS(error, "not valid before");
  EXPECT_HAS(error, "1970-01-01 00:00:42 UTC");
  EXPECT_HAS(error, "real-time clock");
}

TEST_F(KeystoreTest, ACertificateOfAForeignCaIsNamed) {
  // The foreign keystore's certificate and key in the mission's enclave.
  const std::string copy = copy_of("swarm_agent_0");
  fs::copy_file(foreign() + "/enclaves/swarm_agent_0/cert.pem", copy + "/cert.pem",
                fs::copy_options::overwrite_existing);
  fs::copy_file(foreign() + "/enclaves/swarm_agent_0/key.pem", copy + "/key.pem", fs::copy_options::overwrite_existing);
  const std::string error = error_of(find_enclave(copy, "swarm_agent_0"));
  EXPECT_HAS(error, copy + "/cert.pem");
  EXPECT_HAS(error, "not signed by the identity CA");
}

TEST_F(KeystoreTest, AKeyOfAnotherCertificateIsNamed) {
  const std::string copy = copy_of("swarm_agent_0");
  fs::copy_file(mission() + "/enclaves/swarm_agent_1/key.pem", copy + "/key.pem", fs::copy_options::overwrite_existing);
  const std::string error = error_of(find_enclave(copy, "swarm_agent_0"));
  EXPECT_HAS(error, copy + "/key.pem");
  EXPECT_HAS(error, "is not the key of the certificate");
}

TEST_F(KeystoreTest, PermissionsOfAForeignCaAreNamed) {
  const std::string copy = copy_of("swarm_agent_0");
  fs::copy_file(foreign() + "/enclaves/swarm_agent_0/permissions.p7s", copy + "/permissions.p7s",
                fs::copy_options::overwrite_existing);
  const std::string error = error_of(find_enclave(copy, "swarm_agent_0"));
  EXPECT_HAS(error, copy + "/permissions.p7s");
  EXPECT_HAS(error, "does not verify against the permissions CA");
}

TEST_F(KeystoreTest, ASubjectTheGrantsDoNotNameIsNamed) {
  const Enclave e = find_enclave(mission(), "misnamed");
  const std::string error = error_of(e);
  EXPECT_HAS(error, e.permissions);
  EXPECT_HAS(error, "no grant names the subject 'CN=somebody_else,O=swarm-bc'");
  EXPECT_HAS(error, "'CN=misnamed,O=swarm-bc'");
}

TEST_F(KeystoreTest, ATopicTheGrantDoesNotAllowIsNamed) {
  const Enclave world = find_enclave(mission(), kWorldParticipantName);
  const auto error_with = [](const Enclave& e, const std::vector<std::string>& topics) {
    try {
      check_enclave(e, kDomain, std::time(nullptr), topics);
    } catch (const std::exception& ex) {
      return std::string(ex.what());
    }
    return std::string();
  };
  // The world's grant: the relay topic, and every sensing topic by its pattern.
  EXPECT_EQ(error_with(world, {kCoverageRelayTopic, sensing_topic(7), kTickTopic}), "");
  // An agent's grant has neither.
  const Enclave agent = find_enclave(mission(), agent_participant_name(0));
  const std::string error = error_with(agent, {kCommandTopic, kCoverageRelayTopic, sensing_topic(0)});
  EXPECT_HAS(error, agent.permissions);
  EXPECT_HAS(error, "does not let it publish 'swarm/coverage_relay', 'swarm/sensing/0'");
  EXPECT_HAS(error, "'swarm/command'");  // what it grants
  EXPECT_HAS(error, "scripts/keystore create");
}

TEST_F(KeystoreTest, AGovernanceWithoutTheMissionsDomainIsNamed) {
  const Enclave e = find_enclave(mission(), "swarm_world");
  const std::string error = error_of(e, 7);
  EXPECT_HAS(error, e.governance);
  EXPECT_HAS(error, "domain 7");
  EXPECT_HAS(error, "5..5");
}

TEST_F(KeystoreTest, ATamperedDocumentIsNamed) {
  // One byte of the signed governance changed: its signature no longer holds.
  const std::string copy = copy_of("swarm_world");
  std::string text = test::file_bytes(copy + "/governance.p7s");
  const auto at = text.find("<max>5</max>");
  ASSERT_NE(at, std::string::npos);
  text.replace(at, 12, "<max>9</max>");
  test::write_bytes(copy + "/governance.p7s", text);
  const std::string error = error_of(find_enclave(copy, "swarm_world"));
  EXPECT_HAS(error, copy + "/governance.p7s");
  EXPECT_HAS(error, "signature does not verify");
}

TEST(KeystoreTool, RefusesBadUsage) {
  const std::string dir = test::temp_path("keystore_usage");
  EXPECT_EQ(keystore("create " + dir + " --robots 0 2> /dev/null"), 1);
  EXPECT_EQ(keystore("create " + dir + " --robots 2 --domains 240 2> /dev/null"), 1);
  EXPECT_EQ(keystore("verify " + dir + "_none 2> /dev/null"), 1);
  EXPECT_EQ(keystore("frobnicate 2> /dev/null"), 2);
  fs::remove_all(dir);
}

/// A remote writer's GUID, distinct per `n`, as discovery would report it.
eprosima::fastrtps::rtps::GUID_t remote_writer(std::uint8_t n) {
  eprosima::fastrtps::rtps::GUID_t guid;
  for (std::size_t i = 0; i < guid.guidPrefix.size; ++i) guid.guidPrefix.value[i] = static_cast<std::uint8_t>(0x80 + i);
  guid.guidPrefix.value[11] = n;
  guid.entityId.value[3] = 0x02;  // a writer
  return guid;
}

eprosima::fastrtps::rtps::InstanceHandle_t handle_of(const eprosima::fastrtps::rtps::GUID_t& guid) {
  eprosima::fastrtps::rtps::InstanceHandle_t h;
  h = guid;
  return h;
}

/// Security on for one test (WriterBinding reads the process's setting), off after.
class SecureBinding : public ::testing::Test {
 protected:
  void SetUp() override { set_security_keystore("unit-test-keystore"); }
  void TearDown() override { set_security_keystore(""); }
};

using Status = eprosima::fastrtps::rtps::WriterDiscoveryInfo;

TEST_F(SecureBinding, AWriterSpeaksOnlyForTheRobotOfItsPartition) {
  const auto agent3 = remote_writer(1);
  note_remote_writer(agent3, {"swarm_agent_3"}, Status::DISCOVERED_WRITER);
  EXPECT_EQ(writer_partition(handle_of(agent3)), "swarm_agent_3");
  WriterBinding binding(WriterBinding::Speaker::kAgent, 6);
  EXPECT_EQ(binding.claim(handle_of(agent3), 3), "");
  const std::string why = binding.claim(handle_of(agent3), 5);
  EXPECT_HAS(why, "of partition 'swarm_agent_3' speaks for robot 5");
  EXPECT_HAS(why, "only swarm_agent_5 may");
  // Robot 5's own writer is still free to claim it.
  const auto agent5 = remote_writer(2);
  note_remote_writer(agent5, {"swarm_agent_5"}, Status::DISCOVERED_WRITER);
  EXPECT_EQ(binding.claim(handle_of(agent5), 5), "");
  note_remote_writer(agent3, {}, Status::REMOVED_WRITER);
  note_remote_writer(agent5, {}, Status::REMOVED_WRITER);
  EXPECT_EQ(writer_partition(handle_of(agent3)), "");
}

TEST_F(SecureBinding, AWriterOfNoOrManyPartitionsOrOneThatMovedSpeaksForNobody) {
  WriterBinding binding(WriterBinding::Speaker::kAgent, 6);
  const auto unknown = remote_writer(3);
  EXPECT_HAS(binding.claim(handle_of(unknown), 0), "of no known partition");
  const auto two = remote_writer(4);
  note_remote_writer(two, {"swarm_agent_1", "swarm_agent_2"}, Status::DISCOVERED_WRITER);
  EXPECT_NE(binding.claim(handle_of(two), 1), "");
  // A writer that moves to another partition after it was seen keeps none.
  const auto mover = remote_writer(5);
  note_remote_writer(mover, {"swarm_agent_4"}, Status::DISCOVERED_WRITER);
  note_remote_writer(mover, {"swarm_agent_0"}, Status::CHANGED_QOS_WRITER);
  EXPECT_EQ(writer_partition(handle_of(mover)), "");
  EXPECT_NE(binding.claim(handle_of(mover), 0), "");
  for (const auto& g : {two, mover}) note_remote_writer(g, {}, Status::REMOVED_WRITER);
}

TEST_F(SecureBinding, SensingComesFromTheWorldOrTheRobotsOwnBridge) {
  const auto world = remote_writer(6), bridge2 = remote_writer(7), bridge1 = remote_writer(8);
  note_remote_writer(world, {kWorldParticipantName}, Status::DISCOVERED_WRITER);
  note_remote_writer(bridge2, {bridge_participant_name(2)}, Status::DISCOVERED_WRITER);
  note_remote_writer(bridge1, {bridge_participant_name(1)}, Status::DISCOVERED_WRITER);
  WriterBinding from_world(WriterBinding::Speaker::kWorldOrBridge, 6);
  EXPECT_EQ(from_world.claim(handle_of(world), 0), "");
  WriterBinding from_bridge(WriterBinding::Speaker::kWorldOrBridge, 6);
  EXPECT_EQ(from_bridge.claim(handle_of(bridge2), 2), "");
  EXPECT_HAS(from_bridge.claim(handle_of(bridge1), 2), "of partition 'swarm_bridge_1' speaks for robot 2");
  for (const auto& g : {world, bridge2, bridge1}) note_remote_writer(g, {}, Status::REMOVED_WRITER);
}

}  // namespace
}  // namespace swarm::dds
