# tools/faults: the fault matrix runner (parallax-faults; sim_hal/faults/FAULT_MATRIX.md).
add_library(parallax_tools_faults STATIC fault_matrix.cpp)
target_link_libraries(parallax_tools_faults PUBLIC nlohmann_json::nlohmann_json)
target_include_directories(parallax_tools_faults PUBLIC ${PROJECT_SOURCE_DIR})

add_executable(parallax-faults faults_main.cpp)
target_link_libraries(parallax-faults PRIVATE parallax_tools_faults parallax_tools_hil parallax_tools_cli)
