# Static binaries for the vcan VM (tools/parallax vcan-vm): the guest has only busybox,
# the CAN modules, can-utils and these, so they carry their own libc.
add_executable(parallax_vcan_tests vcan_test.cpp $<TARGET_OBJECTS:parallax_test_support>)
target_include_directories(parallax_vcan_tests PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(parallax_vcan_tests PRIVATE parallax_can parallax_hal_linux
                      GTest::gtest GTest::gtest_main Threads::Threads)
target_link_options(parallax_vcan_tests PRIVATE -static)

add_executable(parallax-cannode-static ${PROJECT_SOURCE_DIR}/tools/can/cannode_main.cpp)
target_link_libraries(parallax-cannode-static PRIVATE parallax_tools_can parallax_can
                      parallax_hal_linux)
target_link_options(parallax-cannode-static PRIVATE -static)
