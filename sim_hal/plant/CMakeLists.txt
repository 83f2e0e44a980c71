# The diff-drive plant: DC motors, wheel encoders and the rigid-body kinematics, RK4.
add_library(parallax_sim_plant STATIC
  dc_motor.cpp
  encoder.cpp
  diff_drive_plant.cpp)
target_link_libraries(parallax_sim_plant PUBLIC parallax_config parallax_sim_world Eigen3::Eigen)
