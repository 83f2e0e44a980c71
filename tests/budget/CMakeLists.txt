# tests/budget: the deterministic timing-budget check. parallax_stage_probe runs every
# firmware stage once on fixed inputs; check_stage_budgets.sh runs it under callgrind and
# fails when a stage's instruction count (Ir) exceeds its budget in
# firmware/exec/timing_budget.hpp. Host only (renderer, valgrind).
if(NOT TARGET parallax_stereo)
  message(STATUS "tests/budget skipped: parallax_stereo not built")
  return()
endif()
# The stages on fixed inputs, shared with parallax_bench_stages (tests/bench).
add_library(parallax_stage_pipeline STATIC stage_pipeline.cpp)
target_link_libraries(parallax_stage_pipeline PUBLIC parallax_stereo parallax_perception
                      parallax_control parallax_can parallax_hal_linux
                      PRIVATE parallax_sim_render parallax_render_test_worlds)
target_include_directories(parallax_stage_pipeline PUBLIC ${PROJECT_SOURCE_DIR})
if(TARGET parallax_exec)  # the safety supervisor joins the control cycle once it exists
  target_link_libraries(parallax_stage_pipeline PUBLIC parallax_exec)
  target_compile_definitions(parallax_stage_pipeline PUBLIC PARALLAX_PROBE_HAVE_SUPERVISOR=1)
endif()

add_executable(parallax_stage_probe stage_probe.cpp)
target_link_libraries(parallax_stage_probe PRIVATE parallax_stage_pipeline)
target_compile_definitions(parallax_stage_probe PRIVATE
  PARALLAX_MODELS_DIR="${PROJECT_SOURCE_DIR}/models")

find_program(PARALLAX_VALGRIND valgrind)
if(PARALLAX_VALGRIND)
  add_test(NAME stage_instruction_budgets
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_stage_budgets.sh
                   $<TARGET_FILE:parallax_stage_probe> ${CMAKE_CURRENT_BINARY_DIR}/callgrind)
  set_tests_properties(stage_instruction_budgets PROPERTIES TIMEOUT 300)
else()
  message(STATUS "tests/budget: valgrind not found, stage_instruction_budgets not added")
endif()

# Wall time per stage on this host (Google Benchmark; tools/parallax bench runs it).
if(PARALLAX_BUILD_BENCH)
  add_executable(parallax_bench_stages ${CMAKE_CURRENT_SOURCE_DIR}/../bench/stages_bench.cpp)
  target_link_libraries(parallax_bench_stages PRIVATE parallax_stage_pipeline
                        benchmark::benchmark)
  target_compile_definitions(parallax_bench_stages PRIVATE
    PARALLAX_MODELS_DIR="${PROJECT_SOURCE_DIR}/models")
  # One local-map frame (grid, sectors, planner, grid shield) per benchmark iteration, on
  # the probe's frame and on ideal-band clutter, and the planner's worst case.
  add_executable(parallax_bench_local_map ${CMAKE_CURRENT_SOURCE_DIR}/../bench/local_map_bench.cpp)
  target_link_libraries(parallax_bench_local_map PRIVATE parallax_stage_pipeline
                        benchmark::benchmark)
  target_compile_definitions(parallax_bench_local_map PRIVATE
    PARALLAX_MODELS_DIR="${PROJECT_SOURCE_DIR}/models")
endif()
