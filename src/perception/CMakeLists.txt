# Point-cloud handling. The PCL/OctoMap/FCL stages of the perception pipeline join this target
# (privately) when they land; the layout check below needs none of them.
add_library(cobot_guard_perception cloud_layout.cpp)
add_library(cobot_guard::perception ALIAS cobot_guard_perception)
target_link_libraries(cobot_guard_perception PUBLIC cobot_guard::core PRIVATE cobot_guard_warnings)
