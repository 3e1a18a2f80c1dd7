# Point clouds to distance: decoding, filtering, voxel grid, OctoMap, and the two distance
# channels (FCL and the project's own). FCL and OctoMap are private: their headers stay in the
# .cpp files.
add_library(cobot_guard_perception background.cpp cloud_layout.cpp cloud_decode.cpp geometry.cpp
            human_map.cpp human_speed.cpp unseen_space.cpp)
add_library(cobot_guard::perception ALIAS cobot_guard_perception)
target_link_libraries(cobot_guard_perception
  PUBLIC cobot_guard::core Eigen3::Eigen
  PRIVATE fcl ${OCTOMAP_LIBRARIES} cobot_guard_warnings)
target_include_directories(cobot_guard_perception SYSTEM PRIVATE ${OCTOMAP_INCLUDE_DIRS})
