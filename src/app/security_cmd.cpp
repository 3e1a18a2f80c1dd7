// `security init DIR --config CELL`: a DDS Security keystore for a cell (issue 16), made with
// Debian's openssl command line. Two certificate authorities: the identity CA signs each role's
// certificate, the permissions CA signs the governance and every permissions document (one CA
// for both lets a participant forge its own permissions: the CVE-2023-24011 class). The layout
// follows SROS2's keystore (docs/security.md).

#include <fcntl.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <ctime>
#include <fstream>
#include <iostream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

#include "app/cli.hpp"
#include "config/config_error.hpp"
#include "transport/security.hpp"
#include "transport/topics.hpp"
#include "transport/transport.hpp"

extern char** environ;

namespace cobot_guard::app {

namespace {

namespace fs = std::filesystem;
namespace cg = cobot_guard;

/// A role: who it is, what it may publish and subscribe (DDS topic names, "rt/...").
struct Role {
  std::string name;  ///< the enclave's last part and the certificate's CN
  std::vector<std::string> publish, subscribe;
};

std::string dds(std::string_view ros) {
  return cg::transport::wire_topic_name(ros);
}

/// The roles of a cell (docs/security.md, "Roles").
std::vector<Role> roles_of(const cg::CellConfig& cell, bool simulation) {
  namespace t = cg::topics;
  std::vector<std::string> inputs = {dds(t::kJointStates.name), dds(t::kReset.name),
                                     dds(t::kWrench.name), dds(t::kGuidingEnable.name),
                                     dds(t::kClock.name)};
  for (const cg::SensorConfig& s : cell.sensors)
    inputs.push_back(dds(s.topic));
  const std::vector<std::string> outputs = {dds(t::kSpeedScaling.name), dds(t::kStatus.name),
                                            dds(t::kGuidingCommand.name)};
  const std::vector<std::string> watch = {dds(t::kSpeedScaling.name), dds(t::kStatus.name)};
  std::vector<Role> roles;
  roles.push_back({"monitor", outputs, inputs});
  roles.push_back({"robot_driver", {dds(t::kJointStates.name)}, outputs});
  for (const cg::SensorConfig& s : cell.sensors)
    roles.push_back({"camera_" + s.name, {dds(s.topic)}, {}});
  roles.push_back({"ft_sensor", {dds(t::kWrench.name)}, {}});
  roles.push_back({"enabling_device", {dds(t::kGuidingEnable.name)}, watch});
  roles.push_back({"operator", {dds(t::kReset.name)}, watch});
  roles.push_back({"observer", {}, watch});
  // teach-background: reads the cameras, publishes nothing (not the monitor's key on the
  // commissioning machine: review).
  std::vector<std::string> cameras;
  for (const cg::SensorConfig& s : cell.sensors)
    cameras.push_back(dds(s.topic));
  roles.push_back({"commissioning", {}, cameras});
  if (!simulation)
    return roles;
  // The simulated cell of `run`/`replay`/`feed` (every simulated part, and its clock): it may
  // publish every input, so only a keystore made for simulation has it (security init
  // --simulation, or one made on first use).
  std::vector<std::string> sim_publish = {dds(t::kJointStates.name), dds(t::kWrench.name),
                                          dds(t::kGuidingEnable.name), dds(t::kReset.name),
                                          dds(t::kClock.name)};
  for (const cg::SensorConfig& s : cell.sensors)
    sim_publish.push_back(dds(s.topic));
  roles.push_back({"simulated_cell", sim_publish, outputs});
  return roles;
}

std::string subject(const std::string& cell, const std::string& role) {
  return "CN=" + role + ",O=cobot-guard,OU=cell " + cell;
}

/// Runs openssl with `args`; false (its stderr passed through) when it fails.
bool openssl(const std::vector<std::string>& args) {
  std::vector<std::string> argv = {"openssl"};
  argv.insert(argv.end(), args.begin(), args.end());
  std::vector<char*> c;
  for (std::string& a : argv)
    c.push_back(a.data());
  c.push_back(nullptr);
  // Its chatter goes to a file, printed only when it fails.
  char errors[] = "/tmp/cobot-guard-openssl-XXXXXX";
  const int err_fd = ::mkstemp(errors);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
  if (err_fd >= 0)
    posix_spawn_file_actions_adddup2(&actions, err_fd, 2);
  pid_t pid = -1;
  const int rc = posix_spawnp(&pid, "openssl", &actions, nullptr, c.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  int status = 0;
  if (rc == 0)
    waitpid(pid, &status, 0);
  const bool ok = rc == 0 && WIFEXITED(status) && WEXITSTATUS(status) == 0;
  if (err_fd >= 0) {
    if (!ok) {
      std::ifstream text(errors);
      if (text.peek() != std::ifstream::traits_type::eof())
        std::cerr << text.rdbuf();  // an empty one would set cerr's failbit
    }
    ::close(err_fd);
    ::unlink(errors);
  }
  if (rc != 0)
    std::cerr << "security: cannot run openssl (apt-get install openssl): " << std::strerror(rc)
              << "\n";
  else if (!ok)
    std::cerr << "security: openssl " << args.front() << " failed\n";
  return ok;
}

void write_file(const fs::path& file, const std::string& text, mode_t mode) {
  {
    std::ofstream out(file, std::ios::binary | std::ios::trunc);
    out << text;
    if (!out)
      throw std::runtime_error("cannot write " + file.string());
  }
  fs::permissions(file, static_cast<fs::perms>(mode), fs::perm_options::replace);
}

std::string utc(std::chrono::system_clock::time_point t) {
  const std::time_t s = std::chrono::system_clock::to_time_t(t);
  std::tm tm{};
  gmtime_r(&s, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%S", &tm);
  return buf;
}

std::string permissions(const std::string& cell, int domain, const Role& role,
                        std::chrono::system_clock::time_point from,
                        std::chrono::system_clock::time_point until) {
  std::ostringstream p;
  p << R"(<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_permissions.xsd">
  <permissions>
    <grant name=")"
    << role.name << R"(">
      <subject_name>)"
    << subject(cell, role.name) << R"(</subject_name>
      <validity><not_before>)"
    << utc(from) << "</not_before><not_after>" << utc(until) << R"(</not_after></validity>
)";
  if (!role.publish.empty() || !role.subscribe.empty()) {
    p << "      <allow_rule>\n        <domains><id>" << domain << "</id></domains>\n";
    const auto list = [&](const char* what, const std::vector<std::string>& topics) {
      if (topics.empty())
        return;
      p << "        <" << what << "><topics>\n";
      for (const std::string& t : topics)
        p << "          <topic>" << t << "</topic>\n";
      p << "        </topics></" << what << ">\n";
    };
    list("publish", role.publish);
    list("subscribe", role.subscribe);
    p << "      </allow_rule>\n";
  }
  p << R"(      <default>DENY</default>
    </grant>
  </permissions>
</dds>
)";
  return p.str();
}

}  // namespace

namespace {

/// Writes a keystore for `cell` on DDS `domain` into `dir` (new or empty); false when openssl
/// failed (its message printed). Never leaves a keystore half made.
bool write_keystore(const fs::path& dir, const cg::CellConfig& cell, int domain, int days,
                    bool simulation) {
  // A keystore half made is removed again (the next run would refuse a folder not empty).
  struct Cleanup {
    fs::path dir;
    bool done = false;
    ~Cleanup() {
      if (!done) {
        std::error_code ignored;
        fs::remove_all(dir, ignored);
      }
    }
  } cleanup{dir};
  // The cell's name is in every certificate's subject (OU=cell NAME): no character that a
  // distinguished name gives a meaning to.
  if (cell.name.find_first_of(",=+<>#;\"\\/") != std::string::npos) {
    std::cerr << "security: the cell's name '" << cell.name
              << "' holds a character of a certificate's subject syntax (,=+<>#;\"\\/)\n";
    return false;
  }
  const fs::path pub = dir / "public", priv = dir / "private", enclaves = dir / "enclaves";
  for (const fs::path& d : {dir, pub, priv, enclaves})
    fs::create_directories(d);
  fs::permissions(dir, fs::perms::owner_all, fs::perm_options::replace);
  fs::permissions(priv, fs::perms::owner_all, fs::perm_options::replace);
  const std::string days_text = std::to_string(days);
  const auto now = std::chrono::system_clock::now();
  const auto until = now + std::chrono::hours(24) * days;
  // EC P-256 keys (Cyclone's PKI-DH accepts RSA 2048 and EC prime256v1).
  const std::vector<std::string> ec = {"-newkey", "ec", "-pkeyopt", "ec_paramgen_curve:prime256v1",
                                       "-nodes"};
  const auto make_ca = [&](const std::string& name, const std::string& cn) {
    std::vector<std::string> a = {"req", "-x509"};
    a.insert(a.end(), ec.begin(), ec.end());
    a.insert(a.end(), {"-keyout", (priv / (name + ".key.pem")).string(), "-out",
                       (pub / (name + ".cert.pem")).string(), "-days", days_text, "-subj",
                       "/CN=" + cn + "/O=cobot-guard/OU=cell " + cell.name});
    return openssl(a);
  };
  const mode_t old_mask = ::umask(077);  // every key is the owner's alone
  struct MaskGuard {
    mode_t old;
    ~MaskGuard() { ::umask(old); }
  } mask_guard{old_mask};
  if (!make_ca("identity_ca", "cobot-guard identity CA") ||
      !make_ca("permissions_ca", "cobot-guard permissions CA"))
    return false;
  const fs::path id_ca = pub / "identity_ca.cert.pem", id_key = priv / "identity_ca.key.pem";
  const fs::path perm_ca = pub / "permissions_ca.cert.pem",
                 perm_key = priv / "permissions_ca.key.pem";
  const auto sign = [&](const fs::path& in, const fs::path& out) {
    return openssl({"smime", "-sign", "-text", "-in", in.string(), "-out", out.string(), "-signer",
                    perm_ca.string(), "-inkey", perm_key.string()});
  };
  write_file(enclaves / "governance.xml", cg::transport::cell_governance(domain), 0644);
  if (!sign(enclaves / "governance.xml", enclaves / "governance.p7s"))
    return false;
  for (const Role& role : roles_of(cell, simulation)) {
    const fs::path e = enclaves / "cobot_guard" / role.name;
    fs::create_directories(e);
    fs::permissions(e, fs::perms::owner_all, fs::perm_options::replace);
    std::vector<std::string> req = {"req"};
    req.insert(req.end(), ec.begin(), ec.end());
    // The subject in the order the permissions' subject_name gives it.
    req.insert(req.end(), {"-keyout", (e / "key.pem").string(), "-out", (e / "req.csr").string(),
                           "-subj", "/CN=" + role.name + "/O=cobot-guard/OU=cell " + cell.name});
    if (!openssl(req) || !openssl({"x509", "-req", "-in", (e / "req.csr").string(), "-CA",
                                   id_ca.string(), "-CAkey", id_key.string(), "-CAcreateserial",
                                   "-out", (e / "cert.pem").string(), "-days", days_text}))
      return false;
    fs::remove(e / "req.csr");
    write_file(e / "permissions.xml", permissions(cell.name, domain, role, now, until), 0644);
    if (!sign(e / "permissions.xml", e / "permissions.p7s"))
      return false;
    fs::copy_file(id_ca, e / "identity_ca.cert.pem");
    fs::copy_file(perm_ca, e / "permissions_ca.cert.pem");
    fs::copy_file(enclaves / "governance.p7s", e / "governance.p7s");
  }
  fs::remove(pub / "identity_ca.cert.srl");
  cleanup.done = true;
  return true;
}

}  // namespace

int cmd_security_init(const std::string& dir_text, const std::string& cell_file,
                      std::optional<int> domain_option, int days, bool simulation) {
  const cg::CellConfig cell = cg::load_cell(cell_file);
  const fs::path dir(dir_text);
  if (fs::exists(dir) && !fs::is_empty(dir)) {
    std::cerr << "security: " << dir.string()
              << " exists and is not empty: a keystore is never overwritten (remove it first)\n";
    return kExitConfig;
  }
  const int domain = domain_option ? *domain_option : cell.dds_domain;
  if (!write_keystore(dir, cell, domain, days, simulation))
    return kExitRuntime;
  std::cout << "security: keystore for cell '" << cell.name << "' (DDS domain " << domain << ") in "
            << dir.string() << ": " << roles_of(cell, simulation).size()
            << " roles under enclaves/cobot_guard/, the CA keys in private/ (keep them off the "
               "cell's machines)\n"
            << "security: add to the cell:\n  security:\n    keystore: "
            << fs::absolute(dir).string() << "\n";
  return 0;
}

namespace {

/// A folder only this user can change: made 0700 when missing (its parent exists), else
/// refused when it is a symbolic link, not a folder, another user's, or writable by group or
/// others (review: another user who made /tmp/cobot-guard-UID first could swap the keystore).
void own_folder(const fs::path& dir) {
  if (::mkdir(dir.c_str(), 0700) != 0 && errno != EEXIST)
    throw ConfigError("security: cannot make the folder " + dir.string() + ": " +
                      std::strerror(errno));
  struct stat st {};
  std::string problem;
  if (::lstat(dir.c_str(), &st) != 0)
    problem = std::strerror(errno);
  else if (S_ISLNK(st.st_mode))
    problem = "a symbolic link";
  else if (!S_ISDIR(st.st_mode))
    problem = "not a folder";
  else if (st.st_uid != ::getuid())
    problem = "owned by user " + std::to_string(st.st_uid) + ", not by this user";
  else if ((st.st_mode & (S_IWGRP | S_IWOTH)) != 0)
    problem = "writable by group or others";
  if (!problem.empty())
    throw ConfigError("security: " + dir.string() + ": " + problem +
                      ": a keystore made on first use must be in folders of this user's alone");
}

}  // namespace

fs::path cell_keystore(const cg::CellConfig& cell, int domain) {
  if (cell.security.keystore.empty())
    return {};
  if (!cell.security.create_if_missing)
    return cell.security.keystore;  // checked when a participant is made (names the file)
  // One keystore per domain it is used on (a run picks a private domain), made once: built
  // beside and renamed into place, so that programs starting together agree on one. Every
  // folder from the runtime folder (or the keystore's own) down is this user's alone.
  const fs::path keystore = cell.security.keystore.lexically_normal();
  const fs::path runtime = cg::runtime_dir().lexically_normal();
  const auto [end, ignored] =
      std::mismatch(runtime.begin(), runtime.end(), keystore.begin(), keystore.end());
  fs::path folder;
  auto part = keystore.begin();
  if (end == runtime.end()) {  // under the runtime folder: from it down
    folder = runtime.parent_path();
    part = std::next(keystore.begin(), std::distance(runtime.begin(), runtime.end()) - 1);
  } else {  // elsewhere: the keystore's parent must exist, the keystore down is ours
    folder = keystore.parent_path();
    part = std::prev(keystore.end());
  }
  if (!fs::is_directory(folder))
    throw ConfigError("security: " + folder.string() + " does not exist (the keystore's parent)");
  cg::transport::check_folders_from(folder);
  for (; part != keystore.end(); ++part) {
    folder /= *part;
    own_folder(folder);
  }
  const fs::path dir = keystore / ("domain-" + std::to_string(domain));
  if (fs::exists(dir)) {
    own_folder(dir);
    // One made by an earlier version, with another governance, is made again (a keystore
    // made on first use is a demonstration's; the check would refuse the old one).
    std::ifstream in(dir / "enclaves" / "governance.xml");
    std::ostringstream text;
    text << in.rdbuf();
    if (!in || text.str() == cg::transport::cell_governance(domain))
      return dir;  // as it is (one unreadable is refused with its file named when used)
    // Kept aside, not deleted: a program running with it keeps its files.
    const fs::path aside = dir.string() + ".old-" + std::to_string(::getpid());
    std::cerr << "security: " << dir.string()
              << " was made with another governance (an earlier version): moved to "
              << aside.string() << " and made again\n";
    std::error_code moved;
    fs::rename(dir, aside, moved);  // another program may have moved it first
    if (fs::exists(dir) && moved)
      throw ConfigError("security: cannot move " + dir.string() + " aside: " + moved.message());
  }
  const fs::path building = dir.string() + ".building-" + std::to_string(::getpid());
  fs::remove_all(building);
  if (!write_keystore(building, cell, domain, 365, true))
    throw ConfigError("security: cannot make the keystore " + dir.string() +
                      " (security.create_if_missing; openssl's message above)");
  std::error_code ec;
  fs::rename(building, dir, ec);
  if (ec) {  // another program made it first
    fs::remove_all(building);
    if (!fs::exists(dir))
      throw ConfigError("security: cannot put the keystore in place at " + dir.string() + ": " +
                        ec.message());
  }
  own_folder(dir);
  return dir;
}

}  // namespace cobot_guard::app
