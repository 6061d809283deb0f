#pragma once
/// DDS-Security of a participant (docs/security.md): the files of its enclave, checked
/// before Fast DDS reads them, and the properties that turn the builtin plugins on.
/// Fast DDS 2.9.1 refuses a bad certificate or permissions document by failing to make
/// the participant, with no reason given; these checks name the file and the fault.
/// No DDS header: the properties are name/value pairs the participant copies.
#include <ctime>
#include <string>
#include <utility>
#include <vector>

#include "common/host_manifest.hpp"

namespace swarm::dds {

/// Whether security fits the discovery a participant or a mission uses: the peers check
/// each other's permissions in endpoint discovery, which static endpoints leave out, and
/// Fast DDS 2.9.1 has no secure discovery server.
/// @throws std::invalid_argument saying which of the two is in the way
void check_security_fits(bool static_endpoints, DiscoveryProfile discovery);

/// The files of one participant's enclave (scripts/keystore makes them), absolute paths.
struct Enclave {
  /// The participant it belongs to: the partition its writers publish in.
  std::string name;
  std::string folder;
  std::string certificate;     ///< cert.pem: the participant's identity, signed by the identity CA
  std::string private_key;     ///< key.pem
  std::string identity_ca;     ///< identity_ca.cert.pem
  std::string permissions_ca;  ///< permissions_ca.cert.pem: signs governance and permissions
  std::string governance;      ///< governance.p7s: the domain's rules (S/MIME signed XML)
  std::string permissions;     ///< permissions.p7s: what this participant may publish and read
};

/// The enclave of `enclave_name` under `keystore`: keystore/enclaves/NAME, or `keystore`
/// itself when it holds one enclave's files (the copy a robot gets).
/// @throws std::runtime_error naming the folder or file that is missing.
Enclave find_enclave(const std::string& keystore, const std::string& enclave_name);

/// Checks an enclave for what Fast DDS would refuse without a reason, at time `now`
/// (s since the epoch):
/// - the certificate is valid now (a robot without a real-time clock boots in 1970), is
///   signed by the identity CA and belongs to the private key;
/// - governance and permissions are signed by the permissions CA;
/// - the permissions have a grant for the certificate's subject, valid now, and for
///   `domain_id`, and that rule lets it publish every topic of `must_publish`; the
///   governance has a rule for `domain_id`.
/// @throws std::runtime_error naming the file and what is wrong with it.
void check_enclave(const Enclave& enclave, int domain_id, std::time_t now,
                   const std::vector<std::string>& must_publish = {});

/// The participant properties that turn on authentication (PKI-DH), access control
/// (Access-Permissions) and cryptography (AES-GCM-GMAC) with `enclave`'s files.
std::vector<std::pair<std::string, std::string>> security_properties(const Enclave& enclave);

/// This process's DDS-Security keystore (--security, $SWARM_SECURITY); empty: off.
/// `check_enclaves` false skips check_enclave before a participant is made (only the
/// test tool swarm_rogue does so, to try what an attacker's participant would).
void set_security_keystore(const std::string& keystore, bool check_enclaves = true);
const std::string& security_keystore();
bool security_checks_enclaves();
inline bool security_enabled() { return !security_keystore().empty(); }

}  // namespace swarm::dds
