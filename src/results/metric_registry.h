#pragma once

/// @file
/// The metrics of a cell, defined once: name, title, unit, which way is better, where the
/// metric lives in a cell, how a cell reduces it to its summary scalar, how a group of cells (the
/// seeds) reduces those, whether plots use a log scale, and a one-line definition. The summary
/// (summary.h), `adaptbench compare`'s directions, the report's labels, units and axes and the
/// metric list of assets/schema/cell.schema.json all come from this table (a test checks the
/// schema against it). Adding a metric is one entry here plus the code that computes it.

#include <optional>
#include <span>
#include <string>
#include <string_view>

namespace adb::results {

/// Which way is better.
enum class Direction { kLowerBetter, kHigherBetter, kNone };

/// "lower", "higher" or "none".
const char* ToString(Direction d);

/// Where a metric's values live in a cell.
enum class Scope {
  kPerJointPerIteration,  // metrics.per_iteration[k].<name>: one value per joint
  kPerIteration,          // metrics.per_iteration[k].<name>: one value
  kPerSwitch,             // metrics.segments[k]: one value per load switch
  kPerParameter,          // one value per estimated parameter (a family member per parameter)
  kPerCell,               // one value for the cell
};

/// How a group of cells (the seeds of one robot, method, load, noise) reduces the cells' values.
enum class GroupReduction {
  /// The mean of the cells' summary scalars with a two-sided 95 % Student t interval on the scale
  /// the metric's domain calls for (summary.h, Summarize).
  kMeanStudentT,
  /// A ratio over the trials, Σ err² / Σ (π − π̄)²: each cell stores, under
  /// `metrics.estimates.<metric name>`, `{"sq_error": its time-averaged squared error after the
  /// settling window, "truth": the true value}`; π̄ is the mean truth over the group's cells.
  /// The interval is a percentile bootstrap over the cells (seeded, reproducible).
  kRatioOverTrials,
  /// Pooled over the group's (seed, switch) pairs from each cell's `metrics.segments`
  /// (summary.h, OverSwitches): a mean over the recovered switches, a share of switches, a
  /// geometric mean of ratios; percentile bootstrap interval over the cells.
  kOverSwitches,
};

/// The values a metric can take: what its interval must stay within (summary.h chooses the
/// interval per domain). kUnstated is no domain: every entry of the registry states one (a test
/// checks it).
enum class Domain {
  kUnstated,
  kReal,          ///< any real number
  kNonNegative,   ///< [0, inf): exact zeros occur (times, counts)
  kPositive,      ///< (0, inf): errors, nMSE, ratios (a zero is possible only as an exact fit)
  kUnitInterval,  ///< [0, 1]: shares and accuracies
};

/// "real", "non-negative", "positive", "unit interval" or "unstated".
const char* ToString(Domain d);

/// One metric, or a family of metrics sharing a prefix (`context_accuracy_<offline estimate>`,
/// `load_param_nmse.<param>`).
struct MetricInfo {
  std::string_view name;   ///< the metric name, or for a family its prefix
  bool family;             ///< true: `name` is a prefix completed by a suffix
  std::string_view title;  ///< for labels and table headers
  std::string_view unit;   ///< "" for dimensionless
  Direction direction;
  Scope scope;
  std::string_view cell_reduction;  ///< how a cell reduces its values to its summary scalar
  GroupReduction group_reduction;
  bool log_scale;               ///< plots use a log axis
  std::string_view definition;  ///< one line
  Domain domain;                ///< the values it can take
};

/// Every metric, in the order of the report's table columns.
std::span<const MetricInfo> Metrics();

/// The entry of metric `name`: an exact entry, else the family whose prefix `name` extends by a
/// non-empty suffix; nullptr for an unknown name.
const MetricInfo* FindMetric(std::string_view name);

/// The direction of `name`; kNone for an unknown metric.
Direction MetricDirection(std::string_view name);

/// The title of `name` ("nMSE"; for a family member the family's title with the suffix in
/// parentheses, "load parameter nMSE (m)"); `name` itself for an unknown metric.
std::string MetricTitle(std::string_view name);

/// The title with the unit in brackets when it has one ("tracking error [rad²]").
std::string MetricAxisTitle(std::string_view name);

/// True when plots of `name` use a log scale (false for an unknown metric).
bool MetricLogScale(std::string_view name);

/// The domain of `name`; kReal for an unknown metric.
Domain MetricDomain(std::string_view name);

/// The position of `name`'s entry in Metrics(); Metrics().size() for an unknown metric.
std::size_t MetricRank(std::string_view name);

}  // namespace adb::results
