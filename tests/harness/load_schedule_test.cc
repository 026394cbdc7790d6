// Tests for harness/load_schedule.cc.

#include "harness/load_schedule.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <set>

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
  const json sw = ResolveLoadEntry(json{{"type", "random_switch"},
                                        {"payloads", {"none", "point_1kg", "point_2kg"}},
                                        {"switch_probability", 0.01}},
                                   "", "", test::AssetsDir(), {robot});
  const std::vector<int> a = Contexts(sw, 3, 20000), b = Contexts(sw, 3, 20000),
                         c = Contexts(sw, 4, 20000);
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
  const json sw = ResolveLoadEntry(json{{"type", "random_switch"},
                                        {"payloads", {"none", "point_1kg"}},
                                        {"switch_probability", 0.05},
                                        {"switch_interval", 0.01}},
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

// the canonical random_static load for arm3: 0.5..3 kg at 0..0.2 m along z of the last link,
// a 0.1 x 0.2 x 0.3 m box
json RandomStatic(const json& extra = json::object()) {
  const json robot = ResolveRobotEntry("arm3", "", "", test::AssetsDir());
  json in = {{"type", "random_static"},
             {"mass", {0.5, 3.0}},
             {"com_axis", "z"},
             {"com", {0.0, 0.2}},
             {"shape", {{"box", {0.1, 0.2, 0.3}}}}};
  in.update(extra);
  return ResolveLoadEntry(in, "", "", test::AssetsDir(), {robot});
}

sim::Payload FirstLoad(const json& canonical, std::uint64_t seed) {
  LoadSchedule s(canonical, test::MakeThreeLinkArm(), seed);
  EXPECT_TRUE(s.Advance(0.0, 1e-3));
  EXPECT_EQ(s.payloads().size(), 1u);
  return s.payloads().at(0);
}

// one load per cell: the same seed draws the same load, other seeds others, all inside the
// declared ranges, with the box's inertia at the drawn mass
TEST(LoadScheduleTest, RandomStaticDrawsOneLoadPerSeedInsideTheRanges) {
  const json c = RandomStatic();
  EXPECT_EQ(c["link"], -1);
  EXPECT_EQ(c["shape"], json::parse(R"({"box": [0.1, 0.2, 0.3]})"));
  const sim::ArmModel arm = test::MakeThreeLinkArm();
  const sim::Payload a = FirstLoad(c, 7), b = FirstLoad(c, 7);
  EXPECT_EQ(a.inertia.mass, b.inertia.mass);
  EXPECT_EQ(a.inertia.com, b.inertia.com);
  std::set<double> masses;
  double lo = 1e9, hi = -1e9;
  for (std::uint64_t seed = 1; seed <= 200; ++seed) {
    const sim::Payload p = FirstLoad(c, seed);
    masses.insert(p.inertia.mass);
    EXPECT_EQ(p.link, arm.nq - 1);
    EXPECT_GE(p.inertia.mass, 0.5);
    EXPECT_LT(p.inertia.mass, 3.0);
    EXPECT_EQ(p.inertia.com.x(), 0.0);
    EXPECT_EQ(p.inertia.com.y(), 0.0);
    EXPECT_GE(p.inertia.com.z(), 0.0);
    EXPECT_LT(p.inertia.com.z(), 0.2);
    const double m = p.inertia.mass;
    EXPECT_NEAR(p.inertia.inertia(0, 0), m * (0.04 + 0.09) / 12.0, 1e-15);
    EXPECT_NEAR(p.inertia.inertia(1, 1), m * (0.01 + 0.09) / 12.0, 1e-15);
    EXPECT_NEAR(p.inertia.inertia(2, 2), m * (0.01 + 0.04) / 12.0, 1e-15);
    EXPECT_EQ(p.inertia.inertia(0, 1), 0.0);
    lo = std::min(lo, m);
    hi = std::max(hi, m);
  }
  EXPECT_EQ(masses.size(), 200u) << "different seeds draw different loads";
  // 200 uniform draws cover the range
  EXPECT_LT(lo, 0.6);
  EXPECT_GT(hi, 2.9);
}

TEST(LoadScheduleTest, RandomStaticHoldsItsLoadAndIsContinuous) {
  LoadSchedule s(RandomStatic({{"link", 1}, {"com_axis", "x"}}), test::MakeThreeLinkArm(), 3);
  EXPECT_EQ(s.num_contexts(), 0);
  EXPECT_FALSE(s.switches());
  EXPECT_TRUE(s.Advance(0.0, 1e-3));
  EXPECT_EQ(s.context(), -1);
  const sim::Payload first = s.payloads().at(0);
  EXPECT_EQ(first.link, 1);
  EXPECT_NE(first.inertia.com.x(), 0.0);
  EXPECT_EQ(first.inertia.com.z(), 0.0);
  for (int k = 1; k < 5000; ++k) EXPECT_FALSE(s.Advance(k * 1e-3, 1e-3));
  EXPECT_EQ(s.payloads().at(0).inertia.mass, first.inertia.mass);
  EXPECT_EQ(s.mass(), first.inertia.mass);
  EXPECT_EQ(s.links(), std::vector<int>{1});
  // a point load has no inertia about its centre of mass
  const sim::Payload point = FirstLoad(RandomStatic({{"shape", "point"}}), 3);
  EXPECT_EQ(point.inertia.inertia, Matrix3d::Zero());
  // a degenerate range fixes the value
  EXPECT_EQ(FirstLoad(RandomStatic({{"mass", {1.5, 1.5}}}), 9).inertia.mass, 1.5);
}

// non-stationary random loads: piecewise constant, a fresh draw at each switch of
// random_switch's clock, seeded
TEST(LoadScheduleTest, RandomSwitchContinuousDrawsAFreshLoadAtEverySwitch) {
  const json robot = ResolveRobotEntry("arm3", "", "", test::AssetsDir());
  const json c = ResolveLoadEntry(json{{"type", "random_switch_continuous"},
                                       {"mass", {0.0, 2.0}},
                                       {"com", {-0.1, 0.1}},
                                       {"switch_interval", 0.5},
                                       {"switch_probability", 0.5}},
                                  "", "", test::AssetsDir(), {robot});
  EXPECT_EQ(c["min_dwell"], 0.0);
  EXPECT_EQ(c["shape"], json::parse(R"({"point": true})"));
  const auto masses = [&](std::uint64_t seed) {
    LoadSchedule s(c, test::MakeThreeLinkArm(), seed);
    EXPECT_EQ(s.num_contexts(), 0);
    EXPECT_TRUE(s.switches());
    std::vector<double> out;
    std::vector<long> changes;
    for (long k = 0; k < 100000; ++k) {
      if (s.Advance(k * 1e-3, 1e-3)) changes.push_back(k);
      EXPECT_EQ(s.context(), -1);
      out.push_back(s.mass());
    }
    // a new load only on the clock's ticks, and only then
    for (const long k : changes) {
      EXPECT_EQ(k % 500, 0) << "switch at step " << k;
      if (k > 0) {
        EXPECT_NE(out[k], out[k - 1]);
      }
    }
    for (long k = 1; k < 100000; ++k) {
      if (out[k] != out[k - 1]) {
        EXPECT_TRUE(std::binary_search(changes.begin(), changes.end(), k));
      }
    }
    // 199 ticks at p = 0.5: about 100 switches
    EXPECT_GT(changes.size(), 70u);
    EXPECT_LT(changes.size(), 130u);
    return out;
  };
  const std::vector<double> a = masses(5), b = masses(5), d = masses(6);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, d);
  std::set<double> distinct(a.begin(), a.end());
  EXPECT_GT(distinct.size(), 70u);
  for (const double m : a) {
    EXPECT_GE(m, 0.0);
    EXPECT_LT(m, 2.0);
  }
  // with probability 1 the load changes on every tick
  const json every = ResolveLoadEntry(
      json{{"type", "random_switch_continuous"}, {"mass", {0.0, 2.0}}, {"switch_interval", 0.1}},
      "", "", test::AssetsDir(), {robot});
  LoadSchedule s(every, test::MakeThreeLinkArm(), 1);
  int changes = 0;
  for (long k = 0; k < 10000; ++k) changes += s.Advance(k * 1e-3, 1e-3);
  EXPECT_EQ(changes, 100);
}

}  // namespace
}  // namespace adb::harness
