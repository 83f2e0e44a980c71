add_library(parallax_sim_world STATIC world.cpp)
target_link_libraries(parallax_sim_world PUBLIC parallax_hal parallax_config Eigen3::Eigen)
