adb_add_test(compare_test
  SOURCES compare_test.cc history_test.cc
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

# ci/slurm/ on a real one-node Slurm cluster on localhost (ci/slurm_local_test.sh, about 20 s):
# release builds only; skipped (exit 77) unless run as root with slurm-wlm and munge installed
if(TARGET adaptbench AND CMAKE_BUILD_TYPE STREQUAL "Release")
  add_test(NAME slurm_local
           COMMAND bash ${PROJECT_SOURCE_DIR}/ci/slurm_local_test.sh --no-install
                   --bin $<TARGET_FILE:adaptbench> --work ${CMAKE_CURRENT_BINARY_DIR}/slurm_test)
  set_tests_properties(slurm_local PROPERTIES LABELS "slurm;cli" TIMEOUT 900 SKIP_RETURN_CODE 77)
endif()

# ci/nightly.sh on the smoke sweep and one benchmark, against this build (release builds with
# the benchmarks only)
if(TARGET adaptbench AND ADB_BUILD_BENCH AND CMAKE_BUILD_TYPE STREQUAL "Release")
  add_test(NAME nightly_script
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/nightly_test.sh ${PROJECT_SOURCE_DIR}
                   ${CMAKE_BINARY_DIR} ${CMAKE_CURRENT_BINARY_DIR}/nightly_test)
  set_tests_properties(nightly_script PROPERTIES LABELS "compare;cli" TIMEOUT 600)
endif()

# adaptbench history on a synthetic history, and its page in headless Chromium
if(TARGET adaptbench)
  set(_adb_history_work ${CMAKE_CURRENT_BINARY_DIR}/history_test)
  add_test(NAME history_cli
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/history_cli_test.sh $<TARGET_FILE:adaptbench>
                   ${PROJECT_SOURCE_DIR} ${_adb_history_work})
  set_tests_properties(history_cli PROPERTIES LABELS "compare;cli" TIMEOUT 300
                       FIXTURES_SETUP history_page)
  include(AdbBrowserTest)
  adb_add_browser_test(history_page_browser PAGE ${_adb_history_work}/page/index.html CHARTS 6
                       FIXTURES history_page)
endif()
