# Renderer tests (ground truth against analytic geometry, stereo consistency, determinism)
# and its benchmark.
add_library(parallax_render_test_worlds STATIC test_worlds.cpp)
target_link_libraries(parallax_render_test_worlds PUBLIC parallax_sim_world)
target_include_directories(parallax_render_test_worlds PUBLIC ${PROJECT_SOURCE_DIR})

add_executable(parallax_sim_render_tests
  camera_geometry_test.cpp
  transpose_test.cpp
  depth_truth_test.cpp
  disparity_test.cpp
  instance_truth_test.cpp
  determinism_test.cpp
  caster_agreement_test.cpp
  frame_dump_test.cpp)
target_link_libraries(parallax_sim_render_tests PRIVATE parallax_sim_render
                      parallax_render_test_worlds parallax_heap_monitor ${OpenCV_LIBS}
                      GTest::gtest GTest::gtest_main)
# The dump test writes its PNGs here, for people to look at.
target_compile_definitions(parallax_sim_render_tests PRIVATE
  PARALLAX_RENDER_DUMP_DIR="${CMAKE_CURRENT_BINARY_DIR}/render_dump")
gtest_discover_tests(parallax_sim_render_tests DISCOVERY_MODE PRE_TEST)

if(PARALLAX_BUILD_BENCH)
  add_executable(parallax_bench_render render_bench.cpp)
  target_link_libraries(parallax_bench_render PRIVATE parallax_sim_render
                        parallax_render_test_worlds benchmark::benchmark)
endif()
