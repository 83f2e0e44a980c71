# Perception evaluation (host only; calib3d allowed here and nowhere in the firmware).
if(NOT TARGET parallax_stereo)
  return()
endif()
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs calib3d)
add_library(parallax_eval_cones STATIC cones_eval.cpp)
target_link_libraries(parallax_eval_cones PUBLIC parallax_stereo parallax_heap_monitor
                      opencv_core opencv_imgproc opencv_imgcodecs opencv_calib3d)

# parallax-eval-perception: detector (int8 engine; fp32 libtorch model with --run when Torch
# is found), stereo distances on rendered frames and the Cones scores in one report.
add_executable(parallax-eval-perception eval_perception_main.cpp layer_profile.cpp)
target_link_libraries(parallax-eval-perception PRIVATE parallax_eval_cones parallax_detector_eval
                      parallax_tools_cli
                      parallax_tools_dataset parallax_sim_render parallax_sim_world
                      parallax_perception parallax_stereo)
target_include_directories(parallax-eval-perception PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(parallax-eval-perception PRIVATE
                           PARALLAX_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
find_package(Torch QUIET)
if(Torch_FOUND)
  find_package(nlohmann_json 3 REQUIRED)
  target_link_libraries(parallax-eval-perception PRIVATE parallax_detector
                        nlohmann_json::nlohmann_json)
  target_compile_definitions(parallax-eval-perception PRIVATE PARALLAX_EVAL_TORCH=1)
endif()
