# tools/hil: host-in-the-loop missions (parallax-hil). The library holds what the tests
# exercise without processes: the report merger, telemetry parsing and the pictures.
add_library(parallax_tools_hil STATIC
  child_process.cpp
  json_lines.cpp
  json_lookup.cpp
  telemetry.cpp
  report_merge.cpp
  hil_plots.cpp
  grid_file.cpp
  mission.cpp
  tool_files.cpp)
target_link_libraries(parallax_tools_hil PUBLIC parallax_sim_world parallax_config parallax_hal_sim_link
                      parallax_hal_linux
                      nlohmann_json::nlohmann_json ${OpenCV_LIBS})
target_include_directories(parallax_tools_hil PUBLIC ${PROJECT_SOURCE_DIR})

add_executable(parallax-hil hil_main.cpp)
target_link_libraries(parallax-hil PRIVATE parallax_tools_hil parallax_tools_cli)
