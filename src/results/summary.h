#pragma once

/// @file
/// The summary of cells over seeds: the scalars a cell contributes and their reduction per
/// (robot, method, load, noise) group, as the metric registry defines it.

#include <map>
#include <nlohmann/json.hpp>
#include <span>
#include <string>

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

/// The kRatioOverTrials reduction of metric `name` over `cells` (the ok cells of one group
/// that have a summary scalar for it): Σ sq_error / Σ (truth − mean truth)² from each cell's
/// `metrics.estimates.<name>` {"sq_error", "truth"}, with a percentile bootstrap interval over the
/// cells and the standard deviation of the bootstrap replicates. nullopt when a cell lacks the
/// components or the truths do not vary (then the group falls back to the mean of the scalars).
std::optional<GroupMetric> RatioOverTrials(const std::string& name,
                                           std::span<const CellDocument* const> cells);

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
/// and per (robot, method, load, noise) group the reduction over seeds (metric_registry.h; the
/// mean with its Student t interval for an unknown metric) of every metric in the ok cells'
/// `metrics.summary` (null and non-numeric values skipped; a metric without any value is left
/// out of its group). `sweep_name` and `sweep_id` label it (null allowed).
SummaryDocument Summarize(std::span<const CellDocument> cells, const nlohmann::json& sweep_name,
                          const nlohmann::json& sweep_id);

/// The not-applicable cells of a sweep.json (SweepIndex::not_applicable) grouped by (robot,
/// method, load, noise) in order of appearance, with their seeds and reason, for the summary.
std::vector<NotApplicableGroup> NotApplicableGroups(const nlohmann::json& entries);

}  // namespace adb::results
