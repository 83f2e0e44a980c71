# tests/dds: the Cyclone DDS telemetry (firmware/telemetry/dds), host only.
include(${PROJECT_SOURCE_DIR}/firmware/telemetry/dds/cmake/ParallaxRosIdl.cmake)

# Pure input validation and message filling: no network.
add_executable(parallax_dds_unit_tests
  input_validation_test.cpp
  ros_time_test.cpp
  messages_test.cpp)
target_link_libraries(parallax_dds_unit_tests PRIVATE parallax_dds parallax_hal_linux parallax_control GTest::gtest
                      GTest::gtest_main)
gtest_discover_tests(parallax_dds_unit_tests DISCOVERY_MODE PRE_TEST)

# The independent ROS 2-style participant: its own idlc types from the same
# rosidl-translated IDL, plain Cyclone C API, nothing of parallax_dds.
parallax_add_ros_idl_library(parallax_test_ros_msgs
  IDL_ROOT ${PARALLAX_ROS_IDL_ROOT} MESSAGES ${PARALLAX_ROS_MESSAGES})
add_executable(parallax_dds_ros2_peer ros2_peer.cpp)
target_link_libraries(parallax_dds_ros2_peer PRIVATE parallax_test_ros_msgs CycloneDDS::ddsc)
target_include_directories(parallax_dds_ros2_peer PRIVATE ${PROJECT_SOURCE_DIR})

# Floods rt/goal_pose from its own process (timing comparisons: realtime_flood.sh).
add_executable(parallax_dds_flood flood_peer.cpp)
target_link_libraries(parallax_dds_flood PRIVATE parallax_test_ros_msgs CycloneDDS::ddsc)

add_executable(parallax_dds_loopback_tests dds_loopback_test.cpp peer_process.cpp)
target_link_libraries(parallax_dds_loopback_tests PRIVATE parallax_dds parallax_hal_linux GTest::gtest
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
target_link_libraries(parallax_monitor_tests PRIVATE parallax_monitor_view parallax_dds parallax_hal_linux
                      GTest::gtest GTest::gtest_main)
gtest_discover_tests(parallax_monitor_tests DISCOVERY_MODE PRE_TEST)

# The DDS sink without a network: operator commands into the control task, and a drain
# thread stuck inside a sink costs the control loop nothing (telemetry dropped, counted).
if(TARGET parallax_dds_sink AND TARGET parallax_app)
  add_executable(parallax_dds_sink_tests operator_command_test.cpp telemetry_isolation_test.cpp
                 fw_dds_options_test.cpp)
  target_link_libraries(parallax_dds_sink_tests PRIVATE parallax_dds_sink parallax_app parallax_dds parallax_hal_linux
                        parallax_fw_support parallax_heap_monitor GTest::gtest GTest::gtest_main)
  target_compile_definitions(parallax_dds_sink_tests PRIVATE
    PARALLAX_DDS_LOOPBACK_XML="${PARALLAX_DDS_LOOPBACK_XML}")
  gtest_discover_tests(parallax_dds_sink_tests DISCOVERY_MODE PRE_TEST
                       PROPERTIES TIMEOUT 60 RESOURCE_LOCK dds_loopback)
endif()

# parallax-hil missions with parallax-fw --dds and an independent participant in the test
# (its own types: parallax_test_ros_msgs, not parallax_dds). Lockstep; see dds_hil_test.cpp.
if(TARGET parallax-fw AND TARGET parallax-hil AND TARGET parallax-sim)
  add_executable(parallax_dds_hil_tests dds_hil_test.cpp ros2_participant.cpp peer_process.cpp)
  target_include_directories(parallax_dds_hil_tests PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(parallax_dds_hil_tests PRIVATE parallax_test_ros_msgs CycloneDDS::ddsc
                        nlohmann_json::nlohmann_json GTest::gtest GTest::gtest_main)
  target_compile_definitions(parallax_dds_hil_tests PRIVATE
    PARALLAX_HIL_BIN="$<TARGET_FILE:parallax-hil>"
    PARALLAX_SIM_BIN="$<TARGET_FILE:parallax-sim>"
    PARALLAX_FW_BIN="$<TARGET_FILE:parallax-fw>"
    PARALLAX_MODELS_DIR="${PROJECT_SOURCE_DIR}/models"
    PARALLAX_DDS_LOOPBACK_XML="${PARALLAX_DDS_LOOPBACK_XML}"
    PARALLAX_HIL_OUT="${CMAKE_CURRENT_BINARY_DIR}/out")
  add_dependencies(parallax_dds_hil_tests parallax-hil parallax-sim parallax-fw)
  # One DDS mission at a time (dds_hil_load, with the security missions below): the flood
  # and the attackers each load the loopback interface and both CPUs on purpose, and a clean
  # clone's CI once saw the flood and the security mission, running side by side, both end
  # short of their goals (not reproduced here; failure_context now prints what they leave).
  gtest_discover_tests(parallax_dds_hil_tests DISCOVERY_MODE PRE_TEST
                       PROPERTIES TIMEOUT 600 LABELS "dds;hil" RESOURCE_LOCK dds_hil_load)

  # DDS Security (README.md of firmware/telemetry/dds, "Security"): keystores from
  # tools/keystore/keystore.sh, attackers in their own processes (secure_peer), the
  # mission with parallax-fw --dds-security, parallax-monitor with its enclave.
  add_executable(parallax_dds_secure_peer secure_peer.cpp)
  target_link_libraries(parallax_dds_secure_peer PRIVATE parallax_test_ros_msgs CycloneDDS::ddsc)
  target_include_directories(parallax_dds_secure_peer PRIVATE ${PROJECT_SOURCE_DIR})
  # Round trips plain or secured, for the cost measurement (not a ctest).
  add_executable(parallax_dds_secure_rtt secure_rtt.cpp)
  target_link_libraries(parallax_dds_secure_rtt PRIVATE parallax_test_ros_msgs CycloneDDS::ddsc)
  target_include_directories(parallax_dds_secure_rtt PRIVATE ${PROJECT_SOURCE_DIR})
  add_executable(parallax_dds_security_tests security_hil_test.cpp ros2_participant.cpp
                 peer_process.cpp)
  target_include_directories(parallax_dds_security_tests PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(parallax_dds_security_tests PRIVATE parallax_test_ros_msgs
                        CycloneDDS::ddsc nlohmann_json::nlohmann_json GTest::gtest
                        GTest::gtest_main)
  target_compile_definitions(parallax_dds_security_tests PRIVATE
    PARALLAX_HIL_BIN="$<TARGET_FILE:parallax-hil>"
    PARALLAX_SIM_BIN="$<TARGET_FILE:parallax-sim>"
    PARALLAX_FW_BIN="$<TARGET_FILE:parallax-fw>"
    PARALLAX_MONITOR="$<TARGET_FILE:parallax-monitor>"
    PARALLAX_DDS_SECURE_PEER="$<TARGET_FILE:parallax_dds_secure_peer>"
    PARALLAX_MAKE_TEST_KEYSTORES="${CMAKE_CURRENT_SOURCE_DIR}/make_test_keystores.sh"
    PARALLAX_DDS_SECURITY_PLUGIN_DIR="${PARALLAX_DDS_SECURITY_PLUGIN_DIR}"
    PARALLAX_MODELS_DIR="${PROJECT_SOURCE_DIR}/models"
    PARALLAX_DDS_LOOPBACK_XML="${PARALLAX_DDS_LOOPBACK_XML}"
    PARALLAX_HIL_OUT="${CMAKE_CURRENT_BINARY_DIR}/out")
  add_dependencies(parallax_dds_security_tests parallax-hil parallax-sim parallax-fw
                   parallax-monitor parallax_dds_secure_peer)
  gtest_discover_tests(parallax_dds_security_tests DISCOVERY_MODE PRE_TEST
                       PROPERTIES TIMEOUT 300 LABELS "dds;hil" RESOURCE_LOCK dds_hil_load)
endif()
