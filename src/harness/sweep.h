#pragma once

/// @file
/// Running a sweep: the cells of a grid on a pool of threads, one JSON file per cell written
/// atomically, resumption of an interrupted run, shards, the summary over seeds, and the merge
/// of several result directories into one.
///
/// A result directory holds
/// - `cells/<id>.json`: one cell (assets/schema/cell.schema.json), and `cells/<id>.series`, its
///   time series (results/series_file.h);
/// - `results.sqlite`: the index of the cells and their scalar metrics (results/store.h), put
///   after each cell's files, repaired by --resume, built from the inputs' stores by a merge;
/// - `summary.json`: the aggregate over seeds (assets/schema/summary.schema.json);
/// - `sweep.json`: the resolved sweep, its grid and which cells this directory holds;
/// - `snapshots/<id>/`: the pictures of the cells the sweep's `snapshots` select (snapshots.h).
/// Every file carries `"schema_version": kSchemaVersion`; the documents and their reader are in
/// src/results.

#include <atomic>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "harness/cell.h"
#include "harness/schedule.h"
#include "harness/sweep_config.h"
#include "results/document.h"

namespace adb::harness {

/// The version of the result formats (results/document.h).
using results::kSchemaVersion;

/// How progress is shown.
enum class ProgressMode {
  kAuto,     // kRefresh when the stream is a terminal, else kLines
  kLines,    // one line per finished cell
  kRefresh,  // one line rewritten in place
  kOff,
};

struct SweepResult;

struct SweepOptions {
  std::filesystem::path out_dir;  // created if missing
  int jobs = 0;                   // worker threads; 0: std::thread::hardware_concurrency()
  Shard shard;                    // the 1/N of the grid to run
  bool resume = false;            // keep valid finished cell files, run the others
  /// Without resume, a directory that holds an earlier run's results is refused unless this is
  /// set; then its cell files and summary are removed first.
  bool overwrite = false;
  /// SIGINT and SIGTERM stop the run cleanly (the command line sets it): no new cell starts,
  /// the running ones finish, the summary of what finished is written. A second signal
  /// abandons the running cells: the summary of the finished ones and sweep.json (the cells not
  /// run, run.interrupted) are written, `on_abandon` is called and the process exits with 128 +
  /// the first signal. A third kills.
  bool handle_signals = false;
  /// Called with what finished when a second signal abandons the run (to say so and how to
  /// resume), just before the process exits.
  std::function<void(const SweepResult&)> on_abandon;
  /// Polled like a signal (for tests): set, the run stops as on SIGINT.
  const std::atomic<bool>* stop_request = nullptr;
  std::FILE* progress = stderr;  // where progress goes
  ProgressMode progress_mode = ProgressMode::kAuto;
  /// The expected CPU time of a cell (schedule.h), asked once per configuration but the seed
  /// (with the first seed's configuration); unset: EstimateCellCost.
  CellCostModel cost_model;
  /// Unset, cells start in grid order instead (the estimates still drive the ETA).
  bool longest_first = true;
};

/// What a sweep run did.
struct SweepResult {
  int total = 0;     // cells of the shard
  int resumed = 0;   // kept from an earlier run (--resume)
  int ok = 0;        // including resumed ones
  int diverged = 0;  // including resumed ones
  int failed = 0;
  /// Cells of the shard whose method does not apply to their load: planned, never run, not
  /// counted in `total` and never failed.
  int not_applicable = 0;
  /// Sum of the cells' CPU time (timing.cpu_s), including resumed ones [s]: divided by the
  /// number of cores, the wall time the sweep needs on an otherwise idle machine.
  double cpu_s = 0.0;
  /// The signal that stopped the run (SIGINT, SIGTERM; -1 for a stop_request), 0 if none.
  int interrupted_by = 0;
  int not_run = 0;    // cells of the shard left to run when it was interrupted
  int abandoned = 0;  // cells running when a second signal abandoned the run (among not_run)
  /// Cell files of another configuration moved out of cells/ by --resume, and where to.
  int set_aside = 0;
  std::filesystem::path set_aside_dir;
  /// Of those, the cells of this sweep's grid whose file disagrees with its id and
  /// configuration (labels, seed, configuration hash): set aside and run again (their ids).
  std::vector<std::string> set_aside_mismatched;
  /// Files in cells/ that are no cell of their directory (ResultDir::foreign): skipped.
  std::vector<std::filesystem::path> foreign;
  /// merge --partial: the shard indices of the sweep that no input holds (their cells are
  /// listed as not run).
  std::vector<int> missing_shards;
  int jobs = 0;          // worker threads of the run
  int ran = 0;           // cells this run ran (kept ones aside)
  double ran_cpu_s = 0;  // their CPU time (timing.cpu_s; their wall time without one) [s]
  double wall_s = 0;     // from the start of the run to the end of its last cell [s]
  /// ran_cpu_s / (wall_s × jobs): the share of the workers' time spent computing cells (1 for
  /// a perfect schedule on an idle machine); 0 when no cell ran.
  double parallel_efficiency = 0;
  /// 128 + the signal when interrupted (130 SIGINT, 143 SIGTERM), else 0 when every cell
  /// finished (ok or diverged), 1 when some failed.
  int ExitCode() const {
    if (interrupted_by > 0) return 128 + interrupted_by;
    if (interrupted_by < 0) return 130;
    return failed > 0 ? 1 : 0;
  }
};

/// Metadata of this build and host, collected once per run: {"adaptbench_version",
/// "schema_version", "git": {"commit", "dirty"}, "compiler", "cxx_flags", "build_type", "host",
/// "cpu"}. Git is asked about the source tree (build::SourceDir()) at run time; without one, the
/// commit is the one the build was configured at (dirty null), if known; unknown values are null.
nlohmann::json CollectRunMeta();

/// Runs the cells of `options.shard` of `sweep` with `runner` and writes the result directory.
/// Cells start longest-expected-first (schedule.h): the estimate of `options.cost_model`, or
/// the cost (timing.cpu_s) an earlier run of the same cell recorded in the directory, read
/// before --overwrite removes it. A runner exception marks its cell failed; the sweep goes on.
/// Stale temporary files in the directory are removed first. With `resume`, a cell whose file is a
/// valid cell document (results::ReadCellFile) with the cell's id and exactly its configuration,
/// status ok or diverged, and whose listed snapshot files are all present, is kept (not re-run, not
/// re-drawn); every other cell is (re)run, except that a cell file of another schema version stops
/// the run before anything is written (ConfigError, the same message as every reader gives). The
/// directory is locked (`.adaptbench.lock`, flock) for the life of the run.
/// @throws std::exception if the directory or a file cannot be written, or (ConfigError) if
///         another run holds the directory's lock.
SweepResult RunSweep(const Sweep& sweep, const CellRunner& runner, const SweepOptions& options);

/// Loads and validates `sweep_file` completely (LoadSweepFile) and checks `options` before
/// anything is created, then runs it with RunSweep: bad input writes nothing.
/// @throws std::exception (ConfigError) for a bad sweep file or an `out_dir` that is not a
///         directory.
SweepResult RunSweepFile(const std::filesystem::path& sweep_file, const MethodRegistry& registry,
                         const SweepResolvers& resolvers, const std::filesystem::path& assets_dir,
                         const CellRunner& runner, const SweepOptions& options);

/// The cell document as written to `cells/<id>.json`.
results::CellDocument MakeCellDocument(const SweepCell& cell, const CellOutcome& outcome,
                                       const nlohmann::json& run_meta,
                                       const std::string& start_time, double wall_s);

/// How MergeResults treats its output and missing shards.
struct MergeOptions {
  /// An `out` that holds results is refused unless this is set; then its cell files, summary
  /// and sweep.json are replaced.
  bool overwrite = false;
  /// Shards of one sweep that no input holds are refused unless this is set; then the merged
  /// grid lists their cells as not run (when `plan` can expand the sweep).
  bool partial = false;
  /// Loads the sweep file the shards ran (sweep.json's `file`), for the cells of missing shards
  /// (used only when it gives the inputs' ids at their grid positions); unset, or when the file
  /// is gone or changed, the missing shards are named only.
  std::function<Sweep(const std::string& sweep_file)> plan;
};

/// Combines result directories (each with sweep.json and cells/) into `out`: the union of their
/// cells with the snapshot files they list (`snapshots/<cell-id>/`), a merged sweep.json and a
/// fresh summary.json. A cell present in several inputs is kept
/// once: a finished copy wins over a failed one; two finished copies must agree in status,
/// metrics and series. Refused, as they would mix in one summary group: cells of one (robot,
/// method, load, noise) group whose configurations (but the seed) differ, e.g. shards run with
/// different episode settings, named by the first differing field. Shards of one sweep must all
/// be there (MergeOptions::partial). Files in cells/ that an input's sweep.json does not list are
/// skipped (SweepResult::foreign).
/// The inputs are read with results::ReadResultDir (the cells sweep.json lists; summary.json
/// not required).
/// @throws std::exception (ConfigError) for a missing or invalid input directory (a document of
///         another schema version included), conflicting cells, an `out` that holds results
///         (without overwrite) or is an input, missing shards (without partial), before
///         anything is written.
SweepResult MergeResults(const std::vector<std::filesystem::path>& inputs,
                         const std::filesystem::path& out, const MergeOptions& options = {});

}  // namespace adb::harness
