# parallax-fw: the controller program. The composition root includes only hal/ interfaces
# (hal/board.hpp, hal/realtime.hpp) and firmware/ headers; the backends come in by linking
# parallax_hal_board (hal/board_linux.cpp: hal/linux + hal/sim_link).
if(NOT TARGET parallax_app)
  return()
endif()
find_package(nlohmann_json 3 REQUIRED)  # the --config file (init only)
# Parameters (the table, parser, config file, help), configuration from them, outcome
# classification and the report: init/exit time only, a library so the tests can use them.
add_library(parallax_fw_support STATIC fw_params.cpp fw_options.cpp fw_config.cpp
                                       fw_outcome.cpp fw_report.cpp)
target_compile_definitions(parallax_fw_support PRIVATE
                           PARALLAX_MODELS_DIR="${PROJECT_SOURCE_DIR}/models")
target_link_libraries(parallax_fw_support PUBLIC parallax_app parallax_hal
                      PRIVATE nlohmann_json::nlohmann_json)

# The wiring and the run (hal/ interfaces only; the program links the backends).
add_library(parallax_fw_mission STATIC fw_mission.cpp)
target_link_libraries(parallax_fw_mission PUBLIC parallax_fw_support parallax_app
                      parallax_telemetry parallax_hal)

add_executable(parallax-fw fw_main.cpp)
target_link_libraries(parallax-fw PRIVATE parallax_fw_mission parallax_fw_support parallax_app
                      parallax_telemetry parallax_hal_board parallax_heap_monitor)
# --dds: the DDS sink beside the JSON-lines one (firmware/telemetry/dds), where it is built.
if(TARGET parallax_dds_sink)
  target_compile_definitions(parallax_fw_support PRIVATE
                             PARALLAX_DDS_LOOPBACK_XML="${PARALLAX_DDS_LOOPBACK_XML}")
  target_compile_definitions(parallax-fw PRIVATE PARALLAX_FW_DDS=1)
  target_link_libraries(parallax-fw PRIVATE parallax_dds_sink)
endif()
