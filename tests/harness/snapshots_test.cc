// Tests for the snapshots the episode runner captures (harness/snapshots.h): the moments, the
// captured state, and that capturing never changes a cell's numbers. No rendering here: the
// writer is a fake that keeps the frames.

#include "harness/snapshots.h"

#include <gtest/gtest.h>

#include "canonical_cell.h"
#include "fixture.h"
#include "harness/episode.h"
#include "harness/episode_config.h"
#include "methods/builtin.h"
#include "sim/dynamics.h"

namespace adb::harness {
namespace {

using nlohmann::json;

CellSpec MakeCell(const std::string& robot, const std::string& method, const std::string& load,
                  const json& episode) {
  return CanonicalCell(robot, method, load, 0.001, 3, episode, "0123456789abcdef");
}

struct Captured {
  std::vector<SnapshotFrame> frames;
  int calls = 0;
};

RunOptions CapturingOptions(const SnapshotSettings* settings, Captured* out) {
  RunOptions o;
  o.render = true;
  o.snapshots = settings;
  o.write_snapshots = [out](const CellSpec& cell, const sim::ArmModel&,
                            const std::vector<SnapshotFrame>& frames) {
    ++out->calls;
    out->frames = frames;
    SnapshotFiles f;
    for (std::size_t i = 0; i < frames.size(); ++i) {
      f.snapshots.push_back({{"file", "snapshots/" + cell.id + "/0" + std::to_string(i) + "_" +
                                          frames[i].label + ".png"},
                             {"t", frames[i].t},
                             {"label", frames[i].label},
                             {"iteration", frames[i].iteration}});
    }
    f.filmstrip = "snapshots/" + cell.id + "/filmstrip.png";
    f.wall_s = 0.25;
    return f;
  };
  return o;
}

TEST(SnapshotCaptureTest, MomentsAndStatesOfASuddenSwitch) {
  // arm3: 4 s period, 1 PD iteration, the 1 kg mass arrives at 6 s
  const CellSpec cell =
      MakeCell("arm3", "lwpr", "sudden_1kg", {{"iterations", 3}, {"pd_iterations", 1}});
  SnapshotSettings settings;
  Captured cap;
  const CellOutcome o =
      RunEpisode(cell, methods::BuiltinMethods(), CapturingOptions(&settings, &cap));
  ASSERT_EQ(o.status, CellStatus::kOk) << o.error;
  ASSERT_EQ(cap.calls, 1);
  ASSERT_EQ(cap.frames.size(), 4u);
  const double period = cell.config.at("robot").at("period").get<double>();
  const std::vector<std::pair<std::string, double>> expected = {
      {"start", 0.0}, {"end_of_learning", period}, {"switch", 6.0}, {"end", 3 * period}};
  for (std::size_t i = 0; i < expected.size(); ++i) {
    EXPECT_EQ(cap.frames[i].label, expected[i].first);
    EXPECT_NEAR(cap.frames[i].t, expected[i].second, 1e-9) << expected[i].first;
  }
  EXPECT_EQ(cap.frames[0].iteration, 0);
  EXPECT_EQ(cap.frames[1].iteration, 1);
  EXPECT_EQ(cap.frames[3].iteration, 2);
  // the start pose is the true state the series records first; payloads as the schedule mounts them
  for (int i = 0; i < 3; ++i) EXPECT_EQ(cap.frames[0].q[i], o.series.at("q")[i][0].get<double>());
  double mass_before = 0.0, mass_after = 0.0;
  for (const sim::Payload& p : cap.frames[1].payloads) mass_before += p.inertia.mass;
  for (const sim::Payload& p : cap.frames[2].payloads) mass_after += p.inertia.mass;
  EXPECT_EQ(mass_before, 0.0);
  EXPECT_NEAR(mass_after, 1.0, 1e-12);
  // trails: one closed period of the desired path; at the start nothing travelled yet, later
  // the last period, ending where the arm's end effector is
  const sim::ArmModel arm = RobotModel(cell.config.at("robot"));
  sim::DynamicsData dyn(arm);
  for (const SnapshotFrame& f : cap.frames) {
    ASSERT_GT(f.desired_path.size(), 100u);
    EXPECT_LT((f.desired_path.front() - f.desired_path.back()).norm(), 1e-6);
  }
  EXPECT_LE(cap.frames[0].actual_path.size(), 1u);
  for (std::size_t i = 1; i < 4; ++i) {
    const SnapshotFrame& f = cap.frames[i];
    ASSERT_GT(f.actual_path.size(), 100u) << f.label;
    const Eigen::Vector3d ee = sim::EndEffectorPose(arm, &dyn, f.q).translation();
    EXPECT_LT((f.actual_path.back() - ee).norm(), 0.05) << f.label;
  }
  // the writer's files are the cell's
  ASSERT_EQ(o.snapshots.size(), 4u);
  EXPECT_EQ(o.snapshots[2].at("label"), "switch");
  EXPECT_EQ(o.filmstrip, "snapshots/0123456789abcdef/filmstrip.png");
  EXPECT_EQ(o.timing.at("render_wall_s"), 0.25);
}

TEST(SnapshotCaptureTest, CapturingDoesNotChangeTheNumbers) {
  const CellSpec cell =
      MakeCell("arm3", "lwpr", "switch_3", {{"iterations", 3}, {"pd_iterations", 1}});
  const CellOutcome plain = RunEpisode(cell, methods::BuiltinMethods());
  SnapshotSettings settings;
  Captured cap;
  const CellOutcome drawn =
      RunEpisode(cell, methods::BuiltinMethods(), CapturingOptions(&settings, &cap));
  ASSERT_GE(cap.frames.size(), 3u);
  EXPECT_EQ(plain.metrics, drawn.metrics);
  EXPECT_EQ(plain.series, drawn.series);
  EXPECT_EQ(ToString(plain.status), ToString(drawn.status));
  EXPECT_TRUE(plain.snapshots.empty());
  EXPECT_TRUE(plain.filmstrip.empty());
  EXPECT_FALSE(plain.timing.contains("render_wall_s"));
}

TEST(SnapshotCaptureTest, OnlyTheChosenMomentsAndAtMostMaxSwitches) {
  const CellSpec cell =
      MakeCell("arm3", "pd", "switch_3", {{"iterations", 4}, {"pd_iterations", 0}});
  SnapshotSettings settings;
  settings.at = {"switch", "end"};
  settings.max_switches = 1;
  Captured cap;
  RunEpisode(cell, methods::BuiltinMethods(), CapturingOptions(&settings, &cap));
  ASSERT_EQ(cap.frames.size(), 2u);
  EXPECT_EQ(cap.frames[0].label, "switch");
  EXPECT_EQ(cap.frames[1].label, "end");
  // without render, or without settings, nothing is captured and the writer is not called
  Captured none;
  RunOptions off = CapturingOptions(&settings, &none);
  off.render = false;
  RunEpisode(cell, methods::BuiltinMethods(), off);
  off.render = true;
  off.snapshots = nullptr;
  RunEpisode(cell, methods::BuiltinMethods(), off);
  EXPECT_EQ(none.calls, 0);
}

}  // namespace
}  // namespace adb::harness
