#include "transport/security.hpp"

#include <openssl/bio.h>
#include <openssl/err.h>
#include <openssl/pem.h>
#include <openssl/pkcs7.h>
#include <openssl/x509.h>
#include <openssl/x509_vfy.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstring>
#include <ctime>
#include <memory>
#include <set>
#include <vector>

namespace cobot_guard::transport {

namespace fs = std::filesystem;

namespace {

template <class T, void (*Free)(T*)>
struct Deleter {
  void operator()(T* p) const noexcept { Free(p); }
};
using Bio = std::unique_ptr<BIO, Deleter<BIO, BIO_free_all>>;
using Cert = std::unique_ptr<X509, Deleter<X509, X509_free>>;
using Key = std::unique_ptr<EVP_PKEY, Deleter<EVP_PKEY, EVP_PKEY_free>>;
using Store = std::unique_ptr<X509_STORE, Deleter<X509_STORE, X509_STORE_free>>;
using StoreCtx = std::unique_ptr<X509_STORE_CTX, Deleter<X509_STORE_CTX, X509_STORE_CTX_free>>;
using Pkcs7 = std::unique_ptr<PKCS7, Deleter<PKCS7, PKCS7_free>>;

[[noreturn]] void fail(const fs::path& file, const std::string& problem) {
  ERR_clear_error();
  throw SecurityError("DDS Security: " + file.string() + ": " + problem);
}

/// OpenSSL's last error, as text.
std::string ssl_error() {
  const unsigned long e = ERR_peek_last_error();
  if (e == 0)
    return "no detail";
  char buf[256];
  ERR_error_string_n(e, buf, sizeof buf);
  return buf;
}

/// A file or folder of the keystore must be what it says and no one else's to change: not a
/// symbolic link, owned by this user or root, not writable by group or others (review: a
/// runtime folder in /tmp another user made let them swap in a governance of their own).
void check_owned(const fs::path& path) {
  struct stat st {};
  if (::lstat(path.c_str(), &st) != 0)
    fail(path, std::string("missing (") + std::strerror(errno) + ")");
  if (S_ISLNK(st.st_mode))
    fail(path, "a symbolic link: the keystore's files and folders must be its own");
  if (st.st_uid != ::getuid() && st.st_uid != 0)
    fail(path, "owned by user " + std::to_string(st.st_uid) + ", not by this user (" +
                   std::to_string(::getuid()) + ") or root");
  if ((st.st_mode & (S_IWGRP | S_IWOTH)) != 0)
    fail(path, "writable by group or others (chmod go-w): anyone could replace it");
}

Bio open_file(const fs::path& file) {
  std::error_code ec;
  if (!fs::exists(file, ec))
    fail(file, "missing");
  check_owned(file);
  if (!fs::is_regular_file(file, ec))
    fail(file, "not a regular file");
  Bio b(BIO_new_file(file.c_str(), "r"));
  if (!b)
    fail(file, "cannot be read (" + std::string(std::strerror(errno)) + ")");
  return b;
}

Cert read_cert(const fs::path& file) {
  Bio b = open_file(file);
  Cert c(PEM_read_bio_X509(b.get(), nullptr, nullptr, nullptr));
  if (!c)
    fail(file, "not a PEM certificate (" + ssl_error() + ")");
  return c;
}

std::string time_text(const ASN1_TIME* t) {
  Bio b(BIO_new(BIO_s_mem()));
  ASN1_TIME_print(b.get(), t);
  char* data = nullptr;
  const long n = BIO_get_mem_data(b.get(), &data);
  return std::string(data, static_cast<std::size_t>(n));
}

void check_dates(const fs::path& file, const X509* c, std::time_t now) {
  if (X509_cmp_time(X509_get0_notAfter(c), &now) < 0)
    fail(file, "the certificate expired on " + time_text(X509_get0_notAfter(c)));
  if (X509_cmp_time(X509_get0_notBefore(c), &now) > 0)
    fail(file, "the certificate is not valid before " + time_text(X509_get0_notBefore(c)));
}

Store store_of(const X509* ca, std::time_t now) {
  Store s(X509_STORE_new());
  if (!s || X509_STORE_add_cert(s.get(), const_cast<X509*>(ca)) != 1)
    throw SecurityError("DDS Security: cannot make a certificate store: " + ssl_error());
  X509_VERIFY_PARAM_set_time(X509_STORE_get0_param(s.get()), now);
  return s;
}

/// The subject as a set of "KEY=value" (the permissions' subject_name in any order).
std::set<std::string> name_parts(const std::string& text) {
  std::set<std::string> parts;
  std::size_t start = 0;
  while (start <= text.size()) {
    std::size_t end = text.find(',', start);
    if (end == std::string::npos)
      end = text.size();
    std::string p = text.substr(start, end - start);
    const auto trim = [](std::string& s) {
      while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back())))
        s.pop_back();
      std::size_t i = 0;
      while (i < s.size() && std::isspace(static_cast<unsigned char>(s[i])))
        ++i;
      s.erase(0, i);
    };
    const std::size_t eq = p.find('=');
    if (eq != std::string::npos) {
      std::string k = p.substr(0, eq), v = p.substr(eq + 1);
      trim(k);
      trim(v);
      parts.insert(k + "=" + v);
    }
    start = end + 1;
  }
  return parts;
}

std::set<std::string> name_parts(const X509_NAME* name) {
  std::set<std::string> parts;
  for (int i = 0; i < X509_NAME_entry_count(name); ++i) {
    const X509_NAME_ENTRY* e = X509_NAME_get_entry(name, i);
    const int nid = OBJ_obj2nid(X509_NAME_ENTRY_get_object(e));
    const char* key = OBJ_nid2sn(nid);
    unsigned char* utf8 = nullptr;
    const int n = ASN1_STRING_to_UTF8(&utf8, X509_NAME_ENTRY_get_data(e));
    if (n >= 0 && key != nullptr)
      parts.insert(std::string(key) + "=" + std::string(reinterpret_cast<char*>(utf8), n));
    OPENSSL_free(utf8);
  }
  return parts;
}

std::string joined(const std::set<std::string>& parts) {
  std::string s;
  for (const std::string& p : parts)
    s += (s.empty() ? "" : ",") + p;
  return s;
}

/// The signed document's text, when its S/MIME signature verifies against `ca` alone.
std::string verified_document(const fs::path& file, const X509* ca, std::time_t now,
                              const fs::path& ca_file) {
  Bio b = open_file(file);
  BIO* content_raw = nullptr;
  Pkcs7 p7(SMIME_read_PKCS7(b.get(), &content_raw));
  Bio content(content_raw);
  if (!p7)
    fail(file, "not an S/MIME signed document (" + ssl_error() + ")");
  Store store = store_of(ca, now);
  Bio out(BIO_new(BIO_s_mem()));
  if (PKCS7_verify(p7.get(), nullptr, store.get(), content.get(), out.get(), PKCS7_TEXT) != 1) {
    const unsigned long e = ERR_peek_last_error();
    const int reason = ERR_GET_REASON(e);
    if (reason == PKCS7_R_DIGEST_FAILURE || reason == PKCS7_R_SIGNATURE_FAILURE)
      fail(file, "its signature does not match its text (tampered with after signing)");
    fail(file, "not signed by the permissions CA " + ca_file.string() + " (" + ssl_error() + ")");
  }
  char* data = nullptr;
  const long n = BIO_get_mem_data(out.get(), &data);
  return std::string(data, static_cast<std::size_t>(n));
}

/// The text between <tag> and </tag> from `from`; npos-safe (empty when absent).
std::string element(const std::string& xml, const std::string& tag, std::size_t from,
                    std::size_t until) {
  const std::string open = "<" + tag + ">", close = "</" + tag + ">";
  const std::size_t a = xml.find(open, from);
  if (a == std::string::npos || a >= until)
    return {};
  const std::size_t b = xml.find(close, a);
  if (b == std::string::npos || b > until)
    return {};
  return xml.substr(a + open.size(), b - a - open.size());
}

/// "2026-12-25T13:00:00" (optionally with a zone suffix Z) as UTC seconds; -1 when it is not.
std::time_t parse_utc(const std::string& text) {
  std::tm tm{};
  const char* end = strptime(text.c_str(), "%Y-%m-%dT%H:%M:%S", &tm);
  if (end == nullptr || (*end != '\0' && std::string(end) != "Z"))
    return -1;
  return timegm(&tm);
}

/// Whether the <id> elements between `from` and `until` name `domain`.
bool names_domain(const std::string& xml, int domain, std::size_t from, std::size_t until) {
  const std::string id = "<id>" + std::to_string(domain) + "</id>";
  const std::size_t at = xml.find(id, from);
  return at != std::string::npos && at < until;
}

void check_grant(const fs::path& file, const std::string& xml, const std::set<std::string>& subject,
                 int domain, std::time_t now) {
  std::size_t at = 0;
  std::vector<std::string> others;
  while ((at = xml.find("<grant", at)) != std::string::npos) {
    const std::size_t end = xml.find("</grant>", at);
    const std::size_t until = end == std::string::npos ? xml.size() : end;
    const std::set<std::string> granted = name_parts(element(xml, "subject_name", at, until));
    if (granted == subject) {
      const std::time_t from = parse_utc(element(xml, "not_before", at, until));
      const std::time_t to = parse_utc(element(xml, "not_after", at, until));
      if (from < 0 || to < 0)
        fail(file, "the grant's validity (not_before, not_after) is not UTC YYYY-MM-DDTHH:MM:SS");
      if (now < from)
        fail(file, "the grant is not valid before " + element(xml, "not_before", at, until));
      if (now > to)
        fail(file, "the grant expired on " + element(xml, "not_after", at, until));
      if (!names_domain(xml, domain, at, until))
        fail(file, "the grant allows nothing on DDS domain " + std::to_string(domain));
      return;
    }
    others.push_back(joined(granted));
    at = until;
  }
  std::string listed;
  for (const std::string& o : others)
    listed += (listed.empty() ? "" : "; ") + o;
  fail(file, "grants nothing to the certificate's subject " + joined(subject) +
                 (listed.empty() ? std::string(" (no grant)") : " (it grants " + listed + ")"));
}

}  // namespace

EnclaveFiles enclave_files(const fs::path& enclave) {
  return {
      enclave / "identity_ca.cert.pem",    enclave / "cert.pem",       enclave / "key.pem",
      enclave / "permissions_ca.cert.pem", enclave / "governance.p7s", enclave / "permissions.p7s"};
}

fs::path enclave_of(const fs::path& keystore, const std::string& role) {
  return keystore / "enclaves" / "cobot_guard" / role;
}

fs::path real_enclave(const fs::path& enclave) {
  std::error_code ec;
  const fs::path real = fs::canonical(enclave, ec);
  if (ec || !fs::is_directory(real, ec))
    fail(enclave, "no such enclave (made by `cobot-guard security init` for this cell?)");
  return real;
}

void check_enclave(const fs::path& given, const std::string& role, int domain,
                   std::chrono::system_clock::time_point now_point) {
  const std::time_t now = std::chrono::system_clock::to_time_t(now_point);
  std::error_code ec;
  if (!fs::is_directory(given, ec))
    fail(given, "no such enclave (the keystore has no role '" + role +
                    "': made by `cobot-guard security init` for this cell?)");
  // The folders as the kernel finds them (review: a linked folder, or '..' after a link, had
  // other folders checked than those read).
  const fs::path enclave = real_enclave(given);  // a folder, or it throws
  // The enclave and the folders above it, up to the keystore (KEYSTORE/enclaves/cobot_guard/ROLE),
  // this user's; every folder above, up to /, this user's or root's and, if others may write
  // it, sticky (/tmp): none that another user could rename the keystore out of (review).
  {
    fs::path folder = enclave;
    for (int up = 0; up < 4 && folder.has_relative_path(); ++up, folder = folder.parent_path())
      check_owned(folder);
    check_folders_from(folder);
  }
  const EnclaveFiles f = enclave_files(enclave);
  const Cert id_ca = read_cert(f.identity_ca);
  check_dates(f.identity_ca, id_ca.get(), now);
  const Cert perm_ca = read_cert(f.permissions_ca);
  check_dates(f.permissions_ca, perm_ca.get(), now);
  if (X509_cmp(id_ca.get(), perm_ca.get()) == 0)
    fail(f.permissions_ca,
         "the same certificate as the identity CA: with one CA for both, any participant can "
         "sign its own permissions (CVE-2023-24011); make two (`cobot-guard security init`)");
  const Cert cert = read_cert(f.certificate);
  check_dates(f.certificate, cert.get(), now);
  {
    Store store = store_of(id_ca.get(), now);
    StoreCtx ctx(X509_STORE_CTX_new());
    if (!ctx || X509_STORE_CTX_init(ctx.get(), store.get(), cert.get(), nullptr) != 1)
      throw SecurityError("DDS Security: cannot verify certificates: " + ssl_error());
    if (X509_verify_cert(ctx.get()) != 1) {
      fail(f.certificate,
           std::string("not issued by the identity CA ") + f.identity_ca.string() + " (" +
               X509_verify_cert_error_string(X509_STORE_CTX_get_error(ctx.get())) + ")");
    }
  }
  {  // one CA for both, even as two certificates of one key: the identity verifies as a signer
    Store store = store_of(perm_ca.get(), now);
    StoreCtx ctx(X509_STORE_CTX_new());
    if (ctx && X509_STORE_CTX_init(ctx.get(), store.get(), cert.get(), nullptr) == 1 &&
        X509_verify_cert(ctx.get()) == 1)
      fail(f.permissions_ca,
           "the identity certificate verifies against the permissions CA: one CA for both, so "
           "any participant could sign its own permissions (CVE-2023-24011)");
    ERR_clear_error();
  }
  const std::set<std::string> subject = name_parts(X509_get_subject_name(cert.get()));
  if (subject.count("CN=" + role) == 0)
    fail(f.certificate, "its subject " + joined(subject) + " is not the role '" + role + "'");
  {
    struct stat st {};
    if (::stat(f.private_key.c_str(), &st) == 0 && (st.st_mode & 077) != 0)
      fail(f.private_key,
           "readable by others than its owner (chmod 600): a key others can read is anyone's");
    Bio b = open_file(f.private_key);
    Key key(PEM_read_bio_PrivateKey(b.get(), nullptr, nullptr, nullptr));
    if (!key)
      fail(f.private_key, "not a PEM private key without a passphrase (" + ssl_error() + ")");
    if (X509_check_private_key(cert.get(), key.get()) != 1)
      fail(f.private_key, "not the key of the certificate " + f.certificate.string());
  }
  const std::string governance =
      verified_document(f.governance, perm_ca.get(), now, f.permissions_ca);
  if (governance.find("<domain_access_rules>") == std::string::npos)
    fail(f.governance, "not a governance document (no domain_access_rules)");
  if (!names_domain(governance, domain, 0, governance.size()))
    fail(f.governance, "governs no rule for DDS domain " + std::to_string(domain) +
                           " (a keystore made for another domain: security init --domain)");
  // Exactly the governance `security init` writes (review: a governance matched by strings
  // was fooled by case, entities and repeated elements, which Cyclone's parser reads
  // otherwise); S/MIME text mode may have turned its line ends into CRLF.
  std::string canonical;
  for (std::size_t i = 0; i < governance.size(); ++i) {
    if (!(governance[i] == '\r' && i + 1 < governance.size() && governance[i + 1] == '\n'))
      canonical += governance[i];
  }
  if (canonical != cell_governance(domain))
    fail(f.governance,
         "not the governance `cobot-guard security init` writes for DDS domain " +
             std::to_string(domain) +
             " (any other is refused: one that lets unauthenticated participants in, turns "
             "access control off or leaves a topic unprotected would open the monitor)");

  const std::string permissions =
      verified_document(f.permissions, perm_ca.get(), now, f.permissions_ca);
  check_grant(f.permissions, permissions, subject, domain, now);
}

void check_enclave_cell(const fs::path& enclave, const std::string& cell) {
  const fs::path file = enclave_files(enclave).certificate;
  const Cert cert = read_cert(file);
  const std::set<std::string> subject = name_parts(X509_get_subject_name(cert.get()));
  if (subject.count("OU=cell " + cell) == 0)
    fail(file, "its subject " + joined(subject) + " is not of this cell '" + cell +
                   "' (a keystore made for another cell: security init --config THIS_CELL)");
}

std::string cell_governance(int domain) {
  std::string g = R"(<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      <domains><id>)";
  g += std::to_string(domain);
  g += R"(</id></domains>
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>ENCRYPT_WITH_ORIGIN_AUTHENTICATION</discovery_protection_kind>
      <liveliness_protection_kind>ENCRYPT_WITH_ORIGIN_AUTHENTICATION</liveliness_protection_kind>
      <rtps_protection_kind>NONE</rtps_protection_kind>
      <topic_access_rules>
        <topic_rule>
          <topic_expression>*</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>true</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>ENCRYPT_WITH_ORIGIN_AUTHENTICATION</metadata_protection_kind>
          <data_protection_kind>ENCRYPT</data_protection_kind>
        </topic_rule>
      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
)";
  return g;
}

void check_folders_from(const fs::path& start) {
  for (fs::path folder = fs::absolute(start).lexically_normal();; folder = folder.parent_path()) {
    struct stat st {};
    if (::stat(folder.c_str(), &st) != 0)
      fail(folder, std::string("cannot be read (") + std::strerror(errno) + ")");
    if (st.st_uid != ::getuid() && st.st_uid != 0)
      fail(folder, "a folder above the keystore owned by user " + std::to_string(st.st_uid) +
                       ": they could move the keystore away and put another in its place");
    if ((st.st_mode & (S_IWGRP | S_IWOTH)) != 0 && (st.st_mode & S_ISVTX) == 0)
      fail(folder,
           "a folder above the keystore that others may write and that is not sticky: "
           "they could move the keystore away and put another in its place");
    if (!folder.has_relative_path())
      return;
  }
}

fs::path security_plugin_dir() {
#ifdef COBOT_GUARD_DDS_SECURITY_DIR
  return COBOT_GUARD_DDS_SECURITY_DIR;
#else
  return {};
#endif
}

}  // namespace cobot_guard::transport
