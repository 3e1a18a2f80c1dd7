# The scenario runner: the simulated cell (runner.cpp) and its link to the monitor, over real
# DDS (dds_link.cpp: the real service, lockstep answers) or direct (direct_link.cpp: the
# monitor law in this process).
add_library(cobot_guard_runner runner.cpp dds_link.cpp direct_link.cpp)
add_library(cobot_guard::runner ALIAS cobot_guard_runner)
target_link_libraries(cobot_guard_runner
  PUBLIC cobot_guard::config
  PRIVATE cobot_guard::service cobot_guard::monitor cobot_guard::sim cobot_guard::transport
          cobot_guard::model cobot_guard::safety
          cobot_guard_warnings)
