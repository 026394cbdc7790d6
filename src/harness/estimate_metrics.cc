#include "harness/estimate_metrics.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>

#include "common/check.h"

namespace adb::harness {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// mean and variance (1/N) of x, two passes; {NaN, NaN} when empty
struct Moments {
  double mean = kNaN;
  double variance = kNaN;
};

Moments MeanVariance(std::span<const double> x) {
  Moments m;
  if (x.empty()) return m;
  double sum = 0.0;
  for (const double v : x) sum += v;
  m.mean = sum / static_cast<double>(x.size());
  double ss = 0.0;
  for (const double v : x) ss += (v - m.mean) * (v - m.mean);
  m.variance = ss / static_cast<double>(x.size());
  return m;
}

// all values equal: a variance that is zero up to rounding counts as none
bool Constant(std::span<const double> x) {
  return std::adjacent_find(x.begin(), x.end(), std::not_equal_to<>()) == x.end();
}

double MeanSquaredError(std::span<const double> estimate, std::span<const double> truth) {
  double sum = 0.0;
  for (std::size_t k = 0; k < truth.size(); ++k) {
    const double e = estimate[k] - truth[k];
    sum += e * e;
  }
  return sum / static_cast<double>(truth.size());
}

}  // namespace

std::optional<double> EstimateNmse(std::span<const double> estimate,
                                   std::span<const double> truth) {
  ADB_CHECK_SIZE(estimate.size(), truth.size());
  if (truth.empty() || Constant(truth)) return std::nullopt;
  return MeanSquaredError(estimate, truth) / MeanVariance(truth).variance;
}

LoadParamScore ScoreLoadParam(std::span<const double> t, std::span<const double> estimate,
                              std::span<const double> truth, double settle_time) {
  ADB_CHECK_SIZE(estimate.size(), t.size());
  ADB_CHECK_SIZE(truth.size(), t.size());
  ADB_THROW_UNLESS_MSG(settle_time >= 0.0, "settle_time must be >= 0");
  LoadParamScore out;
  if (t.empty()) {
    out.squared_error = out.truth = out.truth_variance = kNaN;
    return out;
  }
  // the window: every sample from t[0] + settle_time on (times increase)
  const double start = t.front() + settle_time;
  const std::size_t first =
      static_cast<std::size_t>(std::lower_bound(t.begin(), t.end(), start) - t.begin());
  const std::span<const double> e = estimate.subspan(first), x = truth.subspan(first);
  out.samples = static_cast<long>(x.size());
  if (x.empty()) {
    out.squared_error = out.truth = out.truth_variance = kNaN;
    return out;
  }
  const Moments m = MeanVariance(x);
  out.squared_error = MeanSquaredError(e, x);
  out.truth = m.mean;
  out.truth_variance = Constant(x) ? 0.0 : m.variance;
  if (out.truth_variance > 0.0) out.nmse = out.squared_error / out.truth_variance;
  return out;
}

std::optional<double> AcrossTrialsNmse(std::span<const double> squared_errors,
                                       std::span<const double> truths) {
  ADB_CHECK_SIZE(squared_errors.size(), truths.size());
  if (truths.size() < 2 || Constant(truths)) return std::nullopt;
  double err = 0.0;
  for (const double v : squared_errors) err += v;
  const Moments m = MeanVariance(truths);
  return err / (m.variance * static_cast<double>(truths.size()));
}

std::vector<SettlingTime> EstimateSettlingTimes(std::span<const double> t,
                                                std::span<const double> estimate,
                                                std::span<const double> truth,
                                                const SettlingBand& band) {
  ADB_CHECK_SIZE(estimate.size(), t.size());
  ADB_CHECK_SIZE(truth.size(), t.size());
  ADB_THROW_UNLESS_MSG(band.absolute >= 0.0 && band.relative >= 0.0,
                       "the settling band must be >= 0");
  std::vector<SettlingTime> out;
  const std::size_t n = t.size();
  for (std::size_t k = 1; k < n; ++k) {
    if (truth[k] == truth[k - 1]) continue;
    // the segment under the new truth: [k, end)
    std::size_t end = k + 1;
    while (end < n && truth[end] == truth[k]) ++end;
    const double half_width =
        std::max(band.absolute, band.relative * std::abs(truth[k] - truth[k - 1]));
    // walk back from the segment's end while the estimate is inside the band
    std::size_t settled = end;
    while (settled > k && std::abs(estimate[settled - 1] - truth[k]) <= half_width) --settled;
    SettlingTime s;
    s.switch_time = t[k];
    s.censored = settled == end;
    s.time = (s.censored ? t[end - 1] : t[settled]) - t[k];
    out.push_back(s);
  }
  return out;
}

}  // namespace adb::harness
