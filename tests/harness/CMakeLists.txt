adb_add_test(harness_test
  SOURCES sweep_config_test.cc sweep_test.cc
  DEPS adb::harness
  LABELS harness)
