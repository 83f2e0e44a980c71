add_executable(parallax_sim_motor_tests
  pi_controller_test.cpp
  motor_controller_test.cpp
  motor_controller_secoc_test.cpp)
target_link_libraries(parallax_sim_motor_tests PRIVATE parallax_sim_motor parallax_hal_linux parallax_heap_monitor
                      GTest::gtest GTest::gtest_main)
gtest_discover_tests(parallax_sim_motor_tests DISCOVERY_MODE PRE_TEST)
