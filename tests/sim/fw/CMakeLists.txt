# parallax-fw against parallax-sim (two processes, lockstep): end-to-end plumbing smoke.
if(TARGET parallax-fw AND TARGET parallax_make_test_policy)
  add_test(NAME fw_lockstep_smoke
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/fw_lockstep_smoke.sh $<TARGET_FILE:parallax-sim>
                   $<TARGET_FILE:parallax-fw> $<TARGET_FILE:parallax_make_test_policy>
                   ${CMAKE_CURRENT_BINARY_DIR}/out)
  set_tests_properties(fw_lockstep_smoke PROPERTIES TIMEOUT 300)
endif()
