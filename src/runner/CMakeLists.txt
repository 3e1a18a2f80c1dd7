# The scenario runner: the real service and the simulated cell over real DDS, one process.
add_library(cobot_guard_runner runner.cpp)
add_library(cobot_guard::runner ALIAS cobot_guard_runner)
target_link_libraries(cobot_guard_runner
  PUBLIC cobot_guard::config
  PRIVATE cobot_guard::service cobot_guard::sim cobot_guard::transport cobot_guard::model
          cobot_guard::safety
          cobot_guard_warnings)
