// Tests for stats/aggregate.cc: the interquartile mean of known data, the coverage of its
// stratified bootstrap interval on samples of a known distribution, the probability of
// improvement of separated and identical samples.

#include "stats/aggregate.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

#include "common/rng.h"

namespace adb::stats {
namespace {

TEST(InterquartileMeanTest, DropsAQuarterAtEachEnd) {
  // eight values: the two smallest and the two largest go, (3 + 4 + 5 + 6) / 4
  const std::vector<double> eight{8, 1, 7, 2, 6, 3, 5, 4};
  EXPECT_DOUBLE_EQ(InterquartileMean(eight), 4.5);
  // an outlier among four values does not move it: (2 + 3) / 2
  const std::vector<double> outlier{1, 2, 3, 1e9};
  EXPECT_DOUBLE_EQ(InterquartileMean(outlier), 2.5);
  // fewer than four values: nothing is dropped, the mean
  const std::vector<double> three{1, 2, 6};
  EXPECT_DOUBLE_EQ(InterquartileMean(three), 3.0);
  // five values drop one at each end (floor(5 / 4) = 1): (2 + 3 + 4) / 3
  const std::vector<double> five{5, 4, 3, 2, 1};
  EXPECT_DOUBLE_EQ(InterquartileMean(five), 3.0);
  EXPECT_TRUE(std::isnan(InterquartileMean(std::vector<double>{})));
  const std::vector<double> bad{1.0, std::nan("")};
  EXPECT_THROW(InterquartileMean(bad), std::exception);
}

TEST(InterquartileMeanTest, PoolsTheStrata) {
  const Strata runs{{1, 2}, {3, 4, 5}, {6, 7, 8}};
  EXPECT_DOUBLE_EQ(PooledInterquartileMean(runs), 4.5);
}

// Each stratum is resampled from itself: strata that are constant within give the same pooled
// IQM in every replicate, so the interval is the point (a pooled, unstratified bootstrap would
// mix the strata and spread it).
TEST(IqmWithIntervalTest, ResamplesWithinEachStratum) {
  const Strata runs{{0, 0, 0}, {10, 10, 10}};
  const AggregateEstimate e = IqmWithInterval(runs, 500, 1);
  EXPECT_DOUBLE_EQ(e.value, 5.0);
  EXPECT_DOUBLE_EQ(e.lo, 5.0);
  EXPECT_DOUBLE_EQ(e.hi, 5.0);
  EXPECT_EQ(e.resamples, 500);
}

TEST(IqmWithIntervalTest, IsReproducibleForASeed) {
  const Strata runs{{0.3, 1.2, 0.7}, {2.5, 0.1, 0.9}, {0.4, 0.5, 3.0}};
  const AggregateEstimate a = IqmWithInterval(runs, 300, 42), b = IqmWithInterval(runs, 300, 42);
  EXPECT_EQ(a.lo, b.lo);
  EXPECT_EQ(a.hi, b.hi);
  EXPECT_LE(a.lo, a.value);
  EXPECT_GE(a.hi, a.value);
  EXPECT_LT(a.lo, a.hi);
}

// Three tasks offset by -1, 0, +1 with standard normal noise, ten runs each: the mixture is
// symmetric about 0, so its interquartile mean is 0. The 95 % interval covers it in most of
// 200 independent experiments (the percentile bootstrap runs a little narrow with ten runs per
// stratum; an interval that ignored the sampling spread would almost never cover).
TEST(IqmWithIntervalTest, CoversTheTrueValue) {
  Rng draw(2021);
  int covered = 0, degenerate = 0;
  const int experiments = 200;
  for (int e = 0; e < experiments; ++e) {
    Strata runs(3);
    for (int k = 0; k < 3; ++k) {
      for (int s = 0; s < 10; ++s) runs[k].push_back((k - 1) + draw.Gaussian());
    }
    const AggregateEstimate est = IqmWithInterval(runs, 400, 100 + e);
    covered += est.lo <= 0.0 && 0.0 <= est.hi;
    degenerate += est.lo == est.hi;
  }
  EXPECT_GE(covered, 0.85 * experiments);
  EXPECT_EQ(degenerate, 0);
}

TEST(ProbabilityOfImprovementTest, SeparatedSamples) {
  const Strata a{{1, 2, 3}, {10, 11}}, b{{4, 5, 6}, {12, 13}};
  EXPECT_DOUBLE_EQ(ProbabilityOfImprovement(a, b), 1.0);
  EXPECT_DOUBLE_EQ(ProbabilityOfImprovement(b, a), 0.0);
  const AggregateEstimate e = ProbabilityOfImprovementWithInterval(a, b, 300, 7);
  EXPECT_DOUBLE_EQ(e.value, 1.0);
  EXPECT_DOUBLE_EQ(e.lo, 1.0);
  EXPECT_DOUBLE_EQ(e.hi, 1.0);
}

TEST(ProbabilityOfImprovementTest, IdenticalSamplesGiveOneHalf) {
  const Strata a{{1, 2, 3}, {7, 8, 9}};
  EXPECT_DOUBLE_EQ(ProbabilityOfImprovement(a, a), 0.5);
  const Strata tied{{4, 4}, {4, 4}};
  EXPECT_DOUBLE_EQ(ProbabilityOfImprovement(tied, tied), 0.5);
  const AggregateEstimate e = ProbabilityOfImprovementWithInterval(a, a, 500, 3);
  EXPECT_DOUBLE_EQ(e.value, 0.5);
  EXPECT_LT(e.lo, 0.5);
  EXPECT_GT(e.hi, 0.5);
}

// the probability is per task, then averaged: better on one task and worse on the other is
// one half, whatever the tasks' scales
TEST(ProbabilityOfImprovementTest, AveragesOverTasks) {
  const Strata a{{1, 1}, {100, 100}}, b{{2, 2}, {50, 50}};
  EXPECT_DOUBLE_EQ(ProbabilityOfImprovement(a, b), 0.5);
  // a task where one side has no runs is left out
  const Strata c{{1, 1}, {}}, d{{2, 2}, {0}};
  EXPECT_DOUBLE_EQ(ProbabilityOfImprovement(c, d), 1.0);
  EXPECT_TRUE(std::isnan(ProbabilityOfImprovement(Strata{{}}, Strata{{1}})));
}

}  // namespace
}  // namespace adb::stats
