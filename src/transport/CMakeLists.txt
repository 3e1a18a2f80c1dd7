# The only folder that links Cyclone DDS. Generated wire types (idlc, C) go into a private
# static library; cobot_guard::transport exposes only project types.
file(GLOB_RECURSE COBOT_GUARD_IDL_FILES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/idl/*.idl)
idlc_generate(TARGET cobot_guard_idl_sources
              FILES ${COBOT_GUARD_IDL_FILES}
              BASE_DIR ${PROJECT_SOURCE_DIR}/idl
              INCLUDES ${PROJECT_SOURCE_DIR}/idl
              DEFAULT_EXTENSIBILITY final)
add_library(cobot_guard_idl STATIC)
target_link_libraries(cobot_guard_idl PRIVATE cobot_guard_idl_sources PUBLIC CycloneDDS::ddsc)
target_include_directories(cobot_guard_idl PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
set_target_properties(cobot_guard_idl PROPERTIES POSITION_INDEPENDENT_CODE ON)

# Cyclone's DDS Security plugins (authentication, access control, cryptography): Debian ships
# them beside libddsc in libddsc0debian/; they are loaded by full path (docs/security.md).
get_target_property(_ddsc_lib CycloneDDS::ddsc IMPORTED_LOCATION_RELWITHDEBINFO)
if(NOT _ddsc_lib)
  get_target_property(_ddsc_lib CycloneDDS::ddsc IMPORTED_LOCATION_NONE)
endif()
if(NOT _ddsc_lib)
  get_target_property(_ddsc_lib CycloneDDS::ddsc LOCATION)
endif()
get_filename_component(_ddsc_dir "${_ddsc_lib}" DIRECTORY)
find_path(COBOT_GUARD_DDS_SECURITY_DIR libdds_security_auth.so
          HINTS ${_ddsc_dir}/libddsc0debian ${_ddsc_dir}
          PATH_SUFFIXES libddsc0debian NO_DEFAULT_PATH)
if(COBOT_GUARD_DDS_SECURITY_DIR)
  message(STATUS "Cyclone DDS Security plugins: ${COBOT_GUARD_DDS_SECURITY_DIR}")
else()
  message(WARNING "Cyclone DDS Security plugins not found: secured participants are refused")
endif()

add_library(cobot_guard_transport transport.cpp security.cpp)
add_library(cobot_guard::transport ALIAS cobot_guard_transport)
target_link_libraries(cobot_guard_transport PUBLIC cobot_guard::core
                      PRIVATE cobot_guard_idl CycloneDDS::ddsc OpenSSL::Crypto cobot_guard_warnings)
if(COBOT_GUARD_DDS_SECURITY_DIR)
  set_source_files_properties(security.cpp PROPERTIES COMPILE_DEFINITIONS
                              COBOT_GUARD_DDS_SECURITY_DIR="${COBOT_GUARD_DDS_SECURITY_DIR}")
endif()
