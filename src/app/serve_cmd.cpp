// `serve`: the monitor.

#include <spdlog/spdlog.h>

#include "app/cli.hpp"
#include "service/audit_log.hpp"
#include "service/service.hpp"

namespace cobot_guard::app {

namespace cg = cobot_guard;

int cmd_serve(const DdsOptions& o, bool sim_time, const std::string& audit_log) {
  const cg::CellConfig cell = cg::load_cell(o.cell_file);
  const DdsSetup dds = resolve_dds(o, &cell);
  cg::ServiceOptions options;
  options.domain = dds.domain;
  options.dds_config = dds.xml;
  options.sim_time = sim_time;
  options.audit = cell.audit;
  if (!audit_log.empty())
    options.audit.path = audit_log;
  options.program = kProgramVersion;
  spdlog::info("serve: cell '{}', robot '{}' ({} joints), DDS domain {}, config {}, {}", cell.name,
               cell.robot.name, cell.robot.dof(), dds.domain,
               dds.xml.empty() ? std::string("(Cyclone defaults)") : dds.xml.string(),
               sim_time ? "simulated time from /clock" : "CLOCK_MONOTONIC");
  for (const std::string& w : cell.warnings)
    spdlog::warn("serve: {}", w);
  if (options.audit.path.empty())
    spdlog::warn(
        "serve: no audit log (the cell's audit.path or --audit-log): mode changes, faults and "
        "resets are not recorded");
  else
    spdlog::info("serve: audit log {} (rotated at {} bytes, {} kept)", options.audit.path.string(),
                 options.audit.max_bytes, options.audit.keep);
  std::unique_ptr<cg::Service> service;
  try {
    service = std::make_unique<cg::Service>(cell, options);
  } catch (const cg::AuditError& e) {
    spdlog::error("serve: {} (the monitor does not start without its safety record)", e.what());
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
