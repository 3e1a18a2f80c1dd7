# The monitor's plumbing: DDS readers and writers, the waitset, the clock. The law is
# cobot_guard::monitor's.
add_library(cobot_guard_service service.cpp audit_log.cpp)
add_library(cobot_guard::service ALIAS cobot_guard_service)
target_link_libraries(cobot_guard_service
  PUBLIC cobot_guard::config
  PRIVATE cobot_guard::monitor cobot_guard::transport OpenSSL::Crypto Threads::Threads
          PkgConfig::SYSTEMD
          cobot_guard_warnings)
