# Emulated motor-controller CAN nodes (velocity PI on the plant's motors).
add_library(parallax_sim_motor STATIC
  pi_controller.cpp
  speed_estimator.cpp
  motor_controller_config.cpp
  motor_controller.cpp
  secoc_state.cpp)
target_link_libraries(parallax_sim_motor PUBLIC parallax_sim_plant parallax_can parallax_hal)
