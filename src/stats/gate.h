#pragma once

/// @file
/// The regression gate: the one verdict function that `adaptbench compare`, `adaptbench report
/// --baseline` and `adaptbench history` use to decide whether one quantity of one group changed
/// between a base and a new result set (or benchmark file).
///
/// Values pair by seed when both sides ran the same configuration (same labels, same resolved
/// config apart from the seed, ConfigDifferences): the simulation is deterministic, so a pair
/// differs only by what the code changed. Then the test is paired:
/// - every pair equal: *identical*;
/// - the per-seed log ratios d_i = ln(new_i / base_i) (all values > 0; otherwise the differences
///   new_i - base_i) get a one-sample Student t test of mean 0 with n - 1 degrees of freedom; the
///   effect is the geometric-mean ratio exp(mean d) - 1 (differences: mean d / |mean base|), with
///   its two-sided (1 - alpha) confidence interval exp(mean d +- t_{1-alpha/2, n-1} s / sqrt n);
/// - all d equal and not zero (sample standard deviation 0, or below 1e-9 |mean d|, which is
///   rounding: a consistent change, e.g. x3 on every seed, of values that differ by seed): p = 0
///   and the interval is the ratio itself;
/// - one pair only: the test cannot be done (insufficient data).
/// Values that do not pair (other seeds, no configuration) get the two-sided Mann–Whitney U test
/// (stats.h) and the relative change of the medians; identical multisets are *identical*.
///
/// One distinct seed: when each side has at least 2 values and every value of a side is the same
/// (the seeds are copies: noise 0 without per-seed variation), there is one run per side, not a
/// sample; no test runs (p is NaN, test "deterministic (1 distinct seed)"). The comparison is
/// the deterministic one of the two values: *identical* when equal, else the relative change
/// (new - base) / |base| judged by min_effect alone (the values are exact, a change is real).
///
/// The minimum effect: a change counts when |e| >= min_effect ("at least min_effect"; a change of
/// exactly min_effect counts), with e within 1e-9 relative of min_effect taken as equal to it
/// (AtLeastMinEffect), so that a ratio of exactly 1 + min_effect computed through logarithms
/// still counts. A zero change never counts.
///
/// The verdict, with e the effect and p the test's p:
/// - |e| below min_effect: *unchanged* (the test cannot make a small change count);
/// - |e| at least min_effect and p < alpha (unpaired: the rank effect agreeing in sign):
///   *regressed* or *improved* by the direction, *changed* without one;
/// - |e| at least min_effect and fail_on_effect, or one distinct seed: the same, whatever p;
/// - |e| at least min_effect, the test could not reach alpha at all (unpaired: the smallest
///   attainable p, 2 / C(n1 + n2, n1), is not below alpha; paired: one pair): *insufficient
///   data*;
/// - |e| at least min_effect otherwise: *inconclusive*.
/// Every comparison whose effect is at least min_effect carries the reason when it is not
/// regressed, improved or changed (Decision::note), so no large change goes unmentioned.
///
/// The verdict of a whole comparison (SetVerdict, from the tally of every comparison's and
/// status change's verdict): *not comparable* when nothing was compared, *mixed* when something
/// regressed and something improved, *regression* / *improvement* when only one of the two
/// happened, *identical* when every comparison is identical, else *unchanged*. Regression and
/// mixed fail a gate (SetVerdictFails).

#include <cstdint>
#include <map>
#include <nlohmann/json.hpp>
#include <span>
#include <string>
#include <vector>

#include "stats/stats.h"

namespace adb::stats {

/// Which way is better for a quantity.
enum class Direction { kLowerBetter, kHigherBetter, kUnknown };

/// The verdict of one comparison (or of a status change, or overall).
enum class Verdict {
  kImproved,
  kRegressed,
  kUnchanged,
  kInsufficientData,
  kChanged,
  kIdentical,
  kInconclusive
};

/// "improved", "regressed", "unchanged", "insufficient data", "changed" (significant and large,
/// but the quantity has no known direction), "identical", "inconclusive".
const char* VerdictName(Verdict v);

/// True for regressed, improved and changed: the verdicts that report a change.
bool IsChange(Verdict v);

/// |rel_change| >= min_effect, with a relative tolerance of 1e-9 on the boundary (a change of
/// exactly min_effect counts, also when rounding puts it a few ulps below); false for a zero or
/// NaN change.
bool AtLeastMinEffect(double rel_change, double min_effect);

/// The verdict of a whole comparison of two result sets or benchmark files.
enum class SetVerdict { kRegression, kImprovement, kMixed, kUnchanged, kIdentical, kNotComparable };

/// "regression", "improvement", "mixed", "unchanged", "identical", "not comparable".
const char* SetVerdictName(SetVerdict v);

/// True for regression and mixed: the verdicts on which a gate fails (exit status 1).
bool SetVerdictFails(SetVerdict v);

/// How many comparisons (and status changes) had each verdict.
struct Tally {
  int regressed = 0, improved = 0, unchanged = 0, insufficient = 0, changed = 0;
  int identical = 0, inconclusive = 0;
  void Add(Verdict v);
  int Total() const {
    return regressed + improved + unchanged + insufficient + changed + identical + inconclusive;
  }
};

/// The one verdict of a tally: not comparable when it is empty, mixed when it has regressions
/// and improvements, regression or improvement when it has only one kind, identical when every
/// entry is identical, else unchanged.
SetVerdict DecideSet(const Tally& tally);

/// The options of the gate.
struct GateOptions {
  double alpha = 0.05;       ///< two-sided significance level
  double min_effect = 0.05;  ///< smallest relative change that counts
  /// Decide by the effect alone: a change of at least min_effect is a regression or improvement
  /// whatever p is (deterministic sweeps, where any paired difference is real).
  bool fail_on_effect = false;
};

/// A one-sample t test of the per-pair log ratios (or differences).
struct PairedTest {
  int n = 0;               ///< pairs
  bool log_ratio = false;  ///< true: d = ln(new / base); false: d = new - base
  double mean = 0.0, sd = 0.0;
  double t = 0.0;                   ///< mean / (sd / sqrt n); +-inf when sd is 0 and mean is not
  double p_value = 1.0;             ///< two-sided; 0 for a zero-variance non-zero mean; 1 for n < 2
  double ci_lo = 0.0, ci_hi = 0.0;  ///< the (1 - alpha) interval of the mean of d
};

/// The paired test of `next` against `base` (same length, pair i is base[i], next[i]); log ratios
/// when every value is > 0. `alpha` sets the interval's level.
/// @throws std::exception for different lengths or a non-finite value.
PairedTest PairedTTest(std::span<const double> base, std::span<const double> next, double alpha);

/// The decision on one quantity.
struct Decision {
  Verdict verdict = Verdict::kInsufficientData;
  bool paired = false;
  /// "paired t (log ratio)", "paired t (difference)", "Mann-Whitney U", "deterministic (1
  /// distinct seed)", "paired" (identical pairs), ""
  std::string test;
  /// The relative change: paired, the geometric-mean ratio - 1 (log ratios) or mean difference
  /// over |mean base|; unpaired, (median new - median base) / |median base|. +-inf when the base
  /// is 0 and the new side not, 0 when both are 0, NaN when a side is empty.
  double rel_change = 0.0;
  /// new / base: exp(mean log ratio) when paired on log ratios, else the ratio of the medians
  /// when both are > 0; NaN when there is none.
  double ratio = 0.0;
  /// The (1 - alpha) confidence interval of `ratio` (paired only; NaN otherwise).
  double ratio_lo = 0.0, ratio_hi = 0.0;
  double p_value = 1.0;  ///< of the test used; NaN when none ran (one distinct seed)
  /// the smallest p the sample sizes allow (0 when paired with n >= 2; NaN with one distinct
  /// seed)
  double min_p = 1.0;
  bool beyond_min_effect = false;  ///< AtLeastMinEffect(rel_change, min_effect)
  /// The distinct values of each side (1: the seeds are copies of one run).
  int base_distinct = 0, new_distinct = 0;
  /// Each side has >= 2 values, all equal: one distinct seed, decided without a test.
  bool one_distinct = false;
  PairedTest paired_test;    ///< when paired
  MannWhitney mann_whitney;  ///< always computed (new values as a, base values as b)
  std::string note;          ///< why, when the verdict is not a change but the effect is
};

/// The verdict on `next` against `base`. `paired`: base[i] and next[i] are the same seed of the
/// same configuration (same lengths required). Values must be finite.
/// @throws std::exception for paired samples of different lengths or a non-finite value.
Decision Decide(std::span<const double> base, std::span<const double> next, bool paired,
                Direction direction, const GateOptions& options);

/// Values by seed, and the decision on them: paired on the seeds both sides have when
/// `same_config` and there is at least one, unpaired on all values otherwise.
struct SeedDecision {
  std::vector<std::uint64_t> seeds;  ///< the paired seeds (empty when unpaired)
  std::vector<double> base, next;    ///< the values tested (in seed order)
  Decision decision;
};
SeedDecision DecideBySeed(const std::map<std::uint64_t, double>& base,
                          const std::map<std::uint64_t, double>& next, bool same_config,
                          Direction direction, const GateOptions& options);

/// The differences between two cell configurations (the canonical `config` of a cell), seed
/// left out: "episode.iterations: 10 -> 2", "method.params.k: missing -> 3", long values shown
/// as "(differs)". Empty when they are the same configuration.
std::vector<std::string> ConfigDifferences(const nlohmann::json& base, const nlohmann::json& next);

}  // namespace adb::stats
