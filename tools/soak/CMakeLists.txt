# tools/soak: parallax-soak, lockstep HIL missions one after another on a world family,
# for hours of simulated time or N missions (not in CI).
add_executable(parallax-soak soak_main.cpp)
target_link_libraries(parallax-soak PRIVATE parallax_tools_hil parallax_tools_cli nlohmann_json::nlohmann_json
                      ${OpenCV_LIBS})
