# tools/dqn: the DQN environment (world + fast plant + observation sources, no libtorch),
# the libtorch trainer, the classical baselines and the parallax-dqn program
# (train-dqn, eval-policy, export). Wired in by tools/CMakeLists.txt.
add_library(parallax_dqn_env STATIC
  kinematic_plant.cpp
  observation.cpp
  env.cpp
  baselines.cpp
  vo_controller.cpp
  space_time_planner.cpp
  evaluate.cpp
  plots.cpp
  rendered_observation.cpp
  observation_gap.cpp)
target_link_libraries(parallax_dqn_env PUBLIC parallax_control parallax_config parallax_sim_world
                      parallax_sim_render parallax_frame_pipeline
                      Eigen3::Eigen Threads::Threads ${OpenCV_LIBS})
target_include_directories(parallax_dqn_env PUBLIC ${PROJECT_SOURCE_DIR})

find_package(Torch QUIET)
if(Torch_FOUND)
  add_library(parallax_dqn_trainer STATIC trainer.cpp export.cpp)
  target_link_libraries(parallax_dqn_trainer PUBLIC parallax_dqn_env ${TORCH_LIBRARIES}
                        nlohmann_json::nlohmann_json)
  # libtorch's headers are not -Wshadow/-Wconversion clean; ours are.
  target_include_directories(parallax_dqn_trainer SYSTEM PUBLIC ${TORCH_INCLUDE_DIRS})
  add_executable(parallax-dqn dqn_main.cpp)
  target_link_libraries(parallax-dqn PRIVATE parallax_dqn_trainer parallax_tools_cli)
else()
  message(STATUS "libtorch not found: parallax-dqn (training) is not built")
endif()
