adb_add_test(estimate_test
  SOURCES hmm_test.cc labels_test.cc least_squares_test.cc kalman_test.cc pidm_test.cc
          inertia_param_test.cc consistent_estimator_test.cc
          ${PROJECT_SOURCE_DIR}/tests/learn/alloc_counter.cc
  DEPS adb::estimate Threads::Threads
  LABELS estimate)
