# Comparing result sets and benchmark files with a statistical gate, and the history of nightly
# runs. Reads results only: depends on results, stats, common and report (its page writer),
# never on harness, sim or the other physics libraries (checked in src/CMakeLists.txt).
adb_add_library(compare
  SOURCES compare.cc history.cc history_page.cc
  DEPS adb::common adb::stats adb::results adb::report)
