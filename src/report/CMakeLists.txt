# The HTML report: reads result JSON, writes self-contained pages (never links sim or learn).
adb_add_library(report
  SOURCES page.cc results.cc html_report.cc
  DEPS adb::common adb::stats nlohmann_json::nlohmann_json)
