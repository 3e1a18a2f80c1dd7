# The standard's numbers (config/standards/iso_limits.yaml) are compiled in, so a cell cannot
# name a laxer copy; editing the YAML re-runs the configure step.
set(iso_limits_yaml ${PROJECT_SOURCE_DIR}/config/standards/iso_limits.yaml)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${iso_limits_yaml})
file(READ ${iso_limits_yaml} COBOT_GUARD_ISO_LIMITS_YAML)
configure_file(iso_limits.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/iso_limits.cpp @ONLY)

add_library(cobot_guard_config config.cpp yaml_reader.cpp csv.cpp ${CMAKE_CURRENT_BINARY_DIR}/iso_limits.cpp)
add_library(cobot_guard::config ALIAS cobot_guard_config)
target_link_libraries(cobot_guard_config PUBLIC cobot_guard::model cobot_guard::safety cobot_guard::perception cobot_guard::guiding
                      PRIVATE yaml-cpp cobot_guard_warnings)
