// Tests for harness/schedule.cc.

#include "harness/schedule.h"

#include <gtest/gtest.h>

#include <vector>

namespace adb::harness {
namespace {

using nlohmann::json;

TEST(ScheduleTest, LongestFirstWithTiesInPositionOrder) {
  EXPECT_EQ(LongestFirst({1.0, 5.0, 3.0, 5.0, 0.5}), (std::vector<std::size_t>{1, 3, 2, 0, 4}));
  EXPECT_TRUE(LongestFirst({}).empty());
}

TEST(ScheduleTest, RecordedCostsReplaceTheEstimateAndScaleTheirGroup) {
  // group 0: one cell recorded at 10x its estimate, so the other is expected at 10x too;
  // group 1 has no record and keeps its estimates
  const std::vector<CellCost> cells = {
      {1.0, 10.0, 0}, {2.0, -1.0, 0}, {3.0, -1.0, 1}, {4.0, -1.0, 1}};
  EXPECT_EQ(ExpectedCosts(cells), (std::vector<double>{10.0, 20.0, 3.0, 4.0}));
  EXPECT_EQ(LongestFirst(ExpectedCosts(cells)), (std::vector<std::size_t>{1, 0, 3, 2}));
  // a recorded cost of zero is a cost, and scales nothing
  EXPECT_EQ(ExpectedCosts({{1.0, 0.0, 0}, {2.0, -1.0, 0}}), (std::vector<double>{0.0, 2.0}));
}

TEST(ScheduleTest, TheModelGrowsWithJointsEpisodeAndMethod) {
  auto config = [](int nq, const char* method, int iterations) {
    return json{{"robot", {{"nq", nq}, {"period", 4.0}}},
                {"method", {{"name", method}}},
                {"episode", {{"iterations", iterations}}}};
  };
  EXPECT_GT(EstimateCellCost(config(7, "lwpr", 10)), EstimateCellCost(config(3, "lwpr", 10)));
  EXPECT_GT(EstimateCellCost(config(7, "lwpr", 10)), EstimateCellCost(config(7, "pd", 10)));
  EXPECT_DOUBLE_EQ(EstimateCellCost(config(7, "pd", 20)),
                   2 * EstimateCellCost(config(7, "pd", 10)));
  // a method not measured counts as the dearest measured one (em-separation on the 7-joint arm)
  EXPECT_FALSE(HasMeasuredRate("no_such_method"));
  EXPECT_DOUBLE_EQ(EstimateCellCost(config(7, "no_such_method", 10)),
                   EstimateCellCost(config(7, "em-separation", 10)));
  EXPECT_GT(EstimateCellCost(config(7, "em-separation", 10)),
            EstimateCellCost(config(7, "lwpr", 10)));
  EXPECT_GT(EstimateCellCost(json::object()), 0.0);
}

TEST(ScheduleTest, SettledRandomSwitchingCostsAboutWhatAStaticLoadDoes) {
  // lwpr on the 7-joint arm: unrestricted random switching x3.37, a least dwell of a period or
  // more (the default sweep's switch_3_settled) x1.09 of the static rate
  auto config = [](const json& load) {
    return json{{"robot", {{"nq", 7}, {"period", 4.0}}},
                {"method", {{"name", "lwpr"}}},
                {"episode", {{"iterations", 10}}},
                {"load", load}};
  };
  const double stat = EstimateCellCost(config({{"type", "static"}}));
  const double fast = EstimateCellCost(config({{"type", "random_switch"}, {"min_dwell", 0.0}}));
  const double settled = EstimateCellCost(
      config({{"type", "random_switch"}, {"min_dwell", 0.0}, {"min_dwell_periods", 4.0}}));
  const double settled_s =
      EstimateCellCost(config({{"type", "random_switch"}, {"min_dwell", 4.0}}));
  EXPECT_NEAR(fast / stat, 3.37, 1e-12);
  EXPECT_NEAR(settled / stat, 1.09, 1e-12);
  EXPECT_DOUBLE_EQ(settled_s, settled);
  // a dwell below one period is still unrestricted switching
  EXPECT_DOUBLE_EQ(
      EstimateCellCost(config({{"type", "random_switch"}, {"min_dwell_periods", 0.5}})), fast);
}

}  // namespace
}  // namespace adb::harness
