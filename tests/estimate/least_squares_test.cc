// Square-root information least squares and RLS (estimate/least_squares.h), the regressor from
// reference models (reference_regressor.h) and the identifiability classification
// (identifiability.h), against closed forms.

#include "estimate/least_squares.h"

#include <gtest/gtest.h>

#include <Eigen/QR>
#include <cmath>
#include <random>

#include "estimate/identifiability.h"
#include "estimate/reference_regressor.h"
#include "learn/alloc_counter.h"  // tests/learn

namespace adb::estimate {
namespace {

Eigen::MatrixXd Random(int rows, int cols, std::mt19937* gen) {
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::MatrixXd m(rows, cols);
  for (int i = 0; i < rows; ++i)
    for (int j = 0; j < cols; ++j) m(i, j) = n(*gen);
  return m;
}

// with forgetting 1 and no prior, the estimate is the least-squares solution of all rows
TEST(LeastSquaresTest, BatchEqualsTheLeastSquaresSolution) {
  std::mt19937 gen(1);
  const int p = 5, steps = 200, rows = 3;
  Eigen::MatrixXd A(steps * rows, p);
  Eigen::VectorXd b(steps * rows);
  // parameters of different sizes: the scales precondition, the answer must not change
  Eigen::VectorXd scale(p);
  scale << 1.0, 0.01, 100.0, 1.0, 1e-3;
  SqrtInformationLeastSquares ls(p, {}, Eigen::VectorXd::Zero(p), scale);
  for (int s = 0; s < steps; ++s) {
    const Eigen::MatrixXd Y = Random(rows, p, &gen);
    const Eigen::VectorXd r = Random(rows, 1, &gen);
    A.middleRows(s * rows, rows) = Y;
    b.segment(s * rows, rows) = r;
    ls.Update(Y, r);
  }
  Eigen::VectorXd theta(p);
  ls.Estimate(theta);
  const Eigen::VectorXd expected = A.colPivHouseholderQr().solve(b);
  EXPECT_LT((theta - expected).cwiseAbs().maxCoeff(), 1e-10) << theta.transpose() << "\n"
                                                             << expected.transpose();
}

// a constant regressor and a step in the target from a to b: the estimate is
// b + (a - b) lambda^k after k updates, so it covers 1 - 1/e of the step in -1 / ln(lambda),
// about 1 / (1 - lambda), updates
TEST(LeastSquaresTest, RlsTracksAStepWithTimeConstantOneOverOneMinusLambda) {
  for (const double lambda : {0.99, 0.995, 0.999}) {
    LeastSquaresOptions options;
    options.forgetting = lambda;
    SqrtInformationLeastSquares ls(1, options, Eigen::VectorXd::Zero(1), Eigen::VectorXd::Ones(1));
    const Eigen::MatrixXd Y = Eigen::MatrixXd::Ones(1, 1);
    const double a = 2.0, b = 5.0;
    const long history = static_cast<long>(40.0 / (1.0 - lambda));
    for (long k = 0; k < history; ++k) ls.Update(Y, Eigen::VectorXd::Constant(1, a));
    Eigen::VectorXd theta(1);
    long crossed = -1;
    for (long k = 1; k <= static_cast<long>(5.0 / (1.0 - lambda)); ++k) {
      ls.Update(Y, Eigen::VectorXd::Constant(1, b));
      ls.Estimate(theta);
      EXPECT_NEAR(theta[0], b + (a - b) * std::pow(lambda, k), 1e-9) << "k = " << k;
      if (crossed < 0 && theta[0] >= b - (b - a) / std::exp(1.0)) crossed = k;
    }
    const double tau = 1.0 / (1.0 - lambda);
    EXPECT_NEAR(static_cast<double>(crossed), tau, 0.01 * tau + 1.0) << "lambda " << lambda;
  }
}

// a direction the data never excite stays at the prior under forgetting (the prior is topped
// up), and the excited one converges
TEST(LeastSquaresTest, TheRidgeHoldsUnexcitedDirectionsAtThePrior) {
  LeastSquaresOptions options;
  options.forgetting = 0.95;
  options.ridge = 1e-4;
  Eigen::Vector2d mean(0.5, -3.0), scale(1.0, 1.0);
  SqrtInformationLeastSquares ls(2, options, mean, scale);
  Eigen::MatrixXd Y(1, 2);
  Y << 1.0, 0.0;
  for (int k = 0; k < 20000; ++k) ls.Update(Y, Eigen::VectorXd::Constant(1, 4.0));
  Eigen::VectorXd theta(2);
  ls.Estimate(theta);
  // the excited one: the data's information 1 / (1 - lambda) = 20 against the prior's 1e-4
  const double data = 1.0 / (1.0 - options.forgetting);
  EXPECT_NEAR(theta[0], (data * 4.0 + options.ridge * mean[0]) / (data + options.ridge), 1e-9);
  EXPECT_NEAR(theta[1], -3.0, 1e-12);
  EXPECT_TRUE(ls.factor().allFinite());
  // without a prior the unexcited direction has no information and reads as the prior mean
  SqrtInformationLeastSquares bare(2, {}, mean, scale);
  bare.Update(Y, Eigen::VectorXd::Constant(1, 4.0));
  bare.Estimate(theta);
  EXPECT_NEAR(theta[0], 4.0, 1e-12);
  EXPECT_EQ(theta[1], -3.0);
}

TEST(LeastSquaresTest, RejectsBadOptions) {
  const Eigen::VectorXd z = Eigen::VectorXd::Zero(2), one = Eigen::VectorXd::Ones(2);
  for (const double lambda : {0.0, -0.5, 1.5, std::nan("")}) {
    LeastSquaresOptions o;
    o.forgetting = lambda;
    EXPECT_THROW(SqrtInformationLeastSquares(2, o, z, one), std::invalid_argument) << lambda;
  }
  LeastSquaresOptions o;
  o.ridge = -1.0;
  EXPECT_THROW(SqrtInformationLeastSquares(2, o, z, one), std::invalid_argument);
  EXPECT_THROW(SqrtInformationLeastSquares(2, {}, z, Eigen::Vector2d(1.0, 0.0)),
               std::invalid_argument);
  EXPECT_THROW(
      SqrtInformationLeastSquares(11, {}, Eigen::VectorXd::Zero(11), Eigen::VectorXd::Ones(11)),
      std::invalid_argument);
}

// eq. 13: from G = Y [1; P] the regressor comes back exactly, for any m >= p + 1 references
TEST(ReferenceRegressorTest, LabeledReferencesRecoverTheRegressor) {
  std::mt19937 gen(7);
  for (const int extra : {0, 3}) {
    const int n = 3, p = 4, m = p + 1 + extra;
    const Eigen::MatrixXd Y = Random(n, p + 1, &gen);
    // parameters in different units: one row a thousand times smaller
    Eigen::MatrixXd P = Random(p, m, &gen);
    P.row(2) *= 1e-3;
    Eigen::MatrixXd Pt(p + 1, m);
    Pt.row(0).setOnes();
    Pt.bottomRows(p) = P;
    const Eigen::MatrixXd G = Y * Pt;
    const ReferenceRegressor ref = ReferenceRegressor::Labeled(P);
    Eigen::MatrixXd Yhat(n, p + 1);
    ref.Apply(G, Yhat);
    EXPECT_LT((Yhat - Y).cwiseAbs().maxCoeff(), 1e-10) << "m = " << m;
  }
}

// references that do not span the parameters are reported, not solved
TEST(ReferenceRegressorTest, RankDeficientReferencesAreReported) {
  // four references for three parameters, but the third parameter is twice the first in each:
  // rank 3 of the 4 needed
  Eigen::MatrixXd P(3, 4);
  P << 1.0, 2.0, 3.0, 5.0,  //
      0.1, 0.4, 0.2, 0.3,   //
      2.0, 4.0, 6.0, 10.0;
  try {
    ReferenceRegressor::Labeled(P);
    ADD_FAILURE() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("rank 3"), std::string::npos) << e.what();
  }
  // fewer references than parameters + 1
  EXPECT_THROW(ReferenceRegressor::Labeled(Eigen::MatrixXd::Random(3, 3)), std::invalid_argument);
  // the same load twice counts once
  Eigen::MatrixXd Q(1, 2);
  Q << 1.5, 1.5;
  EXPECT_THROW(ReferenceRegressor::Labeled(Q), std::invalid_argument);
}

// eq. 18: without labels, Y A^-1 and the transformed load A pi give the same torques as the
// true regressor and load, for any load
TEST(ReferenceRegressorTest, UnlabeledReferencesGiveTheRightTorques) {
  std::mt19937 gen(3);
  const int n = 3, l = 3, m = l + 1;
  const Eigen::MatrixXd Y = Random(n, l + 1, &gen);
  Eigen::MatrixXd Pt(l + 1, m);
  Pt.row(0).setOnes();
  Pt.bottomRows(l) = Random(l, m, &gen);
  const ReferenceRegressor ref = ReferenceRegressor::Unlabeled(m);
  EXPECT_EQ(ref.num_params(), l);
  Eigen::MatrixXd YA(n, l + 1);
  ref.Apply(Y * Pt, YA);
  // a novel load: least squares on the transformed regressor over many states recovers A pi,
  // and Y A^-1 [1; A pi] is the true torque
  const Eigen::VectorXd pi = Random(l, 1, &gen);
  Eigen::VectorXd pit(l + 1);
  pit << 1.0, pi;
  SqrtInformationLeastSquares ls(l, {}, Eigen::VectorXd::Zero(l), Eigen::VectorXd::Ones(l));
  for (int s = 0; s < 50; ++s) {
    const Eigen::MatrixXd Ys = Random(n, l + 1, &gen);
    Eigen::MatrixXd YsA(n, l + 1);
    ref.Apply(Ys * Pt, YsA);
    ls.Update(YsA.rightCols(l), Ys * pit - YsA.col(0));
  }
  Eigen::VectorXd a(l);
  ls.Estimate(a);
  Eigen::VectorXd at(l + 1);
  at << 1.0, a;
  for (int s = 0; s < 5; ++s) {
    const Eigen::MatrixXd Ys = Random(n, l + 1, &gen);
    Eigen::MatrixXd YsA(n, l + 1);
    ref.Apply(Ys * Pt, YsA);
    EXPECT_LT((YsA * at - Ys * pit).cwiseAbs().maxCoeff(), 1e-9);
  }
}

// a zero column is unidentifiable, two proportional columns are a linear combination, the rest
// identifiable; the column scales do not matter
TEST(IdentifiabilityTest, ClassifiesZeroDependentAndIndependentColumns) {
  std::mt19937 gen(5);
  IdentifiabilityAccumulator acc(5);
  for (int s = 0; s < 100; ++s) {
    Eigen::MatrixXd Y = Random(3, 5, &gen);
    Y.col(1).setZero();
    Y.col(3) = 1e-3 * Y.col(2);
    Y.col(4) *= 1e4;
    acc.Add(Y);
  }
  const IdentifiabilityReport r = acc.Classify();
  EXPECT_EQ(r.classes[0], Identifiability::kIdentifiable);
  EXPECT_EQ(r.classes[1], Identifiability::kUnidentifiable);
  EXPECT_EQ(r.classes[2], Identifiability::kLinearCombination);
  EXPECT_EQ(r.classes[3], Identifiability::kLinearCombination);
  EXPECT_EQ(r.classes[4], Identifiability::kIdentifiable);
  EXPECT_EQ(r.rank, 3);
  EXPECT_EQ(r.identifiable(), (std::vector<int>{0, 4}));
}

TEST(LeastSquaresTest, UpdatesAndRegressorsDoNotAllocate) {
  if (!test::AllocationsAreCounted()) GTEST_SKIP() << "allocations are not counted here";
  LeastSquaresOptions options;
  options.forgetting = 0.99;
  options.ridge = 1e-3;
  SqrtInformationLeastSquares ls(10, options, Eigen::VectorXd::Zero(10), Eigen::VectorXd::Ones(10));
  Eigen::MatrixXd P = Eigen::MatrixXd::Random(5, 8);
  const ReferenceRegressor ref = ReferenceRegressor::Labeled(P);
  ModelOutputs G = ModelOutputs::Random(7, 8);
  RegressorEstimate Y(7, 6);
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxUpdateRows, kMaxLinearParams> rows =
      Eigen::MatrixXd::Random(7, 10);
  ParamVector r = ParamVector::Random(7), theta(10);
  test::StartCountingAllocations();
  for (int k = 0; k < 100; ++k) {
    ref.Apply(G, Y);
    ls.Update(rows, r.head(7));
    ls.Estimate(theta);
  }
  EXPECT_EQ(test::StopCountingAllocations(), 0);
}

}  // namespace
}  // namespace adb::estimate
