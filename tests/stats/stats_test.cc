// Tests for stats/stats.cc: the Mann–Whitney U test against hand-computed and published values
// and against brute-force enumeration of the permutation distribution; the Student t
// distribution and the incomplete beta function against closed forms and the t table.

#include "stats/stats.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <vector>

namespace adb::stats {
namespace {

TEST(MannWhitneyTest, CompleteSeparationGivesTheSmallestExactP) {
  const std::vector<double> a{1, 2, 3}, b{4, 5, 6};
  const MannWhitney r = MannWhitneyU(a, b);
  EXPECT_TRUE(r.exact);
  EXPECT_EQ(r.u1, 0.0);
  EXPECT_EQ(r.effect, -1.0);
  EXPECT_DOUBLE_EQ(r.p_value, 0.1);  // 2 / C(6, 3)
  EXPECT_DOUBLE_EQ(MinimumPValue(3, 3), 0.1);
  const std::vector<double> c{1, 2, 3, 4, 5}, d{6, 7, 8, 9, 10};
  EXPECT_DOUBLE_EQ(MannWhitneyU(d, c).p_value, 2.0 / 252.0);
  EXPECT_DOUBLE_EQ(MannWhitneyU(d, c).effect, 1.0);
  EXPECT_DOUBLE_EQ(MinimumPValue(5, 5), 2.0 / 252.0);
}

// The worked example of the SciPy documentation of mannwhitneyu (5 vs 4 values, no ties):
// U1 = 17, exact p = 0.1111..., asymptotic (continuity-corrected) p = 0.11134688653314041.
TEST(MannWhitneyTest, MatchesPublishedExample) {
  const std::vector<double> a{19, 22, 16, 29, 24}, b{20, 11, 17, 12};
  const MannWhitney exact = MannWhitneyU(a, b);
  EXPECT_TRUE(exact.exact);
  EXPECT_EQ(exact.u1, 17.0);
  EXPECT_NEAR(exact.p_value, 1.0 / 9.0, 1e-15);
  const MannWhitney normal = MannWhitneyU(a, b, PMethod::kAsymptotic);
  EXPECT_FALSE(normal.exact);
  EXPECT_NEAR(normal.p_value, 0.11134688653314041, 1e-12);
}

TEST(MannWhitneyTest, IsSymmetricInItsArguments) {
  const std::vector<double> a{0.3, 1.2, 0.7, 2.5}, b{0.1, 0.2, 0.9, 0.4, 0.5};
  const MannWhitney ab = MannWhitneyU(a, b), ba = MannWhitneyU(b, a);
  EXPECT_DOUBLE_EQ(ab.p_value, ba.p_value);
  EXPECT_DOUBLE_EQ(ab.u1 + ba.u1, 20.0);
  EXPECT_DOUBLE_EQ(ab.effect, -ba.effect);
}

// Exact p with ties equals the share of all relabellings whose rank sum is at least as extreme,
// counted by enumeration of every subset.
TEST(MannWhitneyTest, ExactPWithTiesMatchesEnumeration) {
  std::mt19937 gen(7);
  std::uniform_int_distribution<int> value(0, 4);  // few distinct values: many ties
  for (int trial = 0; trial < 40; ++trial) {
    const int n1 = 2 + trial % 5, n2 = 3 + trial % 4;
    std::vector<double> pooled(n1 + n2);
    for (double& v : pooled) v = value(gen);
    const std::vector<double> a(pooled.begin(), pooled.begin() + n1),
        b(pooled.begin() + n1, pooled.end());
    const MannWhitney r = MannWhitneyU(a, b);
    // reference: U of every subset of size n1 by direct pair counting
    const auto u_of = [&](unsigned mask) {
      double u = 0.0;
      for (int i = 0; i < n1 + n2; ++i) {
        if (!(mask >> i & 1u)) continue;
        for (int j = 0; j < n1 + n2; ++j) {
          if (mask >> j & 1u) continue;
          u += pooled[i] > pooled[j] ? 1.0 : pooled[i] == pooled[j] ? 0.5 : 0.0;
        }
      }
      return u;
    };
    const double u_obs = u_of((1u << n1) - 1u);
    EXPECT_DOUBLE_EQ(r.u1, u_obs);
    double all = 0, lower = 0, upper = 0;
    for (unsigned mask = 0; mask < (1u << (n1 + n2)); ++mask) {
      if (__builtin_popcount(mask) != n1) continue;
      const double u = u_of(mask);
      all += 1;
      lower += u <= u_obs + 1e-12;
      upper += u >= u_obs - 1e-12;
    }
    const bool all_tied =
        std::all_of(pooled.begin(), pooled.end(), [&](double v) { return v == pooled[0]; });
    const double expected = all_tied ? 1.0 : std::min(1.0, 2.0 * std::min(lower, upper) / all);
    EXPECT_NEAR(r.p_value, expected, 1e-12) << "trial " << trial;
  }
}

TEST(MannWhitneyTest, LargeSamplesUseTheNormalApproximation) {
  std::mt19937 gen(3);
  std::normal_distribution<double> noise;
  std::vector<double> a(30), b(30);
  for (double& v : a) v = noise(gen);
  for (double& v : b) v = noise(gen) + 1.0;
  const MannWhitney r = MannWhitneyU(a, b);
  EXPECT_FALSE(r.exact);
  EXPECT_LT(r.p_value, 1e-3);
  EXPECT_LT(r.effect, -0.5);
  // exact and asymptotic agree closely at this size away from the far tail
  std::vector<double> c(18), d(18);
  for (double& v : c) v = noise(gen);
  for (double& v : d) v = noise(gen) + 0.5;
  const double exact = MannWhitneyU(c, d, PMethod::kExact).p_value;
  EXPECT_GT(exact, 1e-3);
  EXPECT_NEAR(MannWhitneyU(c, d, PMethod::kAsymptotic).p_value, exact, 0.05 * exact);
}

// Under the null (both sides from one distribution), p < 0.05 happens at most about 5 % of the
// time: the test is not anti-conservative.
TEST(MannWhitneyTest, FalseAlarmRateUnderTheNullIsAtMostAlpha) {
  std::mt19937 gen(11);
  std::normal_distribution<double> noise;
  int alarms = 0;
  const int trials = 2000;
  for (int t = 0; t < trials; ++t) {
    std::vector<double> a(6), b(6);
    for (double& v : a) v = noise(gen);
    for (double& v : b) v = noise(gen);
    alarms += MannWhitneyU(a, b).p_value < 0.05;
  }
  EXPECT_LE(alarms, 0.06 * trials);
  EXPECT_GE(alarms, 0.01 * trials);  // and it does reject sometimes (exact level here is 0.041)
}

TEST(MannWhitneyTest, DegenerateInputs) {
  const std::vector<double> empty, one{1.0}, tied{2.0, 2.0, 2.0};
  EXPECT_EQ(MannWhitneyU(empty, one).p_value, 1.0);
  EXPECT_EQ(MannWhitneyU(tied, tied).p_value, 1.0);
  EXPECT_EQ(MannWhitneyU(tied, tied).effect, 0.0);
  const std::vector<double> bad{1.0, std::numeric_limits<double>::quiet_NaN()};
  EXPECT_THROW(MannWhitneyU(bad, one), std::invalid_argument);
}

TEST(SampleStatsTest, StudentQuantiles) {
  // reference values of t(0.975, df)
  EXPECT_NEAR(StudentT975(1), 12.7062047, 1e-6);
  EXPECT_NEAR(StudentT975(2), 4.3026527, 1e-6);
  EXPECT_NEAR(StudentT975(10), 2.2281389, 1e-6);
  EXPECT_NEAR(StudentT975(30), 2.0422725, 1e-6);
  EXPECT_NEAR(StudentT975(31), 2.0395134, 1e-5);
  EXPECT_NEAR(StudentT975(40), 2.0210754, 1e-5);
  EXPECT_NEAR(StudentT975(60), 2.0002978, 1e-5);
  EXPECT_NEAR(StudentT975(100), 1.9839715, 1e-5);
  EXPECT_NEAR(StudentT975(1000), 1.9623391, 1e-5);
  EXPECT_THROW(StudentT975(0), std::exception);
}

TEST(SampleStatsTest, MeanStdAndIntervalAgainstHandComputedValues) {
  const std::vector<double> v = {1.0, 2.0, 3.0, 4.0};
  const SampleStats s = ComputeStats(v);
  EXPECT_EQ(s.n, 4);
  EXPECT_DOUBLE_EQ(s.mean, 2.5);
  EXPECT_NEAR(s.std, 1.2909944487358056, 1e-12);   // sqrt(5/3)
  EXPECT_NEAR(s.ci_lo, 0.4457397434226116, 1e-9);  // 2.5 -/+ t(3) s / 2
  EXPECT_NEAR(s.ci_hi, 4.554260256577388, 1e-9);
  const SampleStats one = ComputeStats(std::vector<double>{0.5});
  EXPECT_EQ(one.std, 0.0);
  EXPECT_EQ(one.ci_lo, 0.5);
  EXPECT_EQ(one.ci_hi, 0.5);
  const SampleStats none = ComputeStats({});
  EXPECT_EQ(none.n, 0);
  EXPECT_EQ(none.mean, 0.0);
}

TEST(MedianTest, OddEvenAndEmpty) {
  EXPECT_EQ(Median(std::vector<double>{3.0, 1.0, 2.0}), 2.0);
  EXPECT_EQ(Median(std::vector<double>{4.0, 1.0, 3.0, 2.0}), 2.5);
  EXPECT_TRUE(std::isnan(Median({})));
}

TEST(StatsTest, StudentTIntervalOnTheLinearLogAndLogitScales) {
  const std::vector<double> x = {0.2, 0.4, 0.8};
  // linear: ComputeStats' interval of the mean
  const SampleStats s = ComputeStats(x);
  const auto lin = StudentTInterval(x, Scale::kLinear);
  ASSERT_TRUE(lin.has_value());
  EXPECT_EQ(*lin, std::make_pair(s.ci_lo, s.ci_hi));
  // log: the logs 0.2 * (1, 2, 4) have mean log 0.4 and sd log 2; the geometric mean 0.4
  const double half = 4.302652730 * std::log(2.0) / std::sqrt(3.0);
  const auto log = StudentTInterval(x, Scale::kLog);
  ASSERT_TRUE(log.has_value());
  EXPECT_NEAR(log->first, 0.4 * std::exp(-half), 1e-12);
  EXPECT_NEAR(log->second, 0.4 * std::exp(half), 1e-12);
  EXPECT_LT(s.ci_lo, 0.0);  // where the linear one crosses 0
  // logit: odds 1/4, 2/3, 4 -> the interval around logistic(mean logit), inside (0, 1)
  std::vector<double> logits;
  for (const double v : x) logits.push_back(std::log(v / (1 - v)));
  const SampleStats l = ComputeStats(logits);
  const auto logit = StudentTInterval(x, Scale::kLogit);
  ASSERT_TRUE(logit.has_value());
  EXPECT_NEAR(logit->first, 1 / (1 + std::exp(-l.ci_lo)), 1e-12);
  EXPECT_NEAR(logit->second, 1 / (1 + std::exp(-l.ci_hi)), 1e-12);
  EXPECT_GT(logit->first, 0.0);
  EXPECT_LT(logit->second, 1.0);
  // values outside the scale's domain, too few, not finite
  EXPECT_FALSE(StudentTInterval(std::vector<double>{0.0, 1.0}, Scale::kLog).has_value());
  EXPECT_FALSE(StudentTInterval(std::vector<double>{0.5, 1.0}, Scale::kLogit).has_value());
  EXPECT_FALSE(StudentTInterval(std::vector<double>{0.5}, Scale::kLinear).has_value());
  EXPECT_FALSE(StudentTInterval(std::vector<double>{0.5, NAN}, Scale::kLinear).has_value());
}

TEST(BootstrapTest, PercentileIntervalOfTheMeanIsReproducibleAndCoversIt) {
  std::vector<double> x;
  for (int i = 0; i < 20; ++i) x.push_back(static_cast<double>(i % 5));  // mean 2, sd ~1.45
  const auto mean = [&](std::span<const std::size_t> idx) {
    double s = 0.0;
    for (const std::size_t i : idx) s += x[i];
    return s / static_cast<double>(idx.size());
  };
  const BootstrapInterval a = Bootstrap(x.size(), mean, 4000, 42);
  const BootstrapInterval b = Bootstrap(x.size(), mean, 4000, 42);
  EXPECT_EQ(a.lo, b.lo);
  EXPECT_EQ(a.hi, b.hi);
  EXPECT_EQ(a.resamples, 4000);
  EXPECT_LT(a.lo, 2.0);
  EXPECT_GT(a.hi, 2.0);
  // the bootstrap standard error of a mean is about sd / sqrt(n) = 1.414 * sqrt(19/20) / sqrt(20)
  EXPECT_NEAR(a.std, std::sqrt(2.0) / std::sqrt(20.0), 0.03);
  // about +-1.96 standard errors
  EXPECT_NEAR(a.hi - a.lo, 2 * 1.96 * a.std, 0.1);
  const BootstrapInterval c = Bootstrap(x.size(), mean, 4000, 43);
  EXPECT_NE(c.lo + c.hi, a.lo + a.hi);  // another seed, other resamples
  // replicates that are not finite are dropped
  const BootstrapInterval nan = Bootstrap(
      x.size(),
      [](std::span<const std::size_t>) { return std::numeric_limits<double>::quiet_NaN(); }, 10, 1);
  EXPECT_EQ(nan.resamples, 0);
  EXPECT_EQ(Bootstrap(0, mean, 10, 1).resamples, 0);
}

TEST(IncompleteBetaTest, MatchesClosedForms) {
  for (const double x : {0.0, 0.01, 0.3, 0.5, 0.77, 0.999, 1.0}) {
    EXPECT_NEAR(RegularizedIncompleteBeta(1.0, 1.0, x), x, 1e-14);
    EXPECT_NEAR(RegularizedIncompleteBeta(2.5, 1.0, x), std::pow(x, 2.5), 1e-13);
    EXPECT_NEAR(RegularizedIncompleteBeta(1.0, 3.0, x), 1.0 - std::pow(1.0 - x, 3.0), 1e-13);
    // the symmetry I_x(a, b) = 1 - I_{1-x}(b, a)
    EXPECT_NEAR(RegularizedIncompleteBeta(0.7, 4.2, x),
                1.0 - RegularizedIncompleteBeta(4.2, 0.7, 1.0 - x), 1e-13);
  }
  EXPECT_NEAR(RegularizedIncompleteBeta(6.0, 6.0, 0.5), 0.5, 1e-14);
  EXPECT_THROW(RegularizedIncompleteBeta(0.0, 1.0, 0.5), std::invalid_argument);
  EXPECT_THROW(RegularizedIncompleteBeta(1.0, 1.0, 1.5), std::invalid_argument);
}

TEST(StudentTTest, CdfMatchesClosedFormsAndIntegration) {
  const double pi = 3.14159265358979323846;
  for (const double t : {-30.0, -2.0, -0.3, 0.0, 0.5, 1.0, 4.0, 100.0}) {
    // df 1 (Cauchy) and df 2 have closed forms
    EXPECT_NEAR(StudentTCdf(t, 1.0), 0.5 + std::atan(t) / pi, 1e-13) << t;
    EXPECT_NEAR(StudentTCdf(t, 2.0), 0.5 + t / (2.0 * std::sqrt(2.0 + t * t)), 1e-13) << t;
  }
  // Simpson integration of the density (200,000 intervals)
  EXPECT_NEAR(StudentTCdf(2.0, 5.0), 0.9490302605850673, 1e-12);
  EXPECT_NEAR(StudentTCdf(1.0, 3.0), 0.8044988905221144, 1e-12);
  EXPECT_NEAR(StudentTCdf(3.0, 10.0), 0.9933281724887024, 1e-12);
  EXPECT_NEAR(StudentTCdf(-3.0, 10.0), 1.0 - 0.9933281724887024, 1e-12);
  // many degrees of freedom: the normal distribution
  EXPECT_NEAR(StudentTCdf(1.959963984540054, 1e7), 0.975, 1e-6);
  EXPECT_EQ(StudentTCdf(std::numeric_limits<double>::infinity(), 3.0), 1.0);
  EXPECT_THROW(StudentTCdf(1.0, 0.0), std::invalid_argument);
}

TEST(StudentTTest, QuantileInvertsTheCdfAndMatchesTheTable) {
  for (int df = 1; df <= 40; ++df) {
    EXPECT_NEAR(StudentTQuantile(0.975, df), StudentT975(df), 2e-6 * StudentT975(df)) << df;
  }
  EXPECT_NEAR(StudentTQuantile(0.975, 1.0), 12.706204736174707, 1e-9);
  EXPECT_NEAR(StudentTQuantile(0.975, 2.0), 4.302652729749464, 1e-12);
  EXPECT_NEAR(StudentTQuantile(0.995, 4.0), 4.604094871349993, 1e-9);
  for (const double df : {1.0, 1.5, 2.0, 3.0, 7.3, 50.0}) {
    for (const double p : {0.001, 0.025, 0.3, 0.5, 0.9, 0.999}) {
      EXPECT_NEAR(StudentTCdf(StudentTQuantile(p, df), df), p, 1e-10) << df << " " << p;
    }
  }
  EXPECT_THROW(StudentTQuantile(1.0, 3.0), std::invalid_argument);
  EXPECT_THROW(StudentTQuantile(0.5, -1.0), std::invalid_argument);
}

}  // namespace
}  // namespace adb::stats
