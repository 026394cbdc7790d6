adb_add_test(harness_test
  SOURCES sweep_config_test.cc sweep_test.cc
  DEPS adb::harness
  LABELS harness)

# the run and merge commands through the real CLI (real episodes on a tiny sweep)
if(TARGET adaptbench)
  add_test(NAME harness_cli
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh $<TARGET_FILE:adaptbench>
                   ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/cli_test_work)
  set_tests_properties(harness_cli PROPERTIES LABELS "harness;cli" TIMEOUT 600)
endif()

# the physics half: trajectories, metrics, load schedules, episode settings and real episodes
adb_add_test(harness_physics_test
  SOURCES trajectory_test.cc metrics_test.cc load_schedule_test.cc episode_config_test.cc episode_test.cc
  DEPS adb::harness adb::methods
  LABELS harness)
