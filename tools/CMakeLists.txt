# tools: host-only programs and libraries (DBC reader, CAN nodes, later training and
# evaluation). They may use firmware/ libraries; the firmware never uses them.
add_subdirectory(cli)
add_library(parallax_tools_can STATIC can/dbc.cpp can/describe.cpp)
target_link_libraries(parallax_tools_can PUBLIC parallax_can)

add_executable(parallax-cannode can/cannode_main.cpp)
target_link_libraries(parallax-cannode PRIVATE parallax_tools_can parallax_can parallax_hal_linux
                      parallax_tools_cli)

# The scripted driver (stand-in for the firmware on the bus, and a classical reference).
add_executable(parallax-drive drive/drive_main.cpp drive/pure_pursuit.cpp)
target_link_libraries(parallax-drive PRIVATE parallax_can parallax_control parallax_config
                      parallax_hal_linux parallax_sim_world parallax_sim_lockstep Eigen3::Eigen
                      parallax_tools_cli)

add_executable(parallax-candecode can/candecode_main.cpp)
target_link_libraries(parallax-candecode PRIVATE parallax_tools_can parallax_can parallax_hal_linux
                      parallax_tools_cli)

# Detector dataset generation (Ultralytics YOLO layout) from random rendered worlds.
add_library(parallax_tools_dataset STATIC dataset/dataset_writer.cpp)
target_link_libraries(parallax_tools_dataset PUBLIC parallax_sim_render ${OpenCV_LIBS})
add_executable(parallax-gen-dataset dataset/gen_dataset_main.cpp)
target_link_libraries(parallax-gen-dataset PRIVATE parallax_tools_dataset parallax_sim_world
                      parallax_sim_render parallax_tools_cli)
add_subdirectory(perception_eval)
add_subdirectory(dqn)
add_subdirectory(detector)
if(PARALLAX_WITH_DDS)
  add_subdirectory(monitor)
endif()
add_subdirectory(hil)
add_subdirectory(faults)
add_subdirectory(soak)
add_subdirectory(latency)
