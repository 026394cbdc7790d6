// Tests for harness/estimate_metrics.cc: values against closed forms.

#include "harness/estimate_metrics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "common/rng.h"

namespace adb::harness {
namespace {

// a varying truth: a sine plus noise, and its mean and (1/N) variance
struct Series {
  std::vector<double> t, truth;
  double mean = 0.0, variance = 0.0;
};

Series VaryingTruth(int n) {
  Series s;
  Rng rng(4);
  for (int k = 0; k < n; ++k) {
    s.t.push_back(k * 1e-3);
    s.truth.push_back(1.0 + 0.5 * std::sin(k * 0.01) + 0.1 * rng.Gaussian());
  }
  for (const double x : s.truth) s.mean += x / n;
  for (const double x : s.truth) s.variance += (x - s.mean) * (x - s.mean) / n;
  return s;
}

TEST(EstimateMetricsTest, NmseIsZeroForTheTruthAndOneForItsMean) {
  const Series s = VaryingTruth(5000);
  ASSERT_GT(s.variance, 0.1);
  EXPECT_EQ(EstimateNmse(s.truth, s.truth), 0.0);
  // a constant estimate c: mean (c - x)^2 / var = 1 + (c - mean)^2 / var
  for (const double c : {s.mean, 0.0, 2.5}) {
    const std::vector<double> constant(s.truth.size(), c);
    const std::optional<double> nmse = EstimateNmse(constant, s.truth);
    ASSERT_TRUE(nmse.has_value());
    EXPECT_NEAR(*nmse, 1.0 + (c - s.mean) * (c - s.mean) / s.variance, 1e-12) << "c = " << c;
  }
  // a constant offset d: d^2 / var
  std::vector<double> offset = s.truth;
  for (double& v : offset) v += 0.05;
  EXPECT_NEAR(*EstimateNmse(offset, s.truth), 0.0025 / s.variance, 1e-12);
}

TEST(EstimateMetricsTest, NmseIsNullWithoutVariation) {
  const std::vector<double> truth(100, 0.1), estimate(100, 0.3);
  EXPECT_FALSE(EstimateNmse(estimate, truth).has_value());
  EXPECT_FALSE(EstimateNmse({}, {}).has_value());
  EXPECT_THROW(EstimateNmse(estimate, std::vector<double>(99, 0.1)), std::exception);
  // a non-finite estimate is not scored as a number
  std::vector<double> varying = {0.0, 1.0, 2.0}, bad = {0.0, NAN, 2.0};
  EXPECT_TRUE(std::isnan(*EstimateNmse(bad, varying)));
}

TEST(EstimateMetricsTest, LoadParamScoreAveragesOverTheWindowAfterSettling) {
  // t = 0 .. 0.9 s; the estimate converges from 0 to the truth 2 and then is off by 0.1
  const std::vector<double> t = {0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9};
  const std::vector<double> truth(10, 2.0);
  const std::vector<double> estimate = {0.0, 1.0, 1.5, 1.9, 2.0, 2.1, 1.9, 2.1, 1.9, 2.1};
  const LoadParamScore s = ScoreLoadParam(t, estimate, truth, 0.45);
  EXPECT_EQ(s.samples, 5);
  EXPECT_NEAR(s.squared_error, 0.01, 1e-15);
  EXPECT_EQ(s.truth, 2.0);
  EXPECT_EQ(s.truth_variance, 0.0);
  EXPECT_FALSE(s.nmse.has_value());
  // no settling window: every sample counts
  const LoadParamScore all = ScoreLoadParam(t, estimate, truth, 0.0);
  EXPECT_EQ(all.samples, 10);
  EXPECT_NEAR(all.squared_error, (4.0 + 1.0 + 0.25 + 0.01 + 0.0 + 5 * 0.01) / 10.0, 1e-15);
  // a window past the end is empty
  const LoadParamScore none = ScoreLoadParam(t, estimate, truth, 5.0);
  EXPECT_EQ(none.samples, 0);
  EXPECT_TRUE(std::isnan(none.squared_error));
  EXPECT_THROW(ScoreLoadParam(t, estimate, truth, -1.0), std::exception);
}

TEST(EstimateMetricsTest, LoadParamScoreOfANonStationaryTruthIsItsTimeSeriesNmse) {
  const Series s = VaryingTruth(4000);
  const std::vector<double> constant(s.truth.size(), 0.7);
  const LoadParamScore score = ScoreLoadParam(s.t, constant, s.truth, 0.9995);
  // the window is the second half: the closed form over it
  const std::vector<double> tail(s.truth.begin() + 1000, s.truth.end());
  double mean = 0.0, var = 0.0;
  for (const double x : tail) mean += x / tail.size();
  for (const double x : tail) var += (x - mean) * (x - mean) / tail.size();
  EXPECT_EQ(score.samples, 3000);
  EXPECT_NEAR(score.truth, mean, 1e-12);
  EXPECT_NEAR(score.truth_variance, var, 1e-12);
  ASSERT_TRUE(score.nmse.has_value());
  EXPECT_NEAR(*score.nmse, 1.0 + (0.7 - mean) * (0.7 - mean) / var, 1e-10);
}

TEST(EstimateMetricsTest, AcrossTrialsNmseIsPaper001s) {
  // truths 1, 2, 3 (sum of squared deviations 2), squared errors 0.1, 0.2, 0.3
  EXPECT_NEAR(
      *AcrossTrialsNmse(std::vector<double>{0.1, 0.2, 0.3}, std::vector<double>{1.0, 2.0, 3.0}),
      0.3, 1e-15);
  // trials whose estimate is the mean truth of all trials: nMSE 1; exact ones: 0
  Rng rng(9);
  std::vector<double> truths, errors_of_mean, exact;
  for (int i = 0; i < 50; ++i) truths.push_back(rng.Uniform(0.5, 3.0));
  double mean = 0.0;
  for (const double x : truths) mean += x / truths.size();
  for (const double x : truths) {
    errors_of_mean.push_back((x - mean) * (x - mean));
    exact.push_back(0.0);
  }
  EXPECT_NEAR(*AcrossTrialsNmse(errors_of_mean, truths), 1.0, 1e-12);
  EXPECT_EQ(*AcrossTrialsNmse(exact, truths), 0.0);
  // one trial, or trials of one truth, have no spread to normalise by
  EXPECT_FALSE(AcrossTrialsNmse(std::vector<double>{0.1}, std::vector<double>{1.0}).has_value());
  EXPECT_FALSE(
      AcrossTrialsNmse(std::vector<double>{0.1, 0.2}, std::vector<double>{1.0, 1.0}).has_value());
}

// a first-order response to each switch: e(t) = x1 + (x0 - x1) exp(-(t - ts) / tau) enters
// the 2 % band at tau ln 50 after the switch
TEST(EstimateMetricsTest, SettlingTimeOfAFirstOrderResponse) {
  const double dt = 1e-3, tau = 0.2;
  const std::vector<double> levels = {1.0, 3.0, 0.5, 2.0};
  const double dwell = 2.0;  // s per level: 10 tau, so every switch settles
  std::vector<double> t, truth, estimate;
  double e = levels[0];
  for (std::size_t s = 0; s < levels.size(); ++s) {
    const double ts = s * dwell, from = e;
    for (long k = 0; k < static_cast<long>(dwell / dt); ++k) {
      const double tk = ts + k * dt;
      t.push_back(tk);
      truth.push_back(levels[s]);
      e = levels[s] + (from - levels[s]) * std::exp(-(tk - ts) / tau);
      estimate.push_back(e);
    }
  }
  const std::vector<SettlingTime> st = EstimateSettlingTimes(t, estimate, truth, SettlingBand{});
  ASSERT_EQ(st.size(), 3u);
  for (std::size_t s = 0; s < st.size(); ++s) {
    EXPECT_NEAR(st[s].switch_time, (s + 1) * dwell, 1e-9);
    EXPECT_FALSE(st[s].censored);
    EXPECT_NEAR(st[s].time, tau * std::log(50.0), dt) << "switch " << s;
  }
  // an absolute band wider than the relative one: |jump| e^(-t/tau) = 0.1
  const std::vector<SettlingTime> wide =
      EstimateSettlingTimes(t, estimate, truth, SettlingBand{0.1, 0.0});
  EXPECT_NEAR(wide[0].time, tau * std::log(2.0 / 0.1), dt);
  EXPECT_NEAR(wide[1].time, tau * std::log(2.5 / 0.1), dt);
}

TEST(EstimateMetricsTest, SettlingTimeIsCensoredWhenTheEstimateNeverSettles) {
  // the estimate stays at the old value: censored, the time is the segment's observed length
  const std::vector<double> t = {0.0, 0.1, 0.2, 0.3, 0.4, 0.5};
  const std::vector<double> truth = {1.0, 1.0, 2.0, 2.0, 2.0, 3.0};
  const std::vector<double> estimate = {1.0, 1.0, 1.0, 1.0, 1.99, 1.0};
  const std::vector<SettlingTime> st = EstimateSettlingTimes(t, estimate, truth, SettlingBand{});
  ASSERT_EQ(st.size(), 2u);
  // the first switch settles at 0.4 (within 0.02 of 2 from then to the segment's end)
  EXPECT_FALSE(st[0].censored);
  EXPECT_NEAR(st[0].time, 0.2, 1e-12);
  EXPECT_TRUE(st[1].censored);
  EXPECT_NEAR(st[1].switch_time, 0.5, 1e-12);
  EXPECT_EQ(st[1].time, 0.0);
  // an estimate that leaves the band again has not settled until it stays
  const std::vector<double> wobble = {1.0, 1.0, 2.0, 1.0, 2.0, 3.0};
  EXPECT_NEAR(EstimateSettlingTimes(t, wobble, truth, SettlingBand{})[0].time, 0.2, 1e-12);
  // no switch, no settling times
  EXPECT_TRUE(
      EstimateSettlingTimes(t, estimate, std::vector<double>(6, 1.0), SettlingBand{}).empty());
  EXPECT_THROW(EstimateSettlingTimes(t, estimate, truth, SettlingBand{-1.0, 0.0}), std::exception);
}

}  // namespace
}  // namespace adb::harness
