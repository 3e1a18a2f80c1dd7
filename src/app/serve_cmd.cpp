// `serve`: the monitor.

#include <spdlog/spdlog.h>

#include "app/cli.hpp"
#include "service/service.hpp"

namespace cobot_guard::app {

namespace cg = cobot_guard;

int cmd_serve(const DdsOptions& o, bool sim_time) {
  const cg::CellConfig cell = cg::load_cell(o.cell_file);
  const DdsSetup dds = resolve_dds(o, &cell);
  cg::ServiceOptions options;
  options.domain = dds.domain;
  options.dds_config = dds.xml;
  options.sim_time = sim_time;
  spdlog::info("serve: cell '{}', robot '{}' ({} joints), DDS domain {}, config {}, {}", cell.name,
               cell.robot.name, cell.robot.dof(), dds.domain,
               dds.xml.empty() ? std::string("(Cyclone defaults)") : dds.xml.string(),
               sim_time ? "simulated time from /clock" : "CLOCK_MONOTONIC");
  for (const std::string& w : cell.warnings)
    spdlog::warn("serve: {}", w);
  cg::Service service(cell, options);
  install_signal_handlers();
  service.run(stop_flag());
  spdlog::info("serve: stopped after {} cycles, {} joint states, {} clouds",
               service.counters().cycles.load(), service.counters().joint_states.load(),
               service.counters().clouds.load());
  return 0;
}

}  // namespace cobot_guard::app
