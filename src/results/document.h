#pragma once

/// @file
/// The documents of a result directory, typed: a cell (`cells/<id>.json`,
/// assets/schema/cell.schema.json), the summary over seeds (`summary.json`,
/// summary.schema.json) and the index of the directory (`sweep.json`, sweep_index.schema.json),
/// each with ToJson and a validating FromJson, and the one schema version they all carry.

#include <cstdint>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace adb::results {

/// The version of the cell, summary and sweep.json formats (and of their JSON schemas).
inline constexpr int kSchemaVersion = 3;

/// The problem with a document's "schema_version", or nullopt when it is kSchemaVersion:
/// "/schema_version: <value> is not supported (this adaptbench reads version 3)", or
/// "/schema_version: missing (required)" when the document has none.
std::optional<std::string> SchemaVersionProblem(const nlohmann::json& doc);

/// Refuses a document of another schema version, the same way wherever a result file is read
/// (run --resume, merge, report, compare, history).
/// @throws ConfigError(file, "/schema_version", "<value> is not supported (this adaptbench reads
///         version 3)") (exit 2).
void CheckSchemaVersion(const nlohmann::json& doc, const std::string& file);

/// How a cell is grouped in the summary.
struct CellLabels {
  std::string robot, method, load, noise;
  bool operator==(const CellLabels&) const = default;
};

/// The series file a cell names (series_file.h): "<id>.series" beside the cell's JSON.
struct SeriesFileRef {
  std::string name;         ///< the file name, in the cell's directory
  std::uint64_t bytes = 0;  ///< its size
  std::string crc32;        ///< CRC-32 of the whole file, 8 lowercase hex digits
  bool operator==(const SeriesFileRef&) const = default;
};

/// One cell file. The JSON members are the parts whose layout belongs to their writers (the
/// episode's metrics and series, the runner's timing, the build's metadata).
struct CellDocument {
  int schema_version = kSchemaVersion;
  std::string id;  ///< 16 lowercase hex digits: the hash of `config`
  CellLabels labels;
  std::uint64_t seed = 0;
  nlohmann::json config = nlohmann::json::object();  ///< canonical, fully resolved
  std::string status = "ok";                         ///< "ok", "diverged" or "failed"
  std::optional<std::string> error;                  ///< null exactly when status is "ok"
  /// {"summary": {name: scalar|null}, "per_iteration", "segments", "context", "separation",
  /// "estimates": {"quantities": [...], name: components of a group reduction
  /// (metric_registry.h)}, ...}; continuous estimates (harness/recorders.h, EstimateRecorder).
  nlohmann::json metrics = nlohmann::json::object();
  /// Decimated time series; "estimates": {name: {"unit", "estimate", "truth"}} for methods that
  /// estimate continuous quantities. Inline only in cells written before series files (or by
  /// hand); empty when `series_file` is set. Read them with LoadSeries (series_file.h).
  nlohmann::json series = nlohmann::json::object();
  /// The file that holds the series (written as "series_file" instead of "series").
  std::optional<SeriesFileRef> series_file;
  /// [{"file", "t", "label", "iteration"}], files relative to the result directory; written only
  /// when not empty.
  nlohmann::json snapshots = nlohmann::json::array();
  std::string filmstrip;  ///< written only when not empty
  nlohmann::json timing = nlohmann::json::object();
  /// What the method needed and keeps and its CPU time split into training and test; written
  /// only when not null.
  nlohmann::json costs;
  nlohmann::json meta = nlohmann::json::object();

  /// The document as written to `cells/<id>.json`.
  nlohmann::json ToJson() const;

  /// Checks `doc` (ValidateCell) and reads it.
  /// @throws ConfigError(file, "<JSON path of the first problem>", "<problem> [(and N more
  ///         problems)]") (exit 2).
  static CellDocument FromJson(const nlohmann::json& doc, const std::string& file);

  /// The files the cell lists under "snapshots" and "filmstrip", relative to its result
  /// directory.
  /// @throws ConfigError(file, "/snapshots", ...) for a path that leaves snapshots/.
  std::vector<std::string> SnapshotFiles(const std::string& file) const;
};

/// Checks one parsed cell document against the cell format; returns the problems found (empty
/// when it is usable). Each message starts with the JSON path of the field, e.g.
/// "/labels/robot: must be a string, got 3".
std::vector<std::string> ValidateCell(const nlohmann::json& cell);

/// The statistics of one metric over the ok cells of a group (the seeds); summary.h says how
/// they are computed and the rule every interval keeps.
struct GroupMetric {
  std::optional<double> mean;  ///< null in a hand-written summary is allowed when reading
  /// Sample standard deviation over the seeds (of the bootstrap replicates for a ratio over
  /// trials); null when not defined (a ratio with too few trials).
  std::optional<double> std = 0.0;
  /// The 95 % interval, or null (then ci_note says why).
  std::optional<std::pair<double, double>> ci95;
  /// The seeds the statistics count: n_seeds, except 1 when every seed gave the same value.
  int n = 0;
  /// How ci95 was computed: "student_t", "student_t_log", "student_t_logit",
  /// "student_t_clipped" or "bootstrap_percentile"; null exactly when ci95 is null.
  std::optional<std::string> ci_method;
  /// What ci95 is an interval of: "mean", "geometric_mean", "logit_mean" or "ratio"; null when
  /// ci95 is null.
  std::optional<std::string> ci_of;
  /// Why ci95 is null ("identical seeds", "n too small", ...); null when there is an interval.
  std::optional<std::string> ci_note;
  int n_seeds = 0;     ///< the ok cells with a value for the metric
  int n_distinct = 0;  ///< their distinct values (bitwise-equal values count once)
  /// A bootstrap interval's resamples drawn, and of them those skipped as degenerate (0 and 0
  /// for other methods).
  int resamples = 0, resamples_skipped = 0;
};

/// One (robot, method, load, noise) group of the summary.
struct SummaryGroup {
  CellLabels labels;
  int ok = 0, diverged = 0, failed = 0;  ///< cells per status
  std::vector<std::uint64_t> seeds;
  std::map<std::string, GroupMetric> metrics;
};

/// A failed or diverged cell as the summary lists it.
struct CellBrief {
  std::string id;
  CellLabels labels;
  std::uint64_t seed = 0;
  std::optional<std::string> error;
};

/// Cells of one (robot, method, load, noise) group whose method does not apply to the load:
/// planned, never run; neither failed nor counted in `total`.
struct NotApplicableGroup {
  CellLabels labels;
  std::string reason;
  std::vector<std::uint64_t> seeds;
};

/// `summary.json`.
struct SummaryDocument {
  int schema_version = kSchemaVersion;
  nlohmann::json sweep;     ///< the sweep's name, or null
  nlohmann::json sweep_id;  ///< or null
  int total = 0, ok = 0, diverged = 0, failed = 0;
  std::vector<CellBrief> failed_cells, diverged_cells;
  std::vector<SummaryGroup> groups;
  /// The groups whose method does not apply to their load (written only when not empty).
  std::vector<NotApplicableGroup> not_applicable;

  nlohmann::json ToJson() const;
  /// Checks and reads a summary (schema version, groups with string labels, metrics with a mean
  /// (number or null), a non-negative integer n and ci95 [low, high] or null; the counts and
  /// lists when present).
  /// @throws ConfigError(file, "<JSON path>", "invalid summary: <problem>").
  static SummaryDocument FromJson(const nlohmann::json& doc, const std::string& file);
};

/// `sweep.json`: what a result directory holds.
struct SweepIndex {
  int schema_version = kSchemaVersion;
  nlohmann::json adaptbench_version;
  nlohmann::json file;      ///< the sweep file as given; null for a merge
  nlohmann::json sweep_id;  ///< or null
  nlohmann::json sweep;     ///< the resolved sweep; null for a merge of several sweeps
  /// The sweep's grid, [{"id", "index", "seed", labels...}]: all of it for a run, a shard's own
  /// cells for a shard (`index` their position in the whole grid), the union for a merge.
  nlohmann::json grid = nlohmann::json::array();
  nlohmann::json shard;            ///< {"index", "count"} or null
  std::vector<std::string> cells;  ///< the ids this directory holds
  /// Of `cells`, those an interrupted run did not reach (written only when not empty): the
  /// run stopped cleanly, their files are not missing but still to run (--resume).
  std::vector<std::string> not_run;
  /// The grid's cells whose method does not apply to their load, planned and never run (written
  /// only when not empty): [{"id", "index", "seed", "robot", "method", "load", "noise",
  /// "reason"}].
  nlohmann::json not_applicable = nlohmann::json::array();
  std::optional<std::string> start_time;  ///< written only when set
  nlohmann::json meta;                    ///< written only when not null
  nlohmann::json merged_from;             ///< written only when not null
  /// Facts of the run that wrote the directory, written when it ends (only when not null):
  /// {"jobs", "cells_run", "cpu_s" (of the cells run), "wall_s", "parallel_efficiency"
  /// (cpu_s / (wall_s × jobs), null when no cell ran), "end_time"}.
  nlohmann::json run;

  nlohmann::json ToJson() const;
  /// Checks the schema version, `grid` (objects with a string id) and `cells` (strings).
  /// @throws ConfigError(file, "<JSON path>", ...).
  static SweepIndex FromJson(const nlohmann::json& doc, const std::string& file);
  /// The sweep's name: sweep.name, else the names of merged sweeps joined by "+"; "" if none.
  std::string SweepName() const;
};

}  // namespace adb::results
