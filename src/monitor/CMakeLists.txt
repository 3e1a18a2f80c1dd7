# The monitor law (docs/architecture.md): a constant MonitorModel built from the cell, a
# MonitorData workspace, noexcept steps. No DDS, no threads, no clock of its own.
add_library(cobot_guard_monitor monitor.cpp)
add_library(cobot_guard::monitor ALIAS cobot_guard_monitor)
target_link_libraries(cobot_guard_monitor
  PUBLIC cobot_guard::config cobot_guard::perception cobot_guard::safety cobot_guard::model
         cobot_guard::guiding
  PRIVATE cobot_guard_warnings)
