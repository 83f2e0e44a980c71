# Unit tests of firmware/perception (host and aarch64 under qemu), plus the engine
# benchmark (tests/bench/int8_engine_bench.cpp). Wired in by tests/CMakeLists.txt.

# Random-weight YOLOv8-family detectors written in the real file format, shared by the
# tests and the benchmark.
add_library(parallax_perception_test_models STATIC synthetic_detector.cpp)
target_link_libraries(parallax_perception_test_models PUBLIC parallax_perception_writer)

add_executable(parallax_perception_tests
  requantize_test.cpp
  reference_kernels_test.cpp
  optimised_bitexact_test.cpp
  arena_plan_test.cpp
  model_loader_test.cpp
  engine_test.cpp
  detection_decoder_test.cpp
  format_example_test.cpp
  engine_parallel_test.cpp
  engine_packed_test.cpp)
target_link_libraries(parallax_perception_tests PRIVATE parallax_perception_test_models
                      parallax_heap_monitor parallax_exec GTest::gtest GTest::gtest_main)
get_filename_component(PARALLAX_PERCEPTION_TEST_ROOT "${CMAKE_CURRENT_SOURCE_DIR}/../../.." ABSOLUTE)
target_compile_definitions(parallax_perception_tests PRIVATE
  PARALLAX_DETECTOR_MODEL="${PARALLAX_PERCEPTION_TEST_ROOT}/models/detector_int8.pxq8"
  PARALLAX_DETECTOR_GOLDEN="${PARALLAX_PERCEPTION_TEST_ROOT}/tests/detector/golden")
gtest_discover_tests(parallax_perception_tests DISCOVERY_MODE PRE_TEST)

if(PARALLAX_BUILD_BENCH)
  add_executable(parallax_bench_int8_engine ${CMAKE_CURRENT_SOURCE_DIR}/../../bench/int8_engine_bench.cpp)
  target_link_libraries(parallax_bench_int8_engine PRIVATE parallax_perception_test_models
                        benchmark::benchmark)
endif()
