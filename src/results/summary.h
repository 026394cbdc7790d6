#pragma once

/// @file
/// The summary of cells over seeds: the scalars a cell contributes and their reduction per
/// (robot, method, load, noise) group, as the metric registry defines it.

#include <map>
#include <nlohmann/json.hpp>
#include <span>
#include <string>
#include <vector>

#include "results/document.h"
#include "results/metric_registry.h"

namespace adb::results {

/// The summary scalars of one cell: the finite numbers in its `metrics.summary` (null and
/// non-numeric values skipped), by metric name. Empty when the cell has no such object.
/// Summarize aggregates exactly these over seeds; `adaptbench compare` tests them.
std::map<std::string, double> CellScalars(const CellDocument& cell);

/// Number of bootstrap resamples of a kRatioOverTrials group reduction.
inline constexpr int kBootstrapResamples = 2000;
/// Seed of its generator: the same cells give the same interval.
inline constexpr std::uint64_t kBootstrapSeed = 0x5eedb007u;

/// The fewest seeds (ok cells with a value, at least two of them distinct) a Student t interval
/// of a mean is given for: with 2, t(0.975, 1) = 12.7 puts the bounds 5.9 times the two values'
/// difference beyond them, which says nothing; from 3 on they stay within the rule below.
inline constexpr int kMinSeedsForInterval = 3;
/// The fewest trials (seeds) the bootstrap interval of a ratio over trials is given for.
inline constexpr int kMinTrialsForRatio = 5;
/// A bootstrap resample of a ratio over trials is kept only when its truths' spread
/// Σ (π − π̄)² is at least this share of the full sample's (else skipped and counted): a
/// resample that repeats one trial has no spread to normalise by.
inline constexpr double kTruthSpreadTolerance = 0.1;
/// By how many times their range (on the interval's scale) the bounds of an interval over
/// per-seed values may lie beyond those values (the rule below). A Student t interval of n >= 3
/// values reaches at most 1.10 ranges beyond them (n = 3, values 0, 0, 1: the lower bound
/// 1/3 − 4.30 / 3), 0.55 for n = 4, 0.36 for n = 5, less beyond.
inline constexpr double kBoundRangeFactor = 1.5;

/// The mean over seeds of `values` (the per-seed summary scalars of one metric in one group) for
/// a metric of `domain`, with its 95 % interval: the arithmetic mean and sample sd; n_seeds,
/// n_distinct (bitwise-equal values count once) and n (n_seeds, or 1 when all are equal); and
///  - no interval (ci_note "identical seeds") when n_distinct is 1, or ("n too small") when
///    n_seeds < kMinSeedsForInterval (or "not finite" when the values' squares overflow);
///  - kPositive or kNonNegative with every value > 0: Student t on the log scale,
///    "student_t_log", an interval of the geometric mean; with a zero: Student t of the mean
///    cut at 0 ("student_t_clipped" when cut, else "student_t");
///  - kUnitInterval with every value in (0, 1): Student t on the logit scale, "student_t_logit",
///    an interval of logistic(mean logit); with a 0 or 1: Student t of the mean cut to [0, 1];
///  - kReal (and an unknown metric): "student_t" of the mean.
/// Cutting a confidence interval of the mean to the domain keeps its coverage (the true mean lies
/// in the domain), and the transformed intervals cannot leave it.
GroupMetric MeanOverSeeds(std::span<const double> values, Domain domain);

/// The kRatioOverTrials reduction of metric `name` over `cells` (the ok cells of one group
/// that have a summary scalar for it): Σ sq_error / Σ (truth − mean truth)² from each cell's
/// `metrics.estimates.<name>` {"sq_error", "truth"}, with a percentile bootstrap interval over the
/// cells ("bootstrap_percentile", of the "ratio"; kBootstrapResamples resamples, those whose
/// truth spread is below kTruthSpreadTolerance of the full sample's skipped and counted) and the
/// standard deviation of the kept replicates. With fewer than kMinTrialsForRatio cells the value
/// without an interval (std null, ci_note "n too small"); with fewer than half the resamples
/// kept, no interval (ci_note "degenerate truth spread"). nullopt when a cell lacks the
/// components or the truths do not vary (then the group falls back to MeanOverSeeds of the
/// scalars).
std::optional<GroupMetric> RatioOverTrials(const std::string& name,
                                           std::span<const CellDocument* const> cells);

/// The rule no reported bound may break ("no absurd bound"), for metric statistics `m` of a
/// metric of `domain` computed from the per-seed `values`:
///  1. an interval is there exactly when ci_method is, and else ci_note says why; lo <= hi, both
///     finite; n_distinct counts the distinct values and n is 1 when it is 1 (then no interval);
///  2. every bound lies in the metric's domain (closed: [0, inf) for kPositive and
///     kNonNegative, [0, 1] for kUnitInterval);
///  3. an interval over per-seed values (every method but the ratio's) lies within
///     [min − k r, max + k r] of the values on the interval's scale (the values themselves,
///     their logs or their logits; r their range there, k = kBoundRangeFactor);
///  4. a ratio over n trials lies within [0, (n / kTruthSpreadTolerance) × the ratio]: a kept
///     resample's error sum is at most n times the full one and its truth spread at least
///     kTruthSpreadTolerance times the full one.
/// Returns the broken parts, each as a sentence (empty when the rule holds).
std::vector<std::string> BoundProblems(const GroupMetric& m, std::span<const double> values,
                                       Domain domain);

/// The kOverSwitches reduction of a group's ok cells, pooled over their (seed, switch) pairs
/// from each cell's `metrics.segments` (a switch counts when it has an adaptation time, i.e. a
/// settled "before"): "adaptation_time" the mean over the recovered pairs (n: their number; a
/// null mean when none recovered), "adaptation_recovered" the recovered share k / n (n: the
/// pairs), "adaptation_censored_at" the shortest observed length T of a censored pair (every
/// censored pair is "> T"; n: their number; only when one is censored), "switch_error_ratio" the
/// geometric mean over the pairs that have one. Intervals: percentile bootstrap over the cells
/// (the switches of one episode are not independent), none with one cell. Empty when no cell
/// has a scored switch.
std::map<std::string, GroupMetric> OverSwitches(std::span<const CellDocument* const> cells);

/// The summary of cell documents (in the order given): counts, the failed and diverged cells,
/// and per (robot, method, load, noise) group the reduction over seeds (metric_registry.h:
/// MeanOverSeeds with the metric's domain, kReal for an unknown metric; or RatioOverTrials) of
/// every metric in the ok cells' `metrics.summary` (null and non-numeric values skipped; a
/// metric without any value is left out of its group). Every interval keeps the rule of
/// BoundProblems. `sweep_name` and `sweep_id` label it (null allowed).
SummaryDocument Summarize(std::span<const CellDocument> cells, const nlohmann::json& sweep_name,
                          const nlohmann::json& sweep_id);

/// The not-applicable cells of a sweep.json (SweepIndex::not_applicable) grouped by (robot,
/// method, load, noise) in order of appearance, with their seeds and reason, for the summary.
std::vector<NotApplicableGroup> NotApplicableGroups(const nlohmann::json& entries);

}  // namespace adb::results
