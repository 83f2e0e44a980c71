# Host tests of parallax_stereo: the simulator's renderer (ground-truth depth) and the real
# Middlebury Cones pair, with OpenCV's StereoBM / StereoSGBM (calib3d, host only) printed
# next to ours. Wire in from tests/sim/CMakeLists.txt with:  add_subdirectory(stereo)
if(NOT TARGET parallax_stereo)
  return()
endif()
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs calib3d)
add_executable(parallax_sim_stereo_tests
  rendered_depth_test.cpp
  cones_test.cpp)
target_link_libraries(parallax_sim_stereo_tests PRIVATE parallax_stereo parallax_sim_render
                      parallax_render_test_worlds parallax_heap_monitor parallax_eval_cones
                      opencv_core opencv_imgproc opencv_imgcodecs opencv_calib3d
                      GTest::gtest GTest::gtest_main)
target_include_directories(parallax_sim_stereo_tests PRIVATE ${PROJECT_SOURCE_DIR})
# shared/ lies beside the checkout (as on the developers' machines and in CI).
set(PARALLAX_CONES_DIR "${PROJECT_SOURCE_DIR}/../shared/data/middlebury-cones" CACHE PATH
    "Middlebury 2003 Cones, quarter size (left.png, right.png, disp_left.png); skipped if absent")
target_compile_definitions(parallax_sim_stereo_tests PRIVATE
  PARALLAX_CONES_DIR="${PARALLAX_CONES_DIR}")
gtest_discover_tests(parallax_sim_stereo_tests DISCOVERY_MODE PRE_TEST)
