adb_add_test(compare_test
  SOURCES compare_test.cc
  DEPS adb::compare
  LABELS compare)

# adaptbench compare through the real CLI: synthetic result sets, real benchmark files (when the
# benchmarks are built)
if(TARGET adaptbench)
  set(_adb_sim_bench "")
  if(ADB_BUILD_BENCH)
    set(_adb_sim_bench $<TARGET_FILE:sim_bench>)
  endif()
  add_test(NAME compare_cli
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh $<TARGET_FILE:adaptbench>
                   ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/cli_test_work
                   "${_adb_sim_bench}")
  set_tests_properties(compare_cli PROPERTIES LABELS "compare;cli" TIMEOUT 300)
endif()
