# tests/detector: the detector tool's tests.
#   parallax_detector_tests        torch-free: mAP, float decode vs firmware decoder, and the
#                                  committed golden pair (models/detector_int8.pxq8 in the
#                                  firmware engine, both kernel paths, byte for byte)
#   parallax_detector_torch_tests  libtorch: exported file in the firmware engine is bit-exact
#                                  with the fake-quantised (integer) torch model
get_filename_component(PARALLAX_DETECTOR_TEST_ROOT "${CMAKE_CURRENT_SOURCE_DIR}/../.." ABSOLUTE)

add_executable(parallax_detector_tests golden_test.cpp)
target_link_libraries(parallax_detector_tests PRIVATE parallax_detector_eval parallax_perception
                      GTest::gtest GTest::gtest_main)
target_compile_definitions(parallax_detector_tests PRIVATE
  PARALLAX_DETECTOR_MODEL="${PARALLAX_DETECTOR_TEST_ROOT}/models/detector_int8.pxq8"
  PARALLAX_DETECTOR_GOLDEN="${CMAKE_CURRENT_SOURCE_DIR}/golden")
gtest_discover_tests(parallax_detector_tests DISCOVERY_MODE PRE_TEST)

# Torch's imported targets are directory-scoped: find it here too.
find_package(Torch QUIET)
if(Torch_FOUND AND TARGET parallax_detector)
  add_executable(parallax_detector_torch_tests quant_bitexact_test.cpp)
  target_link_libraries(parallax_detector_torch_tests PRIVATE parallax_detector GTest::gtest
                        GTest::gtest_main)
  gtest_discover_tests(parallax_detector_torch_tests DISCOVERY_MODE PRE_TEST)
endif()
