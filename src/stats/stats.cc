#include "stats/stats.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <numeric>
#include <stdexcept>
#include <string>
#include <vector>

#include "common/rng.h"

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

// the continued fraction of the incomplete beta function (Numerical Recipes' betacf, modified
// Lentz's method)
double BetaContinuedFraction(double a, double b, double x) {
  constexpr double kTiny = 1e-300, kEps = 1e-15;
  const double qab = a + b, qap = a + 1.0, qam = a - 1.0;
  double c = 1.0, d = 1.0 - qab * x / qap;
  if (std::abs(d) < kTiny) d = kTiny;
  d = 1.0 / d;
  double h = d;
  for (int m = 1; m <= 500; ++m) {
    const double m2 = 2.0 * m;
    // the even step
    double aa = m * (b - m) * x / ((qam + m2) * (a + m2));
    d = 1.0 + aa * d;
    if (std::abs(d) < kTiny) d = kTiny;
    c = 1.0 + aa / c;
    if (std::abs(c) < kTiny) c = kTiny;
    d = 1.0 / d;
    h *= d * c;
    // the odd step
    aa = -(a + m) * (qab + m) * x / ((a + m2) * (qap + m2));
    d = 1.0 + aa * d;
    if (std::abs(d) < kTiny) d = kTiny;
    c = 1.0 + aa / c;
    if (std::abs(c) < kTiny) c = kTiny;
    d = 1.0 / d;
    const double del = d * c;
    h *= del;
    if (std::abs(del - 1.0) < kEps) break;
  }
  return h;
}

}  // namespace

double RegularizedIncompleteBeta(double a, double b, double x) {
  if (!(a > 0.0) || !(b > 0.0) || !(x >= 0.0 && x <= 1.0)) {
    throw std::invalid_argument(
        "RegularizedIncompleteBeta: needs a, b > 0 and x in [0, 1], got a " + std::to_string(a) +
        ", b " + std::to_string(b) + ", x " + std::to_string(x));
  }
  if (x == 0.0 || x == 1.0) return x;
  // the prefactor x^a (1 - x)^b / (a B(a, b)), in logs
  const double log_front =
      std::lgamma(a + b) - std::lgamma(a) - std::lgamma(b) + a * std::log(x) + b * std::log1p(-x);
  // the continued fraction converges fast for x < (a + 1) / (a + b + 2); use the symmetry beyond
  if (x < (a + 1.0) / (a + b + 2.0))
    return std::exp(log_front) * BetaContinuedFraction(a, b, x) / a;
  return 1.0 - std::exp(log_front) * BetaContinuedFraction(b, a, 1.0 - x) / b;
}

double StudentTCdf(double t, double df) {
  if (!(df > 0.0) || std::isnan(t)) {
    throw std::invalid_argument("StudentTCdf: needs df > 0 and a number t, got df " +
                                std::to_string(df) + ", t " + std::to_string(t));
  }
  if (std::isinf(t)) return t > 0 ? 1.0 : 0.0;
  // the two-sided tail 2 P(T > |t|) = I_{df / (df + t^2)}(df / 2, 1 / 2)
  const double tail = RegularizedIncompleteBeta(0.5 * df, 0.5, df / (df + t * t));
  return t >= 0.0 ? 1.0 - 0.5 * tail : 0.5 * tail;
}

double StudentTQuantile(double p, double df) {
  if (!(p > 0.0 && p < 1.0) || !(df > 0.0)) {
    throw std::invalid_argument("StudentTQuantile: needs p in (0, 1) and df > 0, got p " +
                                std::to_string(p) + ", df " + std::to_string(df));
  }
  // closed forms: Cauchy (df 1) and df 2
  if (df == 1.0) return std::tan(std::numbers::pi * (p - 0.5));
  if (df == 2.0) return (2.0 * p - 1.0) / std::sqrt(2.0 * p * (1.0 - p));
  if (p == 0.5) return 0.0;
  // bisection on the upper half (the distribution is symmetric)
  const double q = p > 0.5 ? p : 1.0 - p;
  double lo = 0.0, hi = 1.0;
  while (StudentTCdf(hi, df) < q && hi < 1e300) hi *= 2.0;
  for (int i = 0; i < 200 && hi - lo > 1e-15 * hi; ++i) {
    const double mid = 0.5 * (lo + hi);
    (StudentTCdf(mid, df) < q ? lo : hi) = mid;
  }
  const double t = 0.5 * (lo + hi);
  return p > 0.5 ? t : -t;
}

double StudentT975(int df) {
  static constexpr double kTable[30] = {
      12.706204736, 4.302652730, 3.182446305, 2.776445105, 2.570581836, 2.446911851,
      2.364624252,  2.306004135, 2.262157163, 2.228138852, 2.200985160, 2.178812830,
      2.160368656,  2.144786688, 2.131449546, 2.119905299, 2.109815578, 2.100922040,
      2.093024054,  2.085963447, 2.079613845, 2.073873068, 2.068657610, 2.063898562,
      2.059538553,  2.055529439, 2.051830516, 2.048407142, 2.045229642, 2.042272456};
  if (df < 1) throw std::invalid_argument("StudentT975: df must be >= 1");
  if (df <= 30) return kTable[df - 1];
  // Cornish-Fisher expansion about the normal quantile (Abramowitz & Stegun 26.7.5)
  const double z = 1.959963984540054, v = df;
  const double z3 = z * z * z, z5 = z3 * z * z, z7 = z5 * z * z, z9 = z7 * z * z;
  const double g1 = (z3 + z) / 4.0;
  const double g2 = (5 * z5 + 16 * z3 + 3 * z) / 96.0;
  const double g3 = (3 * z7 + 19 * z5 + 17 * z3 - 15 * z) / 384.0;
  const double g4 = (79 * z9 + 776 * z7 + 1482 * z5 - 1920 * z3 - 945 * z) / 92160.0;
  return z + g1 / v + g2 / (v * v) + g3 / (v * v * v) + g4 / (v * v * v * v);
}

SampleStats ComputeStats(std::span<const double> values) {
  SampleStats s;
  s.n = static_cast<int>(values.size());
  if (s.n == 0) return s;
  double sum = 0.0;
  for (const double v : values) sum += v;
  s.mean = sum / s.n;
  if (s.n == 1) {
    s.ci_lo = s.ci_hi = s.mean;
    return s;
  }
  double ss = 0.0;
  for (const double v : values) ss += (v - s.mean) * (v - s.mean);
  s.std = std::sqrt(ss / (s.n - 1));
  const double half = StudentT975(s.n - 1) * s.std / std::sqrt(static_cast<double>(s.n));
  s.ci_lo = s.mean - half;
  s.ci_hi = s.mean + half;
  return s;
}

std::optional<std::pair<double, double>> StudentTInterval(std::span<const double> values,
                                                          Scale scale) {
  if (values.size() < 2) return std::nullopt;
  // the values on the interval's scale
  std::vector<double> y;
  y.reserve(values.size());
  for (const double x : values) {
    if (!std::isfinite(x)) return std::nullopt;
    switch (scale) {
      case Scale::kLinear:
        y.push_back(x);
        break;
      case Scale::kLog:
        if (!(x > 0.0)) return std::nullopt;
        y.push_back(std::log(x));
        break;
      case Scale::kLogit:
        if (!(x > 0.0 && x < 1.0)) return std::nullopt;
        y.push_back(std::log(x) - std::log1p(-x));
        break;
    }
  }
  const SampleStats s = ComputeStats(y);
  // back to the values' scale
  const auto back = [scale](double v) {
    switch (scale) {
      case Scale::kLinear:
        return v;
      case Scale::kLog:
        return std::exp(v);
      case Scale::kLogit:
        return 1.0 / (1.0 + std::exp(-v));
    }
    return v;
  };
  return std::make_pair(back(s.ci_lo), back(s.ci_hi));
}

double Median(std::span<const double> values) {
  if (values.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::vector<double> v(values.begin(), values.end());
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

BootstrapInterval Bootstrap(std::size_t n, const ResampleStatistic& statistic, int resamples,
                            std::uint64_t seed, double level) {
  BootstrapInterval out;
  if (n == 0 || resamples <= 0) return out;
  Rng rng(seed);
  std::vector<std::size_t> indices(n);
  std::vector<double> replicates;
  replicates.reserve(static_cast<std::size_t>(resamples));
  for (int r = 0; r < resamples; ++r) {
    for (std::size_t& i : indices) i = static_cast<std::size_t>(rng.Index(n));
    const double x = statistic(indices);
    if (std::isfinite(x)) replicates.push_back(x);
  }
  if (replicates.empty()) return out;
  std::sort(replicates.begin(), replicates.end());
  out.resamples = static_cast<int>(replicates.size());
  // the percentile interval, by linear interpolation between order statistics
  const auto quantile = [&](double p) {
    const double pos = p * static_cast<double>(replicates.size() - 1);
    const std::size_t lo = static_cast<std::size_t>(std::floor(pos));
    const std::size_t hi = std::min(lo + 1, replicates.size() - 1);
    return replicates[lo] + (pos - static_cast<double>(lo)) * (replicates[hi] - replicates[lo]);
  };
  out.lo = quantile(0.5 * (1.0 - level));
  out.hi = quantile(1.0 - 0.5 * (1.0 - level));
  out.std = ComputeStats(replicates).std;
  return out;
}

MannWhitney MannWhitneyU(std::span<const double> a, std::span<const double> b, PMethod method) {
  for (const auto side : {a, b}) {
    for (const double v : side) {
      if (!std::isfinite(v))
        throw std::invalid_argument("MannWhitneyU: non-finite value " + std::to_string(v));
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
