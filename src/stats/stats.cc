#include "stats/stats.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string>
#include <vector>

namespace adb::stats {
namespace {

// Doubled midranks (integers) of the pooled sample, in the order a then b, and the tie term
// sum(t^3 - t) over groups of tied values.
void DoubledMidranks(std::span<const double> a, std::span<const double> b, std::vector<int>* ranks2,
                     double* tie_term) {
  const std::size_t n = a.size() + b.size();
  std::vector<double> pooled(a.begin(), a.end());
  pooled.insert(pooled.end(), b.begin(), b.end());
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t i, std::size_t j) { return pooled[i] < pooled[j]; });
  ranks2->assign(n, 0);
  *tie_term = 0.0;
  for (std::size_t lo = 0; lo < n;) {
    std::size_t hi = lo + 1;
    while (hi < n && pooled[order[hi]] == pooled[order[lo]]) ++hi;
    // ranks lo+1 .. hi share the midrank (lo + 1 + hi) / 2; doubled: lo + 1 + hi
    for (std::size_t k = lo; k < hi; ++k) (*ranks2)[order[k]] = static_cast<int>(lo + 1 + hi);
    const double t = static_cast<double>(hi - lo);
    *tie_term += t * t * t - t;
    lo = hi;
  }
}

// Two-sided exact p-value of the doubled rank sum w2 of n1 items chosen from `ranks2`, by the
// permutation distribution (counts of subsets of size n1 per doubled rank sum).
double ExactPValue(const std::vector<int>& ranks2, int n1, long w2) {
  const int total_sum = std::accumulate(ranks2.begin(), ranks2.end(), 0);
  // count[k][s]: subsets of size k with doubled rank sum s (counts fit doubles exactly here)
  std::vector<std::vector<double>> count(n1 + 1, std::vector<double>(total_sum + 1, 0.0));
  count[0][0] = 1.0;
  int reach = 0;
  for (const int r : ranks2) {
    reach += r;
    for (int k = n1; k >= 1; --k) {
      for (int s = reach; s >= r; --s) count[k][s] += count[k - 1][s - r];
    }
  }
  double all = 0.0, lower = 0.0, upper = 0.0;
  for (int s = 0; s <= total_sum; ++s) {
    const double c = count[n1][s];
    all += c;
    if (s <= w2) lower += c;
    if (s >= w2) upper += c;
  }
  return std::min(1.0, 2.0 * std::min(lower, upper) / all);
}

}  // namespace

MannWhitney MannWhitneyU(std::span<const double> a, std::span<const double> b, PMethod method) {
  for (const auto side : {a, b}) {
    for (const double v : side) {
      if (!std::isfinite(v)) throw std::invalid_argument("MannWhitneyU: non-finite value " + std::to_string(v));
    }
  }
  MannWhitney r;
  r.n1 = static_cast<int>(a.size());
  r.n2 = static_cast<int>(b.size());
  if (r.n1 == 0 || r.n2 == 0) return r;

  std::vector<int> ranks2;
  double tie_term = 0.0;
  DoubledMidranks(a, b, &ranks2, &tie_term);
  long w2 = 0;  // doubled rank sum of a
  for (int i = 0; i < r.n1; ++i) w2 += ranks2[i];
  const double n1 = r.n1, n2 = r.n2, n = n1 + n2;
  r.u1 = 0.5 * static_cast<double>(w2) - n1 * (n1 + 1.0) / 2.0;
  r.effect = 2.0 * r.u1 / (n1 * n2) - 1.0;

  const double variance = n1 * n2 / 12.0 * ((n + 1.0) - tie_term / (n * (n - 1.0)));
  if (!(variance > 0.0)) {  // every value tied: no evidence either way
    r.effect = 0.0;
    return r;
  }
  if (method == PMethod::kExact || (method == PMethod::kAuto && r.n1 + r.n2 <= kMaxExact)) {
    r.exact = true;
    r.p_value = ExactPValue(ranks2, r.n1, w2);
    return r;
  }
  const double deviation = std::max(0.0, std::abs(r.u1 - n1 * n2 / 2.0) - 0.5);  // continuity
  r.p_value = std::min(1.0, std::erfc(deviation / std::sqrt(variance) / std::sqrt(2.0)));
  return r;
}

double MinimumPValue(int n1, int n2) {
  if (n1 <= 0 || n2 <= 0) return 1.0;
  double c = 1.0;  // C(n1 + n2, n1)
  for (int k = 1; k <= n1; ++k) c = c * (n2 + k) / k;
  return std::min(1.0, 2.0 / c);
}

}  // namespace adb::stats
