add_test(NAME sim_scripted_mission_and_determinism
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/scripted_mission.sh $<TARGET_FILE:parallax-sim>
                 $<TARGET_FILE:parallax-drive> ${CMAKE_CURRENT_BINARY_DIR}/out)
set_tests_properties(sim_scripted_mission_and_determinism PROPERTIES TIMEOUT 300)

add_executable(parallax_sim_robot_tests sim_robot_test.cpp key_nodes_test.cpp)
target_link_libraries(parallax_sim_robot_tests PRIVATE parallax_sim GTest::gtest GTest::gtest_main)
gtest_discover_tests(parallax_sim_robot_tests DISCOVERY_MODE PRE_TEST)
