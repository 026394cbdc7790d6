# Comparing result sets and benchmark files with a statistical gate, and the history of nightly runs.
adb_add_library(compare
  SOURCES compare.cc history.cc history_page.cc
  DEPS adb::common adb::stats adb::harness adb::report)
