// Tests for harness/variation.cc: what a seed varies besides the noise and schedule streams
// (the start state and the trajectory), through real episodes.

#include "harness/variation.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <set>

#include "canonical_cell.h"
#include "common/config_error.h"
#include "fixture.h"
#include "harness/episode.h"
#include "harness/episode_config.h"
#include "methods/builtin.h"
#include "sanitizers.h"

namespace adb::harness {
namespace {

using nlohmann::json;

// a canonical cell at noise 0
CellSpec MakeCell(const json& robot, const std::string& method, const json& load,
                  std::uint64_t seed, const json& episode) {
  return CanonicalCell(robot, method, load, 0, seed, episode);
}

double TrackingError(const CellOutcome& o) {
  return o.metrics["summary"]["tracking_error"].get<double>();
}

// short periods, so the grid below runs in seconds
const json kArm3 = {{"name", "arm3"}, {"period", 1.0}};
const json kIiwa = {{"name", "iiwa14"}, {"period", 2.0}};
const json kStatic = {{"type", "static"}, {"payload", "point_1kg"}};
const json kSudden = {
    {"type", "sudden"}, {"before", "none"}, {"after", "point_1kg"}, {"periods", 1.5}};
const json kSwitching = {{"type", "random_switch"},
                         {"payloads", {"none", "point_1kg"}},
                         {"switch_probability", 0.002},
                         {"min_dwell_periods", 0.5}};

// the default variation at noise 0: every group (robot, method, load) has distinct seeds
TEST(VariationTest, SeedsOfEveryNoiseFreeGroupDiffer) {
  ADB_REPETITION_TEST("VariationTest.OffGivesIdenticalSeedsAndOnIsDeterministic");
  const json episode = {{"iterations", 3}, {"pd_iterations", 1}};
  for (const json& robot : {kArm3, kIiwa}) {
    for (const char* method : {"pd", "oracle", "lwpr"}) {
      for (const json& load : {kStatic, kSudden, kSwitching}) {
        std::set<double> errors;
        for (const std::uint64_t seed : {1u, 2u, 3u}) {
          const CellOutcome o =
              RunEpisode(MakeCell(robot, method, load, seed, episode), methods::BuiltinMethods());
          ASSERT_EQ(o.status, CellStatus::kOk) << o.error;
          errors.insert(TrackingError(o));
        }
        EXPECT_EQ(errors.size(), 3u) << robot["name"] << " " << method << " " << load["type"];
      }
    }
  }
}

// with the variation off the seeds of a static noise-free group are the same run, bit for bit;
// with it on, the same seed still gives the same numbers twice
TEST(VariationTest, OffGivesIdenticalSeedsAndOnIsDeterministic) {
  for (const json& robot : {kArm3, kIiwa}) {
    const json off = {{"iterations", 2}, {"pd_iterations", 1}, {"variation", "off"}};
    const CellOutcome a =
        RunEpisode(MakeCell(robot, "lwpr", kStatic, 1, off), methods::BuiltinMethods());
    const CellOutcome b =
        RunEpisode(MakeCell(robot, "lwpr", kStatic, 2, off), methods::BuiltinMethods());
    ASSERT_EQ(a.status, CellStatus::kOk) << a.error;
    EXPECT_EQ(a.metrics.dump(), b.metrics.dump()) << robot["name"];
    EXPECT_EQ(a.series.dump(), b.series.dump()) << robot["name"];
    const json on = {{"iterations", 2}, {"pd_iterations", 1}};
    const CellOutcome c =
        RunEpisode(MakeCell(robot, "lwpr", kStatic, 2, on), methods::BuiltinMethods());
    const CellOutcome d =
        RunEpisode(MakeCell(robot, "lwpr", kStatic, 2, on), methods::BuiltinMethods());
    ASSERT_EQ(c.status, CellStatus::kOk) << c.error;
    EXPECT_EQ(c.metrics.dump(), d.metrics.dump()) << robot["name"];
    EXPECT_EQ(c.series.dump(), d.series.dump()) << robot["name"];
    EXPECT_NE(c.metrics.dump(), a.metrics.dump()) << robot["name"];
  }
}

// the draws stay within their declared bounds, differ between seeds, and are exactly zero (one)
// with the variation off
TEST(VariationTest, DrawsStayWithinTheirBounds) {
  VariationSettings s;
  s.initial_q = 0.01;
  s.initial_qd = 0.02;
  s.phase = 0.1;
  s.amplitude = 0.03;
  std::set<double> first_phases;
  for (std::uint64_t seed = 0; seed < 50; ++seed) {
    Variation v(s, 7, seed);
    const TrajectoryVariation& t = v.trajectory();
    EXPECT_LE(t.phase.cwiseAbs().maxCoeff(), s.phase);
    EXPECT_LE((t.amplitude_scale.array() - 1.0).abs().maxCoeff(), s.amplitude);
    EXPECT_LE(std::abs(t.eight_phase), s.phase);
    EXPECT_LE(std::abs(t.eight_width_scale - 1.0), s.amplitude);
    EXPECT_LE(v.test_q_offset().cwiseAbs().maxCoeff(), s.initial_q);
    EXPECT_LE(v.test_qd_offset().cwiseAbs().maxCoeff(), s.initial_qd);
    Eigen::VectorXd q, qd;
    v.NextTrainingStart(&q, &qd);
    EXPECT_NE(q, v.test_q_offset());
    EXPECT_LE(q.cwiseAbs().maxCoeff(), s.initial_q);
    first_phases.insert(t.phase[0]);
  }
  EXPECT_EQ(first_phases.size(), 50u);
  Variation off(VariationSettings{}, 3, 5);
  EXPECT_TRUE(off.trajectory().phase.isZero(0.0));
  EXPECT_TRUE(off.trajectory().amplitude_scale.isOnes(0.0));
  EXPECT_TRUE(off.test_q_offset().isZero(0.0));
  EXPECT_TRUE(off.test_qd_offset().isZero(0.0));
}

// the joint-limit check tests the largest trajectory the declared variation allows: amplitudes
// that fit the limits exactly pass with the variation off and fail with it on
TEST(VariationTest, JointLimitCheckCoversTheWorstCase) {
  const json nominal = ResolveRobotEntry("arm3", "", "robots[0]", test::AssetsDir());
  const sim::ArmModel arm = RobotModel(nominal);
  Eigen::VectorXd q0(arm.nq), a(arm.nq);
  for (int i = 0; i < arm.nq; ++i) {
    q0[i] = nominal["q0"][i].get<double>();
    a[i] = nominal["amplitude"][i].get<double>();
  }
  // joint 0's amplitude scaled until its path ends 0.005 rad inside its nearer limit
  const Trajectory t = Trajectory::JointSines(q0, a, 4.0, 0.001);
  const double up = t.q_table().row(0).maxCoeff() - q0[0];
  const double down = q0[0] - t.q_table().row(0).minCoeff();
  const double scale = std::min((arm.joints[0].upper - 0.005 - q0[0]) / up,
                                (q0[0] - arm.joints[0].lower - 0.005) / down);
  json robot = {{"name", "arm3"}, {"amplitude", nominal["amplitude"]}};
  robot["amplitude"][0] = a[0] * scale;
  const json off = {{"iterations", 1}, {"pd_iterations", 1}, {"variation", "off"}};
  EXPECT_NO_THROW(CheckTrajectory(MakeCell(robot, "pd", kStatic, 1, off).config, "s.json"));
  const json on = {{"iterations", 1}, {"pd_iterations", 1}};
  try {
    CheckTrajectory(MakeCell(robot, "pd", kStatic, 1, on).config, "s.json");
    ADD_FAILURE() << "expected a ConfigError";
  } catch (const ConfigError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("s.json: robot.amplitude"), std::string::npos) << what;
    EXPECT_NE(what.find("episode.variation"), std::string::npos) << what;
  }
}

}  // namespace
}  // namespace adb::harness
