#pragma once

/// @file
/// Comparing two result sets, or two Google Benchmark JSON files, with a statistical gate.
///
/// Every compared quantity (a metric of one (robot, method, load, noise) group over its seeds,
/// or a time or counter of one benchmark over its repetitions) gets its direction (lower or
/// higher is better; unknown metrics get none) and the verdict of the regression gate
/// (stats/gate.h, the one verdict function compare, report --baseline and history share):
/// - result cells of the same configuration pair by seed and are tested per seed (a paired t
///   test of the log ratios new/base, with the ratio's confidence interval; a consistent
///   zero-variance change such as x3 on every seed has p = 0), other values by the two-sided
///   Mann–Whitney U test;
/// - *identical* when every pair (or the multisets) are equal, *unchanged* below min_effect,
///   *regressed* / *improved* (*changed* without a direction) at least min_effect with
///   p < alpha (or by effect alone with fail_on_effect), *insufficient data* when the test
///   cannot reach alpha at all (unpaired: 0.1 with 3 values per side, 0.33 with 2; paired: one
///   pair), *inconclusive* otherwise; the last two are listed with their reason whenever the
///   change is at least min_effect;
/// - when the seeds of each side are copies of one run ("1 distinct seed"), no test: identical
///   when the two values are equal, else a deterministic change judged by min_effect alone.
/// Groups whose cells of the same labels and seed ran different configurations (the cells'
/// resolved `config`, seed aside: iterations, episode, robot, load, method parameters) are not
/// compared: they are listed with the differences. Cells that finished on one side and diverged
/// or failed on the other (same labels and seed), and benchmarks that report an error on one
/// side, are status changes: a regression when the new side is the broken one. Groups, seeds,
/// metrics and benchmarks present on one side only are listed.
///
/// One verdict decides the whole comparison (stats::DecideSet over every comparison and status
/// change): *not comparable* when nothing could be compared (no group or benchmark in common,
/// every common group of different configurations, an empty side; a result set of another
/// schema version cannot be read and is refused), *mixed* when some quantity regressed and
/// another improved, *regression* or *improvement* when only one kind of change happened,
/// *identical* when every comparison is identical, else *unchanged*. The text (its first line),
/// the Markdown (its first line), the JSON (`verdict`) and the exit code (1 for regression and
/// mixed) all follow it. The geometric mean over the conclusive comparisons of the cost ratio
/// (new / base when lower is better, base / new when higher is better) is reported as a figure
/// beside it, not a verdict. The base and new values shown are the means over the seeds (or
/// repetitions), as in the summary tables.

#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "common/terminal.h"
#include "results/bounds.h"
#include "stats/gate.h"
#include "stats/stats.h"

namespace adb::compare {

/// Which way is better for a quantity.
using Direction = stats::Direction;

/// "lower", "higher" or "unknown".
const char* ToString(Direction d);

/// The direction of a result metric (summary.json names), from the metric registry
/// (results/metric_registry.h); kUnknown for a name it does not know.
Direction MetricDirection(std::string_view metric);

/// The verdict of one comparison (or of a status change, or overall): stats::Verdict.
using Verdict = stats::Verdict;

/// stats::VerdictName: "improved", "regressed", "unchanged", "insufficient data", "changed",
/// "identical", "inconclusive".
const char* ToString(Verdict v);

struct CompareOptions {
  double alpha = 0.05;       // two-sided significance level of the U test
  double min_effect = 0.05;  // smallest relative change that counts (stats::AtLeastMinEffect)
  /// Control the false-discovery rate over all comparisons of a report (Benjamini–Hochberg):
  /// a change counts only when its adjusted p (q) is below alpha. Useful with many comparisons
  /// and many values per side (benchmark repetitions); with 5 seeds per side the smallest p,
  /// 0.0079, rarely survives it.
  bool fdr = false;
  /// Decide by effect size alone: every change of at least min_effect regresses or improves
  /// whatever p is (deterministic sweeps: a paired change is never noise).
  bool fail_on_effect = false;
};

/// Checks alpha in (0, 1) and min_effect >= 0.
/// @throws std::exception (ConfigError naming the option) otherwise.
void ValidateOptions(const CompareOptions& options);

/// One quantity compared over two samples.
struct Comparison {
  std::string quantity;  // metric, "real_time", "cpu_time" or a counter name
  std::string unit;      // "" for result metrics, "ns" for benchmark times
  Direction direction = Direction::kUnknown;
  /// The values tested: when paired, base[i] and next[i] are seed seeds[i]; else every value of
  /// each side (seeds or repetitions).
  std::vector<double> base, next;
  std::vector<std::uint64_t> seeds;
  bool paired = false;
  std::string test_name;  // stats::Decision::test
  double base_median = 0.0, new_median = 0.0;
  double base_mean = 0.0, new_mean = 0.0;  // shown as the base and new values
  /// stats::Decision: the distinct values of each side, and whether both sides are copies of one
  /// run (decided without a test, p NaN)
  int base_distinct = 0, new_distinct = 0;
  bool one_distinct = false;
  /// stats::Decision::rel_change: paired, the geometric-mean ratio - 1; unpaired,
  /// (new_median - base_median) / |base_median|; +-inf when the base is 0 and the new one not,
  /// 0 when both are 0.
  double rel_change = 0.0;
  double ratio = 0.0, ratio_lo = 0.0, ratio_hi = 0.0;  // new / base and its interval (or NaN)
  double p_value = 1.0;     // of the test used (paired t or Mann–Whitney); NaN when none ran
  stats::MannWhitney test;  // a = new values, b = base values: effect > 0 when new is larger
  double min_p = 1.0;       // the smallest p the sample sizes allow
  double q_value = 1.0;  // the Benjamini–Hochberg adjusted p (with CompareOptions::fdr; else p)
  bool beyond_min_effect = false;
  Verdict verdict = Verdict::kInsufficientData;
  std::string note;  // why, when the change is at least min_effect but not a verdict of change
};

/// Compares two samples of one quantity (values must be finite) by the gate (stats::Decide);
/// `paired`: base[i] and next[i] are the same seed of the same configuration.
Comparison CompareSamples(std::string quantity, Direction direction, std::vector<double> base,
                          std::vector<double> next, const CompareOptions& options,
                          bool paired = false);

/// A change of status of one cell (same labels and seed) or benchmark.
struct StatusChange {
  std::string what;  // "seed 3" or the benchmark name
  std::string base_status, new_status;
  std::string error;                      // the new side's error message, if any
  Verdict verdict = Verdict::kUnchanged;  // kRegressed when the new side broke, else kImproved
};

/// One compared item: a (robot, method, load, noise) group or a benchmark.
struct Item {
  std::string name;  // "arm3 lwpr static_1kg 0" or the benchmark's name
  nlohmann::json key =
      nlohmann::json::object();            // {"robot", "method", "load", "noise"} or {"benchmark"}
  nlohmann::json base_counts, new_counts;  // cells {"ok", "diverged", "failed"} or repetitions
  std::vector<Comparison> comparisons;
  std::vector<StatusChange> status_changes;
  std::vector<std::string> only_base, only_new;  // seeds or quantities present on one side
  std::vector<std::string> notes;
  /// Same labels and seed, different configurations (stats::ConfigDifferences): the item is
  /// not compared.
  std::vector<std::string> config_differences;
  /// The group's method is a bound (results/bounds.h, from the cells of either side): its kind
  /// ("feedback only", "privileged: ..."); "" for a learned method.
  std::string bound;
};

/// The outcome of a comparison of two result sets or benchmark files.
struct Report {
  std::string kind;  // "results" or "bench"
  std::string base_label, new_label;
  CompareOptions options;
  nlohmann::json base_meta, new_meta;            // commit and date when known
  std::vector<Item> items;                       // present on both sides
  std::vector<std::string> only_base, only_new;  // items present on one side only
  std::vector<std::string> notes;
  // totals over comparisons and status changes
  int improved = 0, regressed = 0, unchanged = 0, insufficient = 0, changed = 0;
  int identical = 0, inconclusive = 0;
  std::vector<std::string> different_config;  // items not compared: different configurations
  double geomean = 1.0;  // the geometric-mean cost ratio: a figure, not a verdict
  int geomean_n = 0;     // comparisons in it
  /// The one verdict of the comparison (stats::DecideSet).
  stats::SetVerdict verdict = stats::SetVerdict::kNotComparable;
  /// Why it is not comparable, or what was left out (e.g. groups of different configurations).
  std::string verdict_note;

  /// True when any comparison or status change regressed (the verdict is regression or mixed).
  bool AnyRegression() const { return stats::SetVerdictFails(verdict); }
};

// --- result sets ------------------------------------------------------------------------

/// One cell of a result set, as compare needs it.
struct CellRecord {
  std::string id, file;
  std::string robot, method, load, noise;
  std::uint64_t seed = 0;
  std::string status;  // "ok", "diverged" or "failed"
  std::string error;
  std::map<std::string, double> scalars;  // results::CellScalars (ok cells only)
  nlohmann::json config;                  // the resolved configuration (null when unknown)
  results::MethodBound bound;             // results::CellBound: a bound, not a learned method
};

/// A result directory written by `adaptbench run` or `adaptbench merge`.
struct ResultSet {
  std::filesystem::path dir;
  std::vector<CellRecord> cells;  // in sweep.json's order where it lists them, then by name
  nlohmann::json meta;            // {"commit", "dirty", "start_time"} from the cells, when known
  /// Files in cells/ that are no cell of the directory (not listed in sweep.json): skipped.
  std::vector<std::string> foreign;
};

/// Reads the result directory DIR (results::ReadResultDir: sweep.json when present,
/// summary.json, cells/*.json).
/// @throws std::exception (ConfigError naming the file and the JSON path) for a missing
///         directory, malformed JSON, an invalid cell or summary, a summary that disagrees
///         with the cells, a cell sweep.json lists without a file, two cells with the same
///         labels and seed, or a document of another schema version. Foreign files in cells/
///         are skipped (ResultSet::foreign).
ResultSet LoadResultSet(const std::filesystem::path& dir);

/// Compares result sets group by group and metric by metric.
Report CompareResultSets(const ResultSet& base, const ResultSet& next,
                         const CompareOptions& options);

/// A report with nothing compared whose verdict is not comparable for `reason` (e.g. a result
/// set of another schema version, which cannot be read).
Report NotComparable(std::string kind, std::string base_label, std::string new_label,
                     const CompareOptions& options, std::string reason);

// --- Google Benchmark files ---------------------------------------------------------------

/// A counter to compare besides real_time and cpu_time.
struct CounterSpec {
  std::string name;
  Direction direction = Direction::kHigherBetter;
};

/// Parses `NAME`, `NAME:higher` or `NAME:lower`; without a suffix, names ending in
/// "_per_second" (rates) are higher-better and others lower-better.
/// @throws std::exception (ConfigError) for an empty name or an unknown suffix.
CounterSpec ParseCounterSpec(const std::string& text);

/// The iterations of one benchmark over its repetitions.
struct BenchRecord {
  std::string name;  // run_name (the benchmark without aggregate suffixes)
  std::map<std::string, std::vector<double>> values;  // real_time, cpu_time [ns], counters
  int repetitions = 0;
  std::string error;  // error_message of a repetition that reported one
};

/// A Google Benchmark JSON file (--benchmark_format=json or --benchmark_out).
struct BenchSet {
  std::filesystem::path file;
  nlohmann::json context;
  std::vector<BenchRecord> benchmarks;  // in file order
};

/// Reads a benchmark JSON file; aggregate entries (mean, median, stddev, cv) are skipped, the
/// times are converted to ns.
/// @throws std::exception (ConfigError naming the file and the field) for a missing file,
///         malformed JSON or an entry without name, real_time, cpu_time or a valid time_unit.
BenchSet LoadBenchSet(const std::filesystem::path& file);

/// Compares benchmark files benchmark by benchmark on real_time, cpu_time and `counters`.
Report CompareBenchSets(const BenchSet& base, const BenchSet& next,
                        const std::vector<CounterSpec>& counters, const CompareOptions& options);

// --- output ------------------------------------------------------------------------------

/// Human-readable text: the verdict (first line, "verdict: regression"), the regressions,
/// improvements and status changes, then the missing items, the insufficient-data summary, the
/// totals and the geometric-mean cost ratio. `all` lists every comparison.
std::string FormatText(const Report& report, bool all);

/// The same as a Markdown document (tables), e.g. for a CI job summary; its first line is the
/// verdict ("## verdict: regression").
std::string FormatMarkdown(const Report& report, bool all);

/// Everything, as JSON (the format `adaptbench history` reads back).
nlohmann::json ToJson(const Report& report);

/// A label made safe for a Markdown table cell (common/terminal.h).
using adb::EscapeMarkdown;

/// Exit code of `adaptbench compare`: 1 when the verdict is regression or mixed, else 0.
inline int ExitCode(const Report& report) { return report.AnyRegression() ? 1 : 0; }

}  // namespace adb::compare
