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

TEST(MetricsTest, SettlingTimeFindsWhenTheErrorSettles) {
  // error 1.0 for 0.5 s, then 0.01 for 1.5 s, sampled every 10 ms
  std::vector<double> e(200, 0.01);
  for (int k = 0; k < 50; ++k) e[k] = 1.0;
  const SettlingResult a = ErrorSettlingTime(e, 0.01, 0.1, 1.2, 0.001);
  EXPECT_FALSE(a.censored);
  EXPECT_NEAR(a.time, 0.5, 1e-12);
  EXPECT_DOUBLE_EQ(a.e_inf, 0.01);
}

TEST(MetricsTest, SettlingTimeIsCensoredWhenTheErrorNeverSettles) {
  // the error keeps spiking up to the end of the segment
  std::vector<double> e(200, 0.01);
  for (int k = 9; k < 200; k += 10) e[k] = 1.0;
  const SettlingResult a = ErrorSettlingTime(e, 0.01, 0.1, 1.2, 0.001);
  EXPECT_TRUE(a.censored);
  EXPECT_DOUBLE_EQ(a.time, 2.0) << "a censored time is the segment length";
  EXPECT_TRUE(ErrorSettlingTime(std::vector<double>(10, 0.1), 0.01, 0.1, 1.2, 0.0).censored)
      << "shorter than four windows";
}

TEST(MetricsTest, SettlingTimeIsZeroForAWorseButFlatLevel) {
  // the blind spot the adaptation time closes: a flat error 40x the level before the switch
  // settles at once to its own level
  const std::vector<double> e(200, 0.08);
  const SettlingResult st = ErrorSettlingTime(e, 0.01, 0.1, 1.2, 0.001);
  EXPECT_FALSE(st.censored);
  EXPECT_DOUBLE_EQ(st.time, 0.0);
  const AdaptationResult a = AdaptationTime(e, 0.01, 0.002, 1.2, 0.001);
  EXPECT_TRUE(a.censored);
  EXPECT_DOUBLE_EQ(a.time, 2.0);
}

TEST(MetricsTest, SettledLevelIsTheLastQuarterMedianOfALongEnoughSeries) {
  std::vector<double> e(400, 1.0);
  for (int k = 300; k < 400; ++k) e[k] = 0.01 * (k % 3 + 1);  // 0.01, 0.02, 0.03
  const auto level = SettledLevel(e, 0.01, 1.0);
  ASSERT_TRUE(level.has_value());
  EXPECT_DOUBLE_EQ(*level, 0.02);
  EXPECT_FALSE(SettledLevel(std::vector<double>(399, 0.01), 0.01, 1.0).has_value())
      << "shorter than four windows";
  EXPECT_FALSE(SettledLevel({}, 0.01, 1.0).has_value());
}

TEST(MetricsTest, AdaptationTimeIsTheReturnIntoTheBandOfTheLevelBefore) {
  // before the switch the method tracked at 0.01 rad; after it the error is 0.5 rad for 0.7 s,
  // then back at 0.011 (inside 1.2 * 0.01 + 0.001 = 0.013)
  std::vector<double> e(300, 0.011);
  for (int k = 0; k < 70; ++k) e[k] = 0.5;
  const AdaptationResult a = AdaptationTime(e, 0.01, 0.01, 1.2, 0.001);
  EXPECT_FALSE(a.censored);
  EXPECT_NEAR(a.time, 0.7, 1e-12);
  EXPECT_GT(a.time, 0.0);
  EXPECT_NEAR(a.threshold, 0.013, 1e-15);
  // an excursion after the return restarts the clock: the error must stay in the band
  e[150] = 0.02;
  EXPECT_NEAR(AdaptationTime(e, 0.01, 0.01, 1.2, 0.001).time, 1.51, 1e-12);
}

TEST(MetricsTest, AdaptationTimeIsCensoredWithTheObservedLengthWhenTheErrorNeverReturns) {
  // settles, but at 3x the level before the switch: censored at T = 3 s, never 0
  std::vector<double> e(300, 0.03);
  for (int k = 0; k < 50; ++k) e[k] = 0.5;
  const AdaptationResult a = AdaptationTime(e, 0.01, 0.01, 1.2, 0.001);
  EXPECT_TRUE(a.censored);
  EXPECT_DOUBLE_EQ(a.time, 3.0);
  // returns into the band only at the very end: not censored, the time of the return
  e.back() = 0.005;
  const AdaptationResult b = AdaptationTime(e, 0.01, 0.01, 1.2, 0.001);
  EXPECT_FALSE(b.censored);
  EXPECT_NEAR(b.time, 2.99, 1e-12);
}

TEST(MetricsTest, AdaptationTimeIsZeroWhenTheErrorNeverLeavesTheBand) {
  // an oracle-like method: the switch barely shows, within the absolute floor
  std::vector<double> e(300, 1e-4);
  for (int k = 0; k < 20; ++k) e[k] = 9e-4;  // < 1.2e-4 + 1e-3
  const AdaptationResult a = AdaptationTime(e, 0.01, 1e-4, 1.2, 0.001);
  EXPECT_FALSE(a.censored);
  EXPECT_DOUBLE_EQ(a.time, 0.0);
  // without the floor the same transient takes 0.2 s
  EXPECT_NEAR(AdaptationTime(e, 0.01, 1e-4, 1.2, 0.0).time, 0.2, 1e-12);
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
  const nlohmann::json seg = nlohmann::json::array(
      {{{"adaptation_time", nullptr}, {"settling_time", nullptr}, {"switch_error_ratio", nullptr}},
       {{"adaptation_time", 0.4},
        {"censored", false},
        {"settling_time", 0.3},
        {"settling_censored", false},
        {"switch_error_ratio", 2.0}},
       {{"adaptation_time", 0.8},
        {"censored", false},
        {"settling_time", 0.1},
        {"settling_censored", false},
        {"switch_error_ratio", 0.5}},
       {{"adaptation_time", 5.0},
        {"censored", true},
        {"settling_time", 5.0},
        {"settling_censored", true},
        {"switch_error_ratio", 8.0}},
       {{"adaptation_time", 4.0},
        {"censored", true},
        {"settling_time", 0.0},
        {"settling_censored", false},
        {"switch_error_ratio", nullptr}}});
  const nlohmann::json s = SummaryScalars(it, seg);
  EXPECT_DOUBLE_EQ(s["nmse"].get<double>(), 0.2);
  EXPECT_DOUBLE_EQ(s["feedback_ratio"].get<double>(), 0.2);
  EXPECT_DOUBLE_EQ(s["tracking_error"].get<double>(), 3.0);
  EXPECT_TRUE(s["task_space_error"].is_null());
  EXPECT_DOUBLE_EQ(s["adaptation_time"].get<double>(), 0.6);
  EXPECT_DOUBLE_EQ(s["adaptation_recovered"].get<double>(), 0.5);
  EXPECT_EQ(s["adaptation_censored"], 2);
  EXPECT_DOUBLE_EQ(s["adaptation_censored_at"].get<double>(), 4.0);
  EXPECT_NEAR(s["settling_time"].get<double>(), (0.3 + 0.1 + 0.0) / 3, 1e-15);
  EXPECT_EQ(s["settling_censored"], 1);
  EXPECT_NEAR(s["switch_error_ratio"].get<double>(), 2.0, 1e-12) << "geometric mean of 2, 1/2, 8";
}

TEST(MetricsTest, SummaryOfOnlyCensoredSwitchesHasNoMeanTimeButSaysSo) {
  const nlohmann::json seg = nlohmann::json::array(
      {{{"adaptation_time", nullptr}},
       {{"adaptation_time", 48.0}, {"censored", true}, {"switch_error_ratio", 40.0}}});
  const nlohmann::json s = SummaryScalars(nlohmann::json::array(), seg);
  EXPECT_TRUE(s["adaptation_time"].is_null()) << "a censored time is never averaged as a time";
  EXPECT_DOUBLE_EQ(s["adaptation_recovered"].get<double>(), 0.0);
  EXPECT_EQ(s["adaptation_censored"], 1);
  EXPECT_DOUBLE_EQ(s["adaptation_censored_at"].get<double>(), 48.0);
  EXPECT_DOUBLE_EQ(s["switch_error_ratio"].get<double>(), 40.0);
  const nlohmann::json none = SummaryScalars(nlohmann::json::array(), nlohmann::json::array());
  EXPECT_TRUE(none["adaptation_recovered"].is_null()) << "no switch: nothing recovered or not";
  EXPECT_TRUE(none["adaptation_censored_at"].is_null());
}

}  // namespace
}  // namespace adb::harness
