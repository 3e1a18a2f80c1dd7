add_library(cobot_guard_guiding admittance.cpp wrench.cpp impedance.cpp hand_guiding.cpp)
add_library(cobot_guard::guiding ALIAS cobot_guard_guiding)
target_link_libraries(cobot_guard_guiding PUBLIC cobot_guard::model PRIVATE cobot_guard_warnings)
