add_executable(parallax_sim_lockstep_tests lockstep_test.cpp lockstep_client_loss_test.cpp
                                          lockstep_reattach_test.cpp lockstep_trust_test.cpp)
target_link_libraries(parallax_sim_lockstep_tests PRIVATE parallax_sim_lockstep GTest::gtest
                      GTest::gtest_main)
gtest_discover_tests(parallax_sim_lockstep_tests DISCOVERY_MODE PRE_TEST)
