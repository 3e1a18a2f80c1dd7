find_package(GTest REQUIRED)
find_package(orocos_kdl REQUIRED)  # test-only oracle for forward kinematics

# Paths the tests read: the bundled configuration and the built command.
set(COBOT_GUARD_TEST_DEFS
  COBOT_GUARD_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  COBOT_GUARD_BINARY="$<TARGET_FILE:cobot-guard>")

add_library(cobot_guard_test_support STATIC support/test_support.cpp)
target_link_libraries(cobot_guard_test_support PUBLIC GTest::gtest cobot_guard::core
                      PRIVATE cobot_guard_warnings)
target_include_directories(cobot_guard_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(cobot_guard_test_support PRIVATE ${COBOT_GUARD_TEST_DEFS})
add_dependencies(cobot_guard_test_support cobot-guard)

# Replaces the global operator new/delete to count allocations (linked only where counted).
# GCC 12 warns about free() on memory from "new" although both ends are the replacements.
add_library(cobot_guard_allocation_counter OBJECT support/allocation_counter.cpp)
target_include_directories(cobot_guard_allocation_counter PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(cobot_guard_allocation_counter PRIVATE cobot_guard_warnings)
target_compile_options(cobot_guard_allocation_counter PRIVATE -Wno-mismatched-new-delete)

function(cobot_guard_test name)
  cmake_parse_arguments(T "" "TIMEOUT" "LIBS" ${ARGN})
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE cobot_guard_test_support GTest::gtest_main ${T_LIBS}
                        cobot_guard_warnings)
  add_test(NAME ${name} COMMAND ${name})
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 120)
  endif()
  set_tests_properties(${name} PROPERTIES TIMEOUT ${T_TIMEOUT})
endfunction()

cobot_guard_test(test_kinematics LIBS cobot_guard::config cobot_guard::model
                 ${orocos_kdl_LIBRARIES})
target_include_directories(test_kinematics SYSTEM PRIVATE ${orocos_kdl_INCLUDE_DIRS})
cobot_guard_test(test_dynamics LIBS cobot_guard::config cobot_guard::model
                 ${orocos_kdl_LIBRARIES})
target_include_directories(test_dynamics SYSTEM PRIVATE ${orocos_kdl_INCLUDE_DIRS})
cobot_guard_test(test_identification LIBS cobot_guard::config cobot_guard::model
                 nlohmann_json::nlohmann_json)
cobot_guard_test(test_calibration LIBS cobot_guard::config cobot_guard::model
                 nlohmann_json::nlohmann_json)
cobot_guard_test(test_inverse_kinematics LIBS cobot_guard::config cobot_guard::model)
target_link_libraries(test_inverse_kinematics PRIVATE cobot_guard_allocation_counter)
cobot_guard_test(test_config LIBS cobot_guard::config)
cobot_guard_test(test_input_health LIBS cobot_guard::safety cobot_guard::config)
cobot_guard_test(test_cloud_layout LIBS cobot_guard::perception)
cobot_guard_test(test_ssm LIBS cobot_guard::safety cobot_guard::monitor)
cobot_guard_test(test_pfl LIBS cobot_guard::safety cobot_guard::model cobot_guard::config)
cobot_guard_test(test_perception LIBS cobot_guard::perception)
cobot_guard_test(test_background LIBS cobot_guard::config cobot_guard::scenario)
cobot_guard_test(test_sim LIBS cobot_guard::sim cobot_guard::perception)
cobot_guard_test(test_unseen_space LIBS cobot_guard::sim cobot_guard::perception)
# test_scenario runs every bundled scenario more than once (lockstep over DDS, replays, the
# direct run of all of them): some 100 s alone, more beside the other ctest job.
cobot_guard_test(test_scenario TIMEOUT 300 LIBS cobot_guard::scenario nlohmann_json::nlohmann_json)
cobot_guard_test(test_cycle_allocation LIBS cobot_guard::monitor)
target_link_libraries(test_cycle_allocation PRIVATE cobot_guard_allocation_counter)
cobot_guard_test(test_transport LIBS cobot_guard::transport)
cobot_guard_test(test_serve LIBS cobot_guard::transport cobot_guard::config cobot_guard::perception
                 nlohmann_json::nlohmann_json ${orocos_kdl_LIBRARIES})
target_include_directories(test_serve SYSTEM PRIVATE ${orocos_kdl_INCLUDE_DIRS})
# Under ASan (scripts/check.sh) about 2 minutes on the CI machine: the pruning checks judge
# every pair of random cells unpruned.
cobot_guard_test(test_monitor TIMEOUT 300 LIBS cobot_guard::monitor cobot_guard::sim)
cobot_guard_test(test_cli LIBS cobot_guard::config cobot_guard::perception nlohmann_json::nlohmann_json)
target_compile_definitions(test_cli PRIVATE COBOT_GUARD_BUILD_DIR="${PROJECT_BINARY_DIR}"
                           COBOT_GUARD_CMAKE="${CMAKE_COMMAND}")
target_link_libraries(test_kinematics PRIVATE cobot_guard_allocation_counter)
target_link_libraries(test_dynamics PRIVATE cobot_guard_allocation_counter)

# Every bundled scenario is a test case: the real service and the simulated cell over real DDS
# (cobot-guard run), each on its own domain so they can run in parallel.
file(GLOB COBOT_GUARD_SCENARIOS CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/scenarios/*.yaml)
set(scenario_domain 150)
foreach(scenario ${COBOT_GUARD_SCENARIOS})
  get_filename_component(scenario_name ${scenario} NAME_WE)
  add_test(NAME scenario_${scenario_name}
           COMMAND cobot-guard run ${scenario} --domain ${scenario_domain})
  set_tests_properties(scenario_${scenario_name} PROPERTIES TIMEOUT 120)
  math(EXPR scenario_domain "${scenario_domain} + 1")
endforeach()
cobot_guard_test(test_guiding LIBS cobot_guard::guiding cobot_guard::config cobot_guard::sim)
target_link_libraries(test_guiding PRIVATE cobot_guard_allocation_counter)
cobot_guard_test(test_human_speed LIBS cobot_guard::perception)
target_link_libraries(test_human_speed PRIVATE cobot_guard_allocation_counter)
cobot_guard_test(test_joint_history LIBS cobot_guard::model)
target_link_libraries(test_joint_history PRIVATE cobot_guard_allocation_counter)
# A rogue participant for test_security: what an attacker on the domain would publish.
add_executable(rogue_participant support/rogue_participant.cpp)
target_link_libraries(rogue_participant PRIVATE cobot_guard::transport cobot_guard_warnings)
cobot_guard_test(test_security TIMEOUT 300 LIBS cobot_guard::transport cobot_guard::config
                 OpenSSL::Crypto nlohmann_json::nlohmann_json)
add_dependencies(test_security rogue_participant)
target_compile_definitions(test_security PRIVATE
  ROGUE_PARTICIPANT="$<TARGET_FILE:rogue_participant>")
# Several hosts (issue 17): network namespaces joined by veth (root only; skipped otherwise).
cobot_guard_test(test_netns LIBS cobot_guard::config nlohmann_json::nlohmann_json)
cobot_guard_test(test_audit LIBS cobot_guard::service nlohmann_json::nlohmann_json)
# LD_PRELOADed into serve by test_serve's ServeAuditFaults: a slow or failing audit log file.
add_library(cobot_guard_audit_fault_shim SHARED support/audit_fault_shim.cpp)
set_target_properties(cobot_guard_audit_fault_shim PROPERTIES COMPILE_OPTIONS "" LINK_OPTIONS "")
target_link_libraries(cobot_guard_audit_fault_shim PRIVATE ${CMAKE_DL_LIBS})
add_dependencies(test_serve cobot_guard_audit_fault_shim)
target_compile_definitions(test_serve PRIVATE
  COBOT_GUARD_AUDIT_SHIM="$<TARGET_FILE:cobot_guard_audit_fault_shim>")
