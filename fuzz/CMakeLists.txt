# libFuzzer targets (issue 17), built only with clang and COBOT_GUARD_FUZZ=ON (scripts/fuzz.sh):
# the whole build is instrumented for coverage (fuzzer-no-link) with ASan and UBSan; each target
# links libFuzzer's main. Seed corpora: fuzz/corpus/<name> (in the repository).
function(cobot_guard_fuzz name)
  cmake_parse_arguments(F "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(fuzz_${name} fuzz_${name}.cpp ${F_SOURCES})
  target_link_libraries(fuzz_${name} PRIVATE ${F_LIBS})
  target_include_directories(fuzz_${name} PRIVATE ${PROJECT_SOURCE_DIR}/src
                             ${PROJECT_SOURCE_DIR}/tests)
  target_compile_definitions(fuzz_${name} PRIVATE
                             COBOT_GUARD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
endfunction()

cobot_guard_fuzz(cloud LIBS cobot_guard::perception)
cobot_guard_fuzz(joint_state LIBS cobot_guard::monitor cobot_guard::config)
cobot_guard_fuzz(wrench LIBS cobot_guard::monitor cobot_guard::guiding cobot_guard::config)
cobot_guard_fuzz(config LIBS cobot_guard::scenario cobot_guard::monitor cobot_guard::config)
cobot_guard_fuzz(csv SOURCES ${PROJECT_SOURCE_DIR}/src/app/identify_cmd.cpp
                 ${PROJECT_SOURCE_DIR}/src/app/calibrate_cmd.cpp
                 LIBS cobot_guard::config cobot_guard::model nlohmann_json::nlohmann_json)
