#pragma once
/// The command line's subcommands (src/app): one file each, sharing the exit codes, the stop
/// flag and the DDS options declared here.

#include <atomic>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "config/config.hpp"

namespace CLI {
class App;
}

namespace cobot_guard::app {

/// Exit codes: 0 success, 1 runtime failure (DDS, timeout), 2 bad configuration or usage.
inline constexpr int kExitRuntime = 1;
inline constexpr int kExitConfig = 2;

/// What --version prints and the audit log's start line names.
inline constexpr const char* kProgramVersion = "cobot-guard 0.1.0";

/// Set by SIGINT or SIGTERM once install_signal_handlers() ran.
std::atomic<bool>& stop_flag() noexcept;
void install_signal_handlers();

/// Options shared by every subcommand that touches DDS.
struct DdsOptions {
  std::optional<int> domain;
  std::string dds_config;
  std::string cell_file;
  std::string keystore;  ///< --keystore: instead of the cell's security.keystore
  std::string role;      ///< --role: instead of the command's own role
};

struct DdsSetup {
  int domain = 0;
  std::filesystem::path xml;
  std::filesystem::path keystore;  ///< empty: DDS Security off
};

/// --config, --domain, --dds-config on a DDS subcommand.
void add_dds_options(CLI::App* cmd, DdsOptions& o, bool cell_required);

/// The bundled config/cyclonedds.xml (app/bundled.hpp), or empty: Cyclone's defaults.
std::filesystem::path default_dds_config();

/// The domain and Cyclone XML: the options', else the cell's, else 0 and the bundled file; the
/// keystore: --keystore, else the cell's (cell_keystore).
DdsSetup resolve_dds(const DdsOptions& o, const CellConfig* cell);

/// The enclave of the role a command runs as (--role, else `role`); empty when security is off.
std::filesystem::path enclave_for(const DdsSetup& s, const DdsOptions& o, const char* role);

/// The keystore the cell's programs use on DDS `domain` (empty: security off). With
/// `security.create_if_missing` it is KEYSTORE/domain-N, made here (security init) when it
/// does not exist yet; throws ConfigError when that fails.
std::filesystem::path cell_keystore(const CellConfig& cell, int domain);

/// "1,2.5,3" as numbers; throws CLI::ValidationError naming `what` on anything else.
std::vector<double> parse_list(const std::string& text, const char* what);

/// What echo prints: every sample, or only the named top-level keys of each.
struct EchoOptions {
  long count = 0;
  double timeout_s = 0.0;
  std::vector<std::string> fields;
};

/// `check-config FILE`: a robot or cell YAML resolved, as JSON.
int cmd_check_config(const std::string& file);
/// `model ROBOT --q ... [--qd ...] [--qdd ...]`: kinematics and dynamics as JSON.
int cmd_model(const std::string& file, const std::string& q_text, const std::string& qd_text,
              const std::string& qdd_text);
/// `echo [TOPIC]`: one JSON object per sample.
int cmd_echo(const std::string& topic, const EchoOptions& e, const DdsOptions& o);
/// `serve --config CELL [--sim-time] [--audit-log FILE | --no-audit-log]`: the monitor until
/// SIGINT or SIGTERM. An audit log (the cell's or --audit-log) is required unless
/// --no-audit-log says otherwise (a warning).
int cmd_serve(const DdsOptions& o, bool sim_time, const std::string& audit_log, bool no_audit_log);

/// `security init DIR --config CELL [--domain N] [--days N]`: a DDS Security keystore for the
/// cell's roles. The governance and permissions name `domain`, else the cell's.
/// `simulation`: also the role simulated_cell (run, replay, feed), which may publish every input.
int cmd_security_init(const std::string& dir, const std::string& cell_file,
                      std::optional<int> domain, int days, bool simulation);

/// What `log` prints.
struct LogFilter {
  std::vector<std::string> kinds;  ///< empty: every kind
  std::string since, until;        ///< UTC ISO 8601 prefixes; empty: open
  bool json = false;
};
/// `log FILE...`: an audit log, filtered. Exit 1 when a line is not a complete event.
int cmd_log(const std::vector<std::string>& files, const LogFilter& filter);
/// `feed --config CELL`: a built-in joint-state feed, with `--walk` a walking person.
/// `no_joints`: the clouds only (a camera's host).
int cmd_feed(const DdsOptions& o, double duration_s, double rate_hz, bool walk, bool no_joints);
/// `reset`: asks the monitor to clear a latched fault (/safety/reset).
int cmd_reset(const DdsOptions& o, double timeout_s);

}  // namespace cobot_guard::app
