adb_add_test(harness_test
  SOURCES sweep_config_test.cc sweep_test.cc schedule_test.cc method_params_test.cc
  DEPS adb::harness
  LABELS harness)

# the run and merge commands through the real CLI (real episodes on a tiny sweep)
if(TARGET adaptbench)
  add_test(NAME harness_cli
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh $<TARGET_FILE:adaptbench>
                   ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/cli_test_work)
  set_tests_properties(harness_cli PROPERTIES LABELS "harness;cli" TIMEOUT 600)

  # what merge, report, compare and run --resume refuse or set aside (result integrity)
  add_test(NAME harness_integrity_cli
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/integrity_cli_test.sh $<TARGET_FILE:adaptbench>
                   ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/integrity_cli_test_work)
  set_tests_properties(harness_integrity_cli PROPERTIES LABELS "harness;cli" TIMEOUT 600)

  # the bad-input corpus (tests/testdata/sweeps/bad_input): exit 2, file and field, nothing written
  add_test(NAME harness_bad_input_cli
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/bad_input_cli_test.sh $<TARGET_FILE:adaptbench>
                   ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/bad_input_work)
  set_tests_properties(harness_bad_input_cli PROPERTIES LABELS "harness;cli" TIMEOUT 300)

  # assets/sweeps/smoke.json through the CLI, and its outputs against assets/schema
  add_test(NAME harness_smoke_run
           COMMAND $<TARGET_FILE:adaptbench> run --sweep ${PROJECT_SOURCE_DIR}/assets/sweeps/smoke.json
                   --out ${CMAKE_CURRENT_BINARY_DIR}/smoke_out --overwrite)
  add_test(NAME harness_smoke_schema
           COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/validate_schema.py
                   ${CMAKE_CURRENT_BINARY_DIR}/smoke_out)
  set_tests_properties(harness_smoke_run PROPERTIES LABELS "harness;cli" TIMEOUT 600
                       FIXTURES_SETUP harness_smoke)
  set_tests_properties(harness_smoke_schema PROPERTIES LABELS "harness;cli"
                       FIXTURES_REQUIRED harness_smoke)
endif()

# the physics half: trajectories, metrics, load schedules, episode settings and real episodes
adb_add_test(harness_physics_test
  SOURCES trajectory_test.cc metrics_test.cc load_schedule_test.cc episode_config_test.cc episode_test.cc
          episode_settings_test.cc episode_step_test.cc variation_test.cc
          ${PROJECT_SOURCE_DIR}/tests/learn/alloc_counter.cc
          snapshots_test.cc
  DEPS adb::harness adb::methods
  LABELS harness)

# continuous estimates: their truth, their scores and toy estimators written against the
# Method interface
adb_add_test(harness_estimates_test
  SOURCES estimate_metrics_test.cc estimate_truth_test.cc estimate_episode_test.cc
          ${PROJECT_SOURCE_DIR}/tests/learn/alloc_counter.cc
  DEPS adb::harness
  LABELS harness)
