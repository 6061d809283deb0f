#include "idl/dds/security.hpp"

#include <openssl/bio.h>
#include <openssl/err.h>
#include <openssl/evp.h>
#include <openssl/pem.h>
#include <openssl/pkcs7.h>
#include <openssl/x509.h>
#include <openssl/x509_vfy.h>
#include <fnmatch.h>
#include <tinyxml2.h>

#include <algorithm>
#include <filesystem>
#include <memory>
#include <optional>
#include <stdexcept>

namespace swarm::dds {
namespace {

namespace fs = std::filesystem;

template <class T, void (*Free)(T*)>
struct Deleter {
  void operator()(T* p) const { Free(p); }
};
using BioPtr = std::unique_ptr<BIO, Deleter<BIO, BIO_free_all>>;
using X509Ptr = std::unique_ptr<X509, Deleter<X509, X509_free>>;
using KeyPtr = std::unique_ptr<EVP_PKEY, Deleter<EVP_PKEY, EVP_PKEY_free>>;
using StorePtr = std::unique_ptr<X509_STORE, Deleter<X509_STORE, X509_STORE_free>>;
using StoreCtxPtr = std::unique_ptr<X509_STORE_CTX, Deleter<X509_STORE_CTX, X509_STORE_CTX_free>>;
using Pkcs7Ptr = std::unique_ptr<PKCS7, Deleter<PKCS7, PKCS7_free>>;

/// OpenSSL's last error as text (and the queue cleared), or `fallback`.
std::string openssl_error(const std::string& fallback) {
  const unsigned long code = ERR_get_error();
  ERR_clear_error();
  if (code == 0) return fallback;
  char text[256];
  ERR_error_string_n(code, text, sizeof text);
  return text;
}

BioPtr open_file(const std::string& path) {
  BioPtr bio(BIO_new_file(path.c_str(), "r"));
  if (!bio) throw std::runtime_error(path + ": cannot be read");
  return bio;
}

X509Ptr read_certificate(const std::string& path) {
  auto bio = open_file(path);
  X509Ptr cert(PEM_read_bio_X509(bio.get(), nullptr, nullptr, nullptr));
  if (!cert) throw std::runtime_error(path + ": not a PEM certificate (" + openssl_error("no certificate") + ")");
  return cert;
}

/// "2026-12-24 08:06:52 UTC".
std::string utc_text(std::time_t t) {
  std::tm tm{};
  gmtime_r(&t, &tm);
  char text[32];
  std::strftime(text, sizeof text, "%Y-%m-%d %H:%M:%S UTC", &tm);
  return text;
}

std::string asn1_text(const ASN1_TIME* time) {
  std::tm tm{};
  if (ASN1_TIME_to_tm(time, &tm) != 1) return "(unreadable time)";
  return utc_text(timegm(&tm));
}

/// The subject as Fast DDS compares it with a grant's subject_name (RFC 2253, the last
/// name part first: "CN=swarm_agent_3,O=swarm-bc").
std::string subject_rfc2253(X509* cert) {
  BioPtr out(BIO_new(BIO_s_mem()));
  X509_NAME_print_ex(out.get(), X509_get_subject_name(cert), 0, XN_FLAG_RFC2253 & ~ASN1_STRFLGS_ESC_MSB);
  char* data = nullptr;
  const long size = BIO_get_mem_data(out.get(), &data);
  return std::string(data, static_cast<std::size_t>(size));
}

std::string trimmed(const std::string& s) {
  const auto first = s.find_first_not_of(" \t\n");
  if (first == std::string::npos) return {};
  return s.substr(first, s.find_last_not_of(" \t\n") - first + 1);
}

/// Subject names equal part by part, blanks around each part ignored (as Fast DDS 2.9.1's
/// rfc2253_string_compare).
bool same_subject(const std::string& a, const std::string& b) {
  auto parts = [](const std::string& s) {
    std::vector<std::string> out;
    std::size_t start = 0;
    while (true) {
      const auto comma = s.find(',', start);
      out.push_back(trimmed(s.substr(start, comma == std::string::npos ? std::string::npos : comma - start)));
      if (comma == std::string::npos) return out;
      start = comma + 1;
    }
  };
  return parts(a) == parts(b);
}

StorePtr store_of(const std::string& ca_path, std::time_t now) {
  StorePtr store(X509_STORE_new());
  const X509Ptr ca = read_certificate(ca_path);
  if (!store || X509_STORE_add_cert(store.get(), ca.get()) != 1) {
    throw std::runtime_error(ca_path + ": cannot be used as a CA (" + openssl_error("X509_STORE_add_cert") + ")");
  }
  X509_VERIFY_PARAM_set_time(X509_STORE_get0_param(store.get()), now);
  return store;
}

/// The XML inside an S/MIME document signed by the CA of `ca_path`.
/// @throws std::runtime_error if it is no S/MIME document or another CA signed it.
std::string signed_content(const std::string& path, const std::string& ca_path, std::time_t now) {
  auto in = open_file(path);
  BIO* content_raw = nullptr;
  Pkcs7Ptr p7(SMIME_read_PKCS7(in.get(), &content_raw));
  BioPtr content(content_raw);
  if (!p7) throw std::runtime_error(path + ": not an S/MIME signed document (" + openssl_error("unreadable") + ")");
  const StorePtr store = store_of(ca_path, now);
  BioPtr out(BIO_new(BIO_s_mem()));
  if (PKCS7_verify(p7.get(), nullptr, store.get(), content.get(), out.get(), PKCS7_TEXT) != 1) {
    throw std::runtime_error(path + ": its signature does not verify against the permissions CA " + ca_path + " (" +
                             openssl_error("verification failed") + "); was it signed by another keystore's CA?");
  }
  char* data = nullptr;
  const long size = BIO_get_mem_data(out.get(), &data);
  return std::string(data, static_cast<std::size_t>(size));
}

const tinyxml2::XMLElement* child(const tinyxml2::XMLElement* e, const char* name) {
  return e == nullptr ? nullptr : e->FirstChildElement(name);
}
std::string text_of(const tinyxml2::XMLElement* e) {
  return e == nullptr || e->GetText() == nullptr ? std::string() : trimmed(e->GetText());
}

/// Whether a <domains> element (ids and id ranges; a range without max is open) holds `domain`.
bool domains_hold(const tinyxml2::XMLElement* domains, int domain, std::string& listed) {
  for (auto* e = child(domains, nullptr); e != nullptr; e = e->NextSiblingElement()) {
    const std::string tag = e->Name();
    if (tag == "id") {
      const std::string id = text_of(e);
      listed += (listed.empty() ? "" : ", ") + id;
      if (id == std::to_string(domain)) return true;
    } else if (tag == "id_range") {
      const std::string low = text_of(child(e, "min")), high = text_of(child(e, "max"));
      listed += (listed.empty() ? "" : ", ") + low + ".." + high;
      try {
        if (std::stoi(low) <= domain && (high.empty() || domain <= std::stoi(high))) return true;
      } catch (const std::exception&) {
        // An unreadable range holds no domain; `listed` shows it as written.
      }
    }
  }
  return false;
}

/// "2026-12-24T08:06:52" (UTC, as the permissions write validity) in s since the epoch.
std::optional<std::time_t> xml_time(const std::string& text) {
  std::tm tm{};
  const char* end = strptime(text.c_str(), "%Y-%m-%dT%H:%M:%S", &tm);
  if (end == nullptr) return std::nullopt;
  return timegm(&tm);
}

/// Parses `text`, the signed content of `path`, into `doc`.
void parse_xml(tinyxml2::XMLDocument& doc, const std::string& path, const std::string& text) {
  if (doc.Parse(text.c_str(), text.size()) != tinyxml2::XML_SUCCESS) {
    throw std::runtime_error(path + ": the signed XML does not parse: " + std::string(doc.ErrorStr()));
  }
}

void check_certificate(const Enclave& e, std::time_t now) {
  const X509Ptr cert = read_certificate(e.certificate);
  const std::string clock = "this host's clock says " + utc_text(now) +
                            (now < 946684800 ? " (a robot without a real-time clock boots in 1970: set its clock "
                                               "by NTP or GPS before the agent starts)"
                                             : "");
  if (X509_cmp_time(X509_get0_notBefore(cert.get()), &now) > 0) {
    throw std::runtime_error(e.certificate + ": the certificate is not valid before " +
                             asn1_text(X509_get0_notBefore(cert.get())) + ", and " + clock);
  }
  if (X509_cmp_time(X509_get0_notAfter(cert.get()), &now) < 0) {
    throw std::runtime_error(e.certificate + ": the certificate expired at " +
                             asn1_text(X509_get0_notAfter(cert.get())) + ", and " + clock +
                             "; make the mission a new keystore (scripts/keystore)");
  }
  const StorePtr store = store_of(e.identity_ca, now);
  StoreCtxPtr ctx(X509_STORE_CTX_new());
  if (!ctx || X509_STORE_CTX_init(ctx.get(), store.get(), cert.get(), nullptr) != 1) {
    throw std::runtime_error(e.certificate + ": cannot be verified (" + openssl_error("X509_STORE_CTX_init") + ")");
  }
  if (X509_verify_cert(ctx.get()) != 1) {
    throw std::runtime_error(e.certificate + ": not signed by the identity CA " + e.identity_ca + " (" +
                             X509_verify_cert_error_string(X509_STORE_CTX_get_error(ctx.get())) +
                             "); was it made by another keystore?");
  }
  auto key_bio = open_file(e.private_key);
  const KeyPtr key(PEM_read_bio_PrivateKey(key_bio.get(), nullptr, nullptr, nullptr));
  if (!key) throw std::runtime_error(e.private_key + ": not a PEM private key (" + openssl_error("unreadable") + ")");
  if (X509_check_private_key(cert.get(), key.get()) != 1) {
    ERR_clear_error();
    throw std::runtime_error(e.private_key + ": is not the key of the certificate " + e.certificate);
  }
}

void check_governance(const Enclave& e, int domain_id, std::time_t now) {
  tinyxml2::XMLDocument doc;
  parse_xml(doc, e.governance, signed_content(e.governance, e.permissions_ca, now));
  if (doc.RootElement() == nullptr || child(doc.RootElement(), "domain_access_rules") == nullptr) {
    throw std::runtime_error(e.governance + ": no <domain_access_rules>: not a governance document");
  }
  std::string listed;
  for (auto* rule = child(child(doc.RootElement(), "domain_access_rules"), "domain_rule"); rule != nullptr;
       rule = rule->NextSiblingElement("domain_rule")) {
    if (domains_hold(child(rule, "domains"), domain_id, listed)) return;
  }
  throw std::runtime_error(e.governance + ": no domain rule covers the mission's domain " + std::to_string(domain_id) +
                           " (it covers " + (listed.empty() ? std::string("none") : listed) +
                           "); make the keystore with --domains that include it");
}

/// The topic expressions `rule` lets its participant publish (its <publish><topics>).
std::vector<std::string> published_topics(const tinyxml2::XMLElement* rule) {
  std::vector<std::string> topics;
  for (auto* publish = child(rule, "publish"); publish != nullptr; publish = publish->NextSiblingElement("publish")) {
    for (auto* topic = child(child(publish, "topics"), "topic"); topic != nullptr;
         topic = topic->NextSiblingElement("topic")) {
      topics.push_back(text_of(topic));
    }
  }
  return topics;
}

/// Why `rule` does not let its participant publish every topic of `must_publish`, or
/// empty. Topic expressions are fnmatch patterns, as Fast DDS reads them.
std::string missing_publications(const tinyxml2::XMLElement* rule, const std::vector<std::string>& must_publish) {
  const std::vector<std::string> granted = published_topics(rule);
  std::string missing;
  for (const auto& topic : must_publish) {
    const bool allowed = std::any_of(granted.begin(), granted.end(), [&](const std::string& expression) {
      return fnmatch(expression.c_str(), topic.c_str(), 0) == 0;
    });
    if (!allowed) missing += (missing.empty() ? "'" : ", '") + topic + "'";
  }
  if (missing.empty()) return {};
  std::string listed;
  for (const auto& t : granted) listed += (listed.empty() ? "'" : ", '") + t + "'";
  return "does not let it publish " + missing + " (it grants " + (listed.empty() ? std::string("nothing") : listed) +
         ")";
}

void check_permissions(const Enclave& e, int domain_id, std::time_t now, const std::vector<std::string>& must_publish) {
  const std::string subject = subject_rfc2253(read_certificate(e.certificate).get());
  tinyxml2::XMLDocument doc;
  parse_xml(doc, e.permissions, signed_content(e.permissions, e.permissions_ca, now));
  const auto* permissions = child(doc.RootElement(), "permissions");
  if (permissions == nullptr)
    throw std::runtime_error(e.permissions + ": no <permissions>: not a permissions document");
  std::string granted;
  for (auto* grant = child(permissions, "grant"); grant != nullptr; grant = grant->NextSiblingElement("grant")) {
    const std::string name = text_of(child(grant, "subject_name"));
    if (!same_subject(name, subject)) {
      granted += (granted.empty() ? "'" : ", '") + name + "'";
      continue;
    }
    const auto* validity = child(grant, "validity");
    const std::string from = text_of(child(validity, "not_before")), until = text_of(child(validity, "not_after"));
    const auto from_t = xml_time(from), until_t = xml_time(until);
    if (!from_t || !until_t) {
      throw std::runtime_error(e.permissions + ": the grant for '" + subject +
                               "' has no readable validity (not_before '" + from + "', not_after '" + until +
                               "': write YYYY-MM-DDTHH:MM:SS)");
    }
    if (now < *from_t || now > *until_t) {
      throw std::runtime_error(e.permissions + ": the grant for '" + subject + "' holds from " + from + " to " + until +
                               " UTC, and this host's clock says " + utc_text(now));
    }
    std::string listed;
    for (auto* rule = child(grant, "allow_rule"); rule != nullptr; rule = rule->NextSiblingElement("allow_rule")) {
      if (!domains_hold(child(rule, "domains"), domain_id, listed)) continue;
      if (const std::string why = missing_publications(rule, must_publish); !why.empty()) {
        throw std::runtime_error(e.permissions + ": the grant for '" + subject + "' " + why +
                                 "; a keystore made before this mission's topics: make it again with "
                                 "scripts/keystore create");
      }
      return;
    }
    throw std::runtime_error(e.permissions + ": the grant for '" + subject +
                             "' allows nothing on the mission's domain " + std::to_string(domain_id) +
                             " (its rules are for domains " + (listed.empty() ? std::string("none") : listed) + ")");
  }
  throw std::runtime_error(e.permissions + ": no grant names the subject '" + subject + "' of the certificate " +
                           e.certificate + " (the grants are for " +
                           (granted.empty() ? std::string("nobody") : granted) +
                           "): the subject name must be written as the certificate's, CN first");
}

struct SecuritySetting {
  std::string keystore;
  bool check_enclaves = true;
};

SecuritySetting& security_setting() {
  static SecuritySetting setting;
  return setting;
}

}  // namespace

void check_security_fits(bool static_endpoints, DiscoveryProfile discovery) {
  if (static_endpoints) {
    throw std::invalid_argument("--security needs endpoint discovery, in which the peers check each other's "
                                "permissions, not static endpoints (--static-discovery; a secure mission on one host "
                                "stays within participant id 119)");
  }
  if (discovery == DiscoveryProfile::kDiscoveryServer) {
    throw std::invalid_argument("--security works with loopback or lan discovery: Fast DDS 2.9.1 has no secure "
                                "discovery server");
  }
}

Enclave find_enclave(const std::string& keystore, const std::string& enclave_name) {
  if (!fs::is_directory(keystore)) throw std::runtime_error("--security " + keystore + ": no such folder");
  const fs::path root = fs::absolute(keystore);
  fs::path folder = root / "enclaves" / enclave_name;
  if (fs::exists(root / "cert.pem")) {
    folder = root;  // one enclave's own copy
  } else if (!fs::is_directory(folder)) {
    throw std::runtime_error("--security " + keystore + ": no enclave for participant '" + enclave_name + "' (" +
                             folder.string() + " is missing; scripts/keystore makes one per participant)");
  }
  Enclave e;
  e.name = enclave_name;
  e.folder = folder.string();
  auto file = [&](const char* name) {
    const fs::path path = folder / name;
    if (!fs::is_regular_file(path)) throw std::runtime_error("--security: " + path.string() + " is missing");
    return path.string();
  };
  e.certificate = file("cert.pem");
  e.private_key = file("key.pem");
  e.identity_ca = file("identity_ca.cert.pem");
  e.permissions_ca = file("permissions_ca.cert.pem");
  e.governance = file("governance.p7s");
  e.permissions = file("permissions.p7s");
  return e;
}

void check_enclave(const Enclave& enclave, int domain_id, std::time_t now, const std::vector<std::string>& must_publish) {
  check_certificate(enclave, now);
  check_governance(enclave, domain_id, now);
  check_permissions(enclave, domain_id, now, must_publish);
}

std::vector<std::pair<std::string, std::string>> security_properties(const Enclave& e) {
  const std::string uri = "file://";
  const std::string auth = "dds.sec.auth.builtin.PKI-DH.", access = "dds.sec.access.builtin.Access-Permissions.";
  return {{"dds.sec.auth.plugin", "builtin.PKI-DH"},
          {auth + "identity_ca", uri + e.identity_ca},
          {auth + "identity_certificate", uri + e.certificate},
          {auth + "private_key", uri + e.private_key},
          {"dds.sec.access.plugin", "builtin.Access-Permissions"},
          {access + "permissions_ca", uri + e.permissions_ca},
          {access + "governance", uri + e.governance},
          {access + "permissions", uri + e.permissions},
          {"dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC"}};
}

void set_security_keystore(const std::string& keystore, bool check_enclaves) {
  security_setting() = {keystore, check_enclaves};
}
const std::string& security_keystore() { return security_setting().keystore; }
bool security_checks_enclaves() { return security_setting().check_enclaves; }

}  // namespace swarm::dds
