#pragma once

/// @file
/// The statistics of a group of values (the seeds of a result group, the repetitions of a
/// benchmark), defined once: mean, sample standard deviation and Student t interval, the median,
/// a seeded percentile bootstrap interval, and the two-sided Mann–Whitney U test (Wilcoxon
/// rank-sum) for comparing two groups.

#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <utility>

namespace adb::stats {

/// Mean, sample standard deviation and a two-sided 95 % Student t interval of the mean.
/// n = 1: std 0 and ci95 [mean, mean]. n = 0: all zero.
struct SampleStats {
  double mean = 0.0, std = 0.0, ci_lo = 0.0, ci_hi = 0.0;
  int n = 0;
};
SampleStats ComputeStats(std::span<const double> values);

/// The scale a Student t interval is computed on.
enum class Scale {
  kLinear,  ///< the values themselves
  kLog,     ///< log x, for values > 0
  kLogit,   ///< log(x / (1 - x)), for values in (0, 1)
};

/// The two-sided 95 % Student t interval of the mean of the values on `scale`, mapped back:
/// kLinear mean ± t s / √n (of the mean); kLog exp(mean log x ± t s_log / √n) (of the geometric
/// mean, always > 0); kLogit logistic(mean logit x ± t s_logit / √n) (of the back-transformed
/// mean logit, always in (0, 1)); t = StudentT975(n - 1). nullopt for fewer than 2 values or a
/// value outside the scale's domain (<= 0 for kLog, outside (0, 1) for kLogit; any non-finite
/// value).
std::optional<std::pair<double, double>> StudentTInterval(std::span<const double> values,
                                                          Scale scale);

/// The 0.975 quantile of Student's t distribution with `df` >= 1 degrees of freedom (a table up
/// to 30, the Cornish-Fisher expansion beyond). Throws std::invalid_argument for df < 1.
double StudentT975(int df);

/// The regularised incomplete beta function I_x(a, b) for a, b > 0 and x in [0, 1] (continued
/// fraction, Lentz's method, accurate to about 1e-14). Throws std::invalid_argument otherwise.
double RegularizedIncompleteBeta(double a, double b, double x);

/// The cumulative distribution function of Student's t distribution with `df` > 0 degrees of
/// freedom (df need not be an integer): P(T <= t) = 1 - I_{df/(df+t^2)}(df/2, 1/2) / 2 for
/// t >= 0. Throws std::invalid_argument for df <= 0 or a NaN t.
double StudentTCdf(double t, double df);

/// The quantile of Student's t distribution: the t with StudentTCdf(t, df) = p, for p in (0, 1)
/// and df > 0 (closed forms for df 1 and 2, bisection on the CDF otherwise). Throws
/// std::invalid_argument outside those ranges.
double StudentTQuantile(double p, double df);

/// The median (the mean of the two middle values for an even count); NaN when empty.
double Median(std::span<const double> values);

/// A percentile bootstrap interval of a statistic and the standard deviation of its replicates.
struct BootstrapInterval {
  double lo = 0.0, hi = 0.0, std = 0.0;
  int resamples = 0;  // replicates that gave a finite value
};

/// The statistic of a resample: the indices (into the original n items, with repetition).
using ResampleStatistic = std::function<double(std::span<const std::size_t> indices)>;

/// Draws `resamples` resamples of n items with replacement (std::mt19937_64 seeded with `seed`,
/// so the interval is reproducible) and returns the two-sided `level` percentile interval of
/// `statistic` over them; replicates that are not finite are dropped (a statistic rejects a
/// degenerate resample by returning NaN; `resamples` counts the kept ones). All zero when n is 0
/// or no replicate is finite.
BootstrapInterval Bootstrap(std::size_t n, const ResampleStatistic& statistic, int resamples,
                            std::uint64_t seed, double level = 0.95);

/// The result of a two-sided Mann–Whitney U test of samples a and b.
struct MannWhitney {
  double u1 = 0.0;       // U of a: the number of pairs (a_i, b_j) with a_i > b_j, ties counting 1/2
  double p_value = 1.0;  // two-sided
  /// Rank-biserial correlation 2 u1 / (n1 n2) - 1 in [-1, 1]: > 0 when a tends to exceed b.
  double effect = 0.0;
  /// True when p comes from the exact permutation distribution of the rank sum (midranks for
  /// ties), used up to kMaxExact values in all; false for the normal approximation with tie
  /// and continuity correction.
  bool exact = false;
  int n1 = 0, n2 = 0;
};

/// Largest n1 + n2 for which the exact distribution is computed.
inline constexpr int kMaxExact = 40;

/// How the p-value is computed.
enum class PMethod {
  kAuto,        // exact up to kMaxExact values in all, normal approximation beyond
  kExact,       // the exact permutation distribution (cost grows as n1 (n1 + n2)^3)
  kAsymptotic,  // the normal approximation with tie and continuity correction
};

/// The two-sided Mann–Whitney U test. Throws std::invalid_argument on a non-finite value.
/// When either side is empty, or every value is tied, p_value is 1 and effect 0.
MannWhitney MannWhitneyU(std::span<const double> a, std::span<const double> b,
                         PMethod method = PMethod::kAuto);

/// The smallest two-sided p-value the exact test can give for sample sizes n1, n2 (no ties):
/// 2 / C(n1 + n2, n1). With 3 seeds per side it is 0.1, so no difference can be significant
/// at alpha 0.05 — callers report that as insufficient data rather than as "unchanged".
double MinimumPValue(int n1, int n2);

}  // namespace adb::stats
