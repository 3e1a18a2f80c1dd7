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

add_library(cobot_guard_transport transport.cpp)
add_library(cobot_guard::transport ALIAS cobot_guard_transport)
target_link_libraries(cobot_guard_transport PUBLIC cobot_guard::core
                      PRIVATE cobot_guard_idl CycloneDDS::ddsc cobot_guard_warnings)
