// DDS Security end to end (issue 16), with Cyclone's real plugins and keystores made by
// `cobot-guard security init`: the files' check and the plugins' refusals, another role's
// topics, a rogue participant without a certificate or with a keystore of its own against a
// secured `serve`, the payload on the wire, and a scenario run with and without security.
// Domains 46 (secured), 47 (the controls without security), 48 (the scenario).

#include <gtest/gtest.h>

#include <arpa/inet.h>
#include <linux/if_packet.h>
#include <net/ethernet.h>
#include <net/if.h>
#include <openssl/evp.h>
#include <openssl/pem.h>
#include <openssl/x509.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <sstream>
#include <thread>

#include "config/config.hpp"
#include "support/feeder.hpp"
#include "support/test_support.hpp"
#include "transport/security.hpp"
#include "transport/topics.hpp"
#include "transport/transport.hpp"

namespace cg = cobot_guard;
namespace t = cobot_guard::transport;
namespace fs = std::filesystem;
using namespace std::chrono_literals;

namespace {

constexpr int kDomain = 46;
constexpr int kPlainDomain = 47;
constexpr int kScenarioDomain = 48;

fs::path dds_xml() {
  return cg::test::source_path("config/cyclonedds.xml");
}

/// The cell the secured serve runs (the bundled single camera cell, loose input timeouts).
fs::path test_cell() {
  static const fs::path cell =
      cg::test::edited_cell("single_camera.yaml", "secure_cell", cg::test::loose_timeouts());
  return cell;
}

fs::path temp(const std::string& name) {
  return fs::path(::testing::TempDir()) / name;
}

/// A keystore made by `security init` for `cell` on `domain` (once per process and name), with
/// the simulated cell's role unless `simulation` is false.
fs::path keystore(const std::string& name, const fs::path& cell, int domain,
                  bool simulation = true) {
  // Made anew by the first call of each process (TempDir outlives a run).
  static std::set<std::string> made;
  const fs::path dir = temp("keystores") / name;
  if (made.insert(name).second) {
    fs::remove_all(dir);
    fs::create_directories(dir.parent_path());
    std::vector<std::string> argv = {cg::test::binary_path().string(),
                                     "security",
                                     "init",
                                     dir.string(),
                                     "--config",
                                     cell.string(),
                                     "--domain",
                                     std::to_string(domain)};
    if (simulation)
      argv.push_back("--simulation");
    const auto r = cg::test::run_command(argv);
    EXPECT_EQ(r.exit_code, 0) << r.err;
  }
  return dir;
}

fs::path good_keystore() {
  return keystore("cell", test_cell(), kDomain);
}
void sign(const fs::path& xml, const fs::path& out, const fs::path& cert, const fs::path& key);

/// An attacker's: a keystore of its own for the same cell and domain, with CAs of its own, whose
/// "monitor" grants itself every topic (they hold its permissions CA).
fs::path rogue_keystore() {
  static const fs::path ks = [] {
    const fs::path dir = keystore("rogue", test_cell(), kDomain);
    const fs::path e = dir / "enclaves/cobot_guard/monitor";
    std::string p = cg::test::read_text(e / "permissions.xml");
    const std::size_t at = p.find("<publish><topics>");
    EXPECT_NE(at, std::string::npos);
    p.insert(at + 17, "\n          <topic>*</topic>");
    std::ofstream(e / "permissions.xml", std::ios::trunc) << p;
    sign(e / "permissions.xml", e / "permissions.p7s", dir / "public/permissions_ca.cert.pem",
         dir / "private/permissions_ca.key.pem");
    return dir;
  }();
  return ks;
}

/// A role's enclave copied to a fresh keystore folder (NAME/enclaves/cobot_guard/ROLE, the
/// layout the check walks up), to be spoiled by a test.
fs::path enclave_copy(const std::string& name, const std::string& role = "monitor") {
  const fs::path top = temp("spoiled") / name;
  fs::remove_all(top);
  const fs::path dir = t::enclave_of(top, role);
  fs::create_directories(dir.parent_path());
  fs::copy(t::enclave_of(good_keystore(), role), dir, fs::copy_options::recursive);
  return dir;
}

std::string read(const fs::path& f) {
  return cg::test::read_text(f);
}
void write(const fs::path& f, const std::string& text) {
  std::ofstream(f, std::ios::trunc) << text;
}

/// Runs openssl; asserts it worked.
void openssl(const std::vector<std::string>& args) {
  std::vector<std::string> argv = {"/usr/bin/openssl"};
  argv.insert(argv.end(), args.begin(), args.end());
  const auto r = cg::test::run_command(argv);
  ASSERT_EQ(r.exit_code, 0) << r.err;
}

/// `what` as the signed S/MIME document openssl makes with the signer's certificate and key.
void sign(const fs::path& xml, const fs::path& out, const fs::path& cert, const fs::path& key) {
  openssl({"smime", "-sign", "-text", "-in", xml.string(), "-out", out.string(), "-signer",
           cert.string(), "-inkey", key.string()});
}

/// A certificate for `key_file`'s key with `subject_of`'s subject, issued by the CA, valid from
/// now + from_s to now + until_s (libcrypto: openssl's command line of Debian 12 cannot date
/// a certificate in the past).
void issue(const fs::path& out, const fs::path& key_file, const fs::path& subject_of,
           const fs::path& ca_cert_file, const fs::path& ca_key_file, long from_s, long until_s) {
  const auto pem = [](const fs::path& f, auto reader) {
    FILE* file = std::fopen(f.c_str(), "r");
    EXPECT_NE(file, nullptr) << f;
    auto* p = reader(file, nullptr, nullptr, nullptr);
    std::fclose(file);
    return p;
  };
  EVP_PKEY* key = pem(key_file, PEM_read_PrivateKey);
  EVP_PKEY* ca_key = pem(ca_key_file, PEM_read_PrivateKey);
  X509* ca = pem(ca_cert_file, PEM_read_X509);
  X509* like = pem(subject_of, PEM_read_X509);
  ASSERT_TRUE(key && ca_key && ca && like);
  X509* x = X509_new();
  X509_set_version(x, 2);
  ASN1_INTEGER_set(X509_get_serialNumber(x), 4242);
  X509_set_issuer_name(x, X509_get_subject_name(ca));
  X509_set_subject_name(x, X509_get_subject_name(like));
  X509_gmtime_adj(X509_getm_notBefore(x), from_s);
  X509_gmtime_adj(X509_getm_notAfter(x), until_s);
  X509_set_pubkey(x, key);
  ASSERT_GT(X509_sign(x, ca_key, EVP_sha256()), 0);
  FILE* file = std::fopen(out.c_str(), "w");
  ASSERT_NE(file, nullptr);
  PEM_write_X509(file, x);
  std::fclose(file);
  X509_free(x);
  X509_free(like);
  X509_free(ca);
  EVP_PKEY_free(ca_key);
  EVP_PKEY_free(key);
}

/// The message check_enclave gives, or "" when it accepts.
std::string check_message(const fs::path& enclave, const std::string& role = "monitor",
                          int domain = kDomain) {
  try {
    t::check_enclave(enclave, role, domain, std::chrono::system_clock::now());
  } catch (const t::SecurityError& e) {
    return e.what();
  }
  return "";
}

/// Whether Cyclone's plugins, given the files without our check, refuse the participant.
bool plugins_refuse(const fs::path& enclave, int domain = kDomain) {
  try {
    t::Participant p(domain, dds_xml(), enclave, t::Participant::EnclaveCheck::kPluginsOnly);
  } catch (const t::SecurityError&) {
    return true;
  }
  return false;
}

}  // namespace

TEST(EnclaveCheck, EveryRoleOfAFreshKeystorePassesAndCycloneAcceptsIt) {
  const fs::path ks = good_keystore();
  // The governance docs/security.md gives: nobody unauthenticated, access control, data
  // encrypted, and discovery, liveliness and submessages with origin authentication.
  const std::string g = read(ks / "enclaves/governance.xml");
  for (const char* setting :
       {"<allow_unauthenticated_participants>false<", "<enable_join_access_control>true<",
        "<enable_read_access_control>true<", "<enable_write_access_control>true<",
        "<data_protection_kind>ENCRYPT<",
        "<discovery_protection_kind>ENCRYPT_WITH_ORIGIN_AUTHENTICATION<",
        "<liveliness_protection_kind>ENCRYPT_WITH_ORIGIN_AUTHENTICATION<",
        "<metadata_protection_kind>ENCRYPT_WITH_ORIGIN_AUTHENTICATION<"})
    EXPECT_NE(g.find(setting), std::string::npos) << setting;
  for (const std::string role :
       {"monitor", "robot_driver", "camera_overhead", "ft_sensor", "enabling_device", "operator",
        "observer", "commissioning", "simulated_cell"}) {
    EXPECT_EQ(check_message(t::enclave_of(ks, role), role), "") << role;
    EXPECT_FALSE(plugins_refuse(t::enclave_of(ks, role))) << role;
  }
}

// Each spoiled enclave: our check names the file and the problem, and Cyclone's plugins, given
// the same files without our check, refuse the participant too (the check adds the message,
// not the protection).
TEST(EnclaveCheck, EachSpoiledFileIsNamedAndTheDdsPluginsRefuseItToo) {
  const fs::path ks = good_keystore();
  const fs::path observer = t::enclave_of(ks, "observer");
  // The cell's governance with one text changed, signed by the cell's permissions CA.
  const auto weaken_governance = [&](const fs::path& e, const std::string& from,
                                     const std::string& to) {
    std::string g = read(ks / "enclaves/governance.xml");
    const std::size_t at = g.find(from);
    ASSERT_NE(at, std::string::npos);
    g.replace(at, from.size(), to);
    write(e / "governance.xml", g);
    sign(e / "governance.xml", e / "governance.p7s", ks / "public/permissions_ca.cert.pem",
         ks / "private/permissions_ca.key.pem");
  };
  struct Case {
    std::string name, file, problem;
    std::function<void(const fs::path&)> spoil;
    /// Cyclone does not compare the key with the certificate when it creates a participant:
    /// the handshake fails instead, as no peer can verify its signatures (RogueAgainstServe).
    /// Not asked (nullopt) where Cyclone's own parser misbehaves on the file.
    std::optional<bool> plugins_refuse_locally = true;
  };
  const std::vector<Case> cases = {
      {"missing_key", "key.pem", "missing", [](const fs::path& e) { fs::remove(e / "key.pem"); }},
      {"another_roles_key", "key.pem", "not the key of the certificate",
       [&](const fs::path& e) {
         fs::copy_file(observer / "key.pem", e / "key.pem", fs::copy_options::overwrite_existing);
       },
       false},
      {"another_roles_identity", "cert.pem", "is not the role 'monitor'",
       [&](const fs::path& e) {
         for (const char* f : {"cert.pem", "key.pem"})
           fs::copy_file(observer / f, e / f, fs::copy_options::overwrite_existing);
       }},
      {"another_roles_permissions", "permissions.p7s",
       "grants nothing to the certificate's subject",
       [&](const fs::path& e) {
         fs::copy_file(observer / "permissions.p7s", e / "permissions.p7s",
                       fs::copy_options::overwrite_existing);
       }},
      {"tampered_permissions", "permissions.p7s", "tampered with after signing",
       [](const fs::path& e) {
         // The observer-like edit an attacker wants: publish the scale as another role would.
         std::string p7s = read(e / "permissions.p7s");
         const std::size_t at = p7s.find("<default>DENY</default>");
         ASSERT_NE(at, std::string::npos);
         p7s.replace(at, 23, "<default>ALLOW</default>");
         write(e / "permissions.p7s", p7s);
       }},
      {"permissions_signed_by_the_identity_ca", "permissions.p7s",
       "not signed by the permissions CA",
       [&](const fs::path& e) {
         sign(e / "permissions.xml", e / "permissions.p7s", ks / "public/identity_ca.cert.pem",
              ks / "private/identity_ca.key.pem");
       }},
      {"permissions_signed_by_itself", "permissions.p7s", "not signed by the permissions CA",
       [](const fs::path& e) {  // the CVE-2023-24011 move
         sign(e / "permissions.xml", e / "permissions.p7s", e / "cert.pem", e / "key.pem");
       }},
      {"identity_of_another_ca", "cert.pem", "not issued by the identity CA",
       [](const fs::path& e) {
         const fs::path rogue = t::enclave_of(rogue_keystore(), "monitor");
         for (const char* f : {"cert.pem", "key.pem"})
           fs::copy_file(rogue / f, e / f, fs::copy_options::overwrite_existing);
       }},
      {"expired_certificate", "cert.pem", "the certificate expired on",
       [&](const fs::path& e) {
         issue(e / "cert.pem", e / "key.pem", e / "cert.pem", ks / "public/identity_ca.cert.pem",
               ks / "private/identity_ca.key.pem", -3 * 86400, -86400);
       }},
      {"certificate_not_yet_valid", "cert.pem", "the certificate is not valid before",
       [&](const fs::path& e) {
         issue(e / "cert.pem", e / "key.pem", e / "cert.pem", ks / "public/identity_ca.cert.pem",
               ks / "private/identity_ca.key.pem", 86400, 3 * 86400);
       }},
      {"one_ca_for_both", "permissions_ca.cert.pem", "CVE-2023-24011",
       [](const fs::path& e) {
         fs::copy_file(e / "identity_ca.cert.pem", e / "permissions_ca.cert.pem",
                       fs::copy_options::overwrite_existing);
       }},
      // Signed by the cell's permissions CA, but weakened: the plugins would run it.
      {"governance_letting_anyone_in", "governance.p7s", "not the governance",
       [&](const fs::path& e) {
         weaken_governance(e, "<allow_unauthenticated_participants>false",
                           "<allow_unauthenticated_participants>true");
       },
       false},
      {"governance_in_plaintext", "governance.p7s", "not the governance",
       [&](const fs::path& e) {
         weaken_governance(e, "<data_protection_kind>ENCRYPT", "<data_protection_kind>NONE");
       },
       false},
      // The second review's: a repeated element in upper case, which Cyclone's parser reads
      // (case-insensitively, the last one winning) and a string match did not.
      {"governance_with_a_second_shouted_setting", "governance.p7s", "not the governance",
       [&](const fs::path& e) {
         weaken_governance(
             e, "<allow_unauthenticated_participants>false</allow_unauthenticated_participants>",
             "<allow_unauthenticated_participants>false</allow_unauthenticated_participants>"
             "<ALLOW_UNAUTHENTICATED_PARTICIPANTS>true</ALLOW_UNAUTHENTICATED_PARTICIPANTS>");
       },
       // Not given to the plugins: Cyclone 0.10.2's XML parser leaks the first value of a
       // repeated element (LeakSanitizer in the sanitizer run); it accepts the file (review
       // helper-29 ran it: the rogue got in).
       std::nullopt},
      // One CA key behind two certificates: the "permissions CA" is a second self-signed
      // certificate of the identity CA's key and subject (not byte-equal to the first).
      {"one_ca_key_two_certificates", "permissions_ca.cert.pem",
       "verifies against the permissions CA",
       [&](const fs::path& e) {
         const auto subject = cg::test::run_command({"/usr/bin/openssl", "x509", "-in",
                                                     (ks / "public/identity_ca.cert.pem").string(),
                                                     "-noout", "-subject", "-nameopt", "compat"});
         ASSERT_EQ(subject.exit_code, 0);
         std::string subj = subject.out.substr(subject.out.find('=') + 1);
         subj.erase(subj.find_last_not_of("\n ") + 1);
         openssl({"req", "-x509", "-key", (ks / "private/identity_ca.key.pem").string(), "-subj",
                  subj, "-days", "30", "-out", (e / "permissions_ca.cert.pem").string()});
       }},
      // Another user's files: a link to elsewhere, a folder anyone may write (review: a runtime
      // folder made by another user let them swap in their own governance and CA).
      {"a_linked_certificate", "cert.pem", "a symbolic link",
       [](const fs::path& e) {
         fs::rename(e / "cert.pem", e / "real.pem");
         fs::create_symlink(e / "real.pem", e / "cert.pem");
       },
       false},
      {"an_enclave_anyone_may_write", "", "writable by group or others",
       [](const fs::path& e) {
         fs::permissions(e, fs::perms::others_write, fs::perm_options::add);
       },
       false},
      {"governance_of_another_domain", "governance.p7s", "governs no rule for DDS domain 46",
       [&](const fs::path& e) { weaken_governance(e, "<id>46</id>", "<id>99</id>"); }},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    const fs::path e = enclave_copy(c.name);
    c.spoil(e);
    const std::string m = check_message(e);
    EXPECT_NE(m.find(c.file.empty() ? e.string() + ":" : (e / c.file).string()), std::string::npos)
        << m;
    EXPECT_NE(m.find(c.problem), std::string::npos) << m;
    if (c.plugins_refuse_locally) {
      EXPECT_EQ(plugins_refuse(e), *c.plugins_refuse_locally);
    }
    // And the monitor does not start: exit 2, the file and the problem named.
    if (c.name == "expired_certificate" || c.name == "tampered_permissions") {
      const fs::path ks_copy = temp("keystores") / ("spoiled_" + c.name);
      fs::remove_all(ks_copy);
      fs::copy(ks, ks_copy, fs::copy_options::recursive);
      fs::remove_all(t::enclave_of(ks_copy, "monitor"));
      fs::copy(e, t::enclave_of(ks_copy, "monitor"), fs::copy_options::recursive);
      const auto r = cg::test::run_command(
          {cg::test::binary_path().string(), "serve", "--config", test_cell().string(), "--domain",
           std::to_string(kDomain), "--keystore", ks_copy.string(), "--no-audit-log"});
      EXPECT_EQ(r.exit_code, 2) << r.err;
      EXPECT_NE(r.err.find((t::enclave_of(ks_copy, "monitor") / c.file).string()),
                std::string::npos)
          << r.err;
      EXPECT_NE(r.err.find(c.problem), std::string::npos) << r.err;
    }
  }
}

// Our check is stricter than the plugins in one place: a key others can read.
TEST(EnclaveCheck, AKeyOthersCanReadIsRefused) {
  const fs::path e = enclave_copy("key_0644");
  fs::permissions(e / "key.pem", fs::perms::owner_read | fs::perms::owner_write |
                                     fs::perms::group_read | fs::perms::others_read);
  const std::string m = check_message(e);
  EXPECT_NE(m.find((e / "key.pem").string()), std::string::npos) << m;
  EXPECT_NE(m.find("readable by others"), std::string::npos) << m;
}

TEST(SecureDds, ARoleMayUseOnlyItsOwnTopics) {
  const fs::path ks = good_keystore();
  namespace topics = cg::topics;
  {
    t::Participant observer(kDomain, dds_xml(), t::enclave_of(ks, "observer"));
    EXPECT_NO_THROW(t::Reader<cg::SafetyStatusSample>(observer, topics::kStatus.name,
                                                      topics::kStatus.reader_qos()));
    EXPECT_THROW(t::Writer<t::Float64Sample>(observer, topics::kSpeedScaling.name,
                                             topics::kSpeedScaling.writer_qos()),
                 t::DdsError);
    EXPECT_THROW(
        t::Writer<t::BoolSample>(observer, topics::kReset.name, topics::kReset.writer_qos()),
        t::DdsError);
  }
  {
    t::Participant camera(kDomain, dds_xml(), t::enclave_of(ks, "camera_overhead"));
    EXPECT_NO_THROW(t::Writer<cg::PointCloudSample>(camera, "/human/points",
                                                    topics::kHumanPoints.writer_qos()));
    EXPECT_THROW(t::Writer<cg::JointStateSample>(camera, topics::kJointStates.name,
                                                 topics::kJointStates.writer_qos()),
                 t::DdsError);
    EXPECT_THROW(t::Writer<t::BoolSample>(camera, topics::kReset.name, topics::kReset.writer_qos()),
                 t::DdsError);
  }
  {
    t::Participant driver(kDomain, dds_xml(), t::enclave_of(ks, "robot_driver"));
    EXPECT_NO_THROW(t::Reader<t::Float64Sample>(driver, topics::kSpeedScaling.name,
                                                topics::kSpeedScaling.reader_qos()));
    EXPECT_THROW(t::Writer<t::Float64Sample>(driver, topics::kSpeedScaling.name,
                                             topics::kSpeedScaling.writer_qos()),
                 t::DdsError);
  }
  {
    t::Participant op(kDomain, dds_xml(), t::enclave_of(ks, "operator"));
    EXPECT_NO_THROW(t::Writer<t::BoolSample>(op, topics::kReset.name, topics::kReset.writer_qos()));
  }
}

namespace {

/// What the rogue participant (tests/support/rogue_participant.cpp) reports: the most readers
/// each of its writers matched, by topic.
std::map<std::string, int> rogue_matches(const std::string& out) {
  std::map<std::string, int> m;
  std::istringstream in(out);
  std::string topic, word;
  int n = 0;
  while (in >> topic >> word >> n)
    m[topic] = n;
  return m;
}

/// `serve` on a domain with, or without, the good keystore; this process feeds it as the
/// simulated cell and watches the scale as the robot would.
class RogueAgainstServe : public ::testing::Test {
 protected:
  void start(bool secure) {
    domain = secure ? kDomain : kPlainDomain;
    const fs::path enclave = secure ? t::enclave_of(good_keystore(), "simulated_cell") : fs::path{};
    cell = cg::load_cell(test_cell());
    participant = std::make_unique<t::Participant>(domain, dds_xml(), enclave);
    status = std::make_unique<t::Reader<cg::SafetyStatusSample>>(
        *participant, cg::topics::kStatus.name, cg::topics::kStatus.reader_qos());
    scaling = std::make_unique<t::Reader<t::Float64Sample>>(
        *participant, cg::topics::kSpeedScaling.name, cg::topics::kSpeedScaling.reader_qos());
    reset = std::make_unique<t::Writer<t::BoolSample>>(*participant, cg::topics::kReset.name,
                                                       cg::topics::kReset.writer_qos());
    feeder = std::make_unique<cg::test::Feeder>(*participant, cell);
    std::vector<std::string> argv = {cg::test::binary_path().string(),
                                     "serve",
                                     "--config",
                                     test_cell().string(),
                                     "--domain",
                                     std::to_string(domain),
                                     "--no-audit-log"};
    if (secure) {
      argv.push_back("--keystore");
      argv.push_back(good_keystore().string());
    }
    log = temp(secure ? "secure_serve.log" : "plain_serve.log");
    service = std::make_unique<cg::test::ChildProcess>(argv, log.string());
    ASSERT_TRUE(cg::test::wait_for([&] { return status->publishers().matched > 0; }, 20s))
        << "serve never matched; log: " << read(log);
  }
  void TearDown() override {
    feeder.reset();
    if (service) {
      EXPECT_EQ(service->terminate(), 0) << read(log);
    }
  }
  /// The newest status that satisfies `match` within `timeout`.
  std::optional<cg::SafetyStatusSample> wait_status(
      const std::function<bool(const cg::SafetyStatusSample&)>& match,
      std::chrono::milliseconds timeout = 15s) {
    return cg::test::wait_status(*status, match, timeout);
  }
  /// Runs the rogue for `seconds` (with an enclave, or "-": none) while this process reads
  /// every scale and status; returns its report.
  std::map<std::string, int> rogue(double seconds, const std::string& enclave) {
    std::atomic<bool> done{false};
    std::thread watch([&] {
      while (!done) {
        t::Float64Sample f;
        while (scaling->take_latest(f) > 0)
          max_scale_seen = std::max(max_scale_seen, f.data);
        cg::SafetyStatusSample s;
        if (status->take_latest(s) > 0) {
          ++statuses_seen;
          max_status_scale = std::max(max_status_scale, s.speed_scaling);
          if (!(s.min_distance_m < 0.1))
            ++statuses_without_the_person;
          if (s.mode != expected_mode)
            ++statuses_in_another_mode;
        }
        std::this_thread::sleep_for(1ms);
      }
    });
    const auto r = cg::test::run_command({ROGUE_PARTICIPANT, std::to_string(domain),
                                          std::to_string(seconds), dds_xml().string(), enclave,
                                          "/human/points:" + cell.sensors.at(0).name});
    done = true;
    watch.join();
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return rogue_matches(r.out);
  }
  /// A person 5 cm from the UR5e's base link (as in test_serve): a protective stop.
  /// serve (with or without security) fed as the simulated cell, a person 5 cm from the UR5e's
  /// base link (as in test_serve): the robot held in a protective stop; that status.
  std::optional<cg::SafetyStatusSample> hold_for_a_person_at_the_base(bool secure) {
    start(secure);
    if (::testing::Test::HasFatalFailure())
      return std::nullopt;
    feeder->send_joints = true;
    feeder->send_points = true;
    std::vector<Eigen::Vector3d> person;
    for (double z = 0.85; z < 1.1; z += 0.02)
      person.emplace_back(0.0, 0.13, z);
    feeder->set_person(person);
    return wait_status([](const auto& s) { return s.mode == cg::Mode::kProtectiveStop; });
  }

  int domain = kDomain;
  cg::CellConfig cell;
  fs::path log;
  std::unique_ptr<t::Participant> participant;
  std::unique_ptr<t::Reader<cg::SafetyStatusSample>> status;
  std::unique_ptr<t::Reader<t::Float64Sample>> scaling;
  std::unique_ptr<t::Writer<t::BoolSample>> reset;
  std::unique_ptr<cg::test::Feeder> feeder;
  std::unique_ptr<cg::test::ChildProcess> service;
  double max_scale_seen = -1.0, max_status_scale = -1.0;
  int statuses_seen = 0, statuses_without_the_person = 0, statuses_in_another_mode = 0;
  cg::Mode expected_mode = cg::Mode::kProtectiveStop;
};

}  // namespace

// A person at the base: the monitor holds the robot (scale 0). A participant without a
// certificate publishes scale 1.0 at 200 Hz, an empty cloud in the camera's frame and a reset:
// the robot's reader never sees more than the monitor's scale, the monitor keeps seeing the
// person, and none of the rogue's writers is matched by anyone. Then a latched fault: the
// rogue's reset does not clear it, the simulated cell's does.
TEST_F(RogueAgainstServe, ARogueWithoutACertificateReachesNeitherTheRobotNorTheMonitor) {
  const auto held = hold_for_a_person_at_the_base(true);
  ASSERT_TRUE(held);
  EXPECT_EQ(held->security, "dds_security role monitor");
  const auto matched = rogue(3.0, "-");
  EXPECT_GT(statuses_seen, 20);
  EXPECT_EQ(max_scale_seen, 0.0);
  EXPECT_EQ(max_status_scale, 0.0);
  EXPECT_EQ(statuses_without_the_person, 0);
  EXPECT_EQ(statuses_in_another_mode, 0);
  for (const auto& [topic, n] : matched)
    EXPECT_EQ(n, 0) << topic;
  EXPECT_EQ(matched.size(), 3u);

  // A latched fault: the joint states stop, then come back.
  feeder->send_joints = false;
  ASSERT_TRUE(wait_status([](const auto& s) { return s.mode == cg::Mode::kFaultStop; }));
  feeder->send_joints = true;
  feeder->set_person({});
  ASSERT_TRUE(wait_status([](const auto& s) {
    return s.fault_reason ==
           "fault latched: send a reset (cobot-guard reset) once inputs are valid";
  }));
  expected_mode = cg::Mode::kFaultStop;
  statuses_seen = 0;
  max_scale_seen = max_status_scale = -1.0;
  (void)rogue(2.0, "-");
  EXPECT_GT(statuses_seen, 10);
  EXPECT_EQ(statuses_in_another_mode, 0) << "the rogue's reset cleared the latched fault";
  EXPECT_EQ(max_scale_seen, 0.0);
  // The simulated cell may reset: the same path works for a participant that is allowed.
  ASSERT_TRUE(reset->write(t::BoolSample{true}));
  ASSERT_TRUE(wait_status([](const auto& s) { return s.mode == cg::Mode::kNormal; }));
}

// An attacker who made a keystore of their own for the same cell (`security init`, CAs of
// their own, a "monitor" identity): not authenticated, so not matched either.
TEST_F(RogueAgainstServe, AnAttackersOwnKeystoreIsNotAuthenticated) {
  ASSERT_TRUE(hold_for_a_person_at_the_base(true));
  const auto matched = rogue(3.0, t::enclave_of(rogue_keystore(), "monitor").string());
  EXPECT_EQ(max_scale_seen, 0.0);
  EXPECT_EQ(statuses_without_the_person, 0);
  for (const auto& [topic, n] : matched)
    EXPECT_EQ(n, 0) << topic;
  EXPECT_EQ(matched.size(), 3u);
}

// The control: the same rogue against serve without security reaches the robot's reader and
// the monitor (so the secured tests above can fail).
TEST_F(RogueAgainstServe, WithoutSecurityTheSameRogueReachesBoth) {
  const auto held = hold_for_a_person_at_the_base(false);
  ASSERT_TRUE(held);
  EXPECT_EQ(held->security, "off");
  EXPECT_NE(held->warnings.find("DDS Security off"), std::string::npos) << held->warnings;
  const auto matched = rogue(3.0, "-");
  EXPECT_EQ(max_scale_seen, 1.0) << "the rogue's scale reached the robot's reader";
  EXPECT_GT(statuses_without_the_person, 0) << "the rogue's empty clouds reached the monitor";
  EXPECT_GT(matched.at("/safety/speed_scaling"), 0);
  EXPECT_GT(matched.at("/human/points"), 0);
}

// Certificates are public: an attacker who copies the monitor's certificate and permissions
// but not its key (here: another role's key in their place) is not authenticated.
TEST_F(RogueAgainstServe, AStolenCertificateWithoutItsKeyIsNotAuthenticated) {
  ASSERT_TRUE(hold_for_a_person_at_the_base(true));
  const fs::path e = enclave_copy("stolen_certificate", "simulated_cell");
  fs::copy_file(t::enclave_of(good_keystore(), "observer") / "key.pem", e / "key.pem",
                fs::copy_options::overwrite_existing);
  // The simulated cell's permissions do not grant the scale: the rogue writes the reset and
  // the cloud only; its own check refuses the key, so it runs with the plugins' checks alone.
  const auto matched = rogue(3.0, "plugins-only:" + e.string());
  EXPECT_EQ(statuses_without_the_person, 0);
  EXPECT_EQ(statuses_in_another_mode, 0);
  for (const auto& [topic, n] : matched)
    EXPECT_EQ(n, 0) << topic;
  EXPECT_EQ(matched.size(), 2u);
}

namespace {

/// Every UDP packet of one DDS domain on the loopback interface while it runs (AF_PACKET; root
/// or CAP_NET_RAW), and how many of them hold each marker. The domain's packets are those with
/// a port in its RTPS range, 7400 + 250 d to 7400 + 250 (d + 1) (the other tests of a ctest
/// run talk on other domains, some without security).
class LoopbackCapture {
 public:
  LoopbackCapture(std::vector<std::string> markers, int domain)
      : markers_(std::move(markers)), hits_(markers_.size(), 0), port_min_(7400 + 250 * domain) {
    fd_ = ::socket(AF_PACKET, SOCK_RAW, htons(ETH_P_ALL));
    if (fd_ < 0)
      return;
    sockaddr_ll where{};
    where.sll_family = AF_PACKET;
    where.sll_protocol = htons(ETH_P_ALL);
    where.sll_ifindex = static_cast<int>(if_nametoindex("lo"));
    if (::bind(fd_, reinterpret_cast<sockaddr*>(&where), sizeof where) != 0) {
      ::close(fd_);
      fd_ = -1;
      return;
    }
    int size = 16 << 20;
    (void)::setsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &size, sizeof size);
    thread_ = std::thread([this] { loop(); });
  }
  ~LoopbackCapture() { stop(); }
  [[nodiscard]] bool open() const { return fd_ >= 0; }
  void stop() {
    quit_ = true;
    if (thread_.joinable())
      thread_.join();
    if (fd_ >= 0)
      ::close(fd_);
    fd_ = -1;
  }
  [[nodiscard]] long packets() const { return packets_; }
  [[nodiscard]] long hits(std::size_t marker) const { return hits_.at(marker); }

 private:
  void loop() {
    std::vector<char> buf(1 << 17);
    while (!quit_) {
      pollfd p{fd_, POLLIN, 0};
      if (::poll(&p, 1, 50) <= 0)
        continue;
      const ssize_t n = ::recv(fd_, buf.data(), buf.size(), 0);
      if (n <= 0)
        continue;
      // Loopback frames: a 14-byte Ethernet header, then IPv4 with UDP.
      constexpr ssize_t kEth = 14;
      if (n < kEth + 28 || (static_cast<unsigned char>(buf[kEth]) >> 4) != 4 || buf[kEth + 9] != 17)
        continue;
      const ssize_t udp = kEth + 4 * (static_cast<unsigned char>(buf[kEth]) & 0x0f);
      const auto port = [&](ssize_t at) {
        return (static_cast<unsigned char>(buf[at]) << 8) | static_cast<unsigned char>(buf[at + 1]);
      };
      const auto ours = [this](int port_number) {
        return port_number >= port_min_ && port_number < port_min_ + 250;
      };
      if (udp + 8 > n || !(ours(port(udp)) || ours(port(udp + 2))))
        continue;
      ++packets_;
      for (std::size_t m = 0; m < markers_.size(); ++m) {
        if (std::search(buf.begin(), buf.begin() + n, markers_[m].begin(), markers_[m].end()) !=
            buf.begin() + n)
          ++hits_[m];
      }
    }
  }
  std::vector<std::string> markers_;
  std::vector<long> hits_;
  long packets_ = 0;
  int port_min_;
  int fd_ = -1;
  std::atomic<bool> quit_{false};
  std::thread thread_;
};

struct WireResult {
  long packets = 0, joint_states = 0, clouds = 0;
  std::vector<long> hits;
};

/// `feed --walk` (the simulated cell: joint states and the camera's clouds) in another process
/// for 3 s, this process subscribed as the monitor, every loopback packet captured.
WireResult capture_feed(bool secure, const std::vector<std::string>& markers) {
  WireResult r;
  const int domain = secure ? kDomain : kPlainDomain;
  LoopbackCapture capture(markers, domain);
  if (!capture.open())
    return r;
  t::Participant p(domain, dds_xml(),
                   secure ? t::enclave_of(good_keystore(), "monitor") : fs::path{});
  t::Reader<cg::JointStateSample> joints(p, cg::topics::kJointStates.name,
                                         cg::topics::kJointStates.reader_qos());
  t::Reader<cg::PointCloudSample> clouds(p, "/human/points", cg::topics::kHumanPoints.reader_qos());
  std::vector<std::string> argv = {cg::test::binary_path().string(),
                                   "feed",
                                   "--config",
                                   test_cell().string(),
                                   "--domain",
                                   std::to_string(domain),
                                   "--walk",
                                   "--duration",
                                   "3"};
  if (secure) {
    argv.push_back("--keystore");
    argv.push_back(good_keystore().string());
  }
  cg::test::ChildProcess feed(argv, temp("feed.log").string());
  const auto end = std::chrono::steady_clock::now() + 8s;
  while (feed.running() && std::chrono::steady_clock::now() < end) {
    cg::JointStateSample j;
    cg::PointCloudSample c;
    r.joint_states += joints.take_latest(j);
    r.clouds += clouds.take_latest(c);
    std::this_thread::sleep_for(2ms);
  }
  capture.stop();
  r.packets = capture.packets();
  for (std::size_t m = 0; m < markers.size(); ++m)
    r.hits.push_back(capture.hits(m));
  return r;
}

}  // namespace

// On the wire: the joint names of the joint states, the camera's frame in its clouds and the
// type names of discovery are not in any loopback packet with security on (data encrypted,
// discovery encrypted), while the monitor's participant receives both; without security the
// same capture finds each of them (so the capture can fail). Topic names are not looked for:
// the handshake carries each participant's permissions document, which lists its topics, in
// plaintext (DDS Security 1.1, 9.3.2.5.1, c.perm).
TEST(SecureDds, OnTheWireNoPayloadOrTypeNameIsPlaintext) {
  const std::vector<std::string> markers = {"shoulder_pan_joint", "overhead",
                                            "sensor_msgs::msg::dds_::JointState_"};
  if (!LoopbackCapture({}, kDomain).open())
    GTEST_SKIP() << "capturing loopback packets needs root or CAP_NET_RAW (AF_PACKET)";
  const WireResult secure = capture_feed(true, markers);
  EXPECT_GT(secure.joint_states, 20);
  EXPECT_GT(secure.clouds, 5);
  EXPECT_GT(secure.packets, 100);
  for (std::size_t m = 0; m < markers.size(); ++m)
    EXPECT_EQ(secure.hits.at(m), 0) << markers[m] << " in plaintext on the wire";
  const WireResult plain = capture_feed(false, markers);
  EXPECT_GT(plain.joint_states, 20);
  for (std::size_t m = 0; m < markers.size(); ++m)
    EXPECT_GT(plain.hits.at(m), 0) << markers[m] << " not seen without security";
}

namespace {

/// The timeline of `run SCENARIO` on the scenario domain, without its first column (the
/// scenario's name), and the run's JSON summary.
std::pair<std::string, nlohmann::json> run_timeline(const std::string& scenario) {
  const fs::path csv = temp(scenario + ".timeline.csv");
  const auto r = cg::test::run_command({cg::test::binary_path().string(), "run",
                                        cg::test::source_path("scenarios/" + scenario).string(),
                                        "--json", "--timeline", csv.string(), "--domain",
                                        std::to_string(kScenarioDomain)});
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
  std::istringstream in(read(csv));
  std::string line, rows;
  while (std::getline(in, line))
    rows += line.substr(line.find(',') + 1) + "\n";
  return {rows, r.out.empty() ? nlohmann::json() : nlohmann::json::parse(r.out)};
}

}  // namespace

// The bundled secure cell (its keystore made on first use, in the runtime folder) runs the demo
// with the same outcome as the default cell without security: in lockstep every row of the
// timeline is the same, bit for bit, and so are the summary's figures.
TEST(SecureScenario, TheDemoWithSecurityHasTheTimelineOfTheDemoWithout) {
  const fs::path runtime = temp("runtime");
  fs::remove_all(runtime);  // made on first use: by this run
  fs::create_directories(runtime);
  ASSERT_EQ(::setenv("XDG_RUNTIME_DIR", runtime.c_str(), 1), 0);
  const auto [plain_rows, plain] = run_timeline("demo.yaml");
  const auto [secure_rows, secure] = run_timeline("secure_demo.yaml");
  EXPECT_TRUE(fs::exists(runtime / "cobot-guard/keystores/secure" /
                         ("domain-" + std::to_string(kScenarioDomain)) /
                         "enclaves/cobot_guard/monitor/cert.pem"))
      << "the secure cell's keystore was not made in the runtime folder";
  ASSERT_GT(plain_rows.size(), 1000u);
  if (secure_rows != plain_rows) {  // the first row that differs, not the whole timeline
    std::istringstream a(plain_rows), b(secure_rows);
    std::string la, lb;
    int row = 0;
    while (std::getline(a, la) && std::getline(b, lb) && la == lb)
      ++row;
    ADD_FAILURE() << "timelines differ at row " << row << ":\n  plain  " << la << "\n  secure "
                  << lb;
  }
  ASSERT_TRUE(secure.is_object() && plain.is_object());
  EXPECT_TRUE(secure["passed"].get<bool>());
  for (const char* k : {"passed", "min_true_separation_m", "min_speed_scaling",
                        "mean_speed_scaling", "time_stopped_s", "task_time_s", "contacts"})
    EXPECT_EQ(secure[k], plain[k]) << k;
  // The keys are the owner's alone.
  const auto perms = fs::status(runtime / "cobot-guard/keystores/secure" /
                                ("domain-" + std::to_string(kScenarioDomain)) /
                                "enclaves/cobot_guard/monitor/key.pem")
                         .permissions();
  EXPECT_EQ(perms & (fs::perms::group_all | fs::perms::others_all), fs::perms::none);
}

namespace {

cg::test::CommandResult serve_briefly(const std::vector<std::string>& extra) {
  std::vector<std::string> argv = {"/usr/bin/timeout",
                                   "10",
                                   cg::test::binary_path().string(),
                                   "serve",
                                   "--domain",
                                   std::to_string(kDomain),
                                   "--no-audit-log"};
  argv.insert(argv.end(), extra.begin(), extra.end());
  return cg::test::run_command(argv);
}

}  // namespace

// The bundled secure cell makes its keystore on first use under ${RUNTIME_DIR}: a folder there
// that another user made, or that others may write, is refused before anything is made or
// read (review: an attacker who made /tmp/cobot-guard-UID first swapped in a governance of
// their own and let participants without a certificate in).
TEST(SecureRuntime, AKeystoreFolderAnotherUserCouldChangeIsRefused) {
  const fs::path runtime = temp("runtime_taken");
  fs::remove_all(runtime);
  fs::create_directories(runtime / "cobot-guard");
  fs::permissions(runtime / "cobot-guard", fs::perms::all);  // 0777
  ASSERT_EQ(::setenv("XDG_RUNTIME_DIR", runtime.c_str(), 1), 0);
  const std::string cell = cg::test::source_path("config/cells/secure.yaml").string();
  auto r = serve_briefly({"--config", cell});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find((runtime / "cobot-guard").string() + ": writable by group or others"),
            std::string::npos)
      << r.err;
  EXPECT_FALSE(fs::exists(runtime / "cobot-guard/keystores")) << "made inside a folder not ours";
  if (::getuid() == 0) {  // another owner, with the right mode
    fs::permissions(runtime / "cobot-guard", fs::perms::owner_all, fs::perm_options::replace);
    ASSERT_EQ(::chown((runtime / "cobot-guard").c_str(), 4242, 4242), 0);
    r = serve_briefly({"--config", cell});
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_NE(r.err.find("owned by user 4242"), std::string::npos) << r.err;
  }
}

// A keystore made for another cell: serve exits 2 naming the certificate (its subject names
// the other cell); and one of a cell of the same name with fewer cameras, which the monitor's
// permissions do not grant all of: exit 2 naming the permissions, not 1 with a DDS error
// (review).
TEST(SecureRuntime, AKeystoreOfAnotherCellStopsServeNamingTheFile) {
  const fs::path other =
      keystore("other_cell", cg::test::source_path("config/cells/tracking.yaml"), kDomain);
  auto r = serve_briefly({"--config", test_cell().string(), "--keystore", other.string()});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find((t::enclave_of(other, "monitor") / "cert.pem").string() + ": its subject"),
            std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("is not of this cell 'single_camera'"), std::string::npos) << r.err;
  // The two-camera default cell under the test cell's name, run with the test cell's keystore
  // (one camera): the second camera's topic is not granted.
  const fs::path two = cg::test::edited_cell("default.yaml", "two_cameras_as_single",
                                             {{"name: default", "name: single_camera"}});
  r = serve_briefly({"--config", two.string(), "--keystore", good_keystore().string()});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find((t::enclave_of(good_keystore(), "monitor") / "permissions.p7s").string()),
            std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("/cameras/opposite/points"), std::string::npos) << r.err;
}

// A keystore for a plant (security init without --simulation) has no simulated cell, the role
// that may publish every input: feed, which runs as it, is refused naming the enclave.
TEST(SecureRuntime, APlantKeystoreHasNoRoleThatMayPublishEveryInput) {
  const fs::path plant = keystore("plant", test_cell(), kDomain, false);
  EXPECT_TRUE(fs::exists(t::enclave_of(plant, "monitor")));
  EXPECT_TRUE(fs::exists(t::enclave_of(plant, "commissioning")));
  EXPECT_FALSE(fs::exists(t::enclave_of(plant, "simulated_cell")));
  const auto r = cg::test::run_command({cg::test::binary_path().string(), "feed", "--config",
                                        test_cell().string(), "--domain", std::to_string(kDomain),
                                        "--keystore", plant.string(), "--duration", "0.1"});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find(t::enclave_of(plant, "simulated_cell").string() + ": no such enclave"),
            std::string::npos)
      << r.err;
}

// A folder above the keystore that another user owns could have the keystore moved out of it
// and another put in its place between the check and the plugins' reading (second review).
TEST(SecureRuntime, AFolderAboveTheKeystoreOfAnotherUserIsRefused) {
  if (::getuid() != 0)
    GTEST_SKIP() << "giving a folder to another user needs root";
  const fs::path parent = temp("foreign_parent");
  fs::remove_all(parent);
  fs::create_directories(parent);
  fs::copy(good_keystore(), parent / "ks", fs::copy_options::recursive);
  ASSERT_EQ(::chown(parent.c_str(), 4242, 4242), 0);
  const std::string m = check_message(t::enclave_of(parent / "ks", "monitor"));
  EXPECT_NE(m.find(parent.string() + ": a folder above the keystore owned by user 4242"),
            std::string::npos)
      << m;
}

// The keystore's CA keys beside the monitor: serve warns (in its log and every status) when
// it can read them, whether the keystore is the cell's or --keystore's (second review).
TEST(SecureRuntime, ServeWarnsWhenTheCaKeysAreBesideIt) {
  // The secure cell makes its own keystore (create_if_missing): --keystore replaces it, and
  // the warning holds for that one (it was skipped for such a cell: third review).
  const auto r = cg::test::run_command(
      {"/usr/bin/timeout", "3", cg::test::binary_path().string(), "serve", "--config",
       cg::test::source_path("config/cells/secure.yaml").string(), "--domain",
       std::to_string(kDomain), "--no-audit-log", "--keystore", good_keystore().string()});
  EXPECT_NE(r.err.find("the keystore's CA key " +
                       (good_keystore() / "private/identity_ca.key.pem").string()),
            std::string::npos)
      << r.err;
}

// teach-background runs as commissioning: a keystore without the monitor's enclave (as on a
// commissioning machine) still lets it start and wait for the camera (exit 1 when no frame
// comes, not 2 for a missing enclave).
TEST(SecureRuntime, TeachBackgroundNeedsNotTheMonitorsKey) {
  const fs::path ks = temp("keystores/without_monitor");
  fs::remove_all(ks);
  fs::copy(good_keystore(), ks, fs::copy_options::recursive);
  fs::remove_all(t::enclave_of(ks, "monitor"));
  const auto r = cg::test::run_command(
      {cg::test::binary_path().string(), "teach-background", "--config",
       cg::test::source_path("config/cells/single_camera.yaml").string(), "--domain",
       std::to_string(kDomain), "--keystore", ks.string(), "--sensor", "overhead", "--output",
       temp("taught.pcd").string(), "--timeout", "1"});
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_EQ(r.err.find("no such enclave"), std::string::npos) << r.err;
}

// The monitor a secured run forks ends with the run, even when the run is killed (review:
// an orphan kept publishing as the monitor on the domain).
TEST(SecureRuntime, AForkedMonitorEndsWithItsKilledRun) {
  const fs::path runtime = temp("runtime_fork");
  fs::remove_all(runtime);
  fs::create_directories(runtime);
  ASSERT_EQ(::setenv("XDG_RUNTIME_DIR", runtime.c_str(), 1), 0);
  cg::test::ChildProcess run({cg::test::binary_path().string(), "run",
                              cg::test::source_path("scenarios/secure_demo.yaml").string(),
                              "--realtime", "--domain", std::to_string(kScenarioDomain)},
                             temp("fork_run.log").string());
  // Its child: the forked monitor.
  int child = -1;
  ASSERT_TRUE(cg::test::wait_for(
      [&] {
        std::ifstream children("/proc/" + std::to_string(run.pid()) + "/task/" +
                               std::to_string(run.pid()) + "/children");
        return static_cast<bool>(children >> child);
      },
      20s))
      << read(temp("fork_run.log"));
  const auto alive = [](int pid) {
    std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
    std::string pid_text, name, state;
    return stat >> pid_text >> name >> state && state != "Z";
  };
  ASSERT_TRUE(alive(child));
  run.kill_hard();
  EXPECT_TRUE(cg::test::wait_for([&] { return !alive(child); }, 5s))
      << "the forked monitor " << child << " outlived its run";
}

// A folder above the keystore that others may write and that is not sticky, reached directly
// or through a link: refused either way (third review: stat() of a linked folder judged the
// link's target and skipped the folders above it).
TEST(SecureRuntime, AnOpenFolderAboveTheKeystoreIsRefusedAlsoThroughALink) {
  const fs::path top = temp("open_parent");
  fs::remove_all(top);
  fs::create_directories(top / "team");
  fs::permissions(top / "team", fs::perms::all);  // 0777, not sticky
  fs::copy(good_keystore(), top / "team/ks", fs::copy_options::recursive);
  std::string m = check_message(t::enclave_of(top / "team/ks", "monitor"));
  EXPECT_NE(m.find((top / "team").string() + ": a folder above the keystore that others may write"),
            std::string::npos)
      << m;
  fs::create_directories(top / "safe");
  fs::create_directory_symlink(top / "team", top / "safe/link");
  m = check_message(t::enclave_of(top / "safe/link/ks", "monitor"));
  EXPECT_NE(m.find((top / "team").string() + ": a folder above the keystore that others may write"),
            std::string::npos)
      << m;
}
