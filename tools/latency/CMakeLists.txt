# tools/latency: parallax-latency, the firmware's realtime timing against its budget table
# (firmware/exec/timing_budget.hpp); `tools/parallax latency`.
add_library(parallax_tools_latency STATIC latency_report.cpp latency_plot.cpp)
target_link_libraries(parallax_tools_latency PUBLIC nlohmann_json::nlohmann_json ${OpenCV_LIBS})
target_include_directories(parallax_tools_latency PUBLIC ${PROJECT_SOURCE_DIR})
add_executable(parallax-latency latency_main.cpp)
target_link_libraries(parallax-latency PRIVATE parallax_tools_latency parallax_tools_hil parallax_tools_cli)
