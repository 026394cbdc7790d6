#pragma once

/// @file
/// Reading a result directory (`sweep.json`, `summary.json`, `cells/*.json`): the one reader
/// that `run --resume`, `merge`, `report`, `compare` and `history` use. Every document is
/// checked (document.h) and one of another schema version is refused with the same message
/// everywhere.

#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "results/document.h"

namespace adb::results {

/// Reads and checks one cell file.
/// @throws ConfigError naming the file and the JSON path: malformed JSON, an invalid cell, another
///         schema version.
CellDocument ReadCellFile(const std::filesystem::path& file);

/// Reads and checks a sweep.json.
/// @throws ConfigError naming the file and the JSON path.
SweepIndex ReadSweepIndexFile(const std::filesystem::path& file);

/// How ReadResultDir treats what it finds.
struct ReadOptions {
  /// false: an unreadable, invalid or missing cell file is an error; true: such cells are
  /// listed in ResultDir::unreadable and left out. A cell of another schema version is an error
  /// either way.
  bool allow_invalid = false;
  bool require_summary = true;  ///< summary.json must be there (else it is read when present)
  bool require_index = false;   ///< sweep.json must be there
  /// Only the cells sweep.json lists (else every *.json under cells/).
  bool listed_only = false;
  /// Appended to the message of a cell sweep.json lists that has no file.
  std::string missing_hint = " (an unfinished run? run it again with --resume)";
  /// Appended to the message of an invalid cell file.
  std::string invalid_hint;
  /// Recompute the summary from the cells and check summary.json against it (when present):
  /// a summary edited, copied from another run or left behind by a deleted cell is an error
  /// naming its first differing field (with allow_invalid: listed in ResultDir::summary_problems).
  /// Either way ResultDir::summary is then the one the cells give.
  bool verify_summary = true;
};

/// A cell read from its file.
struct CellFile {
  std::filesystem::path file;
  CellDocument doc;
};

/// A cell file that could not be used, or a cell sweep.json lists that has no file.
struct UnreadableCell {
  std::string file;   ///< path of the cell file
  std::string error;  ///< what is wrong, with the JSON path of the offending field
};

/// One result directory.
struct ResultDir {
  std::filesystem::path dir;
  std::optional<SweepIndex> index;         ///< sweep.json, when present
  nlohmann::json index_json;               ///< as read (null when absent)
  std::optional<SummaryDocument> summary;  ///< summary.json, when present
  nlohmann::json summary_json;             ///< as read (null when absent)
  std::vector<CellFile> cells;  ///< in sweep.json's order where it lists them, then by name
  std::vector<UnreadableCell> unreadable;
  /// Cells sweep.json lists as not reached by an interrupted run, that have no file (ids).
  std::vector<std::string> not_run;
  /// The sweep's name ("default"), or the names of merged sweeps joined by "+"; "" if unknown.
  std::string sweep_name;
  /// Files in cells/ that are no cell of this directory (not listed in sweep.json, or not
  /// `<id>.json`): never read, named here so that every reader can say it skipped them.
  std::vector<std::filesystem::path> foreign;
  /// Where summary.json disagreed with its cells (verify_summary with allow_invalid), as
  /// "<file>: <JSON path>: <what>"; `summary` holds what the cells give.
  std::vector<std::string> summary_problems;
};

/// The summary of the cells of `dir` as a run or merge writes it (results::Summarize over the
/// cells in their order, labelled with `sweep_name` and `sweep_id`, with the not-applicable
/// groups of sweep.json). The documents are moved out of `dir` and back.
SummaryDocument DeriveSummary(ResultDir& dir, const nlohmann::json& sweep_name,
                              const nlohmann::json& sweep_id);

/// The first difference between two summaries (groups matched by their labels, cell lists by
/// id; numbers exactly; a field `stored` leaves out is no difference): its path ("/groups/<robot
/// method load noise>/metrics/<m>/mean") and what differs; nullopt when they agree.
std::optional<std::pair<std::string, std::string>> SummaryDifference(const nlohmann::json& stored,
                                                                     const nlohmann::json& derived);

/// True when `dir` holds results of 'adaptbench run' or 'merge' (sweep.json, summary.json or
/// cell files).
bool HoldsResults(const std::filesystem::path& dir);

/// Refuses (ConfigError naming `option`) an output path that is one of a result directory's
/// own files: sweep.json, summary.json, results.sqlite, its lock, or anything under its cells/,
/// snapshots/ or set_aside/, or the result directory itself.
void CheckNotResultFile(const std::filesystem::path& out, const std::string& option);

/// Reads the result directory `dir`. Cells with the labels and seed of another cell are refused
/// (they would mix in one summary group), as is a cell whose id is not its file name. Files in
/// cells/ that sweep.json does not list are foreign: skipped and named in ResultDir::foreign.
/// summary.json is checked against the cells (ReadOptions::verify_summary).
/// @throws ConfigError (exit 2) naming the file and field: a missing directory, cells/ or
///         (when required) summary.json or sweep.json, a malformed or invalid file (unless
///         allow_invalid, for cells), a document of another schema version.
ResultDir ReadResultDir(const std::filesystem::path& dir, const ReadOptions& options = {});

}  // namespace adb::results
