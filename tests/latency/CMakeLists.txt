# parallax-latency's evaluation (host only): budgets, combining runs, refusals, the PNG.
add_executable(parallax_latency_tests latency_report_test.cpp)
target_link_libraries(parallax_latency_tests PRIVATE parallax_tools_latency GTest::gtest
                      GTest::gtest_main)
target_compile_definitions(parallax_latency_tests PRIVATE
  PARALLAX_LATENCY_OUT="${CMAKE_CURRENT_BINARY_DIR}/out")
gtest_discover_tests(parallax_latency_tests DISCOVERY_MODE PRE_TEST)
