add_library(cobot_guard_app_json STATIC json_out.cpp)
target_link_libraries(cobot_guard_app_json
  PUBLIC cobot_guard::config cobot_guard::transport nlohmann_json::nlohmann_json
  PRIVATE cobot_guard_warnings)

add_executable(cobot-guard main.cpp identify_cmd.cpp calibrate_cmd.cpp run_cmd.cpp report.cpp)
target_link_libraries(cobot-guard PRIVATE cobot_guard_app_json cobot_guard::service cobot_guard::runner
                      cobot_guard::model CLI11::CLI11 spdlog::spdlog cobot_guard_warnings)
target_compile_definitions(cobot-guard PRIVATE
  COBOT_GUARD_DEFAULT_DDS_CONFIG="${PROJECT_SOURCE_DIR}/config/cyclonedds.xml"
  COBOT_GUARD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
install(TARGETS cobot-guard RUNTIME DESTINATION bin)
