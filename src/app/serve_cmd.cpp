// `serve`: the monitor.

#include <spdlog/spdlog.h>

#include <unistd.h>

#include <string_view>

#include "app/cli.hpp"
#include "service/audit_log.hpp"
#include "service/service.hpp"
#include "transport/security.hpp"
#include "transport/transport.hpp"

namespace cobot_guard::app {

namespace cg = cobot_guard;

int cmd_serve(const DdsOptions& o, bool sim_time, const std::string& audit_log, bool no_audit_log) {
  cg::CellConfig cell = cg::load_cell(o.cell_file);
  if (no_audit_log && !audit_log.empty()) {
    spdlog::error("serve: --audit-log and --no-audit-log contradict each other");
    return kExitConfig;
  }
  if (!no_audit_log && audit_log.empty() && cell.audit.path.empty()) {
    spdlog::error(
        "serve: no audit log: name one (the cell's audit.path, or --audit-log FILE), or run "
        "without the safety record and the restart interlock it gives with --no-audit-log");
    return kExitConfig;
  }
  if (no_audit_log)
    cell.warnings.push_back(
        "serve --no-audit-log: no safety record, and a monitor restarted after a crash or a "
        "kill lets the robot go without a reset");
  const DdsSetup dds = resolve_dds(o, &cell);
  cg::ServiceOptions options;
  options.domain = dds.domain;
  options.dds_config = dds.xml;
  options.sim_time = sim_time;
  options.audit = cell.audit;
  if (!audit_log.empty())
    options.audit.path = audit_log;
  if (no_audit_log)
    options.audit.path.clear();
  options.program = kProgramVersion;
  options.enclave = enclave_for(dds, o, "monitor");
  if (options.enclave.empty())
    cell.warnings.push_back(cg::security_off_warning(dds.domain));
  // The CA keys beside the monitor: every identity and permissions could be made here (each
  // role's key belongs on its own machine, the CA keys on none of the cell's).
  if (!options.enclave.empty() && (!o.keystore.empty() || !cell.security.create_if_missing)) {
    for (const char* key : {"private/identity_ca.key.pem", "private/permissions_ca.key.pem"}) {
      if (::access((dds.keystore / key).c_str(), R_OK) == 0) {
        std::string w = "DDS Security: the keystore's CA key ";
        w += (dds.keystore / key).string();
        w += " is readable on the monitor's machine: whoever runs here can make any identity "
             "and permissions (keep private/ off the cell's machines)";
        cell.warnings.push_back(std::move(w));
      }
    }
  }
  spdlog::info("serve: cell '{}', robot '{}' ({} joints), DDS domain {}, config {}, {}", cell.name,
               cell.robot.name, cell.robot.dof(), dds.domain,
               dds.xml.empty() ? std::string("(Cyclone defaults)") : dds.xml.string(),
               sim_time ? "simulated time from /clock" : "CLOCK_MONOTONIC");
  if (!options.enclave.empty())
    spdlog::info("serve: DDS Security, enclave {}", options.enclave.string());
  for (const std::string& w : cell.warnings)
    spdlog::warn("serve: {}", w);
  if (!options.audit.path.empty())
    spdlog::info("serve: audit log {} (rotated at {} bytes, {} kept)", options.audit.path.string(),
                 options.audit.max_bytes, options.audit.keep);
  std::unique_ptr<cg::Service> service;
  try {
    if (!options.enclave.empty())
      cg::transport::check_enclave_cell(options.enclave, cell.name);
    service = std::make_unique<cg::Service>(cell, options);
  } catch (const cg::AuditError& e) {
    spdlog::error("serve: {} (the monitor does not start without its safety record)", e.what());
    return kExitConfig;
  } catch (const cg::transport::SecurityError& e) {
    spdlog::error("serve: {} (the monitor does not start with security it cannot run)", e.what());
    return kExitConfig;
  } catch (const cg::transport::DdsError& e) {
    // Only a topic the permissions refuse (the transport says "DDS Security: the permissions
    // of role ..." for that return code alone).
    if (options.enclave.empty() ||
        std::string_view(e.what()).find("DDS Security: the permissions") == std::string_view::npos)
      throw;
    // A topic the permissions do not grant: a keystore made for another cell (its sensors).
    spdlog::error("serve: {}: {} (a keystore made for another cell? security init --config {})",
                  (options.enclave / "permissions.p7s").string(), e.what(), o.cell_file);
    return kExitConfig;
  }
  install_signal_handlers();
  service->run(stop_flag());
  spdlog::info("serve: stopped after {} cycles, {} joint states, {} clouds",
               service->counters().cycles.load(), service->counters().joint_states.load(),
               service->counters().clouds.load());
  return 0;
}

}  // namespace cobot_guard::app
