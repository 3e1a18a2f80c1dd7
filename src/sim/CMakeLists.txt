# The simulated cell: people, depth sensor, robot plant and ground truth (the cell-simulator
# issue). Pure C++ and Eigen; the scenario runner and DDS wiring build on it.
add_library(cobot_guard_sim body.cpp raycast.cpp ground_truth.cpp plant.cpp velocity_plant.cpp)
add_library(cobot_guard::sim ALIAS cobot_guard_sim)
target_link_libraries(cobot_guard_sim PUBLIC cobot_guard::core Eigen3::Eigen
                      PRIVATE cobot_guard_warnings)
