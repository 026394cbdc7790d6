adb_add_test(results_test
  SOURCES document_test.cc result_dir_test.cc summary_test.cc metric_registry_test.cc
          bounds_test.cc
  DEPS adb::results
  LABELS results)
