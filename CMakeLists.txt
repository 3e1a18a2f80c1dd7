cmake_minimum_required(VERSION 3.22)
project(cobot_guard VERSION 0.1.0 LANGUAGES C CXX)

option(COBOT_GUARD_TESTS "Build the tests" ON)
option(COBOT_GUARD_BENCHMARKS "Build the benchmarks (use Release)" OFF)
option(COBOT_GUARD_WERROR "Treat warnings as errors (on in CI)" OFF)
option(COBOT_GUARD_SANITIZE "Build with AddressSanitizer and UBSan" OFF)
option(COBOT_GUARD_FUZZ "Build the libFuzzer targets (clang; scripts/fuzz.sh)" OFF)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()
find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_C_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()
if(COBOT_GUARD_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
  # Eigen's run-time allocation check (set_is_malloc_allowed): the allocation test forbids heap
  # use in the cycle; with assertions on (no NDEBUG), Eigen aborts on any allocation then.
  add_compile_definitions(EIGEN_RUNTIME_NO_MALLOC)
endif()
if(COBOT_GUARD_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "COBOT_GUARD_FUZZ needs clang for libFuzzer: -DCMAKE_CXX_COMPILER=clang++")
  endif()
  # Coverage for libFuzzer in every library, ASan and UBSan (a UBSan finding aborts).
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# Every dependency comes from Debian 12 packages (scripts/deps.sh); nothing is downloaded.
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(spdlog REQUIRED)
find_package(CycloneDDS REQUIRED)
find_package(OpenSSL REQUIRED)  # SHA-256 of the configuration in the audit log
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
# sd_notify: readiness and the watchdog when serve runs as a systemd service (systemd/)
pkg_check_modules(SYSTEMD REQUIRED IMPORTED_TARGET libsystemd)
# Geometry stack of the perception pipeline (FCL distance over an OctoMap): found here so a
# missing package fails at configure time. PCL is not used: the filters and the voxel grid are
# the project's own (docs/architecture.md, "Dependencies"); it comes back with the recorded
# clouds' PCD files (pcl_io), not before.
find_package(fcl REQUIRED)
find_package(octomap REQUIRED)

include(cmake/warnings.cmake)

add_subdirectory(src/core)
add_subdirectory(src/model)
add_subdirectory(src/safety)
add_subdirectory(src/guiding)
add_subdirectory(src/perception)
add_subdirectory(src/config)
add_subdirectory(src/transport)
add_subdirectory(src/sim)
add_subdirectory(src/monitor)
add_subdirectory(src/service)
add_subdirectory(src/scenario)
add_subdirectory(src/app)

if(COBOT_GUARD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(COBOT_GUARD_BENCHMARKS)
  add_subdirectory(bench)
endif()
if(COBOT_GUARD_FUZZ)
  # The law's numeric loops gain nothing from comparison tracing and cost most of a joint-state
  # input's time with it; the parsers and checks keep it.
  set(numeric_sources monitor/monitor.cpp safety/ssm.cpp safety/pfl.cpp perception/human_map.cpp
      perception/human_speed.cpp perception/unseen_space.cpp perception/geometry.cpp
      model/robot_model.cpp model/dynamics.cpp)
  foreach(f ${numeric_sources})
    get_filename_component(dir ${f} DIRECTORY)
    set_source_files_properties(src/${f} DIRECTORY src/${dir} PROPERTIES COMPILE_OPTIONS
                                -fno-sanitize-coverage=trace-cmp)
  endforeach()
  add_subdirectory(fuzz)
endif()
