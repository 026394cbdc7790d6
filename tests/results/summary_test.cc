// Tests for results/summary.h: the summary over seeds and the registry's group reductions.

#include "results/summary.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "stats/stats.h"

namespace adb::results {
namespace {

using nlohmann::json;

// a cell document with the given labels, status and summary metrics
CellDocument Doc(const std::string& method, std::uint64_t seed, const std::string& status,
                 const json& summary) {
  CellDocument d;
  d.id = method + std::to_string(seed);
  d.labels = {"arm3", method, "a", "0"};
  d.seed = seed;
  d.status = status;
  if (status != "ok") d.error = "why";
  d.metrics = {{"summary", summary}};
  return d;
}

TEST(SummaryTest, StatisticsAgainstHandComputedValues) {
  // "score" is not in the registry: a real-valued metric, the Student t interval of the mean
  const std::vector<CellDocument> docs = {
      Doc("a", 1, "ok", {{"score", 1.0}, {"tracking_error", 5.0}, {"task_space_error", nullptr}}),
      Doc("a", 2, "ok", {{"score", 2.0}, {"tracking_error", nullptr}, {"nmse", 1.0}}),
      Doc("a", 3, "ok", {{"score", 3.0}, {"tracking_error", 3.0}, {"nmse", 2.0}}),
      Doc("a", 4, "ok", {{"score", 4.0}, {"nmse", 4.0}}),
      Doc("a", 5, "diverged", {{"score", 1000.0}}),
      Doc("a", 6, "failed", json::object()),
      Doc("b", 1, "ok", {{"nmse", 0.5}}),
  };
  const json s = Summarize(docs, "name", "0123456789abcdef").ToJson();
  EXPECT_EQ(s.at("counts"), json::parse(R"({"total": 7, "ok": 5, "diverged": 1, "failed": 1})"));
  ASSERT_EQ(s.at("groups").size(), 2u);
  const json& a = s.at("groups")[0];
  EXPECT_EQ(a.at("method"), "a");
  EXPECT_EQ(a.at("cells"), json::parse(R"({"ok": 4, "diverged": 1, "failed": 1})"));
  EXPECT_EQ(a.at("seeds"), json::parse("[1, 2, 3, 4, 5, 6]"));
  // score over 1, 2, 3, 4: mean 2.5, s = sqrt(5/3), t(0.975, 3) = 3.182446305
  const json& score = a.at("metrics").at("score");
  EXPECT_EQ(score.at("n"), 4);
  EXPECT_EQ(score.at("n_seeds"), 4);
  EXPECT_EQ(score.at("n_distinct"), 4);
  EXPECT_EQ(score.at("ci_method"), "student_t");
  EXPECT_EQ(score.at("ci_of"), "mean");
  EXPECT_FALSE(score.contains("ci_note"));
  EXPECT_DOUBLE_EQ(score.at("mean").get<double>(), 2.5);
  EXPECT_NEAR(score.at("std").get<double>(), 1.2909944487358056, 1e-12);
  EXPECT_NEAR(score.at("ci95")[0].get<double>(), 0.4457397434226116, 1e-9);
  EXPECT_NEAR(score.at("ci95")[1].get<double>(), 4.554260256577388, 1e-9);
  // nmse (positive) over 1, 2, 4: the arithmetic mean 7/3; the interval of the geometric mean 2,
  // exp(log 2 ± t(0.975, 2) s_log / sqrt(3)), s_log = log 2
  const json& nmse = a.at("metrics").at("nmse");
  EXPECT_EQ(nmse.at("ci_method"), "student_t_log");
  EXPECT_EQ(nmse.at("ci_of"), "geometric_mean");
  EXPECT_DOUBLE_EQ(nmse.at("mean").get<double>(), 7.0 / 3.0);
  const double half = 4.302652730 * std::log(2.0) / std::sqrt(3.0);
  EXPECT_NEAR(nmse.at("ci95")[0].get<double>(), 2.0 * std::exp(-half), 1e-9);
  EXPECT_NEAR(nmse.at("ci95")[1].get<double>(), 2.0 * std::exp(half), 1e-9);
  // tracking_error over 5, 3 (the null skipped): 2 seeds give the mean and sd, no interval
  const json& te = a.at("metrics").at("tracking_error");
  EXPECT_EQ(te.at("n"), 2);
  EXPECT_DOUBLE_EQ(te.at("mean").get<double>(), 4.0);
  EXPECT_NEAR(te.at("std").get<double>(), std::sqrt(2.0), 1e-12);
  EXPECT_TRUE(te.at("ci95").is_null());
  EXPECT_TRUE(te.at("ci_method").is_null());
  EXPECT_EQ(te.at("ci_note"), "n too small");
  // a metric without any value is left out
  EXPECT_FALSE(a.at("metrics").contains("task_space_error"));
  // n = 1: std 0, no interval
  const json& b = s.at("groups")[1].at("metrics").at("nmse");
  EXPECT_EQ(b, json::parse(R"({"mean": 0.5, "std": 0.0, "ci95": null, "ci_method": null,
                              "ci_note": "n too small", "n": 1, "n_seeds": 1,
                              "n_distinct": 1})"));
  // the failed and diverged cells are listed
  EXPECT_EQ(s.at("failed").size(), 1u);
  EXPECT_EQ(s.at("failed")[0].at("seed"), 6);
  EXPECT_EQ(s.at("failed")[0].at("error"), "why");
  EXPECT_EQ(s.at("diverged")[0].at("seed"), 5);
  EXPECT_EQ(s.at("sweep"), "name");
}

TEST(SummaryTest, IdenticalSeedsAreOneDistinctSeedWithoutAnInterval) {
  const std::vector<CellDocument> docs = {
      Doc("a", 1, "ok", {{"tracking_error", 0.25}, {"nmse", 0.1}}),
      Doc("a", 2, "ok", {{"tracking_error", 0.25}, {"nmse", 0.1}}),
      Doc("a", 3, "ok", {{"tracking_error", 0.25}, {"nmse", std::nextafter(0.1, 1.0)}}),
  };
  const SummaryDocument s = Summarize(docs, nullptr, nullptr);
  const GroupMetric& same = s.groups[0].metrics.at("tracking_error");
  EXPECT_EQ(same.n, 1);
  EXPECT_EQ(same.n_seeds, 3);
  EXPECT_EQ(same.n_distinct, 1);
  EXPECT_EQ(same.mean, 0.25);
  EXPECT_FALSE(same.ci95.has_value());
  EXPECT_FALSE(same.ci_method.has_value());
  EXPECT_EQ(same.ci_note, "identical seeds");
  // values one ulp apart are distinct: three seeds, two distinct values, an interval
  const GroupMetric& close = s.groups[0].metrics.at("nmse");
  EXPECT_EQ(close.n, 3);
  EXPECT_EQ(close.n_distinct, 2);
  EXPECT_TRUE(close.ci95.has_value());
  // the JSON round trip keeps the counts and the note
  const json j = s.ToJson();
  EXPECT_EQ(SummaryDocument::FromJson(j, "s.json").ToJson(), j);
  EXPECT_EQ(j.at("groups")[0].at("metrics").at("tracking_error").at("ci_note"), "identical seeds");
}

TEST(SummaryTest, IntervalsStayInTheMetricsDomain) {
  // adaptation times with zeros: Student t of the mean (10 ± 43) cut at 0
  const std::vector<double> times = {0.0, 0.0, 30.0};
  const GroupMetric t = MeanOverSeeds(times, Domain::kNonNegative);
  EXPECT_EQ(t.ci_method, "student_t_clipped");
  EXPECT_EQ(t.ci_of, "mean");
  EXPECT_EQ(t.ci95->first, 0.0);
  EXPECT_NEAR(t.ci95->second, 10.0 + 4.302652730 * std::sqrt(300.0) / std::sqrt(3.0), 1e-9);
  // positive times: the interval of the geometric mean, above 0
  const std::vector<double> positive = {0.5, 1.0, 26.0};
  const GroupMetric p = MeanOverSeeds(positive, Domain::kNonNegative);
  EXPECT_EQ(p.ci_method, "student_t_log");
  EXPECT_GT(p.ci95->first, 0.0);
  EXPECT_LT(MeanOverSeeds(positive, Domain::kReal).ci95->first, 0.0);  // the plain one crosses 0
  // accuracies: inside (0, 1) on the logit scale; with a 1, cut at 1
  const std::vector<double> inside = {0.9, 0.95, 0.99};
  const GroupMetric u = MeanOverSeeds(inside, Domain::kUnitInterval);
  EXPECT_EQ(u.ci_method, "student_t_logit");
  EXPECT_EQ(u.ci_of, "logit_mean");
  EXPECT_GT(u.ci95->first, 0.0);
  EXPECT_LT(u.ci95->second, 1.0);
  const std::vector<double> perfect = {0.9, 1.0, 1.0};
  const GroupMetric c = MeanOverSeeds(perfect, Domain::kUnitInterval);
  EXPECT_EQ(c.ci_method, "student_t_clipped");
  EXPECT_EQ(c.ci95->second, 1.0);
  EXPECT_LT(c.ci95->first, 0.9);
  // a zero in a positive domain (an exact fit): the mean's interval cut at 0
  const std::vector<double> exact = {0.0, 1e-3, 2e-3};
  const GroupMetric e = MeanOverSeeds(exact, Domain::kPositive);
  EXPECT_EQ(e.ci_method, "student_t_clipped");
  EXPECT_EQ(e.ci95->first, 0.0);
}

// the rule of BoundProblems over random and adversarial seeds, 2, 3 and 5 of them per group
TEST(SummaryTest, NoBoundBreaksTheRuleWithFewSeeds) {
  std::mt19937_64 rng(20261221);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::normal_distribution<double> normal(0.0, 1.0);
  const Domain domains[] = {Domain::kReal, Domain::kNonNegative, Domain::kPositive,
                            Domain::kUnitInterval};
  int checked = 0, with_interval = 0;
  for (const std::size_t n : {2u, 3u, 5u}) {
    // adversarial: two clusters at the ends, one outlier, near-identical values, zeros and ones,
    // decades of spread, tiny and huge magnitudes
    std::vector<std::vector<double>> cases = {
        std::vector<double>(n, 1.0),
        std::vector<double>(n, 0.0),
    };
    std::vector<double> split(n, 0.0), outlier(n, 1e-3), ulps(n, 0.3), decades(n), ends(n), tiny(n),
        huge(n), times(n, 0.0), ones(n, 1.0);
    for (std::size_t i = 0; i < n; ++i) {
      split[i] = i < n / 2 ? 1e-6 : 1.0;
      ulps[i] = std::nextafter(0.3, 1.0 + static_cast<double>(i));
      decades[i] = std::pow(10.0, -6.0 * static_cast<double>(i) / static_cast<double>(n - 1));
      ends[i] = i % 2 == 0 ? 1e-9 : 1.0 - 1e-9;
      tiny[i] = 1e-300 * static_cast<double>(i + 1);
      huge[i] = 1e300 * static_cast<double>(i + 1);
    }
    outlier.back() = 1e3;
    times.back() = 26.0;
    ones.front() = 0.0;
    for (const auto& v : {split, outlier, ulps, decades, ends, tiny, huge, times, ones})
      cases.push_back(v);
    // random: lognormal over decades, uniform shares, zero-inflated times, normal reals
    for (int r = 0; r < 300; ++r) {
      std::vector<double> v(n);
      for (std::size_t i = 0; i < n; ++i) {
        switch (r % 4) {
          case 0:
            v[i] = std::exp(3.0 * normal(rng));
            break;
          case 1:
            v[i] = unit(rng);
            break;
          case 2:
            v[i] = unit(rng) < 0.5 ? 0.0 : 40.0 * unit(rng);
            break;
          default:
            v[i] = normal(rng);
        }
      }
      cases.push_back(v);
    }
    for (const std::vector<double>& v : cases) {
      for (const Domain d : domains) {
        // only values the domain admits
        const bool admits = std::all_of(v.begin(), v.end(), [d](double x) {
          if (d == Domain::kReal) return true;
          if (d == Domain::kUnitInterval) return x >= 0.0 && x <= 1.0;
          return x >= 0.0;
        });
        if (!admits) continue;
        const GroupMetric m = MeanOverSeeds(v, d);
        ++checked;
        if (m.ci95) ++with_interval;
        const std::vector<std::string> problems = BoundProblems(m, v, d);
        EXPECT_TRUE(problems.empty()) << "n " << n << ", domain " << ToString(d) << ": "
                                      << (problems.empty() ? "" : problems.front());
        if (n < kMinSeedsForInterval) {
          EXPECT_FALSE(m.ci95.has_value());
        }
      }
    }
  }
  EXPECT_GT(checked, 2000);
  EXPECT_GT(with_interval, 1000);
}

TEST(SummaryTest, TheBoundRuleCatchesAbsurdIntervals) {
  // the Student t interval of two values: 5.9 times their difference beyond them
  const std::vector<double> two = {1.0, 2.0};
  GroupMetric m = MeanOverSeeds(two, Domain::kReal);
  const stats::SampleStats s = stats::ComputeStats(two);
  m.ci95 = std::make_pair(s.ci_lo, s.ci_hi);
  m.ci_method = "student_t";
  ASSERT_EQ(BoundProblems(m, two, Domain::kReal).size(), 1u);
  // a negative adaptation time
  const std::vector<double> times = {0.0, 0.0, 30.0};
  m = MeanOverSeeds(times, Domain::kNonNegative);
  m.ci95->first = -26.0;
  EXPECT_EQ(BoundProblems(m, times, Domain::kNonNegative).front(), "lower bound -26 below 0");
  // a share above 1, an interval without a method, identical seeds with n 3
  const std::vector<double> shares = {0.9, 0.95, 0.99};
  m = MeanOverSeeds(shares, Domain::kUnitInterval);
  m.ci95->second = 1.01;
  EXPECT_EQ(BoundProblems(m, shares, Domain::kUnitInterval).front(), "upper bound 1.01 above 1");
  m.ci_method.reset();
  EXPECT_FALSE(BoundProblems(m, shares, Domain::kUnitInterval).empty());
  const std::vector<double> same = {0.5, 0.5, 0.5};
  m = MeanOverSeeds(same, Domain::kPositive);
  m.n = 3;
  EXPECT_FALSE(BoundProblems(m, same, Domain::kPositive).empty());
  // a ratio's upper bound beyond n / tolerance times the ratio (8.8e31 for a ratio of 0.0119)
  m = GroupMetric{};
  m.mean = 0.0119;
  m.n = m.n_seeds = 5;
  m.ci95 = std::make_pair(0.001, 8.8e31);
  m.ci_method = "bootstrap_percentile";
  EXPECT_FALSE(BoundProblems(m, {}, Domain::kPositive).empty());
}

TEST(SummaryTest, CellScalarsAreTheFiniteSummaryNumbers) {
  CellDocument d = Doc("a", 1, "ok", {{"nmse", 0.5}, {"x", nullptr}, {"y", "text"}});
  EXPECT_EQ(CellScalars(d), (std::map<std::string, double>{{"nmse", 0.5}}));
  d.metrics = json::object();
  EXPECT_TRUE(CellScalars(d).empty());
}

// trials of a static load: the cell's load_param_nmse.<p> components under metrics.estimates
CellDocument Trial(std::uint64_t seed, double sq_error, double truth) {
  CellDocument d = Doc("est", seed, "ok", {{"load_param_nmse.m", sq_error / 0.25}});
  d.metrics["estimates"] = {{"load_param_nmse.m", {{"sq_error", sq_error}, {"truth", truth}}}};
  return d;
}

TEST(SummaryTest, LoadParameterNmseIsARatioOverTheTrials) {
  // truths 1, 2, 3 (mean 2, Σ (π − π̄)² = 2), squared errors 0.1, 0.2, 0.3: ratio 0.6 / 2;
  // three trials give the value without an interval
  const std::vector<CellDocument> docs = {Trial(1, 0.1, 1.0), Trial(2, 0.2, 2.0),
                                          Trial(3, 0.3, 3.0)};
  const SummaryDocument s = Summarize(docs, nullptr, nullptr);
  ASSERT_EQ(s.groups.size(), 1u);
  const GroupMetric& m = s.groups[0].metrics.at("load_param_nmse.m");
  ASSERT_TRUE(m.mean.has_value());
  EXPECT_DOUBLE_EQ(*m.mean, 0.3);  // not the mean of the cells' scalars (0.8)
  EXPECT_EQ(m.n, 3);
  EXPECT_FALSE(m.ci95.has_value());
  EXPECT_FALSE(m.std.has_value());
  EXPECT_EQ(m.ci_note, "n too small");
  // five trials: a bootstrap interval, seeded (the same cells give the same interval)
  const std::vector<CellDocument> five = {Trial(1, 0.1, 1.0), Trial(2, 0.2, 2.0),
                                          Trial(3, 0.3, 3.0), Trial(4, 0.1, 4.0),
                                          Trial(5, 0.2, 5.0)};
  const GroupMetric b = Summarize(five, nullptr, nullptr).groups[0].metrics.at("load_param_nmse.m");
  EXPECT_DOUBLE_EQ(*b.mean, 0.9 / 10.0);
  ASSERT_TRUE(b.ci95.has_value());
  EXPECT_EQ(b.ci_method, "bootstrap_percentile");
  EXPECT_EQ(b.ci_of, "ratio");
  EXPECT_LE(b.ci95->first, b.ci95->second);
  EXPECT_GT(*b.std, 0.0);
  EXPECT_EQ(b.resamples, kBootstrapResamples);
  const GroupMetric again =
      Summarize(five, nullptr, nullptr).groups[0].metrics.at("load_param_nmse.m");
  EXPECT_EQ(again.ci95, b.ci95);
  EXPECT_EQ(again.std, b.std);
}

TEST(SummaryTest, RatioOverTrialsSkipsResamplesWithoutATruthSpread) {
  // four trials share a truth and one differs: a resample that draws the fifth k times has the
  // spread k (5 - k) / 4 of the full one, none (skipped) for k = 0 or 5; the skipped are counted
  // and no replicate exceeds n / tolerance times the ratio
  std::vector<CellDocument> docs;
  for (std::uint64_t s = 1; s <= 4; ++s) docs.push_back(Trial(s, 0.01 * s, 1.0));
  docs.push_back(Trial(5, 0.001, 1.0 + 1e-3));
  std::vector<const CellDocument*> ptrs;
  for (const CellDocument& d : docs) ptrs.push_back(&d);
  const auto m = RatioOverTrials("load_param_nmse.m", ptrs);
  ASSERT_TRUE(m.has_value());
  // the resamples without trial 5 or only it: (4/5)^5 + (1/5)^5 of them, about 656 of 2000
  EXPECT_GT(m->resamples_skipped, 500);
  EXPECT_LT(m->resamples_skipped, 800);
  ASSERT_TRUE(m->ci95.has_value());
  EXPECT_TRUE(BoundProblems(*m, {}, Domain::kPositive).empty());
  EXPECT_LE(m->ci95->second, 5.0 / kTruthSpreadTolerance * *m->mean);
  // a nearly constant truth: whatever the rounding, no bound beyond the rule
  docs.back() = Trial(5, 0.001, 1.0 + 1e-12);
  ptrs.back() = &docs.back();
  const auto near = RatioOverTrials("load_param_nmse.m", ptrs);
  ASSERT_TRUE(near.has_value());
  EXPECT_TRUE(BoundProblems(*near, {}, Domain::kPositive).empty());
  // 20 trials, one differing: the resamples without it, (19/20)^20 = 36 %, are skipped
  std::vector<CellDocument> flat;
  for (std::uint64_t s = 1; s <= 20; ++s) flat.push_back(Trial(s, 0.01, s == 1 ? 2.0 : 1.0));
  std::vector<const CellDocument*> fptrs;
  for (const CellDocument& d : flat) fptrs.push_back(&d);
  const auto one = RatioOverTrials("load_param_nmse.m", fptrs);
  ASSERT_TRUE(one.has_value());
  EXPECT_GT(one->resamples_skipped, 600);
  EXPECT_LT(one->resamples_skipped, 850);
  EXPECT_TRUE(BoundProblems(*one, {}, Domain::kPositive).empty());
}

TEST(SummaryTest, RatioOverTrialsMatchesABootstrapComputedByHand) {
  // a perfect estimator: every replicate is 0, whatever the resample
  std::vector<CellDocument> docs;
  for (std::uint64_t s = 1; s <= 6; ++s)
    docs.push_back(Trial(s, 0.0, 0.5 * static_cast<double>(s)));
  std::vector<const CellDocument*> ptrs;
  for (const CellDocument& d : docs) ptrs.push_back(&d);
  const auto m = RatioOverTrials("load_param_nmse.m", ptrs);
  ASSERT_TRUE(m.has_value());
  EXPECT_EQ(*m->mean, 0.0);
  EXPECT_EQ(m->ci95, std::make_pair(0.0, 0.0));
  EXPECT_EQ(m->std, 0.0);
}

TEST(SummaryTest, RatioOverTrialsFallsBackToTheMeanWithoutComponentsOrVariance) {
  // the same truth in every trial: no variance to normalise by
  const std::vector<CellDocument> same = {Trial(1, 0.1, 2.0), Trial(2, 0.3, 2.0)};
  const GroupMetric m = Summarize(same, nullptr, nullptr).groups[0].metrics.at("load_param_nmse.m");
  EXPECT_DOUBLE_EQ(*m.mean, 0.5 * (0.1 / 0.25 + 0.3 / 0.25));
  EXPECT_EQ(m.n, 2);
  // a cell without its components
  std::vector<CellDocument> partial = {Trial(1, 0.1, 1.0), Trial(2, 0.2, 2.0)};
  partial[1].metrics.erase("estimates");
  std::vector<const CellDocument*> ptrs = {&partial[0], &partial[1]};
  EXPECT_FALSE(RatioOverTrials("load_param_nmse.m", ptrs).has_value());
  const GroupMetric p =
      Summarize(partial, nullptr, nullptr).groups[0].metrics.at("load_param_nmse.m");
  EXPECT_DOUBLE_EQ(*p.mean, 0.5 * (0.4 + 0.8));
  EXPECT_EQ(p.ci_note, "n too small");
}

}  // namespace
}  // namespace adb::results
