// Tests for harness/episode.cc: physics sanity of the baseline methods through the harness.

#include "harness/episode.h"

#include <gtest/gtest.h>

#include "fixture.h"
#include "harness/episode_config.h"
#include "methods/builtin.h"

namespace adb::harness {
namespace {

using nlohmann::json;

CellSpec MakeCell(const std::string& robot, const std::string& method, const json& load, const json& noise,
                  std::uint64_t seed, const json& episode, const json& robot_overrides = json::object()) {
  json r = robot_overrides;
  if (robot.find(".urdf") != std::string::npos) {
    r["urdf"] = robot;
  } else {
    r["name"] = robot;
  }
  const json canonical_robot = ResolveRobotEntry(r, "", "robots[0]", test::AssetsDir());
  const MethodRegistry& reg = methods::BuiltinMethods();
  CellSpec c;
  c.id = "test";
  c.config = {{"robot", canonical_robot},
              {"method", {{"name", method}, {"params", reg.ValidateParams(*reg.Find(method), json::object(), "", "")}}},
              {"load", ResolveLoadEntry(load, "", "loads[0]", test::AssetsDir(), {canonical_robot})},
              {"noise", ResolveNoiseEntry(noise, "", "noise[0]")},
              {"seed", seed},
              {"episode", ResolveEpisodeSettings(episode, "", "episode")}};
  return c;
}

double Summary(const CellOutcome& o, const char* key) { return o.metrics["summary"][key].get<double>(); }

TEST(EpisodeTest, OracleTracksFarBetterThanPd) {
  const json ep = {{"iterations", 3}, {"pd_iterations", 1}};
  const CellOutcome pd = RunEpisode(MakeCell("arm3", "pd", "static_1kg", 0, 1, ep), methods::BuiltinMethods());
  const CellOutcome oracle = RunEpisode(MakeCell("arm3", "oracle", "static_1kg", 0, 1, ep), methods::BuiltinMethods());
  ASSERT_EQ(pd.status, CellStatus::kOk) << pd.error;
  ASSERT_EQ(oracle.status, CellStatus::kOk) << oracle.error;
  EXPECT_LT(Summary(oracle, "tracking_error"), 0.01 * Summary(pd, "tracking_error"));
  EXPECT_DOUBLE_EQ(Summary(pd, "feedback_ratio"), 1.0);
  EXPECT_LT(Summary(oracle, "feedback_ratio"), 0.05);
  EXPECT_LT(Summary(oracle, "nmse"), 1e-6) << "the true model predicts the applied torque";
  EXPECT_TRUE(pd.metrics["summary"]["nmse"].is_null()) << "pd has no torque model";
}

// the papers' Fig. 3: nMSE falls, feedback ratio drops well below PD's 1.0, tracking improves
// after the switch to composite control
TEST(EpisodeTest, LwprLearnsTheThreeDofArmAndTakesOverFromFeedback) {
  const json ep = {{"iterations", 12}, {"pd_iterations", 3}};
  const CellOutcome o = RunEpisode(MakeCell("arm3", "lwpr", "static_1kg", 0, 1, ep), methods::BuiltinMethods());
  ASSERT_EQ(o.status, CellStatus::kOk) << o.error;
  const json& it = o.metrics["per_iteration"];
  ASSERT_EQ(it.size(), 12u);
  EXPECT_LT(Summary(o, "nmse"), 0.05);
  EXPECT_LT(Summary(o, "feedback_ratio"), 0.3);
  auto mean_tracking = [&](int k) {
    double s = 0;
    for (const json& v : it[k]["tracking_error"]) s += v.get<double>();
    return s / it[k]["tracking_error"].size();
  };
  EXPECT_LT(mean_tracking(11), 0.2 * mean_tracking(2)) << "composite control must beat PD";
  double nmse_first = 0;
  for (const json& v : it[0]["nmse"]) nmse_first += v.get<double>() / 3;
  EXPECT_GT(nmse_first, Summary(o, "nmse")) << "nMSE falls as training proceeds";
  EXPECT_GT(o.metrics["method"]["fields"][0].get<int>(), 0);
}

TEST(EpisodeTest, SameCellSameNumbersDifferentSeedDifferent) {
  const json ep = {{"iterations", 2}, {"pd_iterations", 1}, {"series_points", 100}};
  const CellSpec a = MakeCell("arm3", "lwpr", "switch_3", 0.001, 7, ep);
  const CellOutcome o1 = RunEpisode(a, methods::BuiltinMethods());
  const CellOutcome o2 = RunEpisode(a, methods::BuiltinMethods());
  EXPECT_EQ(o1.metrics.dump(), o2.metrics.dump());
  EXPECT_EQ(o1.series.dump(), o2.series.dump());
  const CellOutcome o3 = RunEpisode(MakeCell("arm3", "lwpr", "switch_3", 0.001, 8, ep), methods::BuiltinMethods());
  EXPECT_NE(o1.metrics.dump(), o3.metrics.dump());
}

TEST(EpisodeTest, SuddenSwitchRecordsSegmentsAndAdaptationTime) {
  const json ep = {{"iterations", 4}, {"pd_iterations", 0}};
  const CellOutcome o = RunEpisode(MakeCell("arm3", "oracle", "sudden_1kg", 0, 1, ep), methods::BuiltinMethods());
  ASSERT_EQ(o.status, CellStatus::kOk) << o.error;
  const json& seg = o.metrics["segments"];
  ASSERT_EQ(seg.size(), 2u);
  EXPECT_DOUBLE_EQ(seg[1]["start"].get<double>(), 6.0);
  EXPECT_EQ(seg[1]["payload"], "point_1kg");
  EXPECT_TRUE(seg[1]["adaptation_time"].is_number());
  // the payload shows in the mass series
  const json& mass = o.series["payload_mass"];
  EXPECT_DOUBLE_EQ(mass.front().get<double>(), 0.0);
  EXPECT_DOUBLE_EQ(mass.back().get<double>(), 1.0);
}

TEST(EpisodeTest, SevenDofTaskSpaceErrorIsReported) {
  const json ep = {{"iterations", 1}, {"pd_iterations", 1}, {"series_points", 50}};
  const CellOutcome pd = RunEpisode(MakeCell("iiwa14", "pd", "static_1kg", 0, 1, ep), methods::BuiltinMethods());
  const CellOutcome oracle = RunEpisode(MakeCell("iiwa14", "oracle", "static_1kg", 0, 1, ep), methods::BuiltinMethods());
  ASSERT_EQ(pd.status, CellStatus::kOk) << pd.error;
  EXPECT_GT(Summary(pd, "task_space_error"), 0.01);
  EXPECT_LT(Summary(oracle, "task_space_error"), 0.1 * Summary(pd, "task_space_error"));
  EXPECT_TRUE(pd.series.contains("task_space_error"));
}

TEST(EpisodeTest, UnstableGainsAreRecordedAsDivergedNotThrown) {
  const json ep = {{"iterations", 2}, {"pd_iterations", 2}};
  const json stiff = {{"kp", {1e7, 1e7, 1e7}}, {"kd", {1e5, 1e5, 1e5}}};
  // an arm whose actuators never saturate, with gains far beyond explicit integration's bound
  const CellOutcome o = RunEpisode(MakeCell(test::TestData("robots/arm3_unlimited.urdf"), "pd", "static_1kg", 0, 1, ep, stiff),
                                   methods::BuiltinMethods());
  EXPECT_EQ(o.status, CellStatus::kDiverged);
  EXPECT_TRUE(o.metrics["diverged_at"].is_number());
  EXPECT_LT(o.metrics["diverged_at"].get<double>(), 8.0);
  EXPECT_FALSE(o.error.empty());
}

}  // namespace
}  // namespace adb::harness
