// Tests for the kOverSwitches reduction of results/summary.h: adaptation after load switches
// pooled over (seed, switch) pairs.

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "results/summary.h"

namespace adb::results {
namespace {

using nlohmann::json;

// a switch segment: recovered after `t` seconds, or censored at `t`; a ratio or none
json Segment(double t, bool censored, std::optional<double> ratio) {
  return {{"adaptation_time", t},
          {"censored", censored},
          {"switch_error_ratio", ratio ? json(*ratio) : json(nullptr)}};
}

// a cell with a first segment (no before) and the given switch segments; its summary scalars
// as the harness writes them are not needed by the reduction, which reads the segments
CellDocument Cell(std::uint64_t seed, std::vector<json> switches,
                  const std::string& status = "ok") {
  CellDocument d;
  d.id = std::to_string(seed);
  d.labels = {"arm3", "m", "switching", "0"};
  d.seed = seed;
  d.status = status;
  json segs = json::array({{{"adaptation_time", nullptr},
                            {"censored", nullptr},
                            {"before", nullptr},
                            {"switch_error_ratio", nullptr}}});
  double recovered = 0.0;
  int k = 0, n = 0;
  for (const json& s : switches) {
    segs.push_back(s);
    ++n;
    if (!s.at("censored").get<bool>()) {
      recovered += s.at("adaptation_time").get<double>();
      ++k;
    }
  }
  d.metrics = {{"segments", segs},
               {"summary",
                {{"adaptation_time", k > 0 ? json(recovered / k) : json(nullptr)},
                 {"adaptation_recovered", n > 0 ? json(static_cast<double>(k) / n) : json()},
                 {"adaptation_censored", n - k},
                 {"tracking_error", 1.0}}}};
  return d;
}

TEST(SummarySwitchesTest, PoolsTheRecoveredPairsAndCountsTheCensored) {
  const std::vector<CellDocument> docs = {
      Cell(1, {Segment(2.0, false, 4.0), Segment(48.0, true, 16.0)}),
      Cell(2, {Segment(4.0, false, 1.0), Segment(6.0, false, 1.0)}),
      Cell(3, {Segment(40.0, true, 2.0)}),
      Cell(4, {Segment(1.0, false, 1.0)}, "diverged"),  // not an ok cell: not counted
  };
  const json s = Summarize(docs, nullptr, nullptr).ToJson();
  ASSERT_EQ(s.at("groups").size(), 1u);
  const json& m = s.at("groups")[0].at("metrics");
  // adaptation time: the mean over the 3 recovered pairs (2, 4, 6), not over cells' means
  EXPECT_DOUBLE_EQ(m.at("adaptation_time").at("mean").get<double>(), 4.0);
  EXPECT_EQ(m.at("adaptation_time").at("n"), 3);
  // recovered: 3 of 5 pairs
  EXPECT_DOUBLE_EQ(m.at("adaptation_recovered").at("mean").get<double>(), 0.6);
  EXPECT_EQ(m.at("adaptation_recovered").at("n"), 5);
  // "> T": the shortest censored length
  EXPECT_DOUBLE_EQ(m.at("adaptation_censored_at").at("mean").get<double>(), 40.0);
  EXPECT_EQ(m.at("adaptation_censored_at").at("n"), 2);
  // the geometric mean of 4, 16, 1, 1, 2 = 2^(7/5)
  EXPECT_NEAR(m.at("switch_error_ratio").at("mean").get<double>(), std::pow(2.0, 1.4), 1e-12);
  // intervals by bootstrap over the cells stay in the domain
  const json& ci = m.at("adaptation_time").at("ci95");
  ASSERT_TRUE(ci.is_array());
  EXPECT_GE(ci[0].get<double>(), 2.0);
  EXPECT_LE(ci[1].get<double>(), 6.0);
  const json& rci = m.at("adaptation_recovered").at("ci95");
  EXPECT_GE(rci[0].get<double>(), 0.0);
  EXPECT_LE(rci[1].get<double>(), 1.0);
  EXPECT_GT(m.at("switch_error_ratio").at("ci95")[0].get<double>(), 0.0);
  // the other metrics keep their reduction
  EXPECT_DOUBLE_EQ(m.at("adaptation_censored").at("mean").get<double>(), 2.0 / 3.0);
  EXPECT_DOUBLE_EQ(m.at("tracking_error").at("mean").get<double>(), 1.0);
}

TEST(SummarySwitchesTest, AGroupThatNeverRecoveredHasANullTimeBesideItsCount) {
  const std::vector<CellDocument> docs = {Cell(1, {Segment(48.0, true, 40.0)}),
                                          Cell(2, {Segment(48.0, true, 38.0)})};
  const SummaryDocument sd = Summarize(docs, nullptr, nullptr);
  const json s = sd.ToJson();
  const json& m = s.at("groups")[0].at("metrics");
  ASSERT_TRUE(m.contains("adaptation_time")) << "never dropped";
  EXPECT_TRUE(m.at("adaptation_time").at("mean").is_null()) << "a censored time is no time";
  EXPECT_EQ(m.at("adaptation_time").at("n"), 0);
  EXPECT_DOUBLE_EQ(m.at("adaptation_recovered").at("mean").get<double>(), 0.0);
  EXPECT_EQ(m.at("adaptation_recovered").at("n"), 2);
  EXPECT_DOUBLE_EQ(m.at("adaptation_censored_at").at("mean").get<double>(), 48.0);
  // and the document reads back
  const SummaryDocument back = SummaryDocument::FromJson(s, "summary.json");
  EXPECT_FALSE(back.groups[0].metrics.at("adaptation_time").mean.has_value());
}

TEST(SummarySwitchesTest, NoScoredSwitchNoSwitchMetrics) {
  const std::vector<CellDocument> docs = {Cell(1, {}), Cell(2, {})};
  const json m = Summarize(docs, nullptr, nullptr).ToJson().at("groups")[0].at("metrics");
  EXPECT_FALSE(m.contains("adaptation_time"));
  EXPECT_FALSE(m.contains("adaptation_recovered"));
  EXPECT_FALSE(m.contains("adaptation_censored_at"));
  EXPECT_FALSE(m.contains("switch_error_ratio"));
}

TEST(SummarySwitchesTest, OneCellHasNoInterval) {
  const std::vector<CellDocument> docs = {Cell(1, {Segment(2.0, false, 2.0)})};
  const json m = Summarize(docs, nullptr, nullptr).ToJson().at("groups")[0].at("metrics");
  EXPECT_DOUBLE_EQ(m.at("adaptation_time").at("mean").get<double>(), 2.0);
  EXPECT_TRUE(m.at("adaptation_time").at("ci95").is_null());
}

}  // namespace
}  // namespace adb::results
