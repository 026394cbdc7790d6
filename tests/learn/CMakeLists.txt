adb_add_test(learn_test
  SOURCES lwpr_test.cc lwpr_config_test.cc spgp_test.cc learn_command_test.cc alloc_counter.cc
  DEPS adb::learn Threads::Threads
  LABELS learn)
