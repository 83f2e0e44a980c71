# tests/dds: the Cyclone DDS telemetry (firmware/telemetry/dds), host only.
include(${PROJECT_SOURCE_DIR}/firmware/telemetry/dds/cmake/ParallaxRosIdl.cmake)

# Pure input validation and message filling: no network.
add_executable(parallax_dds_unit_tests
  input_validation_test.cpp
  ros_time_test.cpp
  messages_test.cpp)
target_link_libraries(parallax_dds_unit_tests PRIVATE parallax_dds parallax_control GTest::gtest
                      GTest::gtest_main)
gtest_discover_tests(parallax_dds_unit_tests DISCOVERY_MODE PRE_TEST)

# The independent ROS 2-style participant: its own idlc types from the same
# rosidl-translated IDL, plain Cyclone C API, nothing of parallax_dds.
parallax_add_ros_idl_library(parallax_test_ros_msgs
  IDL_ROOT ${PARALLAX_ROS_IDL_ROOT} MESSAGES ${PARALLAX_ROS_MESSAGES})
add_executable(parallax_dds_ros2_peer ros2_peer.cpp)
target_link_libraries(parallax_dds_ros2_peer PRIVATE parallax_test_ros_msgs CycloneDDS::ddsc)

add_executable(parallax_dds_loopback_tests dds_loopback_test.cpp peer_process.cpp)
target_link_libraries(parallax_dds_loopback_tests PRIVATE parallax_dds GTest::gtest
                      GTest::gtest_main)
target_compile_definitions(parallax_dds_loopback_tests PRIVATE
  PARALLAX_DDS_LOOPBACK_XML="${PARALLAX_DDS_LOOPBACK_XML}"
  PARALLAX_DDS_PEER="$<TARGET_FILE:parallax_dds_ros2_peer>"
  PARALLAX_MONITOR="$<TARGET_FILE:parallax-monitor>")
add_dependencies(parallax_dds_loopback_tests parallax_dds_ros2_peer parallax-monitor)
# One at a time: the domain id per process already separates them, the lock makes sure.
gtest_discover_tests(parallax_dds_loopback_tests DISCOVERY_MODE PRE_TEST
                     PROPERTIES TIMEOUT 60 LABELS dds RESOURCE_LOCK dds_loopback)

# The checked-in IDL is what `rosidl translate` makes of the .msg files (skipped, exit 77,
# where rosidl or its Python dependencies are missing).
add_test(NAME dds_idl_matches_rosidl_translate
         COMMAND ${PROJECT_SOURCE_DIR}/firmware/telemetry/dds/translate_msgs.sh --check)
set_tests_properties(dds_idl_matches_rosidl_translate PROPERTIES SKIP_RETURN_CODE 77)

add_executable(parallax_monitor_tests monitor_view_test.cpp)
target_link_libraries(parallax_monitor_tests PRIVATE parallax_monitor_view parallax_dds
                      GTest::gtest GTest::gtest_main)
gtest_discover_tests(parallax_monitor_tests DISCOVERY_MODE PRE_TEST)
