#pragma once
/// DDS Security of a participant (docs/security.md): the enclave of its role, in SROS2's
/// keystore layout, and the check made before Cyclone's plugins see it, so that a missing,
/// expired or mismatched file stops a program with a message that names the file and the
/// problem (the plugins refuse the same files, but say why only in Cyclone's log).

#include <chrono>
#include <filesystem>
#include <stdexcept>
#include <string>

namespace cobot_guard::transport {

/// An enclave (or the keystore around it) that DDS Security refuses; the message names the
/// file and the problem.
class SecurityError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The files of one enclave (KEYSTORE/enclaves/cobot_guard/ROLE/).
struct EnclaveFiles {
  std::filesystem::path identity_ca, certificate, private_key, permissions_ca, governance,
      permissions;
};
[[nodiscard]] EnclaveFiles enclave_files(const std::filesystem::path& enclave);

/// The enclave's folder with every link and '..' resolved, as check_enclave checks it and the
/// plugins are to read it; throws SecurityError when there is none.
[[nodiscard]] std::filesystem::path real_enclave(const std::filesystem::path& enclave);

/// KEYSTORE/enclaves/cobot_guard/ROLE
[[nodiscard]] std::filesystem::path enclave_of(const std::filesystem::path& keystore,
                                               const std::string& role);

/// Checks an enclave as Cyclone's plugins will: every file there and readable, the private key
/// the owner's alone and the certificate's, the certificate valid at `now` and issued by the
/// identity CA, its common name `role`, the governance and permissions S/MIME-signed by the
/// permissions CA (not tampered with), the permissions granted to the certificate's subject
/// and valid at `now`, both for DDS `domain`. Throws SecurityError naming the first problem
/// found.
void check_enclave(const std::filesystem::path& enclave, const std::string& role, int domain,
                   std::chrono::system_clock::time_point now);

/// The enclave's certificate names the cell (`security init` puts OU=cell NAME in every
/// subject): throws SecurityError when it names another, so that a keystore of another cell is
/// refused with that reason.
void check_enclave_cell(const std::filesystem::path& enclave, const std::string& cell);

/// `start` and every folder above it, up to /, owned by this user or root and, if group or
/// others may write it, sticky (as /tmp): throws SecurityError naming the first that is not.
void check_folders_from(const std::filesystem::path& start);

/// The governance of a cell's domain, as `security init` writes and signs it and as
/// check_enclave requires it (docs/security.md, "Governance"): only authenticated
/// participants, join, read and write access control on every topic, discovery, liveliness and
/// every submessage encrypted with origin authentication (a reader cannot forge a writer's
/// samples with the key it shares), every topic's data encrypted.
[[nodiscard]] std::string cell_governance(int domain);

/// The folder of Cyclone's security plugins found when this program was built; empty when it
/// was built without them (then every secured participant is refused).
[[nodiscard]] std::filesystem::path security_plugin_dir();

}  // namespace cobot_guard::transport
