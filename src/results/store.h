#pragma once

/// @file
/// The result store: `DIR/results.sqlite` beside `cells/`, an index of every cell of a result
/// directory that any SQLite client can query (README.md, "The result store"). It holds each
/// cell's identity and its scalar metrics; the cell files stay the full, validated record.
///
/// Tables (every value bound as a parameter, never spliced into SQL):
/// - `store_info(key, value)`: "store_version" ("1");
/// - `cells`: one row per cell: id, robot, method, method_label, load, noise, seed, status,
///   error, config_hash (FNV-1a 64 of the configuration without its seed: the same for every
///   seed of one configuration), method_params (JSON), schema_version, cell_file (name in
///   cells/), series_file, series_bytes, series_crc32, start_time, duration_s, cpu_s;
/// - `metrics(cell_id, metric, value)`: metrics.summary, one row per metric (value NULL where
///   the cell records null);
/// - `iteration_metrics(cell_id, iteration, metric, joint, value)`: metrics.per_iteration, one
///   row per scalar (joint NULL) or per joint of a per-joint value;
/// - `segment_metrics(cell_id, segment, metric, value, text)`: metrics.segments (the load
///   switches), one row per member: numbers and booleans (0/1) in value, strings in text, the
///   members of a nested object as "<member>.<key>".
///
/// `run` puts each cell right after its files are durable (sidecar, then JSON, then the row, in
/// WAL mode); a run killed between the two leaves a file without its row, which the next
/// `--resume` adds (RepairStore). `merge` copies the inputs' rows (MergeStores);
/// `adaptbench index DIR` rebuilds the store from cells/ (RebuildStore).

#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "results/document.h"
#include "results/result_dir.h"

namespace adb::results {

class Database;

inline constexpr const char* kStoreFileName = "results.sqlite";
inline constexpr int kStoreVersion = 1;

/// A row of `cells`.
struct StoredCell {
  std::string id;
  CellLabels labels;
  std::string method_label;
  std::uint64_t seed = 0;
  std::string status;
  std::optional<std::string> error;
  std::string config_hash;
  std::string cell_file;
  std::optional<SeriesFileRef> series_file;
  std::string start_time;
  std::optional<double> duration_s, cpu_s;
};

/// One metric of one cell as the store holds it.
struct StoredMetric {
  std::string cell_id, metric;
  std::optional<double> value;
};

/// The configuration hash the store records: FNV-1a 64 of the compact dump of `config` without
/// its "seed", 16 lowercase hex digits.
std::string ConfigHashWithoutSeed(const nlohmann::json& config);

/// An open result store.
class ResultStore {
 public:
  /// Opens `dir`/results.sqlite, creating it (and its tables) when absent.
  /// @throws SqliteError (sqlite.h) when it cannot be opened or is of another store version.
  explicit ResultStore(const std::filesystem::path& dir);
  ~ResultStore();
  ResultStore(const ResultStore&) = delete;
  ResultStore& operator=(const ResultStore&) = delete;

  static std::filesystem::path PathIn(const std::filesystem::path& dir);

  /// Adds the cell, or replaces its rows, in one transaction.
  void Put(const CellDocument& doc);
  /// Puts several cells in one transaction.
  void PutAll(const std::vector<const CellDocument*>& docs);
  /// Removes the cell's rows (nothing when it has none).
  void Remove(const std::string& id);

  /// The ids of the cells, sorted.
  std::vector<std::string> Ids();
  /// The rows of `cells`, by id.
  std::vector<StoredCell> Cells();
  /// The cell's row, or nullopt.
  std::optional<StoredCell> Cell(const std::string& id);
  /// Calls `f` for every row of `metrics`, by cell id and metric.
  void ForEachMetric(const std::function<void(const StoredMetric&)>& f);
  /// metrics.summary of one cell, as stored.
  std::vector<StoredMetric> Metrics(const std::string& id);

  Database& db() { return *db_; }

 private:
  void PutRows(const CellDocument& doc);
  std::filesystem::path dir_;
  std::unique_ptr<Database> db_;
};

/// Removes `dir`/results.sqlite and its WAL files, if any.
void RemoveStore(const std::filesystem::path& dir);

/// What a repair or rebuild changed.
struct StoreRepair {
  int added = 0;    ///< valid cell files that had no row (or another one): rows put
  int removed = 0;  ///< rows without a valid cell file: removed
  int kept = 0;     ///< rows that matched their file
  std::vector<UnreadableCell> invalid;  ///< cell files that are not valid (no row kept)
};

/// Makes the store agree with cells/: rows without a valid cell file (JSON valid, its id its
/// file name, its series file intact) are removed, valid cell files without a matching row are
/// put. The store is created when absent.
/// @throws ConfigError for a cell file of another schema version (as every reader).
StoreRepair RepairStore(const std::filesystem::path& dir);

/// Builds the store of `dir` afresh from cells/ (adaptbench index).
/// @throws ConfigError (exit 2) for a directory without cells/, or a cell of another schema
///         version.
StoreRepair RebuildStore(const std::filesystem::path& dir);

/// One input of MergeStores: a result directory and the cells taken from it (with the cell
/// documents the merge read, used only when the directory has no store).
struct StoreSource {
  std::filesystem::path dir;
  std::vector<const CellDocument*> cells;
};

/// Builds `out_dir`'s store from the inputs' stores: the rows of the cells each source gives
/// are copied from its results.sqlite without reading cell files. A source without a store (a
/// directory written before stores) has its cells' rows made from the documents given.
/// The output store is written anew.
void MergeStores(const std::filesystem::path& out_dir, const std::vector<StoreSource>& sources);

}  // namespace adb::results
