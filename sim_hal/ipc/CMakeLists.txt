add_library(parallax_sim_ipc STATIC futex.cpp shared_memory.cpp)
target_link_libraries(parallax_sim_ipc PUBLIC parallax_hal)
