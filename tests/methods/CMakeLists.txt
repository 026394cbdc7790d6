# multi-model and em-separation through real episodes
adb_add_test(methods_test
  SOURCES multi_model_test.cc method_params_test.cc load_estimation_test.cc augmented_test.cc
          pidm_test.cc compare_all_test.cc
          ${PROJECT_SOURCE_DIR}/tests/learn/alloc_counter.cc
  DEPS adb::harness adb::methods Threads::Threads
  LABELS methods)

# bad method parameters in a sweep file: exit 2, the file and the JSON path in the message
if(TARGET adaptbench)
  add_test(NAME methods_bad_params_cli
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/bad_params_cli_test.sh $<TARGET_FILE:adaptbench>
                   ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/bad_params_work)
  # parsing a sweep makes each method once per configuration; under the sanitizers the iiwa14
  # sweep alone takes about 2 min (its figure-eight trajectory solved by IK per probe)
  set_tests_properties(methods_bad_params_cli PROPERTIES LABELS "methods;cli" TIMEOUT 480)
endif()
