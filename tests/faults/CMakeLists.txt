# Fault injection and the fault matrix (host only).
#   parallax_fault_injection_tests  scenario parsing, the CAN/camera/clock injectors, verdicts
#   fault_matrix.<row>              one lockstep HIL mission per row of fault_matrix.json
#                                   (parallax-hil + parallax-sim --faults + parallax-fw),
#                                   checked against the row's expectation
#   faulted_run_repeats             a mission under five faults, run twice: identical logs
#   fault_matrix.table              runs after the rows: FAULT_TABLE.md in
#                                   ${CMAKE_CURRENT_BINARY_DIR}/matrix; fails unless every
#                                   row has a verdict and it holds
add_executable(parallax_fault_injection_tests fault_injection_test.cpp)
target_link_libraries(parallax_fault_injection_tests PRIVATE parallax_sim_faults
                      parallax_tools_faults GTest::gtest GTest::gtest_main)
gtest_discover_tests(parallax_fault_injection_tests DISCOVERY_MODE PRE_TEST)

if(TARGET parallax-fw)
  set(matrix ${CMAKE_CURRENT_SOURCE_DIR}/fault_matrix.json)
  set(out ${CMAKE_CURRENT_BINARY_DIR}/matrix)
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${matrix})
  file(READ ${matrix} matrix_text)
  string(JSON n_rows LENGTH "${matrix_text}" rows)
  math(EXPR last "${n_rows} - 1")
  foreach(i RANGE ${last})
    string(JSON row GET "${matrix_text}" rows ${i} name)
    add_test(NAME fault_matrix.${row}
             COMMAND parallax-faults run --matrix ${matrix} --out ${out} --row ${row}
                     --models ${PROJECT_SOURCE_DIR}/models --hil $<TARGET_FILE:parallax-hil>
                     --sim $<TARGET_FILE:parallax-sim> --firmware $<TARGET_FILE:parallax-fw>)
    set_tests_properties(fault_matrix.${row} PROPERTIES TIMEOUT 300 FIXTURES_REQUIRED fault_rows)
    # A realtime row's parallax-fw --realtime holds a PM QoS request (cpu-wakeup-latency-us):
    # not at the same time as the test that reads the kernel's aggregate of those requests.
    string(JSON clock ERROR_VARIABLE no_clock GET "${matrix_text}" rows ${i} clock)
    if(NOT no_clock AND clock STREQUAL "realtime")
      set_tests_properties(fault_matrix.${row} PROPERTIES RESOURCE_LOCK cpu_dma_latency)
    endif()
  endforeach()
  add_test(NAME faulted_run_repeats
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/faulted_run_repeats.sh $<TARGET_FILE:parallax-hil>
                   $<TARGET_FILE:parallax-sim> $<TARGET_FILE:parallax-fw> ${PROJECT_SOURCE_DIR}/models
                   ${CMAKE_CURRENT_SOURCE_DIR}/mixed_faults.json ${CMAKE_CURRENT_BINARY_DIR}/repeats)
  set_tests_properties(faulted_run_repeats PROPERTIES TIMEOUT 300)
  add_test(NAME fault_matrix.table COMMAND parallax-faults table --check --matrix ${matrix}
                                            --out ${out})
  set_tests_properties(fault_matrix.table PROPERTIES FIXTURES_CLEANUP fault_rows)
endif()
