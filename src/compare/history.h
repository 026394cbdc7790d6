#pragma once

/// @file
/// The history of nightly runs (ci/nightly.sh): every tracked metric and benchmark over
/// commits, each step marked by the same test as `adaptbench compare` against the previous
/// nightly, and change points found by binary segmentation.
///
/// A history directory holds one entry per nightly, `<YYYYMMDDTHHMMSSZ>_<commit12>/`, with
/// `nightly.json` ({"commit", "date", "subject", "dirty", ...}; written last, so an entry
/// without it is incomplete and skipped), `results/` (a result directory) and
/// `bench/<name>.json` (Google Benchmark JSON). Entries are ordered by their names (UTC date).
///
/// Change points (ChangePoints): binary segmentation of a series of per-nightly medians. For a
/// segment x[0..n), every split k (both sides at least `min_size` points) is scored by the
/// standardised Mann–Whitney statistic |U - k (n - k) / 2| / sqrt(k (n - k) (n + 1) / 12) of
/// x[0..k) against x[k..n); the best split is kept when a permutation test of the maximum
/// score (the series shuffled `permutations` times, a fixed seed) gives p < alpha and the
/// medians of the two sides differ by at least min_effect (relative, stats::AtLeastMinEffect), and
/// the search recurses into both sides. The permutation test accounts for choosing the best of all
/// splits.

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "compare/compare.h"

namespace adb::compare {

/// One nightly of a history directory.
struct HistoryEntry {
  std::string name;  // the directory name
  std::filesystem::path dir;
  nlohmann::json nightly;  // nightly.json
  std::string commit, date, subject;
  bool dirty = false;
  bool has_results = false;
  ResultSet results;
  std::vector<std::pair<std::string, BenchSet>> bench;  // by file stem ("sim_bench")
};

/// The complete entries of `root`, ordered by name; `skipped` gets the incomplete ones.
/// @throws std::exception (ConfigError naming the file and field) for a missing directory or a
///         malformed nightly.json, result or benchmark file in a complete entry.
std::vector<HistoryEntry> LoadHistory(const std::filesystem::path& root,
                                      std::vector<std::string>* skipped = nullptr);

/// One nightly's value of a series.
struct HistoryPoint {
  int entry = 0;               // index into HistoryModel::entries
  std::vector<double> values;  // the seeds' or repetitions' values
  double median = 0.0;
  /// Against the previous point of the series (the compare test); kInsufficientData for the
  /// first point.
  Verdict verdict = Verdict::kInsufficientData;
  double p_value = 1.0, rel_change = 0.0;
};

/// A detected change: the series' level shifts between points[index - 1] and points[index].
struct ChangePoint {
  int index = 0;         // the first point of the new segment
  double before = 0.0;   // the median of the points' medians before, in the segment searched
  double after = 0.0;    // and after
  double p_value = 1.0;  // of the permutation test
};

/// One tracked quantity over the nightlies.
struct HistorySeries {
  std::string kind;      // "metric" or "bench"
  std::string source;    // "results" or the benchmark file's stem
  std::string item;      // the group ("arm3 lwpr static_1kg 0") or the benchmark's name
  std::string quantity;  // the metric, "real_time", "cpu_time" or a counter
  std::string unit;
  Direction direction = Direction::kUnknown;
  std::vector<HistoryPoint> points;  // in entry order, only the nightlies that have it
  std::vector<ChangePoint> change_points;
};

/// Everything the history page shows.
struct HistoryModel {
  std::vector<HistoryEntry> entries;
  std::vector<std::string> skipped;
  std::vector<HistorySeries> series;
  /// Per entry (from the second on): the compare report against the previous entry.
  std::vector<nlohmann::json> step_counts;  // {"regressed", "improved", ...} per entry
  CompareOptions options;
};

/// Options of the change-point search.
struct ChangePointOptions {
  double alpha = 0.05;
  double min_effect = 0.05;
  int min_size = 2;  // points on each side of a split
  int permutations = 999;
  std::uint64_t seed = 1;  // of the permutations
};

/// The change points of `x` (binary segmentation, see the file comment), sorted by index.
std::vector<ChangePoint> ChangePoints(const std::vector<double>& x, const ChangePointOptions& o);

/// Builds the series of `entries`: per (group, metric) of the results and per (benchmark,
/// real_time | cpu_time | counter) of each benchmark file, the step verdicts of compare between
/// consecutive entries and the change points.
HistoryModel BuildHistory(std::vector<HistoryEntry> entries, const CompareOptions& options,
                          const std::vector<CounterSpec>& counters,
                          const ChangePointOptions& cp_options);

/// The model as JSON (history.json next to the page).
nlohmann::json ToJson(const HistoryModel& model);

}  // namespace adb::compare
