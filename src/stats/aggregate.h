#pragma once

/// @file
/// Aggregates of a method's runs over several tasks (loads) with few runs (seeds) per task, as
/// robotics and RL evaluation reports them (Agarwal et al. 2021, "Deep reinforcement learning at
/// the edge of the statistical precipice"): the interquartile mean of the pooled runs with a
/// stratified bootstrap interval, and the probability of improvement of one method over another.
///
/// Runs are given stratified by task: `runs[k]` holds the scores of task k's runs (one per
/// seed). Lower scores are better here (errors, normalised errors); P(A < B) is the probability
/// that a run of A scores below a run of B.

#include <cstdint>
#include <span>
#include <vector>

namespace adb::stats {

/// The scores of one method's runs, by task: strata[k] are task k's runs (its seeds).
using Strata = std::vector<std::vector<double>>;

/// The interquartile mean: the mean of the values left after dropping floor(n / 4) of the
/// smallest and floor(n / 4) of the largest (scipy.stats.trim_mean(x, 0.25), which the paper
/// above uses). NaN when `values` is empty. Non-finite values are not allowed.
/// @throws std::exception if a value is not finite.
double InterquartileMean(std::span<const double> values);

/// The interquartile mean of every run of every stratum, pooled.
double PooledInterquartileMean(const Strata& runs);

/// The probability that a random run of `a` scores below a random run of `b` on the same task
/// (ties count one half), averaged over the tasks where both have runs: the Mann–Whitney
/// U / (n_a n_b) per task. NaN when no task has runs of both. The strata are matched by index.
double ProbabilityOfImprovement(const Strata& a, const Strata& b);

/// A point estimate with a percentile bootstrap interval.
struct AggregateEstimate {
  double value = 0.0;         ///< the statistic on the runs as given
  double lo = 0.0, hi = 0.0;  ///< the two-sided `level` percentile interval of the replicates
  int resamples = 0;          ///< replicates that gave a finite value
};

/// Number of resamples and seed the report uses (the same runs give the same interval).
inline constexpr int kAggregateResamples = 2000;
inline constexpr std::uint64_t kAggregateSeed = 0xa66e6a7eu;

/// PooledInterquartileMean with a stratified bootstrap interval: each replicate draws, within
/// every task, as many runs as the task has, with replacement (adb::Rng seeded with `seed`).
/// All zero, value NaN, when there are no runs.
AggregateEstimate IqmWithInterval(const Strata& runs, int resamples, std::uint64_t seed,
                                  double level = 0.95);

/// ProbabilityOfImprovement with a stratified bootstrap interval: each replicate resamples the
/// runs of `a` and of `b` within every task, independently, with replacement.
AggregateEstimate ProbabilityOfImprovementWithInterval(const Strata& a, const Strata& b,
                                                       int resamples, std::uint64_t seed,
                                                       double level = 0.95);

}  // namespace adb::stats
