add_library(cobot_guard_safety input_health.cpp ssm.cpp modes.cpp pfl.cpp)
add_library(cobot_guard::safety ALIAS cobot_guard_safety)
target_link_libraries(cobot_guard_safety PUBLIC cobot_guard::model PRIVATE cobot_guard_warnings)
