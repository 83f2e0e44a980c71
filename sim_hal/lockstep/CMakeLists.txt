# The simulator's side of lockstep time; the firmware's clock is the HAL backend
# parallax_hal_sim_link (hal/sim_link/lockstep_client.hpp), which also holds the shared layout.
add_library(parallax_sim_lockstep STATIC lockstep_channel.cpp)
target_link_libraries(parallax_sim_lockstep PUBLIC parallax_hal_sim_link parallax_hal)
