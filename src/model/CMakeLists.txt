add_library(cobot_guard_model robot_model.cpp dynamics.cpp identification.cpp calibration.cpp inverse_kinematics.cpp
            joint_history.cpp)
add_library(cobot_guard::model ALIAS cobot_guard_model)
target_link_libraries(cobot_guard_model PUBLIC cobot_guard::core Eigen3::Eigen
                      PRIVATE cobot_guard_warnings)
