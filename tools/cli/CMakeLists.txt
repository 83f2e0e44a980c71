# tools/cli: the command-line layer every tool and parallax-sim share (over CLI11).
add_library(parallax_tools_cli STATIC cli.cpp)
target_link_libraries(parallax_tools_cli PUBLIC CLI11::CLI11)
target_include_directories(parallax_tools_cli PUBLIC ${PROJECT_SOURCE_DIR})
