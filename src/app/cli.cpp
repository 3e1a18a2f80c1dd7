#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <cmath>
#include <csignal>
#include <sstream>

#include "app/bundled.hpp"
#include "app/cli.hpp"

namespace cobot_guard::app {

namespace cg = cobot_guard;

namespace {
std::atomic<bool> g_stop{false};
extern "C" void on_signal(int) {
  g_stop.store(true);
}
}  // namespace

std::atomic<bool>& stop_flag() noexcept {
  return g_stop;
}

void install_signal_handlers() {
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

void add_dds_options(CLI::App* cmd, DdsOptions& o, bool cell_required) {
  auto* cfg = cmd->add_option("--config", o.cell_file, "Cell YAML (gives the robot and domain)")
                  ->check(CLI::ExistingFile);
  if (cell_required)
    cfg->required();
  cmd->add_option("--domain", o.domain, "DDS domain id (default: the cell's, else 0)")
      ->check(CLI::Range(0, 232));
  cmd->add_option("--dds-config", o.dds_config,
                  "Cyclone DDS XML (default: the cell's dds.config, else the bundled "
                  "config/cyclonedds.xml)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--keystore", o.keystore,
                  "DDS Security keystore (security init), instead of the cell's "
                  "security.keystore")
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--role", o.role,
                  "DDS Security role to run as (an enclave of the keystore), instead of the "
                  "command's own");
}

std::filesystem::path enclave_for(const DdsSetup& s, const DdsOptions& o, const char* role) {
  if (s.keystore.empty()) {
    if (!o.role.empty())
      throw CLI::ValidationError("--role",
                                 "needs DDS Security (a keystore: the cell's or --keystore)");
    return {};
  }
  return s.keystore / "enclaves" / "cobot_guard" / (o.role.empty() ? std::string(role) : o.role);
}

std::filesystem::path default_dds_config() {
  return bundled_file("config/cyclonedds.xml");
}

DdsSetup resolve_dds(const DdsOptions& o, const cg::CellConfig* cell) {
  DdsSetup s;
  s.domain = o.domain ? *o.domain : (cell != nullptr ? cell->dds_domain : 0);
  if (!o.dds_config.empty()) {
    s.xml = o.dds_config;
  } else if (cell != nullptr && !cell->dds_config.empty()) {
    s.xml = cell->dds_config;
  } else {
    s.xml = default_dds_config();
    if (s.xml.empty()) {
      spdlog::warn(
          "no Cyclone DDS XML given and the bundled config/cyclonedds.xml was not found "
          "(COBOT_GUARD_DATA_DIR: the folder holding config/ and scenarios/): Cyclone's "
          "defaults apply (multicast discovery on every interface)");
    }
  }
  if (!o.keystore.empty())
    s.keystore = o.keystore;
  else if (cell != nullptr)
    s.keystore = cell_keystore(*cell, s.domain);
  return s;
}

std::vector<double> parse_list(const std::string& text, const char* what) {
  std::vector<double> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    std::size_t used = 0;
    double v = 0.0;
    try {
      v = std::stod(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    while (used < item.size() && std::isspace(static_cast<unsigned char>(item[used])))
      ++used;
    if (item.empty() || used != item.size() || !std::isfinite(v)) {
      throw CLI::ValidationError(what, "'" + item + "' is not a finite number");
    }
    out.push_back(v);
  }
  return out;
}

}  // namespace cobot_guard::app
