adb_add_test(common_test
  SOURCES common/args_test.cc common/check_test.cc common/json_io_test.cc common/json_fields_test.cc common/rng_test.cc
          common/terminal_test.cc
  DEPS adb::common)
# no standard-library distribution or shuffle in src/ or bench/ (common/rng.h draws portably)
add_test(NAME common_no_std_distributions
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/common/no_std_distributions.sh ${PROJECT_SOURCE_DIR})
set_tests_properties(common_no_std_distributions PROPERTIES LABELS common)
adb_add_test(stats_test SOURCES stats/stats_test.cc stats/gate_test.cc stats/aggregate_test.cc
  DEPS adb::stats)
add_subdirectory(results)
add_subdirectory(sim)
add_subdirectory(learn)
add_subdirectory(estimate)
add_subdirectory(harness)
if(TARGET adb_render)
  add_subdirectory(render)
endif()
add_subdirectory(compare)
add_subdirectory(report)
add_subdirectory(methods)
