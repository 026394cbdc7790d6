#include "stats/aggregate.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "common/rng.h"

namespace adb::stats {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// the share of pairs (x of a, y of b) with x < y, ties one half
double PairShareBelow(std::span<const double> a, std::span<const double> b) {
  double below = 0.0;
  for (const double x : a) {
    for (const double y : b) below += x < y ? 1.0 : (x == y ? 0.5 : 0.0);
  }
  return below / (static_cast<double>(a.size()) * static_cast<double>(b.size()));
}

// the percentile interval of `replicates` (sorted here), linear between order statistics
void PercentileInterval(std::vector<double>* replicates, double level, AggregateEstimate* out) {
  if (replicates->empty()) return;
  std::sort(replicates->begin(), replicates->end());
  const auto quantile = [&](double p) {
    const double pos = p * static_cast<double>(replicates->size() - 1);
    const std::size_t lo = static_cast<std::size_t>(std::floor(pos));
    const std::size_t hi = std::min(lo + 1, replicates->size() - 1);
    return (*replicates)[lo] +
           (pos - static_cast<double>(lo)) * ((*replicates)[hi] - (*replicates)[lo]);
  };
  out->lo = quantile(0.5 * (1.0 - level));
  out->hi = quantile(1.0 - 0.5 * (1.0 - level));
  out->resamples = static_cast<int>(replicates->size());
}

// one stratified resample of `runs` into `out` (same shape): each stratum drawn from itself
void Resample(const Strata& runs, Rng* rng, Strata* out) {
  out->resize(runs.size());
  for (std::size_t k = 0; k < runs.size(); ++k) {
    const std::vector<double>& s = runs[k];
    std::vector<double>& r = (*out)[k];
    r.resize(s.size());
    for (double& x : r) x = s[rng->Index(s.size())];
  }
}

}  // namespace

double InterquartileMean(std::span<const double> values) {
  if (values.empty()) return kNaN;
  std::vector<double> v(values.begin(), values.end());
  for (const double x : v) {
    if (!std::isfinite(x))
      throw std::invalid_argument("InterquartileMean: non-finite value " + std::to_string(x));
  }
  std::sort(v.begin(), v.end());
  const std::size_t cut = v.size() / 4;
  double sum = 0.0;
  for (std::size_t i = cut; i < v.size() - cut; ++i) sum += v[i];
  return sum / static_cast<double>(v.size() - 2 * cut);
}

double PooledInterquartileMean(const Strata& runs) {
  std::vector<double> all;
  for (const std::vector<double>& s : runs) all.insert(all.end(), s.begin(), s.end());
  return InterquartileMean(all);
}

double ProbabilityOfImprovement(const Strata& a, const Strata& b) {
  double sum = 0.0;
  int tasks = 0;
  for (std::size_t k = 0; k < std::min(a.size(), b.size()); ++k) {
    if (a[k].empty() || b[k].empty()) continue;
    sum += PairShareBelow(a[k], b[k]);
    ++tasks;
  }
  return tasks == 0 ? kNaN : sum / tasks;
}

AggregateEstimate IqmWithInterval(const Strata& runs, int resamples, std::uint64_t seed,
                                  double level) {
  AggregateEstimate out;
  out.value = PooledInterquartileMean(runs);
  if (!std::isfinite(out.value)) return out;
  Rng rng(seed);
  Strata draw;
  std::vector<double> replicates;
  replicates.reserve(static_cast<std::size_t>(std::max(resamples, 0)));
  for (int i = 0; i < resamples; ++i) {
    Resample(runs, &rng, &draw);
    replicates.push_back(PooledInterquartileMean(draw));
  }
  PercentileInterval(&replicates, level, &out);
  return out;
}

AggregateEstimate ProbabilityOfImprovementWithInterval(const Strata& a, const Strata& b,
                                                       int resamples, std::uint64_t seed,
                                                       double level) {
  AggregateEstimate out;
  out.value = ProbabilityOfImprovement(a, b);
  if (!std::isfinite(out.value)) return out;
  Rng rng(seed);
  Strata da, db;
  std::vector<double> replicates;
  replicates.reserve(static_cast<std::size_t>(std::max(resamples, 0)));
  for (int i = 0; i < resamples; ++i) {
    Resample(a, &rng, &da);
    Resample(b, &rng, &db);
    replicates.push_back(ProbabilityOfImprovement(da, db));
  }
  PercentileInterval(&replicates, level, &out);
  return out;
}

}  // namespace adb::stats
