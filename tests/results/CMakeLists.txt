adb_add_test(results_test
  SOURCES document_test.cc result_dir_test.cc summary_test.cc metric_registry_test.cc
          summary_switches_test.cc bounds_test.cc series_file_test.cc store_test.cc
  DEPS adb::results
  LABELS results)

# the bound rule on paper001-stationary with 2, 3 and 5 seeds through the real CLI (runs of 22-34,
# 32-52 and 56-60 s with --jobs 2, 161 s for the test, measured on the 2-core machine while other
# builds ran; expect less on an idle one); Release only: under the sanitizers it would take most of
# the CI budget, and the rule is also tested on synthetic groups in results_test
if(TARGET adaptbench AND CMAKE_BUILD_TYPE STREQUAL "Release")
  add_test(NAME results_intervals_sweep
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/intervals_sweep_test.sh
                   $<TARGET_FILE:adaptbench> ${PROJECT_SOURCE_DIR}
                   ${CMAKE_CURRENT_BINARY_DIR}/intervals_sweep_work)
  set_tests_properties(results_intervals_sweep PROPERTIES LABELS "results;cli" TIMEOUT 900)
endif()

# SIGKILL during run at 10 random points of the smoke sweep: the store and the cell files agree
# after --resume
if(TARGET adaptbench)
  add_test(NAME results_store_kill
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/store_kill_test.sh $<TARGET_FILE:adaptbench>
                   ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/store_kill_work)
  set_tests_properties(results_store_kill PROPERTIES LABELS "results;cli" TIMEOUT 600)
  if(ADB_SANITIZE)
    # a repetition test (tests/sanitizers.h): 3 kills under the sanitizers, 10 in the release build
    set_tests_properties(results_store_kill PROPERTIES ENVIRONMENT ADB_STORE_KILLS=3)
  endif()
endif()
