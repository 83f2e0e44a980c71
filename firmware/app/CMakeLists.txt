# firmware/app: the firmware application — the control and perception/decision tasks that
# parallax-fw (firmware/main) schedules. Needs the stereo library (OpenCV core/imgproc);
# skipped where that is unavailable.
if(NOT TARGET parallax_stereo)
  message(WARNING "parallax_app skipped: parallax_stereo is not available")
  return()
endif()
add_library(parallax_app STATIC control_task.cpp perception_task.cpp model_store.cpp)
target_include_directories(parallax_app PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(parallax_app PUBLIC parallax_exec parallax_telemetry parallax_can
                      parallax_control parallax_config parallax_perception parallax_stereo
                      parallax_frame_pipeline parallax_mapping
                      parallax_hal)
