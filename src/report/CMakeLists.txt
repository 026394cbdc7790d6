# The HTML report: reads result JSON through results, writes self-contained pages. Depends on
# results, stats and common only, never on harness, sim or learn (checked in src/CMakeLists.txt).
adb_add_library(report
  SOURCES page.cc results.cc html_report.cc headline.cc paper_figures.cc tables_export.cc
          methods_compared.cc
  DEPS adb::common adb::stats adb::results nlohmann_json::nlohmann_json)
