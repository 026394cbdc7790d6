#pragma once

/// @file
/// A result directory read for the report, through the one reader of src/results
/// (results::ReadResultDir): sweep.json, summary.json and every cell file, checked against the
/// result formats.

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "results/result_dir.h"

namespace adb::report {

/// A cell file that could not be used, or a cell sweep.json lists that has no file.
using results::UnreadableCell;

/// One result directory, as the page builder reads it.
struct Results {
  std::filesystem::path dir;
  nlohmann::json sweep;               ///< sweep.json (null when the directory has none)
  nlohmann::json summary;             ///< summary.json
  std::vector<nlohmann::json> cells;  ///< the valid cell documents, in sweep order where known
  std::vector<UnreadableCell> unreadable;
  /// Cells an interrupted run did not reach (ids; sweep.json's not_run without a file).
  std::vector<std::string> not_run;
  /// Files in cells/ that are no cell of the directory (not listed in sweep.json): skipped.
  std::vector<std::string> foreign;
  /// Where summary.json disagreed with the cells (allow_invalid only; the numbers are the
  /// cells').
  std::vector<std::string> summary_problems;
  int schema_version = 0;
  /// The sweep's name ("default", "paper000-fig6"), or the names of merged sweeps joined by
  /// "+"; empty when unknown.
  std::string sweep_name;
};

/// Reads the result directory `dir` (summary.json and cells/ required). Every number comes from
/// the cells: a summary.json that disagrees with them is an error (listed with allow_invalid).
/// @param allow_invalid  false: any unreadable, invalid or missing cell file is an error; true:
///        such cells are listed in Results::unreadable and left out of the rest. A document of
///        another schema version is an error either way.
/// @throws std::exception (ConfigError, exit 2) naming the file and field: a missing directory
///         or summary.json, a malformed or invalid file, a summary that disagrees with the cells
///         (unless allow_invalid for these two).
Results ReadResults(const std::filesystem::path& dir, bool allow_invalid);

}  // namespace adb::report
