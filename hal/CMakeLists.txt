# hal: the interfaces the firmware sees (header-only, plus enum names) and the Linux
# backends. The firmware links parallax_hal only; programs pick a backend library.
# Include paths are rooted at the repository ("hal/clock.hpp", "firmware/can/..."), and
# tests/layout checks that firmware/ never includes sim_hal/ or tools/.
add_library(parallax_hal STATIC strings.cpp)
target_include_directories(parallax_hal PUBLIC ${PROJECT_SOURCE_DIR})

add_library(parallax_hal_linux STATIC
  linux/posix_clock.cpp
  linux/can_error_state.cpp
  linux/socketcan_bus.cpp
  linux/udp_can_bus.cpp
  linux/open_can_bus.cpp)
target_link_libraries(parallax_hal_linux PUBLIC parallax_hal)
