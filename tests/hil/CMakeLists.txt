# Host-in-the-loop tests (host only).
#   parallax_hil_tests          report merger, path ratio, telemetry parsing, pictures, the
#                               firmware's grid files read back
#   parallax_hil_mission_tests  parallax-hil runs with parallax-sim and parallax-fw as
#                               processes; they fail when parallax-fw or its policy is
#                               missing (see mission_test.cpp)
add_executable(parallax_hil_tests
  report_merge_test.cpp
  telemetry_test.cpp
  json_lines_test.cpp
  grid_map_test.cpp)
target_link_libraries(parallax_hil_tests PRIVATE parallax_tools_hil parallax_mapping GTest::gtest
                      GTest::gtest_main)
gtest_discover_tests(parallax_hil_tests DISCOVERY_MODE PRE_TEST)

add_executable(parallax_hil_mission_tests mission_test.cpp)
target_link_libraries(parallax_hil_mission_tests PRIVATE parallax_hal_linux
                      nlohmann_json::nlohmann_json GTest::gtest GTest::gtest_main)
target_compile_definitions(parallax_hil_mission_tests PRIVATE
  PARALLAX_HIL_BIN="$<TARGET_FILE:parallax-hil>"
  PARALLAX_SIM_BIN="$<TARGET_FILE:parallax-sim>"
  PARALLAX_DRIVE_BIN="$<TARGET_FILE:parallax-drive>"
  PARALLAX_FW_BIN="$<$<TARGET_EXISTS:parallax-fw>:$<TARGET_FILE:parallax-fw>>"
  PARALLAX_MAKE_TEST_POLICY_BIN="$<$<TARGET_EXISTS:parallax_make_test_policy>:$<TARGET_FILE:parallax_make_test_policy>>"
  PARALLAX_MODELS_DIR="${PROJECT_SOURCE_DIR}/models"
  PARALLAX_SDF_ROOM="${PROJECT_SOURCE_DIR}/tests/sim/world/sdf/room_1_6.sdf"
  PARALLAX_DART_SDF_DIR="/usr/share/doc/dart/data/sdf"
  PARALLAX_HIL_OUT="${CMAKE_CURRENT_BINARY_DIR}/out")
add_dependencies(parallax_hil_mission_tests parallax-hil parallax-sim parallax-drive)
if(TARGET parallax-fw)
  add_dependencies(parallax_hil_mission_tests parallax-fw parallax_make_test_policy)
endif()
gtest_discover_tests(parallax_hil_mission_tests DISCOVERY_MODE PRE_TEST PROPERTIES TIMEOUT 240)

# A short realtime mission (parallax-hil --clock realtime, 8 s simulated, ~20 s wall on a
# loaded 2-core VM): deadline misses < 5 % of each task's jobs and end-to-end p99 < 100 ms
# (realtime_mission.py and docs/hil.md say why these bounds). The second test holds the
# firmware (SIGSTOP) for 4 s and passes only if the check then fails. RUN_SERIAL: no
# other test of this ctest run adds load meanwhile.
if(TARGET parallax-fw)
  set(realtime_mission_args $<TARGET_FILE:parallax-hil> $<TARGET_FILE:parallax-sim>
      $<TARGET_FILE:parallax-fw> ${PROJECT_SOURCE_DIR}/models)
  add_test(NAME realtime_mission_meets_deadline_and_latency_bounds
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/realtime_mission.py ${realtime_mission_args}
                   ${CMAKE_CURRENT_BINARY_DIR}/out/realtime)
  add_test(NAME realtime_mission_check_fails_when_the_firmware_is_held
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/realtime_mission.py ${realtime_mission_args}
                   ${CMAKE_CURRENT_BINARY_DIR}/out/realtime_held --hold-firmware-ms 4000
                   --expect-fail)
  set_tests_properties(realtime_mission_meets_deadline_and_latency_bounds
                       realtime_mission_check_fails_when_the_firmware_is_held
                       PROPERTIES TIMEOUT 120 RUN_SERIAL TRUE LABELS realtime)
endif()
