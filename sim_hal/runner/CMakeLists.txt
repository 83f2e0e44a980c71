add_library(parallax_sim STATIC sim_runner.cpp sim_robot.cpp sim_report.cpp sim_dump.cpp)
target_link_libraries(parallax_sim PUBLIC parallax_sim_world parallax_sim_plant parallax_sim_motor
                      parallax_sim_render parallax_sim_camera parallax_sim_lockstep
                      parallax_sim_clock parallax_sim_faults parallax_hal_linux parallax_can nlohmann_json::nlohmann_json)
