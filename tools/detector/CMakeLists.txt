# tools/detector: the YOLOv8-family detector's training / quantisation / export tool
# (libtorch from Debian's libtorch-dev). The torch-free part (dataset reader, augmentation,
# float decode, mAP, PNG plots) always builds; the rest only when Torch is found.
get_filename_component(PARALLAX_DETECTOR_ROOT "${CMAKE_CURRENT_SOURCE_DIR}/../.." ABSOLUTE)

add_library(parallax_detector_eval STATIC detector_eval.cpp)
target_include_directories(parallax_detector_eval PUBLIC ${PARALLAX_DETECTOR_ROOT})
target_link_libraries(parallax_detector_eval PUBLIC parallax_perception opencv_core opencv_imgproc
                      opencv_imgcodecs)
target_compile_features(parallax_detector_eval PUBLIC cxx_std_20)

find_package(Torch QUIET)
if(Torch_FOUND)
  add_library(parallax_detector STATIC detector_model.cpp quant_model.cpp)
  target_link_libraries(parallax_detector PUBLIC ${TORCH_LIBRARIES} parallax_detector_eval
                        parallax_perception_writer parallax_perception)
  # libtorch's headers are not -Wshadow/-Wconversion/-Wpedantic clean.
  target_compile_options(parallax_detector PUBLIC -Wno-shadow -Wno-conversion -Wno-pedantic)

  find_package(nlohmann_json 3 REQUIRED)
  add_executable(parallax-train-detector train_main.cpp)
  target_link_libraries(parallax-train-detector PRIVATE parallax_detector nlohmann_json::nlohmann_json
                        parallax_tools_cli)
else()
  message(STATUS "tools/detector: Torch not found, parallax-train-detector is not built")
endif()
