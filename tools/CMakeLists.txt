# tools: host-only programs and libraries (DBC reader, CAN nodes, later training and
# evaluation). They may use firmware/ libraries; the firmware never uses them.
add_library(parallax_tools_can STATIC can/dbc.cpp can/describe.cpp)
target_link_libraries(parallax_tools_can PUBLIC parallax_can)

add_executable(parallax-cannode can/cannode_main.cpp)
target_link_libraries(parallax-cannode PRIVATE parallax_tools_can parallax_can parallax_hal_linux)
