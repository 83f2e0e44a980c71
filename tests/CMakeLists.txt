# Test suites:
#   parallax_unit_tests   firmware libraries only; also built and run for aarch64 (qemu)
#   parallax_host_tests   host transports, DBC agreement, tools (host only)
#   parallax_vcan_tests   static binary run inside the vcan VM (tools/parallax vcan-vm)
# OBJECT, not STATIC: the TEST_P definitions must be linked even though nothing
# references them by symbol.
add_library(parallax_test_support OBJECT support/bus_conformance.cpp)
target_link_libraries(parallax_test_support PUBLIC parallax_can parallax_hal_linux GTest::gtest)

add_executable(parallax_unit_tests
  unit/can/crc8_test.cpp
  unit/can/e2e_test.cpp
  unit/can/signal_test.cpp
  unit/can/messages_test.cpp
  unit/can/candump_format_test.cpp
  unit/can/secoc_test.cpp
  unit/can/secoc_sync_test.cpp
  unit/can/key_holder_test.cpp
  unit/core/crc32_test.cpp
  unit/core/heap_monitor_test.cpp
  unit/control/odometry_test.cpp
  unit/control/state_builder_test.cpp
  unit/control/reward_test.cpp
  unit/control/actions_test.cpp
  unit/control/policy_test.cpp
  unit/control/sector_memory_test.cpp
  unit/control/action_shield_test.cpp
  unit/control/view_memory_test.cpp
  unit/control/robot_configs_test.cpp)
target_link_libraries(parallax_unit_tests PRIVATE parallax_can parallax_control parallax_heap_monitor
                      GTest::gtest GTest::gtest_main)
gtest_discover_tests(parallax_unit_tests DISCOVERY_MODE PRE_TEST)
add_subdirectory(unit/perception)
add_subdirectory(unit/stereo)
add_subdirectory(unit/app)
add_subdirectory(unit/exec)
add_subdirectory(unit/mapping)
if(CMAKE_CROSSCOMPILING AND CMAKE_SYSTEM_PROCESSOR STREQUAL "aarch64")
  # the stage probe's aarch64 instruction counts (tests/budget, tools/a72)
  add_subdirectory(budget)
endif()
if(CMAKE_CROSSCOMPILING AND CMAKE_SYSTEM_PROCESSOR STREQUAL "aarch64" AND TARGET parallax-fw)
  if(TARGET parallax-monitor)
    add_subdirectory(package)
  else()
    message(WARNING "no package test: the package needs parallax-monitor, which needs Cyclone "
                    "DDS for aarch64 (cyclonedds-dev:arm64; tools/parallax cross installs it)")
  endif()
endif()

if(NOT PARALLAX_FIRMWARE_ONLY)
  include(fuzz/replay.cmake)
  add_executable(parallax_host_tests
    host/dbc_matches_codec_test.cpp
    host/udp_can_bus_test.cpp
    host/dataset_writer_test.cpp)
  target_compile_definitions(parallax_host_tests PRIVATE
    PARALLAX_DBC_PATH="${PROJECT_SOURCE_DIR}/firmware/can/parallax.dbc")
  target_link_libraries(parallax_host_tests PRIVATE parallax_test_support parallax_tools_can
                        parallax_tools_dataset GTest::gtest GTest::gtest_main)
  gtest_discover_tests(parallax_host_tests DISCOVERY_MODE PRE_TEST)

  # hal/linux backends without hardware: V4L2 camera (split, timestamps, open errors) and
  # the realtime settings (reported, never fatal).
  add_executable(parallax_hal_linux_tests
    host/v4l2_stereo_camera_test.cpp
    host/realtime_test.cpp
    host/key_file_test.cpp
    host/counter_file_test.cpp)
  target_link_libraries(parallax_hal_linux_tests PRIVATE parallax_hal_linux GTest::gtest
                        GTest::gtest_main)
  # CpuWakeupLatency.* reads the kernel's aggregate PM QoS request, which any parallax-fw
  # --realtime of another test changes (the fault matrix's realtime row holds the same lock).
  gtest_discover_tests(parallax_hal_linux_tests DISCOVERY_MODE PRE_TEST
                       PROPERTIES RESOURCE_LOCK cpu_dma_latency)
  add_subdirectory(budget)

  add_test(NAME cannode_pair_on_udp_bus
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/host/cannode_pair.sh $<TARGET_FILE:parallax-cannode>
                   ${CMAKE_CURRENT_BINARY_DIR}/cannode_pair)
  add_test(NAME cannode_operator_reset_on_udp_bus
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/host/cannode_reset.sh $<TARGET_FILE:parallax-cannode>
                   $<TARGET_FILE:parallax-candecode> ${CMAKE_CURRENT_BINARY_DIR}/cannode_reset)
  # The layer order (host/layers.txt, docs/layers.md) against this build's real dependency
  # graph; and the check itself failing on each injected form of a violation.
  add_test(NAME layout_follows_the_declared_layers
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/host/check_layout.sh ${PROJECT_SOURCE_DIR}
                   ${CMAKE_BINARY_DIR})
  add_test(NAME layout_check_fails_on_each_injected_violation
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/host/check_layout_test.sh
                   ${CMAKE_CURRENT_BINARY_DIR}/layout_check_test)
  # docs/results.md reproduced from docs/reports/ by `tools/parallax results`; reports budget
  add_test(NAME results_page_is_generated
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/host/results_test.sh ${PROJECT_SOURCE_DIR})
  # Function length: ~80 lines in firmware/ and hal/, ~120 in tools/ and sim_hal/, listed
  # exceptions only; the self-test shows the check fails on an over-long function.
  add_test(NAME function_length_within_limits
           COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/host/check_function_length.py
                   ${PROJECT_SOURCE_DIR} --exceptions
                   ${CMAKE_CURRENT_SOURCE_DIR}/host/function_length_exceptions.txt)
  add_test(NAME function_length_check_fails_on_an_overlong_function
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/host/check_function_length_selftest.sh)

  add_subdirectory(sim)
  if(PARALLAX_WITH_DDS)
    add_subdirectory(dds)
  endif()
  add_subdirectory(hil)
  add_subdirectory(soak)
  add_subdirectory(faults)
  add_subdirectory(latency)
  add_subdirectory(cli)
  add_subdirectory(dqn)
  add_subdirectory(detector)

  if(PARALLAX_STATIC_VM_TESTS)
    add_subdirectory(vm)
  endif()
endif()

if(PARALLAX_BUILD_BENCH)
  add_executable(parallax_bench_can bench/can_codec_bench.cpp)
  target_link_libraries(parallax_bench_can PRIVATE parallax_can benchmark::benchmark)
endif()
