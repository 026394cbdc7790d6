#pragma once

/// @file
/// A result directory read for the report: sweep.json, summary.json and every cell file,
/// checked against the formats in assets/schema (required keys, their types, schema_version).

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace adb::report {

/// A cell file that could not be used, or a cell sweep.json lists that has no file.
struct UnreadableCell {
  std::string file;   ///< path of the cell file
  std::string error;  ///< what is wrong, with the JSON path of the offending field
};

/// One result directory.
struct Results {
  std::filesystem::path dir;
  nlohmann::json sweep;    ///< sweep.json (null when the directory has none)
  nlohmann::json summary;  ///< summary.json
  std::vector<nlohmann::json> cells;  ///< the valid cell files, in sweep order where known
  std::vector<UnreadableCell> unreadable;
  int schema_version = 0;
  /// The sweep's name ("default", "paper000-fig6"), or the names of merged sweeps joined by
  /// "+"; empty when unknown.
  std::string sweep_name;
};

/// Checks one parsed cell document; returns the problems found (empty when it is usable).
/// Each message starts with the JSON path of the field, e.g. "/labels/robot: must be a string".
std::vector<std::string> ValidateCell(const nlohmann::json& cell);

/// Reads the result directory `dir`.
/// @param allow_invalid  false: any unreadable, invalid or missing cell file, or cells of mixed
///        schema versions, is an error; true: such cells are listed in Results::unreadable and
///        left out of the rest.
/// @throws std::exception (ConfigError, exit 2) naming the file and field: a missing directory
///         or summary.json, a malformed or invalid file (unless allow_invalid for cells).
Results ReadResults(const std::filesystem::path& dir, bool allow_invalid);

}  // namespace adb::report
