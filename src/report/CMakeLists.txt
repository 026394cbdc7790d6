# The HTML report: reads result JSON, writes self-contained pages (never links sim or learn).
adb_add_library(report
  SOURCES page.cc
  DEPS adb::common nlohmann_json::nlohmann_json)
