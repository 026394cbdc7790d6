// Tests for estimate/inertia_param.cc: the log-Cholesky parameterisation of rigid-body inertia
// against its definition (round trips, central differences, positive-definite pseudo-inertia,
// the triangle inequalities).

#include "estimate/inertia_param.h"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <cmath>
#include <random>

namespace adb::estimate {
namespace {

// a random consistent body: mass 0.1..5 kg, centre of mass within 0.3 m, a rotated box-like
// second moment about the centre of mass with sides 1 cm..0.3 m; the inertia about the origin
InertialVector RandomBody(std::mt19937_64* gen) {
  std::uniform_real_distribution<double> u(-1.0, 1.0), mass(0.1, 5.0), side(0.01, 0.3);
  const double m = mass(*gen);
  const Eigen::Vector3d c(0.3 * u(*gen), 0.3 * u(*gen), 0.3 * u(*gen));
  const Eigen::Quaterniond q = Eigen::Quaterniond(u(*gen), u(*gen), u(*gen), u(*gen)).normalized();
  Eigen::Vector3d s(side(*gen), side(*gen), side(*gen));
  const Eigen::Matrix3d R = q.toRotationMatrix();
  const Eigen::Matrix3d Sc = m * R * (s.array().square() / 12.0).matrix().asDiagonal() *
                             R.transpose();  // second moment about the COM
  const Eigen::Matrix3d Ic = Sc.trace() * Eigen::Matrix3d::Identity() - Sc;
  const Eigen::Matrix3d Io =
      Ic + m * (c.squaredNorm() * Eigen::Matrix3d::Identity() - c * c.transpose());
  InertialVector pi;
  pi << m, m * c.x(), m * c.y(), m * c.z(), Io(0, 0), Io(0, 1), Io(0, 2), Io(1, 1), Io(1, 2),
      Io(2, 2);
  return pi;
}

// the inertia about the centre of mass of a body with m > 0
Eigen::Matrix3d InertiaAboutCom(const InertialVector& pi) {
  const double m = pi[0];
  const Eigen::Vector3d c = pi.segment<3>(1) / m;
  Eigen::Matrix3d Io;
  Io << pi[4], pi[5], pi[6], pi[5], pi[7], pi[8], pi[6], pi[8], pi[9];
  return Io - m * (c.squaredNorm() * Eigen::Matrix3d::Identity() - c * c.transpose());
}

TEST(InertiaParamTest, PseudoInertiaIsLinearAndInvertible) {
  std::mt19937_64 gen(1);
  for (int i = 0; i < 100; ++i) {
    const InertialVector pi = RandomBody(&gen);
    const PseudoInertia J = PseudoInertiaFromParams(pi);
    EXPECT_DOUBLE_EQ(J(3, 3), pi[0]);
    EXPECT_LT((ParamsFromPseudoInertia(J) - pi).cwiseAbs().maxCoeff(), 1e-14);
    // Sigma is the second moment: its trace is (Ixx + Iyy + Izz) / 2
    const double trace = J.topLeftCorner<3, 3>().trace();
    EXPECT_NEAR(trace, 0.5 * (pi[4] + pi[7] + pi[9]), 1e-14);
  }
}

TEST(InertiaParamTest, RoundTripOfConsistentBodiesTo1e12) {
  std::mt19937_64 gen(2);
  for (int i = 0; i < 1000; ++i) {
    const InertialVector pi = RandomBody(&gen);
    ASSERT_TRUE(IsPhysicallyConsistent(pi)) << pi.transpose();
    LogCholeskyVector theta;
    ASSERT_TRUE(LogCholeskyFromParams(pi, &theta)) << pi.transpose();
    const InertialVector back = ParamsFromLogCholesky(theta);
    EXPECT_LT(((back - pi).array() / pi.cwiseAbs().array().max(1e-3)).abs().maxCoeff(), 1e-12)
        << pi.transpose() << "\n"
        << back.transpose();
    // and theta -> pi -> theta
    LogCholeskyVector theta2;
    ASSERT_TRUE(LogCholeskyFromParams(back, &theta2));
    EXPECT_LT((theta2 - theta).cwiseAbs().maxCoeff(), 1e-9);
    // m = e^(2 alpha), c = t
    EXPECT_NEAR(std::exp(2.0 * theta[kLogCholeskyAlpha]), pi[0], 1e-12 * pi[0]);
    EXPECT_LT((theta.segment<3>(kLogCholeskyT) - pi.segment<3>(1) / pi[0]).norm(), 1e-12);
  }
}

TEST(InertiaParamTest, JacobianMatchesCentralDifferences) {
  std::mt19937_64 gen(3);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int i = 0; i < 50; ++i) {
    LogCholeskyVector theta;
    for (int k = 0; k < 10; ++k) theta[k] = n(gen);
    InertialVector pi;
    InertialJacobian D;
    ParamsFromLogCholesky(theta, &pi, &D);
    EXPECT_LT((pi - ParamsFromLogCholesky(theta)).cwiseAbs().maxCoeff(), 1e-15);
    const double h = 1e-6;
    for (int k = 0; k < 10; ++k) {
      LogCholeskyVector tp = theta, tm = theta;
      tp[k] += h;
      tm[k] -= h;
      const InertialVector fd = (ParamsFromLogCholesky(tp) - ParamsFromLogCholesky(tm)) / (2.0 * h);
      EXPECT_LT((fd - D.col(k)).cwiseAbs().maxCoeff(), 1e-7 * std::max(1.0, D.col(k).norm()))
          << "column " << k << "\n"
          << fd.transpose() << "\n"
          << D.col(k).transpose();
    }
  }
}

// every theta, random and large, is a body with J > 0 satisfying the triangle inequalities
TEST(InertiaParamTest, EveryThetaIsAConsistentBody) {
  std::mt19937_64 gen(4);
  std::normal_distribution<double> n(0.0, 1.0);
  for (const double spread : {0.1, 1.0, 3.0, 8.0}) {
    for (int i = 0; i < 500; ++i) {
      LogCholeskyVector theta;
      for (int k = 0; k < 10; ++k) theta[k] = spread * n(gen);
      const InertialVector pi = ParamsFromLogCholesky(theta);
      ASSERT_TRUE(pi.allFinite());
      EXPECT_GT(pi[0], 0.0);
      // J positive definite (eigenvalues of J / m); beyond a spread of 3 the smallest
      // eigenvalue may fall below the rounding of the largest (e^(2 d) against |t|^2): there
      // it must be non-negative up to that rounding
      const PseudoInertia Jm = PseudoInertiaFromParams(pi) / pi[0];
      const Eigen::SelfAdjointEigenSolver<PseudoInertia> es(Jm);
      const double rounding = spread > 3.0 ? 1e-13 * es.eigenvalues().cwiseAbs().maxCoeff() : 0.0;
      EXPECT_GT(es.eigenvalues().minCoeff(), -rounding)
          << "spread " << spread << ": " << theta.transpose();
      // the inertia about the centre of mass: its principal moments satisfy the triangle
      // inequalities (up to rounding relative to the largest)
      const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> ic(InertiaAboutCom(pi));
      const Eigen::Vector3d l = ic.eigenvalues();
      const double tol = 1e-9 * l.cwiseAbs().maxCoeff();
      EXPECT_GT(l.minCoeff(), -tol);
      EXPECT_LE(l[0], l[1] + l[2] + tol);
      EXPECT_LE(l[1], l[0] + l[2] + tol);
      EXPECT_LE(l[2], l[0] + l[1] + tol);
      if (spread <= 1.0) {
        EXPECT_TRUE(IsPhysicallyConsistent(pi)) << theta.transpose();
      }
    }
  }
}

TEST(InertiaParamTest, InconsistentBodiesAreRecognised) {
  std::mt19937_64 gen(5);
  const InertialVector good = RandomBody(&gen);
  LogCholeskyVector theta;
  // negative mass
  InertialVector bad = good;
  bad[0] = -bad[0];
  EXPECT_FALSE(IsPhysicallyConsistent(bad));
  EXPECT_FALSE(LogCholeskyFromParams(bad, &theta));
  // a negative moment (the RLS failure: Ixx -0.43)
  bad = good;
  bad[4] = -0.43;
  EXPECT_FALSE(IsPhysicallyConsistent(bad));
  // the triangle inequality violated about the centre of mass: Izz > Ixx + Iyy
  InertialVector box = InertialVector::Zero();
  box << 1.0, 0.0, 0.0, 0.0, 0.01, 0.0, 0.0, 0.01, 0.0, 0.025;
  EXPECT_FALSE(IsPhysicallyConsistent(box));
  box[9] = 0.019;
  EXPECT_TRUE(IsPhysicallyConsistent(box));
  // not finite
  bad = good;
  bad[6] = std::nan("");
  EXPECT_FALSE(IsPhysicallyConsistent(bad));
}

}  // namespace
}  // namespace adb::estimate
