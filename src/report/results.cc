// Reading a result directory for the report.

#include "report/results.h"

#include <utility>

#include "common/config_error.h"
#include "results/series_file.h"

namespace adb::report {

Results ReadResults(const std::filesystem::path& dir, bool allow_invalid) {
  results::ReadOptions options;
  options.allow_invalid = allow_invalid;
  options.invalid_hint = "; --allow-invalid writes a report that lists such cells";
  options.missing_hint = " (an unfinished run? --allow-invalid writes a report that lists it)";
  // every number from the cells: a disagreeing summary.json is an error, or listed
  results::ResultDir in = results::ReadResultDir(dir, options);
  Results r;
  r.dir = dir;
  r.sweep = std::move(in.index_json);
  r.summary = std::move(in.summary_json);
  r.schema_version = in.summary->schema_version;
  r.sweep_name = std::move(in.sweep_name);
  r.unreadable = std::move(in.unreadable);
  r.not_run = std::move(in.not_run);
  r.summary_problems = std::move(in.summary_problems);
  for (const std::filesystem::path& f : in.foreign) {
    r.foreign.push_back(f.string());
    // the page names them with the files it could not use
    r.unreadable.push_back({f.string(),
                            "foreign: not a cell of this directory (sweep.json does "
                            "not list it), skipped"});
  }
  r.cells.reserve(in.cells.size());
  for (const results::CellFile& c : in.cells) {
    nlohmann::json cell = c.doc.ToJson();
    try {
      cell["series"] = results::LoadSeries(c.file, c.doc);
    } catch (const ConfigError& e) {
      if (!allow_invalid) throw;
      r.unreadable.push_back({c.file.string(), e.what()});
      continue;
    }
    r.cells.push_back(std::move(cell));
  }
  if (r.cells.empty() && r.unreadable.empty()) {
    throw ConfigError((dir / "cells").string(), "", "no cell files");
  }
  return r;
}

}  // namespace adb::report
