# The result format: the typed cell, summary and sweep.json documents, the one reader of a result
# directory, the summary over seeds, the metric registry and which methods are bounds
# (bounds.h), the series files (series_file.h) and the result store in SQLite (store.h, over the
# small wrapper sqlite.h). Depends on common and stats only (never on sim, harness, learn or render).
adb_add_library(results
  SOURCES document.cc result_dir.cc summary.cc metric_registry.cc bounds.cc series_file.cc
          sqlite.cc store.cc
  DEPS adb::common adb::stats nlohmann_json::nlohmann_json SQLite::SQLite3 ZLIB::ZLIB)
