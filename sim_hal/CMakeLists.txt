# sim_hal: the simulated hardware. One library per concept; parallax-sim ties them up.
#   world/   arena, obstacles, JSON files, paper arenas, random feasible worlds, planner
#   plant/   diff-drive ODE plant with DC motors (RK4, Eigen)
#   motor/   emulated motor controllers on the CAN bus
#   render/  stereo camera renderer with ground truth
#   clock/   lockstep and realtime sim clocks
#   ipc/     futex + named shared memory (the two cross-process primitives)
#   camera/  shared-memory camera channel (writer here, HAL reader backend)
#   lockstep/ cross-process lockstep time (simulator server, firmware clock backend)
#   faults/  fault injection from a scenario file (FAULTS.md)
#   runner/  one mission: ties the parts together (parallax-sim = sim_main.cpp + runner)
foreach(part ipc world plant render motor clock camera lockstep faults runner)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt)
    add_subdirectory(${part})
  endif()
endforeach()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/sim_main.cpp)
  add_executable(parallax-sim sim_main.cpp)
  target_link_libraries(parallax-sim PRIVATE parallax_sim parallax_tools_cli)
endif()
