add_executable(parallax_sim_plant_tests
  kinematics_test.cpp
  motor_dynamics_test.cpp
  encoder_test.cpp)
target_link_libraries(parallax_sim_plant_tests PRIVATE parallax_sim_plant parallax_heap_monitor
                      GTest::gtest GTest::gtest_main)
gtest_discover_tests(parallax_sim_plant_tests DISCOVERY_MODE PRE_TEST)

if(PARALLAX_BUILD_BENCH)
  add_executable(parallax_bench_plant plant_bench.cpp)
  target_link_libraries(parallax_bench_plant PRIVATE parallax_sim_plant benchmark::benchmark)
endif()
