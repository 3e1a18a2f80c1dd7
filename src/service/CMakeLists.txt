add_library(cobot_guard_service service.cpp)
add_library(cobot_guard::service ALIAS cobot_guard_service)
target_link_libraries(cobot_guard_service
  PUBLIC cobot_guard::config
  PRIVATE cobot_guard::transport cobot_guard::perception cobot_guard::safety cobot_guard::model
          cobot_guard::guiding
          cobot_guard_warnings)
