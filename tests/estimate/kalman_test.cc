// The random-walk Kalman filter, its non-temporal estimate and the RTS smoother
// (estimate/kalman.h) against closed forms.

#include "estimate/kalman.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <random>

#include "learn/alloc_counter.h"  // tests/learn

namespace adb::estimate {
namespace {

GaussianBelief Belief(const Eigen::VectorXd& mean, const Eigen::MatrixXd& cov) {
  GaussianBelief b;
  b.mean = mean;
  b.cov = cov;
  return b;
}

// a random observation model of n values over d: B, a and the noise variances r (positive)
struct Observation {
  Eigen::MatrixXd B;
  Eigen::VectorXd a, r;
};
Observation RandomObservation(int n, int d, double r_min, double r_scale, std::mt19937* gen) {
  std::normal_distribution<double> N(0.0, 1.0);
  Observation o{Eigen::MatrixXd(n, d), Eigen::VectorXd(n), Eigen::VectorXd(n)};
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < d; ++j) o.B(i, j) = N(*gen);
  for (int i = 0; i < n; ++i) {
    o.a[i] = N(*gen);
    o.r[i] = r_min + r_scale * std::abs(N(*gen));
  }
  return o;
}

// a scalar random walk observed directly with constant noise: the covariance converges to
// the steady state of the Riccati recursion, P = (-q + sqrt(q^2 + 4 q r)) / 2
TEST(KalmanTest, ScalarRandomWalkReachesTheSteadyStateRiccatiSolution) {
  for (const auto& [q, r] : std::vector<std::pair<double, double>>{{1e-4, 1e-2}, {0.1, 2.0}}) {
    RandomWalkKalman kf(Belief(Eigen::VectorXd::Zero(1), Eigen::MatrixXd::Constant(1, 1, 10.0)),
                        Eigen::MatrixXd::Constant(1, 1, q));
    const Eigen::VectorXd y = Eigen::VectorXd::Constant(1, 0.3), a = Eigen::VectorXd::Zero(1),
                          rv = Eigen::VectorXd::Constant(1, r);
    const Eigen::MatrixXd B = Eigen::MatrixXd::Ones(1, 1);
    for (int k = 0; k < 5000; ++k) kf.Step(y, a, B, rv);
    const double expected = (-q + std::sqrt(q * q + 4.0 * q * r)) / 2.0;
    EXPECT_NEAR(kf.belief().cov(0, 0), expected, 1e-12 * std::max(1.0, expected))
        << "q " << q << " r " << r;
    EXPECT_NEAR(kf.belief().mean[0], 0.3, 1e-9);
  }
}

// with Q = 0 the filtered estimate is the MAP estimate of a constant context from the prior and
// all observations together
TEST(KalmanTest, WithoutTransitionNoiseTheFilterIsTheBatchMapEstimate) {
  std::mt19937 gen(2);
  std::normal_distribution<double> N(0.0, 1.0);
  const int d = 3, n = 4, T = 200;
  Eigen::VectorXd m0(d);
  m0 << 0.5, -1.0, 2.0;
  Eigen::MatrixXd P0 = Eigen::MatrixXd::Identity(d, d) * 4.0;
  P0(0, 1) = P0(1, 0) = 1.0;
  RandomWalkKalman kf(Belief(m0, P0), Eigen::MatrixXd::Zero(d, d));
  // information form of the batch problem
  Eigen::MatrixXd info = P0.inverse();
  Eigen::VectorXd rhs = info * m0;
  const Eigen::Vector3d c_true(1.0, 0.2, -0.7);
  for (int t = 0; t < T; ++t) {
    const auto [B, a, r] = RandomObservation(n, d, 0.1, 0.5, &gen);
    Eigen::VectorXd y = a + B * c_true;
    for (int i = 0; i < n; ++i) y[i] += std::sqrt(r[i]) * N(gen);
    kf.Step(y, a, B, r);
    info += B.transpose() * r.cwiseInverse().asDiagonal() * B;
    rhs += B.transpose() * r.cwiseInverse().asDiagonal() * (y - a);
  }
  const Eigen::VectorXd map = info.ldlt().solve(rhs);
  EXPECT_LT((kf.belief().mean - map).cwiseAbs().maxCoeff(), 1e-10);
  EXPECT_LT((kf.belief().cov - Eigen::MatrixXd(info.inverse())).cwiseAbs().maxCoeff(), 1e-12);
}

// the smoother's means and marginal covariances equal those of the joint Gaussian over
// c_0..c_{T-1} (prior, random-walk terms and observations), solved as one linear system
TEST(KalmanTest, RtsSmootherMatchesTheBatchGaussianSolve) {
  std::mt19937 gen(9);
  std::normal_distribution<double> N(0.0, 1.0);
  const int d = 2, n = 3, T = 6;
  Eigen::MatrixXd Q(d, d);
  Q << 0.05, 0.01, 0.01, 0.02;
  const Eigen::MatrixXd P0 = Eigen::MatrixXd::Identity(d, d) * 2.0;
  const Eigen::VectorXd m0 = Eigen::VectorXd::Constant(d, 0.4);
  RandomWalkKalman kf(Belief(m0, P0), Q);
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(d * T, d * T);
  Eigen::VectorXd g = Eigen::VectorXd::Zero(d * T);
  H.topLeftCorner(d, d) += P0.inverse();
  g.head(d) += P0.inverse() * m0;
  const Eigen::MatrixXd Qi = Q.inverse();
  std::vector<GaussianBelief> filtered;
  for (int t = 0; t < T; ++t) {
    const auto [B, a, r] = RandomObservation(n, d, 0.2, 1.0, &gen);
    Eigen::VectorXd y(n);
    for (int i = 0; i < n; ++i) y[i] = N(gen);
    kf.Step(y, a, B, r);
    filtered.push_back(kf.belief());
    H.block(d * t, d * t, d, d) += B.transpose() * r.cwiseInverse().asDiagonal() * B;
    g.segment(d * t, d) += B.transpose() * r.cwiseInverse().asDiagonal() * (y - a);
    if (t > 0) {
      H.block(d * (t - 1), d * (t - 1), d, d) += Qi;
      H.block(d * t, d * t, d, d) += Qi;
      H.block(d * (t - 1), d * t, d, d) -= Qi;
      H.block(d * t, d * (t - 1), d, d) -= Qi;
    }
  }
  const Eigen::MatrixXd cov = H.inverse();
  const Eigen::VectorXd mean = H.ldlt().solve(g);
  const std::vector<GaussianBelief> smoothed = SmoothRandomWalk(filtered, Q);
  ASSERT_EQ(smoothed.size(), static_cast<std::size_t>(T));
  for (int t = 0; t < T; ++t) {
    EXPECT_LT((smoothed[t].mean - mean.segment(d * t, d)).cwiseAbs().maxCoeff(), 1e-10) << t;
    EXPECT_LT((smoothed[t].cov - cov.block(d * t, d * t, d, d)).cwiseAbs().maxCoeff(), 1e-10) << t;
  }
  // the last smoothed belief is the last filtered one
  EXPECT_LT((smoothed.back().mean - filtered.back().mean).cwiseAbs().maxCoeff(), 1e-15);
}

// the non-temporal estimate is the prior updated by one step's evidence, whatever came before
TEST(KalmanTest, StaticPosteriorUsesThePriorAndOneStepOnly) {
  RandomWalkKalman kf(
      Belief(Eigen::VectorXd::Constant(1, 1.0), Eigen::MatrixXd::Constant(1, 1, 4.0)),
      Eigen::MatrixXd::Constant(1, 1, 1e-3));
  const Eigen::MatrixXd B = Eigen::MatrixXd::Constant(1, 1, 2.0);
  const Eigen::VectorXd a = Eigen::VectorXd::Zero(1), r = Eigen::VectorXd::Constant(1, 1.0);
  for (int k = 0; k < 50; ++k) kf.Step(Eigen::VectorXd::Constant(1, 6.0), a, B, r);
  GaussianBelief s;
  kf.StaticPosterior(Eigen::VectorXd::Constant(1, 6.0), a, B, r, &s);
  // prior precision 1/4, evidence precision B^2 / r = 4: mean (1/4 * 1 + 2 * 6) / (1/4 + 4)
  EXPECT_NEAR(s.cov(0, 0), 1.0 / 4.25, 1e-14);
  EXPECT_NEAR(s.mean[0], (0.25 + 12.0) / 4.25, 1e-14);
  EXPECT_NEAR(kf.belief().mean[0], 3.0, 1e-3);  // the filter: B c = 6
}

TEST(KalmanTest, RejectsBadModelsAndSkipsBadObservations) {
  const GaussianBelief prior = Belief(Eigen::VectorXd::Zero(2), Eigen::MatrixXd::Identity(2, 2));
  Eigen::MatrixXd Qneg = Eigen::MatrixXd::Zero(2, 2);
  Qneg(1, 1) = -0.1;
  EXPECT_THROW(RandomWalkKalman(prior, Qneg), std::invalid_argument);
  EXPECT_THROW(RandomWalkKalman(Belief(Eigen::VectorXd::Zero(2), Eigen::MatrixXd::Zero(2, 2)),
                                Eigen::MatrixXd::Zero(2, 2)),
               std::invalid_argument);
  EXPECT_THROW(RandomWalkKalman(prior, Eigen::MatrixXd::Zero(3, 3)), std::invalid_argument);
  RandomWalkKalman kf(prior, Eigen::MatrixXd::Zero(2, 2));
  const Eigen::MatrixXd B = Eigen::MatrixXd::Ones(1, 2);
  kf.Step(Eigen::VectorXd::Constant(1, NAN), Eigen::VectorXd::Zero(1), B, Eigen::VectorXd::Ones(1));
  kf.Step(Eigen::VectorXd::Ones(1), Eigen::VectorXd::Zero(1), B, Eigen::VectorXd::Zero(1));
  EXPECT_EQ(kf.skipped(), 2);
  EXPECT_EQ(kf.belief().mean, prior.mean);
}

TEST(KalmanTest, StepsDoNotAllocate) {
  if (!test::AllocationsAreCounted()) GTEST_SKIP() << "allocations are not counted here";
  const int d = 3, n = 7;
  RandomWalkKalman kf(Belief(Eigen::VectorXd::Zero(d), Eigen::MatrixXd::Identity(d, d)),
                      Eigen::MatrixXd::Identity(d, d) * 1e-4);
  ObservationMatrix B = ObservationMatrix::Random(n, d);
  ObservationVector y = ObservationVector::Random(n), a = ObservationVector::Random(n),
                    r = ObservationVector::Constant(n, 0.5);
  GaussianBelief s = kf.belief();
  test::StartCountingAllocations();
  for (int k = 0; k < 100; ++k) {
    kf.Step(y, a, B, r);
    kf.StaticPosterior(y, a, B, r, &s);
  }
  EXPECT_EQ(test::StopCountingAllocations(), 0);
}

}  // namespace
}  // namespace adb::estimate
