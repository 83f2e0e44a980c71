# Smoke test of parallax-eval-perception (20 rendered frames, the Cones pair if present):
# the report has every key and sane values. Wire in from tests/sim/CMakeLists.txt with:
#   add_subdirectory(eval)
if(NOT TARGET parallax-eval-perception)
  return()
endif()
add_test(NAME eval_perception_smoke
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_eval_perception.sh
                 $<TARGET_FILE:parallax-eval-perception> ${CMAKE_CURRENT_BINARY_DIR}/out)
set_tests_properties(eval_perception_smoke PROPERTIES TIMEOUT 60)
