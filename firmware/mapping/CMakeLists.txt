# firmware/mapping: the rolling occupancy grid around the robot (ray casting from the stereo
# depths, decay, recentring) and the sector distances read from it (docs/occupancy-grid.md).
# Depends on firmware/config only. Wired in by firmware/CMakeLists.txt.
add_library(parallax_mapping STATIC
  occupancy_grid.cpp
  grid_sectors.cpp
  subgoal_planner.cpp
  local_map.cpp)
target_include_directories(parallax_mapping PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(parallax_mapping PUBLIC parallax_config)
