# Unit tests of firmware/mapping (host and aarch64 under qemu), plus the grid, planner and
# person-tracker benchmarks (tests/bench/). Wired in by tests/CMakeLists.txt.
add_executable(parallax_mapping_tests
  grid_ray_test.cpp
  occupancy_grid_test.cpp
  grid_sectors_test.cpp
  grid_bad_input_test.cpp
  grid_ideal_world_test.cpp
  subgoal_planner_test.cpp
  local_map_test.cpp
  grid_shield_test.cpp
  grid_snapshot_test.cpp
  person_tracker_test.cpp
  people_forecast_test.cpp
  walk_memory_test.cpp
  walk_forecast_test.cpp)
target_link_libraries(parallax_mapping_tests PRIVATE parallax_mapping parallax_heap_monitor
                      GTest::gtest GTest::gtest_main)
gtest_discover_tests(parallax_mapping_tests DISCOVERY_MODE PRE_TEST)

if(PARALLAX_BUILD_BENCH)
  add_executable(parallax_bench_occupancy_grid
                 ${CMAKE_CURRENT_SOURCE_DIR}/../../bench/occupancy_grid_bench.cpp)
  target_link_libraries(parallax_bench_occupancy_grid PRIVATE parallax_mapping
                        benchmark::benchmark)
  add_executable(parallax_bench_subgoal_planner
                 ${CMAKE_CURRENT_SOURCE_DIR}/../../bench/subgoal_planner_bench.cpp)
  target_link_libraries(parallax_bench_subgoal_planner PRIVATE parallax_mapping
                        benchmark::benchmark)
  add_executable(parallax_bench_person_tracker
                 ${CMAKE_CURRENT_SOURCE_DIR}/../../bench/person_tracker_bench.cpp)
  target_link_libraries(parallax_bench_person_tracker PRIVATE parallax_mapping
                        benchmark::benchmark)
endif()
