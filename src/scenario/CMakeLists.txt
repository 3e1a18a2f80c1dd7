# Scenarios: the file format (scenario.cpp, typed fault and expectation kinds parsed once), the
# simulated cell stepped without DDS (simulated_cell.cpp), the expectations judged on a run
# (expectations.cpp), the player (runner.cpp) and its links to the monitor, over real DDS
# (dds_link.cpp: the real service, lockstep answers) or direct (direct_link.cpp: the monitor
# law in this process).
add_library(cobot_guard_scenario scenario.cpp simulated_cell.cpp expectations.cpp runner.cpp
            dds_link.cpp direct_link.cpp)
add_library(cobot_guard::scenario ALIAS cobot_guard_scenario)
target_link_libraries(cobot_guard_scenario
  PUBLIC cobot_guard::config
  PRIVATE cobot_guard::service cobot_guard::monitor cobot_guard::sim cobot_guard::transport
          cobot_guard::model cobot_guard::safety yaml-cpp
          cobot_guard_warnings)
