// Tests for compare/history.cc: the change-point search (planted steps found at their index,
// noise-only series rarely flagged over repeated trials), the history model's step verdicts and
// the loading of a history directory.

#include "compare/history.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "common/config_error.h"

namespace adb::compare {
namespace {

namespace fs = std::filesystem;

std::vector<double> Steps(std::mt19937_64& rng, const std::vector<std::pair<int, double>>& parts,
                          double cv) {
  std::normal_distribution<double> noise(0.0, cv);
  std::vector<double> x;
  for (const auto& [n, level] : parts)
    for (int i = 0; i < n; ++i) x.push_back(level * std::exp(noise(rng)));
  return x;
}

TEST(ChangePointTest, OneStepIsFoundAtItsIndex) {
  std::mt19937_64 rng(1);
  const std::vector<double> x = Steps(rng, {{5, 1.0}, {5, 1.5}}, 0.02);
  const std::vector<ChangePoint> cps = ChangePoints(x, {});
  ASSERT_EQ(cps.size(), 1u);
  EXPECT_EQ(cps[0].index, 5);
  EXPECT_NEAR(cps[0].after / cps[0].before, 1.5, 0.05);
  EXPECT_LT(cps[0].p_value, 0.05);
}

TEST(ChangePointTest, TwoStepsAreBothFound) {
  std::mt19937_64 rng(2);
  const std::vector<double> x = Steps(rng, {{6, 1.0}, {6, 2.0}, {6, 1.3}}, 0.02);
  const std::vector<ChangePoint> cps = ChangePoints(x, {});
  ASSERT_EQ(cps.size(), 2u);
  EXPECT_EQ(cps[0].index, 6);
  EXPECT_EQ(cps[1].index, 12);
}

TEST(ChangePointTest, ShortFlatOrSmallChangesAreNone) {
  EXPECT_TRUE(ChangePoints({1.0, 2.0, 3.0}, {}).empty());  // too short to split in 2 + 2
  EXPECT_TRUE(ChangePoints(std::vector<double>(10, 1.0), {}).empty());  // all tied
  std::mt19937_64 rng(3);
  // a 2 % step: significant but below the 5 % minimum effect
  EXPECT_TRUE(ChangePoints(Steps(rng, {{8, 1.0}, {8, 1.02}}, 0.002), {}).empty());
  EXPECT_THROW(ChangePoints({1.0, NAN, 1.0, 1.0}, {}), std::invalid_argument);
}

TEST(ChangePointTest, FalseAlarmRateOnNoiseOverRepeatedTrials) {
  // 300 series of 12 nightlies of pure 10 % noise: the permutation test of the best split
  // keeps the chance of any change point near alpha (the minimum effect lowers it further)
  std::mt19937_64 rng(4);
  ChangePointOptions o;
  o.permutations = 199;
  const int trials = 300;
  int flagged = 0;
  for (int t = 0; t < trials; ++t)
    flagged += !ChangePoints(Steps(rng, {{12, 1.0}}, 0.1), o).empty();
  const double rate = static_cast<double>(flagged) / trials;
  std::printf("change points on noise: %.3f of series flagged (%d trials)\n", rate, trials);
  RecordProperty("change_point_false_alarm_rate", std::to_string(rate));
  EXPECT_LE(rate, 0.05 + 0.04);  // binomial sd ~0.013 at 300 trials; recursion adds a little
  // and the power on a 30 % step at the same noise
  int found = 0;
  for (int t = 0; t < 100; ++t) {
    const auto cps = ChangePoints(Steps(rng, {{6, 1.0}, {6, 1.3}}, 0.1), o);
    found += cps.size() == 1 && std::abs(cps[0].index - 6) <= 1;
  }
  std::printf("change points: a 30 %% step at 10 %% noise found in %d of 100\n", found);
  EXPECT_GE(found, 60);
}

// an entry whose results hold one group (arm3 lwpr l0 0) with `seeds` seeds of nmse ~ level
HistoryEntry Entry(std::mt19937_64& rng, int i, double level) {
  std::normal_distribution<double> noise(0.0, 0.01);
  HistoryEntry e;
  e.name = "2026010" + std::to_string(i) + "T000000Z_c" + std::to_string(i);
  e.commit = "c" + std::to_string(i);
  e.date = "2026-01-0" + std::to_string(i) + "T00:00:00Z";
  e.has_results = true;
  for (int s = 1; s <= 6; ++s) {
    CellRecord c;
    c.robot = "arm3";
    c.method = "lwpr";
    c.load = "l0";
    c.noise = "0";
    c.seed = static_cast<std::uint64_t>(s);
    c.status = "ok";
    c.scalars = {{"nmse", level * std::exp(noise(rng))}};
    e.results.cells.push_back(c);
  }
  return e;
}

TEST(HistoryModelTest, StepVerdictsAndChangePointOfAPlantedRegression) {
  std::mt19937_64 rng(5);
  std::vector<HistoryEntry> entries;
  for (int i = 1; i <= 8; ++i) entries.push_back(Entry(rng, i, i <= 4 ? 0.1 : 0.13));
  const HistoryModel m = BuildHistory(entries, {}, {}, {});
  ASSERT_EQ(m.series.size(), 1u);
  const HistorySeries& s = m.series[0];
  EXPECT_EQ(s.item, "arm3 lwpr l0 0");
  EXPECT_EQ(s.quantity, "nmse");
  EXPECT_EQ(s.direction, Direction::kLowerBetter);
  ASSERT_EQ(s.points.size(), 8u);
  EXPECT_EQ(s.points[0].verdict, Verdict::kInsufficientData);
  for (int i = 1; i < 8; ++i) {
    EXPECT_EQ(s.points[i].verdict, i == 4 ? Verdict::kRegressed : Verdict::kUnchanged) << i;
  }
  EXPECT_NEAR(s.points[4].rel_change, 0.3, 0.05);
  ASSERT_EQ(s.change_points.size(), 1u);
  EXPECT_EQ(s.change_points[0].index, 4);
  EXPECT_EQ(m.step_counts[4].at("regressed"), 1);
  EXPECT_TRUE(m.step_counts[0].is_null());
  const nlohmann::json j = ToJson(m);
  EXPECT_EQ(j.at("series")[0].at("change_points")[0].at("entry"), 4);
}

TEST(HistoryModelTest, LoadsCompleteEntriesInOrderAndSkipsUnfinishedOnes) {
  const fs::path root = fs::temp_directory_path() / "adb_history_test";
  fs::remove_all(root);
  auto entry = [&](const std::string& name, const std::string& nightly) {
    fs::create_directories(root / name / "bench");
    if (!nightly.empty()) std::ofstream(root / name / "nightly.json") << nightly;
  };
  entry("20260102T000000Z_bbbbbbbbbbbb", R"({"commit": "bbbb", "date": "2026-01-02T00:00:00Z"})");
  entry("20260101T000000Z_aaaaaaaaaaaa",
        R"({"commit": "aaaa", "date": "2026-01-01T00:00:00Z", "subject": "s"})");
  entry("20260103T000000Z_cccccccccccc", "");
  std::vector<std::string> skipped;
  const std::vector<HistoryEntry> e = LoadHistory(root, &skipped);
  ASSERT_EQ(e.size(), 2u);
  EXPECT_EQ(e[0].commit, "aaaa");
  EXPECT_EQ(e[0].subject, "s");
  EXPECT_EQ(e[1].commit, "bbbb");
  EXPECT_FALSE(e[0].has_results);
  ASSERT_EQ(skipped.size(), 1u);
  EXPECT_NE(skipped[0].find("20260103T000000Z_cccccccccccc"), std::string::npos);
  std::ofstream(root / "20260102T000000Z_bbbbbbbbbbbb" / "bench" / "x.json") << "{";
  EXPECT_THROW(LoadHistory(root), ConfigError);
  fs::remove_all(root);
  EXPECT_THROW(LoadHistory(root), ConfigError);
}

}  // namespace
}  // namespace adb::compare
