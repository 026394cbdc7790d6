// The parametric inverse-dynamics model's data side (estimate/pidm.h): alignment of conditions
// by nearest neighbours and the eigen-models by SVD, on synthetic data with known answers.

#include "estimate/pidm.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <numeric>
#include <random>
#include <stdexcept>
#include <string>

namespace adb::estimate {
namespace {

constexpr int kIn = 4, kOut = 2;

// condition m's outputs at x: a smooth function of its own
Eigen::Vector2d Output(int m, const Eigen::VectorXd& x) {
  return {std::sin(x[0] + m) + x[1] * (m + 1), x[2] * x[3] - 0.5 * m};
}

// every condition holds the shared inputs (in its own order) and extra inputs of its own far
// from everything else
std::vector<ConditionData> SharedConditions(const Eigen::MatrixXd& shared, int conditions,
                                            int extra, std::mt19937* gen) {
  std::normal_distribution<double> N(0.0, 1.0);
  std::vector<ConditionData> out;
  for (int m = 0; m < conditions; ++m) {
    Eigen::MatrixXd x(kIn, shared.cols() + extra);
    x.leftCols(shared.cols()) = shared;
    for (int e = 0; e < extra; ++e) {
      for (int i = 0; i < kIn; ++i) x(i, shared.cols() + e) = N(*gen);
      x(0, shared.cols() + e) += 20.0 + 10.0 * m;  // far from the shared set and each other
    }
    std::vector<int> order(static_cast<std::size_t>(x.cols()));
    std::iota(order.begin(), order.end(), 0);
    std::shuffle(order.begin(), order.end(), *gen);
    ConditionData c;
    c.inputs.resize(kIn, x.cols());
    c.outputs.resize(kOut, x.cols());
    for (Eigen::Index t = 0; t < x.cols(); ++t) {
      c.inputs.col(t) = x.col(order[static_cast<std::size_t>(t)]);
      c.outputs.col(t) = Output(m, c.inputs.col(t));
    }
    out.push_back(std::move(c));
  }
  return out;
}

TEST(PidmAlignmentTest, RecoversTheSharedInputsExactly) {
  std::mt19937 gen(3);
  std::normal_distribution<double> N(0.0, 1.0);
  Eigen::MatrixXd shared(kIn, 60);
  for (Eigen::Index t = 0; t < shared.cols(); ++t) {
    for (int i = 0; i < kIn; ++i) shared(i, t) = N(gen);
  }
  const int M = 5;
  const std::vector<ConditionData> data = SharedConditions(shared, M, 25, &gen);
  AlignmentOptions options;
  options.max_distance = 1e-9;
  options.reference = 2;
  const AlignedData a = AlignConditions(data, options);
  EXPECT_EQ(a.candidates, 85);
  ASSERT_EQ(a.contents.cols(), shared.cols());
  ASSERT_EQ(a.torques.rows(), M);
  ASSERT_EQ(a.torques.cols(), kOut * shared.cols());
  for (Eigen::Index c = 0; c < a.contents.cols(); ++c) {
    // the content is one of the shared inputs, and each condition's torques are its own there
    Eigen::Index best = 0;
    (shared.colwise() - a.contents.col(c)).colwise().squaredNorm().minCoeff(&best);
    EXPECT_EQ((shared.col(best) - a.contents.col(c)).norm(), 0.0) << "content " << c;
    EXPECT_EQ(a.distance[c], 0.0);
    for (int m = 0; m < M; ++m) {
      const Eigen::Vector2d want = Output(m, a.contents.col(c));
      EXPECT_EQ(a.torques(m, c * kOut), want[0]);
      EXPECT_EQ(a.torques(m, c * kOut + 1), want[1]);
      EXPECT_EQ(data[static_cast<std::size_t>(m)].inputs.col(a.neighbours(m, c)),
                a.contents.col(c));
    }
  }
  // no shared input is lost: the contents are distinct
  for (Eigen::Index c = 1; c < a.contents.cols(); ++c) {
    EXPECT_GT((a.contents.leftCols(c).colwise() - a.contents.col(c)).colwise().norm().minCoeff(),
              0.0);
  }
  // without a distance limit every candidate is a content, the extras aligned to far ones
  const AlignedData all = AlignConditions(data, {});
  EXPECT_EQ(all.contents.cols(), 85);
  EXPECT_GT(all.distance.maxCoeff(), 1.0);  // in pooled standard deviations
}

TEST(PidmAlignmentTest, BadDataIsAnError) {
  std::mt19937 gen(4);
  Eigen::MatrixXd shared = Eigen::MatrixXd::Random(kIn, 10);
  std::vector<ConditionData> data = SharedConditions(shared, 3, 0, &gen);
  auto expect = [](const std::vector<ConditionData>& d, const AlignmentOptions& o,
                   const std::string& text) {
    try {
      AlignConditions(d, o);
      ADD_FAILURE() << "no error, expected " << text;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(text), std::string::npos) << e.what();
    }
  };
  expect({}, {}, "no conditions");
  std::vector<ConditionData> empty = data;
  empty[1].inputs.resize(kIn, 0);
  empty[1].outputs.resize(kOut, 0);
  expect(empty, {}, "condition 1 has no samples");
  std::vector<ConditionData> nan = data;
  nan[2].outputs(1, 3) = std::nan("");
  expect(nan, {}, "condition 2 has a value that is not finite");
  std::vector<ConditionData> sizes = data;
  sizes[1].inputs.conservativeResize(kIn - 1, Eigen::NoChange);
  expect(sizes, {}, "condition 1: its inputs are 3 x 10");
  AlignmentOptions bad_ref;
  bad_ref.reference = 3;
  expect(data, bad_ref, "reference condition 3 of 3");
  // shifted conditions share nothing within a tiny distance
  std::vector<ConditionData> apart = data;
  apart[1].inputs.array() += 1.0;
  AlignmentOptions tight;
  tight.max_distance = 1e-6;
  tight.scale = Eigen::VectorXd::Ones(kIn);
  expect(apart, tight, "no input is within max_distance");
}

// torques made of exactly J known models mixed per condition: the SVD finds J and reconstructs
TEST(PidmEigenModelsTest, FindsTheNumberOfMixedModelsAndReconstructs) {
  std::mt19937 gen(5);
  std::normal_distribution<double> N(0.0, 1.0);
  const int M = 8, J = 3, C = 40;
  Eigen::MatrixXd W0(M, J), F0(J, kOut * C);
  for (Eigen::Index i = 0; i < W0.size(); ++i) W0.data()[i] = N(gen);
  for (Eigen::Index i = 0; i < F0.size(); ++i) F0.data()[i] = N(gen);
  const Eigen::MatrixXd U = W0 * F0;
  EigenModelOptions all;
  all.explained = 1.0;
  const EigenModels e = ExtractEigenModels(U, all);
  ASSERT_EQ(e.dimensions(), J);
  EXPECT_NEAR(e.explained, 1.0, 1e-12);
  EXPECT_LT((e.weights * e.basis - U).cwiseAbs().maxCoeff(), 1e-8 * U.cwiseAbs().maxCoeff());
  // the eigen-models span the known ones: each known model is a combination of them
  const Eigen::MatrixXd coeffs =
      e.basis.transpose().colPivHouseholderQr().solve(F0.transpose());  // J x J
  EXPECT_LT((e.basis.transpose() * coeffs - F0.transpose()).cwiseAbs().maxCoeff(), 1e-8);
  // the weights are orthonormal columns (the left singular vectors)
  EXPECT_LT(
      (e.weights.transpose() * e.weights - Eigen::MatrixXd::Identity(J, J)).cwiseAbs().maxCoeff(),
      1e-12);
  // eigen-model j's targets, reshaped per content
  const Eigen::MatrixXd t1 = BasisTargets(e, 1, kOut);
  ASSERT_EQ(t1.rows(), kOut);
  ASSERT_EQ(t1.cols(), C);
  EXPECT_EQ(t1(1, 7), e.basis(1, 7 * kOut + 1));

  // a model that explains little is left out at a 90 % threshold; a given J is taken as is
  Eigen::MatrixXd weak = W0;
  weak.col(2) *= 1e-3;
  EigenModelOptions ninety;
  const EigenModels e90 = ExtractEigenModels(weak * F0, ninety);
  EXPECT_LE(e90.dimensions(), 2);
  EXPECT_GE(e90.explained, 0.9);
  EigenModelOptions given;
  given.dimensions = 3;
  EXPECT_EQ(ExtractEigenModels(weak * F0, given).dimensions(), 3);
}

TEST(PidmEigenModelsTest, BadOptionsAreErrors) {
  const Eigen::MatrixXd U = Eigen::MatrixXd::Random(4, 12);
  auto expect = [&](const Eigen::MatrixXd& u, const EigenModelOptions& o, const std::string& text) {
    try {
      ExtractEigenModels(u, o);
      ADD_FAILURE() << "no error, expected " << text;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(text), std::string::npos) << e.what();
    }
  };
  EigenModelOptions too_many;
  too_many.dimensions = 5;
  expect(U, too_many, "J = 5 with 4 conditions");
  EigenModelOptions fraction;
  fraction.explained = 1.5;
  expect(U, fraction, "explained fraction must be in (0, 1]");
  expect(Eigen::MatrixXd::Zero(4, 12), {}, "all zero");
  expect(Eigen::MatrixXd(0, 3), {}, "no data");
}

}  // namespace
}  // namespace adb::estimate
