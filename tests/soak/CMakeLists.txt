# parallax-soak as a batch evaluator (host only; needs parallax-fw and the shipped models).
#   soak_batch   two short clutter missions and two random ones through parallax-hil: the
#                summary's outcome rates, time to goal and path ratio agree with its
#                per-mission records; --worlds specs that are no world family are refused
if(TARGET parallax-fw)
  add_test(NAME soak_batch
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/soak_batch_test.sh $<TARGET_FILE:parallax-soak>
                   $<TARGET_FILE:parallax-hil> $<TARGET_FILE:parallax-sim>
                   $<TARGET_FILE:parallax-fw> ${PROJECT_SOURCE_DIR}/models
                   ${CMAKE_CURRENT_BINARY_DIR}/out)
  set_tests_properties(soak_batch PROPERTIES TIMEOUT 120)
endif()
