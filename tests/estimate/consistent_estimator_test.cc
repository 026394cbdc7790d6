// Tests for estimate/consistent_estimator.cc: the extended Kalman filter on log-Cholesky
// coordinates recovers a body from exact data, tracks a step, never leaves the consistent set,
// keeps unexcited directions at the prior, and allocates nothing per update.

#include "estimate/consistent_estimator.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>

#include "learn/alloc_counter.h"  // tests/learn

namespace adb::estimate {
namespace {

using RowBlock = Eigen::Matrix<double, Eigen::Dynamic, 10, 0, kMaxUpdateRows, 10>;
using RowValues = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxUpdateRows, 1>;

// a random consistent body (mass 0.3..3 kg, centre of mass within 0.15 m, sides 2..20 cm)
InertialVector RandomBody(std::mt19937_64* gen) {
  std::uniform_real_distribution<double> u(-1.0, 1.0), mass(0.3, 3.0), side(0.02, 0.2);
  const double m = mass(*gen);
  const Eigen::Vector3d c(0.15 * u(*gen), 0.15 * u(*gen), 0.15 * u(*gen));
  const Eigen::Matrix3d R =
      Eigen::Quaterniond(u(*gen), u(*gen), u(*gen), u(*gen)).normalized().toRotationMatrix();
  const Eigen::Vector3d s(side(*gen), side(*gen), side(*gen));
  const Eigen::Matrix3d Sc =
      m * R * (s.array().square() / 12.0).matrix().asDiagonal() * R.transpose();
  const Eigen::Matrix3d Io =
      Sc.trace() * Eigen::Matrix3d::Identity() - Sc +
      m * (c.squaredNorm() * Eigen::Matrix3d::Identity() - c * c.transpose());
  InertialVector pi;
  pi << m, m * c.x(), m * c.y(), m * c.z(), Io(0, 0), Io(0, 1), Io(0, 2), Io(1, 1), Io(1, 2),
      Io(2, 2);
  return pi;
}

// typical magnitudes of the parameters, so that a random regressor excites all of them
const InertialVector kScale =
    (InertialVector() << 1.0, 0.1, 0.1, 0.1, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01).finished();

// a random regressor of `rows` joints whose columns are scaled by 1 / kScale
RowBlock RandomRegressor(int rows, std::mt19937_64* gen) {
  std::normal_distribution<double> n(0.0, 1.0);
  RowBlock Y(rows, 10);
  for (int i = 0; i < rows; ++i)
    for (int j = 0; j < 10; ++j) Y(i, j) = n(*gen) / kScale[j];
  return Y;
}

LogCholeskyVector DefaultPriorStd() {
  LogCholeskyVector s;
  s << 1.0, 1.0, 1.0, 1.0, 0.1, 0.1, 0.1, 0.2, 0.2, 0.2;
  return s;
}

double ScaledError(const InertialVector& a, const InertialVector& b) {
  return ((a - b).array() / kScale.array()).abs().maxCoeff();
}

TEST(ConsistentEstimatorTest, RecoversARandomConsistentLoadFromExactData) {
  std::mt19937_64 gen(11);
  for (int trial = 0; trial < 10; ++trial) {
    const InertialVector truth = RandomBody(&gen), prior = RandomBody(&gen);
    ConsistentInertiaEstimator est(prior, DefaultPriorStd(), {});
    const RowValues sigma = RowValues::Constant(7, 0.01);
    for (int k = 0; k < 3000; ++k) {
      const RowBlock Y = RandomRegressor(7, &gen);
      const RowValues r = Y * truth;
      est.Update(Y, r, sigma);
    }
    EXPECT_LT(ScaledError(est.estimate(), truth), 1e-6) << "trial " << trial << "\n"
                                                        << est.estimate().transpose() << "\n"
                                                        << truth.transpose();
    EXPECT_EQ(est.skipped(), 0);
  }
}

// a step change of the body: the estimate follows to the new body
TEST(ConsistentEstimatorTest, TracksAStepChange) {
  std::mt19937_64 gen(12);
  const InertialVector a = RandomBody(&gen), b = RandomBody(&gen);
  ConsistentEstimatorOptions options;
  options.process_std = 1e-2;
  ConsistentInertiaEstimator est(a, DefaultPriorStd(), options);
  const RowValues sigma = RowValues::Constant(7, 0.01);
  for (int k = 0; k < 1000; ++k) {
    const RowBlock Y = RandomRegressor(7, &gen);
    est.Update(Y, Y * a, sigma);
  }
  EXPECT_LT(ScaledError(est.estimate(), a), 1e-6);
  long settled = -1;
  for (int k = 1; k <= 3000; ++k) {
    const RowBlock Y = RandomRegressor(7, &gen);
    est.Update(Y, Y * b, sigma);
    if (settled < 0 && ScaledError(est.estimate(), b) < 1e-3) settled = k;
  }
  EXPECT_GT(settled, 0);
  EXPECT_LT(settled, 1000);
  EXPECT_LT(ScaledError(est.estimate(), b), 1e-6);
}

// under noise and switching among bodies the estimate is a consistent body at every step; the
// unconstrained RLS on the same data is not
TEST(ConsistentEstimatorTest, NeverLeavesTheConsistentSetUnderNoiseAndSwitching) {
  std::mt19937_64 gen(13);
  std::normal_distribution<double> n(0.0, 1.0);
  InertialVector bodies[3] = {RandomBody(&gen), RandomBody(&gen), RandomBody(&gen)};
  // one body is a thin rod: close to the boundary of the consistent set
  bodies[2] << 1.0, 0.05, 0.0, 0.0, 1e-5, 0.0, 0.0, 0.01, 0.0, 0.01;
  bodies[2][7] += 1.0 * 0.05 * 0.05;
  bodies[2][9] += 1.0 * 0.05 * 0.05;
  ASSERT_TRUE(IsPhysicallyConsistent(bodies[2]));
  ConsistentEstimatorOptions options;
  options.process_std = 3e-2;
  ConsistentInertiaEstimator est(bodies[0], DefaultPriorStd(), options);
  LeastSquaresOptions lso;
  lso.forgetting = 0.95;
  lso.ridge = 1e-6;
  const Eigen::VectorXd scale = kScale;
  SqrtInformationLeastSquares rls(10, lso, bodies[0], scale);
  const RowValues sigma = RowValues::Constant(3, 1.0);
  long rls_inconsistent = 0;
  Eigen::VectorXd theta(10);
  for (int k = 0; k < 30000; ++k) {
    const InertialVector& truth = bodies[(k / 500) % 3];
    // three joints: the body is not identified by one step
    const RowBlock Y = RandomRegressor(3, &gen) * 0.1;
    RowValues r = Y * truth;
    for (int i = 0; i < 3; ++i) r[i] += n(gen);
    est.Update(Y, r, sigma);
    ASSERT_TRUE(IsPhysicallyConsistent(est.estimate())) << "step " << k;
    ASSERT_TRUE(est.theta().allFinite()) << "step " << k;
    ASSERT_TRUE(est.covariance().allFinite()) << "step " << k;
    rls.Update(Y, r);
    rls.Estimate(theta);
    const InertialVector pi = theta;
    if (!IsPhysicallyConsistent(pi)) ++rls_inconsistent;
  }
  EXPECT_GT(rls_inconsistent, 0) << "the test data do not challenge consistency";
}

// data that excite only the mass and the first moments (columns 0-3) move the mass and the
// centre of mass; the shape coordinates (d, s) stay exactly at the prior
TEST(ConsistentEstimatorTest, DegenerateExcitationKeepsUnexcitedDirectionsAtThePrior) {
  std::mt19937_64 gen(14);
  const InertialVector truth = RandomBody(&gen), prior = RandomBody(&gen);
  ConsistentEstimatorOptions options;
  options.process_std = 1e-2;
  ConsistentInertiaEstimator est(prior, DefaultPriorStd(), options);
  const RowValues sigma = RowValues::Constant(7, 0.01);
  for (int k = 0; k < 5000; ++k) {
    RowBlock Y = RandomRegressor(7, &gen);
    Y.rightCols<6>().setZero();
    est.Update(Y, Y * truth, sigma);
  }
  EXPECT_LT(((est.estimate().head<4>() - truth.head<4>()).array() / kScale.head<4>().array())
                .abs()
                .maxCoeff(),
            1e-6);
  const LogCholeskyVector& th = est.theta();
  const LogCholeskyVector& th0 = est.prior_theta();
  EXPECT_LT((th.segment<6>(1) - th0.segment<6>(1)).cwiseAbs().maxCoeff(), 1e-12)
      << th.transpose() << "\n"
      << th0.transpose();
  // their covariance stays the prior's, without winding up
  const auto P = est.covariance();
  for (int k = 1; k < 7; ++k) {
    EXPECT_NEAR(P(k, k), DefaultPriorStd()[k] * DefaultPriorStd()[k], 1e-12);
  }
}

// pinned parameters are held at their value while the others are estimated
TEST(ConsistentEstimatorTest, PinsHoldKnownParameters) {
  std::mt19937_64 gen(15);
  const InertialVector truth = RandomBody(&gen);
  InertialVector prior = RandomBody(&gen);
  ConsistentInertiaEstimator est(prior, DefaultPriorStd(), {});
  // y and z first moments are known (those of the truth); the regressor does not see them
  est.Pin(2, truth[2], 1e-5);
  est.Pin(3, truth[3], 1e-5);
  const RowValues sigma = RowValues::Constant(7, 0.01);
  for (int k = 0; k < 3000; ++k) {
    RowBlock Y = RandomRegressor(7, &gen);
    Y.col(2).setZero();
    Y.col(3).setZero();
    est.Update(Y, Y * truth, sigma);
  }
  EXPECT_LT(ScaledError(est.estimate(), truth), 1e-4) << est.estimate().transpose() << "\n"
                                                      << truth.transpose();
}

TEST(ConsistentEstimatorTest, SkipsNonFiniteRows) {
  std::mt19937_64 gen(16);
  const InertialVector prior = RandomBody(&gen);
  ConsistentInertiaEstimator est(prior, DefaultPriorStd(), {});
  RowBlock Y = RandomRegressor(3, &gen);
  Y(1, 4) = std::nan("");
  RowValues r = Y * prior;
  RowValues sigma = RowValues::Constant(3, 0.1);
  sigma[2] = 0.0;
  est.Update(Y, r, sigma);
  EXPECT_EQ(est.skipped(), 2);
  EXPECT_TRUE(est.theta().allFinite());
  EXPECT_TRUE(IsPhysicallyConsistent(est.estimate()));
}

TEST(ConsistentEstimatorTest, RejectsBadPriorsAndOptions) {
  std::mt19937_64 gen(17);
  const InertialVector good = RandomBody(&gen);
  InertialVector bad = good;
  bad[4] = -1.0;
  EXPECT_THROW(ConsistentInertiaEstimator(bad, DefaultPriorStd(), {}), std::invalid_argument);
  LogCholeskyVector zero_std = DefaultPriorStd();
  zero_std[3] = 0.0;
  EXPECT_THROW(ConsistentInertiaEstimator(good, zero_std, {}), std::invalid_argument);
  ConsistentEstimatorOptions o;
  o.process_std = 1.0;
  EXPECT_THROW(ConsistentInertiaEstimator(good, DefaultPriorStd(), o), std::invalid_argument);
  o = {};
  o.iterations = 0;
  EXPECT_THROW(ConsistentInertiaEstimator(good, DefaultPriorStd(), o), std::invalid_argument);
  o = {};
  o.max_step = 0.0;
  EXPECT_THROW(ConsistentInertiaEstimator(good, DefaultPriorStd(), o), std::invalid_argument);
  ConsistentInertiaEstimator est(good, DefaultPriorStd(), {});
  EXPECT_THROW(est.Pin(10, 0.0, 1.0), std::invalid_argument);
  EXPECT_THROW(est.Pin(1, 0.0, 0.0), std::invalid_argument);
}

TEST(ConsistentEstimatorTest, UpdatesDoNotAllocate) {
  if (!test::AllocationsAreCounted()) GTEST_SKIP() << "allocations are not counted here";
  std::mt19937_64 gen(18);
  const InertialVector prior = RandomBody(&gen), truth = RandomBody(&gen);
  ConsistentInertiaEstimator est(prior, DefaultPriorStd(), {});
  est.Pin(5, truth[5], 1e-4);
  const RowBlock Y = RandomRegressor(7, &gen);
  const RowValues r = Y * truth;
  const RowValues sigma = RowValues::Constant(7, 0.01);
  test::StartCountingAllocations();
#ifdef EIGEN_RUNTIME_NO_MALLOC
  Eigen::internal::set_is_malloc_allowed(false);
#endif
  for (int k = 0; k < 100; ++k) est.Update(Y, r, sigma);
#ifdef EIGEN_RUNTIME_NO_MALLOC
  Eigen::internal::set_is_malloc_allowed(true);
#endif
  EXPECT_EQ(test::StopCountingAllocations(), 0);
}

}  // namespace
}  // namespace adb::estimate
