# Tests of tools/dqn (host only): environment, observation, baselines, and with libtorch
# the trainer's determinism and the firmware-vs-libtorch policy agreement. Wired in by
# tests/CMakeLists.txt (add_subdirectory(dqn) inside if(NOT PARALLAX_FIRMWARE_ONLY)).
add_executable(parallax_dqn_tests env_test.cpp rendered_observation_test.cpp walkers_env_test.cpp
               readings_test.cpp grid_env_test.cpp space_time_planner_test.cpp)
target_link_libraries(parallax_dqn_tests PRIVATE parallax_dqn_env GTest::gtest GTest::gtest_main)
target_compile_definitions(parallax_dqn_tests PRIVATE
  PARALLAX_MODELS_DIR="${PROJECT_SOURCE_DIR}/models")
gtest_discover_tests(parallax_dqn_tests DISCOVERY_MODE PRE_TEST)

# The firmware's band, as the grid takes it, clears no obstacle it did not measure (rendered
# frames along the grid policy's path on a clutter course; about 5 s).
if(TARGET parallax-dqn)
  add_test(NAME band_columns_clear_no_unmeasured_obstacle
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/band_gap_check.py $<TARGET_FILE:parallax-dqn>
                   ${PROJECT_SOURCE_DIR}/models ${CMAKE_CURRENT_BINARY_DIR}/out/band_gap)
endif()

# libtorch's imported targets are directory-scoped: find it here too.
find_package(Torch QUIET)
if(TARGET parallax_dqn_trainer AND Torch_FOUND)
  add_executable(parallax_dqn_torch_tests policy_torch_match_test.cpp trainer_test.cpp)
  target_link_libraries(parallax_dqn_torch_tests PRIVATE parallax_dqn_trainer GTest::gtest
                        GTest::gtest_main)
  gtest_discover_tests(parallax_dqn_torch_tests DISCOVERY_MODE PRE_TEST)
  add_test(NAME DqnCli.DefaultsPresetsAndSnapshots
           COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/dqn_cli_test.sh $<TARGET_FILE:parallax-dqn>
                   ${PROJECT_SOURCE_DIR}/models)
endif()

if(PARALLAX_BUILD_BENCH)
  add_executable(parallax_bench_dqn_env ${CMAKE_CURRENT_SOURCE_DIR}/../bench/dqn_env_bench.cpp)
  target_link_libraries(parallax_bench_dqn_env PRIVATE parallax_dqn_env benchmark::benchmark)
endif()
