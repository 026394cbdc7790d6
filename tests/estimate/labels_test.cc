// Tests for estimate/labels.cc.

#include "estimate/labels.h"

#include <gtest/gtest.h>

namespace adb::estimate {
namespace {

TEST(LabelsTest, ConfusionAndAccuracy) {
  const std::vector<int> truth = {0, 0, 1, 1, 2, 2, 2, 1};
  const std::vector<int> est = {0, 1, 1, 1, 2, 0, -1, 1};
  const Eigen::MatrixXi c = ConfusionMatrix(truth, est, 3, 3);
  Eigen::Matrix3i expected;
  expected << 1, 1, 0, 0, 3, 0, 1, 0, 1;
  EXPECT_EQ(c, expected);
  EXPECT_DOUBLE_EQ(Accuracy(c), 5.0 / 7.0) << "the -1 estimate is not counted";
  EXPECT_THROW(ConfusionMatrix(truth, {0}, 3, 3), std::exception);
}

TEST(LabelsTest, BestMatchingUndoesAPermutation) {
  // estimates are the truth relabelled 0->2, 1->0, 2->1, with two errors
  const std::vector<int> truth = {0, 0, 0, 1, 1, 1, 2, 2, 2, 2};
  const std::vector<int> est = {2, 2, 0, 0, 0, 0, 1, 1, 1, 2};
  const Eigen::MatrixXi c = ConfusionMatrix(truth, est, 3, 3);
  const std::vector<int> match = BestMatching(c);
  EXPECT_EQ(match, (std::vector<int>{1, 2, 0}));
  const std::vector<int> mapped = Relabel(est, match);
  EXPECT_DOUBLE_EQ(Accuracy(ConfusionMatrix(truth, mapped, 3, 3)), 0.8);
}

TEST(LabelsTest, BestMatchingOfUnequalLabelCounts) {
  // four clusters for two contexts: one cluster stays unmatched
  const std::vector<int> truth = {0, 0, 0, 1, 1, 1};
  const std::vector<int> est = {3, 3, 2, 1, 1, 0};
  const std::vector<int> match = BestMatching(ConfusionMatrix(truth, est, 2, 4));
  EXPECT_EQ(match[3], 0);
  EXPECT_EQ(match[1], 1);
  EXPECT_EQ(std::count(match.begin(), match.end(), -1), 2);
  EXPECT_THROW(BestMatching(Eigen::MatrixXi::Zero(10, 10)), std::exception);
}

}  // namespace
}  // namespace adb::estimate
