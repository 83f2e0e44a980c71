# Simulator tests and benchmarks, one folder per sim_hal part.
foreach(part ipc world plant render motor clock camera lockstep runner)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt)
    add_subdirectory(${part})
  endif()
endforeach()
add_subdirectory(stereo)
add_subdirectory(fw)
add_subdirectory(eval)
