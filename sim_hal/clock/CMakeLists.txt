# Simulated clocks behind hal::Clock: lockstep (time owned by the simulator) and realtime.
add_library(parallax_sim_clock STATIC
  lockstep_clock.cpp
  realtime_clock.cpp)
target_link_libraries(parallax_sim_clock PUBLIC parallax_hal Threads::Threads)
