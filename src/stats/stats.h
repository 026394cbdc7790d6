#pragma once

/// @file
/// Nonparametric statistics for comparing result sets: the two-sided Mann–Whitney U test
/// (Wilcoxon rank-sum) over the per-seed values of two groups.

#include <span>

namespace adb::stats {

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
