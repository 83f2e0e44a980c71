# Perception evaluation (host only; calib3d allowed here and nowhere in the firmware).
if(NOT TARGET parallax_stereo)
  return()
endif()
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs calib3d)
add_library(parallax_eval_cones STATIC cones_eval.cpp)
target_link_libraries(parallax_eval_cones PUBLIC parallax_stereo parallax_heap_monitor
                      opencv_core opencv_imgproc opencv_imgcodecs opencv_calib3d)
