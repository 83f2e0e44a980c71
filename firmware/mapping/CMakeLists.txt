# firmware/mapping: the rolling occupancy grid around the robot (ray casting from the stereo
# depths, decay, recentring), the sector distances read from it (docs/occupancy-grid.md), the
# subgoal planner, the person tracker (person_tracker.hpp) and its memory of walks
# (walk_memory.hpp), the per-frame local map and the action shield against the grid
# (grid_shield.hpp, on firmware/control's rollout; both are in the services layer) and the
# grid's snapshots and files for the mission's map (grid_snapshot.hpp).
# Wired in by firmware/CMakeLists.txt.
add_library(parallax_mapping STATIC
  occupancy_grid.cpp
  grid_sectors.cpp
  subgoal_planner.cpp
  person_tracker.cpp
  people_forecast.cpp
  walk_memory.cpp
  people_sectors.cpp
  local_map.cpp
  grid_shield.cpp
  grid_snapshot.cpp)
target_include_directories(parallax_mapping PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(parallax_mapping PUBLIC parallax_config parallax_control)
