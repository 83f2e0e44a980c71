# hal: the interfaces the firmware sees (header-only, plus enum names) and the Linux
# backends. The firmware links parallax_hal only; programs pick a backend library.
# Include paths are rooted at the repository ("hal/clock.hpp", "firmware/can/..."), and
# tests/layout checks that firmware/ never includes sim_hal/ or tools/.
if(PARALLAX_WERROR)
  add_compile_options(-Werror)  # every target of this folder (CMakeLists.txt: PARALLAX_WERROR)
endif()
add_library(parallax_hal STATIC strings.cpp event.cpp)
target_include_directories(parallax_hal PUBLIC ${PROJECT_SOURCE_DIR})

add_library(parallax_hal_linux STATIC
  linux/posix_clock.cpp
  linux/can_error_state.cpp
  linux/socketcan_bus.cpp
  linux/udp_can_bus.cpp
  linux/open_can_bus.cpp
  linux/v4l2_stereo_camera.cpp
  linux/realtime.cpp
  linux/key_file.cpp
  linux/counter_file.cpp)
target_link_libraries(parallax_hal_linux PUBLIC parallax_hal)

# hal/sim_link: the firmware's link to the simulator (its side of parallax-sim's channels):
# the lockstep clock and the shared-memory stereo camera, plus the futex and shared-memory
# primitives they use. sim_hal's servers (LockstepServer, CameraWriter) include the shared
# layouts from here.
add_library(parallax_hal_sim_link STATIC
  sim_link/futex.cpp
  sim_link/shared_memory.cpp
  sim_link/lockstep_client.cpp
  sim_link/shm_stereo_camera.cpp)
target_link_libraries(parallax_hal_sim_link PUBLIC parallax_hal)

# open_board() (hal/board.hpp): picks the backends from configuration strings.
add_library(parallax_hal_board STATIC board_linux.cpp)
target_link_libraries(parallax_hal_board PUBLIC parallax_hal_linux parallax_hal_sim_link)
