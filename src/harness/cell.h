#pragma once

/// @file
/// One cell of a sweep grid: the fully resolved configuration of one episode (robot, method,
/// load schedule, noise level, seed, episode settings) and what running it produced. The sweep
/// (sweep.h) expands the grid into CellSpecs and writes CellOutcomes; the episode runner
/// (episode.h) turns one into the other. Neither knows how the other works.

#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>

namespace adb::harness {

/// A cell, as the sweep hands it to the runner.
struct CellSpec {
  /// Stable id: a hash of the canonical `config` (hex, 16 characters).
  std::string id;
  /// The canonical, fully resolved configuration with every default filled in:
  /// ```
  /// {"robot":  {"name": "arm3", "urdf": "<path>", ...robot overrides},
  ///  "method": {"name": "lwpr", "params": {...}, "label": "lwpr[init_D=0.05]"},
  ///  "load":   {"name": ..., "type": "static|random_switch|sudden|continuous", ...},
  ///  "noise":  {"name": "0.01", "q": 0.01, "qd": 0.01, "tau": 0, "qdd_cutoff_hz": 0},
  ///  "seed":   1,
  ///  "episode": {...episode settings}}
  /// ```
  nlohmann::json config;
};

/// How a cell ended.
enum class CellStatus {
  kOk,        // finished
  kDiverged,  // finished early: the simulation blew up (NaN, velocity beyond limits); recorded
  kFailed,    // an error stopped it (an exception); the sweep goes on and exits 1
};

const char* ToString(CellStatus status);

/// What running a cell produced; the sweep adds `config`, `meta` and writes the file.
struct CellOutcome {
  CellStatus status = CellStatus::kOk;
  std::string error;  // for kFailed: the message; for kDiverged: what diverged
  /// ```
  /// {"summary": {"nmse": x|null, "feedback_ratio": x|null, "tracking_error": x|null,
  ///              "task_space_error": x|null, "adaptation_time": x|null, ...},
  ///  "per_iteration": [{"iteration": k, "nmse": [per joint]|null, ...}],
  ///  "segments": [...], "diverged_at": t|null}
  /// ```
  /// `summary` holds one scalar per metric name (the sweep's summary.json aggregates these).
  nlohmann::json metrics = nlohmann::json::object();
  /// Decimated time series for the report.
  nlohmann::json series = nlohmann::json::object();
  /// Durations and rates measured by the runner: {"wall_s", "sim_s", "sim_per_wall",
  /// "training_wall_s", ...}.
  nlohmann::json timing = nlohmann::json::object();
  /// What the method needed and keeps and the CPU time it took (cell.schema.json, "costs"):
  /// the method's MethodCosts (method.h) with {"cpu": {"training_s", "test_s", "test_steps",
  /// "test_per_step_us"}}; null when the runner records none.
  nlohmann::json costs;
  /// The snapshots written for this cell (snapshots.h): [{"file", "t", "label", "iteration"}],
  /// files relative to the result directory; empty when none were taken.
  nlohmann::json snapshots = nlohmann::json::array();
  /// "snapshots/<cell-id>/filmstrip.png", or empty.
  std::string filmstrip;
};

/// Runs one cell. Must not throw for a diverging simulation (return kDiverged); may throw for
/// errors, which the sweep records as kFailed.
using CellRunner = std::function<CellOutcome(const CellSpec&)>;

}  // namespace adb::harness
