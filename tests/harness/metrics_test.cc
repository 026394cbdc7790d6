// Tests for harness/metrics.cc.

#include "harness/metrics.h"

#include <gtest/gtest.h>

namespace adb::harness {
namespace {

TEST(MetricsTest, IterationRecordMatchesHandComputedValues) {
  IterationAccumulator acc(2);
  acc.AddStep(Eigen::Vector2d(0.1, -0.2), Eigen::Vector2d(3, 0), Eigen::Vector2d(1, -1), 0.01);
  acc.AddStep(Eigen::Vector2d(0.3, 0.0), Eigen::Vector2d(-1, 0), Eigen::Vector2d(1, 1), 0.03);
  // held out: truth (1, 2), (3, 2), (5, 2); predictions off by 1 on joint 0, exact on joint 1
  acc.AddHeldOut(Eigen::Vector2d(2, 2), Eigen::Vector2d(1, 2));
  acc.AddHeldOut(Eigen::Vector2d(4, 2), Eigen::Vector2d(3, 2));
  acc.AddHeldOut(Eigen::Vector2d(6, 2), Eigen::Vector2d(5, 2));
  const nlohmann::json r = acc.Finish(4);
  EXPECT_EQ(r["iteration"], 4);
  EXPECT_DOUBLE_EQ(r["tracking_error"][0].get<double>(), (0.01 + 0.09) / 2);
  EXPECT_DOUBLE_EQ(r["tracking_error"][1].get<double>(), 0.04 / 2);
  EXPECT_DOUBLE_EQ(r["feedback_ratio"][0].get<double>(), 2.0 / 6.0);
  EXPECT_DOUBLE_EQ(r["feedback_ratio"][1].get<double>(), 1.0);
  // nmse: mse 1 over variance 8/3
  EXPECT_NEAR(r["nmse"][0].get<double>(), 3.0 / 8.0, 1e-12);
  EXPECT_TRUE(r["nmse"][1].is_null()) << "a constant target has no variance";
  EXPECT_DOUBLE_EQ(r["task_space_error"].get<double>(), 0.02);
}

TEST(MetricsTest, NoPredictionsMeansNoNmse) {
  IterationAccumulator acc(1);
  acc.AddStep(Eigen::VectorXd::Ones(1), Eigen::VectorXd::Zero(1), Eigen::VectorXd::Ones(1), -1);
  const nlohmann::json r = acc.Finish(0);
  EXPECT_TRUE(r["nmse"].is_null());
  EXPECT_TRUE(r["task_space_error"].is_null());
  EXPECT_DOUBLE_EQ(r["feedback_ratio"][0].get<double>(), 1.0);
}

TEST(MetricsTest, AdaptationTimeFindsWhenTheErrorSettles) {
  // error 1.0 for 0.5 s, then 0.01 for 1.5 s, sampled every 10 ms
  std::vector<double> e(200, 0.01);
  for (int k = 0; k < 50; ++k) e[k] = 1.0;
  const AdaptationResult a = AdaptationTime(e, 0.01, 0.1, 1.2, 0.001);
  EXPECT_FALSE(a.censored);
  EXPECT_NEAR(a.time, 0.5, 1e-12);
  EXPECT_DOUBLE_EQ(a.e_inf, 0.01);
}

TEST(MetricsTest, AdaptationTimeIsCensoredWhenTheErrorNeverSettles) {
  // the error keeps spiking up to the end of the segment
  std::vector<double> e(200, 0.01);
  for (int k = 9; k < 200; k += 10) e[k] = 1.0;
  const AdaptationResult a = AdaptationTime(e, 0.01, 0.1, 1.2, 0.001);
  EXPECT_TRUE(a.censored);
  EXPECT_DOUBLE_EQ(a.time, 2.0) << "a censored time is the segment length";
  EXPECT_TRUE(AdaptationTime(std::vector<double>(10, 0.1), 0.01, 0.1, 1.2, 0.0).censored)
      << "shorter than four windows";
}

TEST(MetricsTest, WindowedRmsIsCausal) {
  const std::vector<double> r = WindowedRms({4, 4, 0, 0}, 2);
  EXPECT_DOUBLE_EQ(r[0], 2.0);
  EXPECT_DOUBLE_EQ(r[1], 2.0);
  EXPECT_DOUBLE_EQ(r[2], std::sqrt(2.0));
  EXPECT_DOUBLE_EQ(r[3], 0.0);
}

TEST(MetricsTest, SummaryTakesTheLastIterationAndUncensoredSwitches) {
  const nlohmann::json it = nlohmann::json::array({{{"nmse", {0.5, 0.7}},
                                                    {"feedback_ratio", {1, 1}},
                                                    {"tracking_error", {1, 3}},
                                                    {"task_space_error", nullptr}},
                                                   {{"nmse", {0.1, 0.3}},
                                                    {"feedback_ratio", {0.2, nullptr}},
                                                    {"tracking_error", {2, 4}},
                                                    {"task_space_error", nullptr}}});
  const nlohmann::json seg =
      nlohmann::json::array({{{"adaptation_time", nullptr}},
                             {{"adaptation_time", 0.4}, {"censored", false}},
                             {{"adaptation_time", 0.8}, {"censored", false}},
                             {{"adaptation_time", 5.0}, {"censored", true}}});
  const nlohmann::json s = SummaryScalars(it, seg);
  EXPECT_DOUBLE_EQ(s["nmse"].get<double>(), 0.2);
  EXPECT_DOUBLE_EQ(s["feedback_ratio"].get<double>(), 0.2);
  EXPECT_DOUBLE_EQ(s["tracking_error"].get<double>(), 3.0);
  EXPECT_TRUE(s["task_space_error"].is_null());
  EXPECT_DOUBLE_EQ(s["adaptation_time"].get<double>(), 0.6);
  EXPECT_EQ(s["adaptation_censored"], 1);
}

}  // namespace
}  // namespace adb::harness
