# Firmware-only unit tests of parallax_stereo (host and aarch64 under qemu; no simulator).
# Wire in from tests/CMakeLists.txt with:  add_subdirectory(unit/stereo)
if(NOT TARGET parallax_stereo)
  message(STATUS "tests/unit/stereo skipped: parallax_stereo not built (OpenCV missing)")
  return()
endif()
add_executable(parallax_stereo_tests
  matcher_test.cpp
  census_neon_test.cpp
  census_x86_test.cpp
  calibration_test.cpp
  box_depth_test.cpp
  box_occlusion_test.cpp
  camera_readings_test.cpp)
target_link_libraries(parallax_stereo_tests PRIVATE parallax_stereo parallax_heap_monitor
                      GTest::gtest GTest::gtest_main)
target_include_directories(parallax_stereo_tests PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(parallax_stereo_tests PRIVATE
  PARALLAX_MODELS_DIR="${PROJECT_SOURCE_DIR}/models"
  PARALLAX_PROBE_FRAME="${PROJECT_SOURCE_DIR}/tests/budget/probe_frame.pgm")
gtest_discover_tests(parallax_stereo_tests DISCOVERY_MODE PRE_TEST)
