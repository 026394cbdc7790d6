// Tests for harness/load_schedule.cc.

#include "harness/load_schedule.h"

#include <gtest/gtest.h>

#include "fixture.h"
#include "harness/episode_config.h"

namespace adb::harness {
namespace {

using nlohmann::json;

std::vector<int> Contexts(const json& canonical, std::uint64_t seed, int steps) {
  const sim::ArmModel arm = test::MakeThreeLinkArm();
  LoadSchedule s(canonical, arm, seed);
  std::vector<int> out;
  for (int k = 0; k < steps; ++k) {
    s.Advance(k * 1e-3, 1e-3);
    out.push_back(s.context());
  }
  return out;
}

TEST(LoadScheduleTest, RandomSwitchingIsSeededAndHasTheRightRate) {
  const json robot = ResolveRobotEntry("arm3", "", "", test::AssetsDir());
  const json sw = ResolveLoadEntry(json{{"type", "random_switch"}, {"payloads", {"none", "point_1kg", "point_2kg"}},
                                        {"switch_probability", 0.01}},
                                   "", "", test::AssetsDir(), {robot});
  const std::vector<int> a = Contexts(sw, 3, 20000), b = Contexts(sw, 3, 20000), c = Contexts(sw, 4, 20000);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
  int switches = 0;
  for (std::size_t k = 1; k < a.size(); ++k) {
    switches += a[k] != a[k - 1];
    EXPECT_GE(a[k], 0);
    EXPECT_LT(a[k], 3);
  }
  // 20000 steps at p = 0.01: about 200 switches
  EXPECT_GT(switches, 140);
  EXPECT_LT(switches, 260);
}

// with a switch interval the draws happen once per interval: switches only on multiples of
// it, at the rate p per interval, and the schedule is still seeded
TEST(LoadScheduleTest, SwitchIntervalSetsTheSwitchingClock) {
  const json robot = ResolveRobotEntry("arm3", "", "", test::AssetsDir());
  const json sw = ResolveLoadEntry(json{{"type", "random_switch"}, {"payloads", {"none", "point_1kg"}},
                                        {"switch_probability", 0.05}, {"switch_interval", 0.01}},
                                   "", "", test::AssetsDir(), {robot});
  EXPECT_DOUBLE_EQ(sw["switch_interval"].get<double>(), 0.01);
  const std::vector<int> a = Contexts(sw, 3, 100000), b = Contexts(sw, 3, 100000);
  EXPECT_EQ(a, b);
  int switches = 0;
  for (std::size_t k = 1; k < a.size(); ++k) {
    if (a[k] == a[k - 1]) continue;
    ++switches;
    EXPECT_EQ(k % 10, 0u) << "switch at step " << k;
  }
  // 10000 draws at p = 0.05: about 500 switches (10x fewer than one draw per step)
  EXPECT_GT(switches, 400);
  EXPECT_LT(switches, 600);
}

TEST(LoadScheduleTest, SuddenSwitchHappensOnceAtItsTime) {
  const json robot = ResolveRobotEntry("arm3", "", "", test::AssetsDir());
  const json su = ResolveLoadEntry("sudden_1kg", "", "", test::AssetsDir(), {robot});
  const std::vector<int> c = Contexts(su, 1, 8000);
  EXPECT_EQ(c[5999], 0);
  EXPECT_EQ(c[6000], 1);
  EXPECT_EQ(c[7999], 1);
}

TEST(LoadScheduleTest, ContinuousMassStaysInItsRange) {
  const sim::ArmModel arm = test::MakeThreeLinkArm();
  const json robot = ResolveRobotEntry("arm3", "", "", test::AssetsDir());
  LoadSchedule s(ResolveLoadEntry("drifting_mass", "", "", test::AssetsDir(), {robot}), arm, 5);
  double lo = 1e9, hi = -1e9;
  for (int k = 0; k < 200000; ++k) {
    s.Advance(k * 1e-3, 1e-3);
    lo = std::min(lo, s.mass());
    hi = std::max(hi, s.mass());
  }
  EXPECT_GE(lo, 0.0);
  EXPECT_LE(hi, 2.0);
  EXPECT_GT(hi - lo, 0.5) << "the mass must actually wander";
}

}  // namespace
}  // namespace adb::harness
