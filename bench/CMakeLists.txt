# Benchmarks (Google Benchmark). Build in Release in a separate tree:
#   cmake -S . -B build-release -DCMAKE_BUILD_TYPE=Release -DCOBOT_GUARD_BENCHMARKS=ON
find_package(benchmark REQUIRED)
find_package(orocos_kdl REQUIRED)  # the baseline run side by side

add_executable(bench_model bench_model.cpp)
target_link_libraries(bench_model PRIVATE cobot_guard::model cobot_guard::config cobot_guard::guiding
                      benchmark::benchmark ${orocos_kdl_LIBRARIES})
target_include_directories(bench_model SYSTEM PRIVATE ${orocos_kdl_INCLUDE_DIRS})
target_include_directories(bench_model PRIVATE ${PROJECT_SOURCE_DIR}/tests)  # support/kdl_chain.hpp
target_compile_definitions(bench_model PRIVATE COBOT_GUARD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(bench_pipeline bench_pipeline.cpp)
target_include_directories(bench_pipeline PRIVATE ${PROJECT_SOURCE_DIR}/tests)  # support/synthetic_cloud.hpp
target_link_libraries(bench_pipeline PRIVATE cobot_guard::monitor cobot_guard::perception cobot_guard::safety cobot_guard::sim cobot_guard::model
                      cobot_guard::config benchmark::benchmark ${OCTOMAP_LIBRARIES})
target_include_directories(bench_pipeline SYSTEM PRIVATE ${OCTOMAP_INCLUDE_DIRS})
target_compile_definitions(bench_pipeline PRIVATE COBOT_GUARD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# End-to-end latency harness over real DDS (not Google Benchmark: one process, three
# participants, matched samples).
add_executable(e2e_latency e2e_latency.cpp)
target_include_directories(e2e_latency PRIVATE ${PROJECT_SOURCE_DIR}/tests)  # support/synthetic_cloud.hpp
target_link_libraries(e2e_latency PRIVATE cobot_guard::service cobot_guard::transport
                      cobot_guard::config)
target_compile_definitions(e2e_latency PRIVATE COBOT_GUARD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
