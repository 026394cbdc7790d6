// Tests for results/summary.h: the summary over seeds and the registry's group reductions.

#include "results/summary.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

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
  const std::vector<CellDocument> docs = {
      Doc("a", 1, "ok", {{"nmse", 1.0}, {"tracking_error", 5.0}, {"task_space_error", nullptr}}),
      Doc("a", 2, "ok", {{"nmse", 2.0}, {"tracking_error", nullptr}}),
      Doc("a", 3, "ok", {{"nmse", 3.0}, {"tracking_error", 3.0}}),
      Doc("a", 4, "ok", {{"nmse", 4.0}}),
      Doc("a", 5, "diverged", {{"nmse", 1000.0}}),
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
  // nmse over 1, 2, 3, 4: mean 2.5, s = sqrt(5/3), t(0.975, 3) = 3.182446305
  const json& nmse = a.at("metrics").at("nmse");
  EXPECT_EQ(nmse.at("n"), 4);
  EXPECT_DOUBLE_EQ(nmse.at("mean").get<double>(), 2.5);
  EXPECT_NEAR(nmse.at("std").get<double>(), 1.2909944487358056, 1e-12);
  EXPECT_NEAR(nmse.at("ci95")[0].get<double>(), 0.4457397434226116, 1e-9);
  EXPECT_NEAR(nmse.at("ci95")[1].get<double>(), 4.554260256577388, 1e-9);
  // tracking_error over 5, 3 (the null skipped): mean 4, s = sqrt(2), half = t(1) s / sqrt(2)
  const json& te = a.at("metrics").at("tracking_error");
  EXPECT_EQ(te.at("n"), 2);
  EXPECT_DOUBLE_EQ(te.at("mean").get<double>(), 4.0);
  EXPECT_NEAR(te.at("std").get<double>(), std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(te.at("ci95")[0].get<double>(), 4.0 - 12.706204736, 1e-9);
  EXPECT_NEAR(te.at("ci95")[1].get<double>(), 4.0 + 12.706204736, 1e-9);
  // a metric without any value is left out
  EXPECT_FALSE(a.at("metrics").contains("task_space_error"));
  // n = 1: std 0, ci95 [mean, mean]
  const json& b = s.at("groups")[1].at("metrics").at("nmse");
  EXPECT_EQ(b, json::parse(R"({"mean": 0.5, "std": 0.0, "ci95": [0.5, 0.5], "n": 1})"));
  // the failed and diverged cells are listed
  EXPECT_EQ(s.at("failed").size(), 1u);
  EXPECT_EQ(s.at("failed")[0].at("seed"), 6);
  EXPECT_EQ(s.at("failed")[0].at("error"), "why");
  EXPECT_EQ(s.at("diverged")[0].at("seed"), 5);
  EXPECT_EQ(s.at("sweep"), "name");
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
  // truths 1, 2, 3 (mean 2, Σ (π − π̄)² = 2), squared errors 0.1, 0.2, 0.3: ratio 0.6 / 2
  const std::vector<CellDocument> docs = {Trial(1, 0.1, 1.0), Trial(2, 0.2, 2.0),
                                          Trial(3, 0.3, 3.0)};
  const SummaryDocument s = Summarize(docs, nullptr, nullptr);
  ASSERT_EQ(s.groups.size(), 1u);
  const GroupMetric& m = s.groups[0].metrics.at("load_param_nmse.m");
  ASSERT_TRUE(m.mean.has_value());
  EXPECT_DOUBLE_EQ(*m.mean, 0.3);  // not the mean of the cells' scalars (0.8)
  EXPECT_EQ(m.n, 3);
  ASSERT_TRUE(m.ci95.has_value());
  EXPECT_LE(m.ci95->first, m.ci95->second);
  EXPECT_GT(m.std, 0.0);
  // the bootstrap is seeded: the same cells give the same interval
  const GroupMetric again =
      Summarize(docs, nullptr, nullptr).groups[0].metrics.at("load_param_nmse.m");
  EXPECT_EQ(again.ci95, m.ci95);
  EXPECT_EQ(again.std, m.std);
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
}

}  // namespace
}  // namespace adb::results
