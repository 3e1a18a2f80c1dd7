add_library(cobot_guard_app_json STATIC json_out.cpp)
target_link_libraries(cobot_guard_app_json
  PUBLIC cobot_guard::config cobot_guard::transport nlohmann_json::nlohmann_json
  PRIVATE cobot_guard_warnings)

add_executable(cobot-guard main.cpp cli.cpp bundled.cpp model_cmd.cpp echo_cmd.cpp serve_cmd.cpp
               feed_cmd.cpp teach_cmd.cpp reset_cmd.cpp identify_cmd.cpp calibrate_cmd.cpp run_cmd.cpp report.cpp log_cmd.cpp
               security_cmd.cpp)
target_link_libraries(cobot-guard PRIVATE cobot_guard_app_json cobot_guard::service cobot_guard::scenario
                      cobot_guard::model CLI11::CLI11 spdlog::spdlog cobot_guard_warnings)
# No source-tree path is compiled in: the bundled files are found beside the executable
# (app/bundled.hpp), installed under <prefix>/share/cobot-guard.
install(TARGETS cobot-guard RUNTIME DESTINATION bin)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/config ${PROJECT_SOURCE_DIR}/scenarios
        DESTINATION share/cobot-guard)
# The systemd unit (systemd/cobot-guard@.service.in), its ExecStart at the prefix installed to.
install(CODE "
  set(COBOT_GUARD_BINDIR \"\${CMAKE_INSTALL_PREFIX}/bin\")
  configure_file(\"${PROJECT_SOURCE_DIR}/systemd/cobot-guard@.service.in\"
                 \"${CMAKE_BINARY_DIR}/cobot-guard@.service\" @ONLY)
  file(INSTALL \"${CMAKE_BINARY_DIR}/cobot-guard@.service\"
       DESTINATION \"\${CMAKE_INSTALL_PREFIX}/lib/systemd/system\")
")
