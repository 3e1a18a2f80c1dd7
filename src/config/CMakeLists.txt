add_library(cobot_guard_config config.cpp yaml_reader.cpp csv.cpp)
add_library(cobot_guard::config ALIAS cobot_guard_config)
target_link_libraries(cobot_guard_config PUBLIC cobot_guard::model cobot_guard::safety cobot_guard::perception cobot_guard::guiding
                      PRIVATE yaml-cpp cobot_guard_warnings)
