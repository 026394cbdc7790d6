// Tests for sim/dynamics.cc.

#include "sim/dynamics.h"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include "fixture.h"

namespace adb::sim {
namespace {

using test::CompareMatrices;

class DynamicsTest : public ::testing::TestWithParam<int> {
 protected:
  ArmModel Arm() const { return GetParam() == 3 ? test::MakeThreeLinkArm() : test::MakeSevenDofArm(); }
};

// tau(payload) = tau_0 + Y_link pi for random states and payloads, on the last and a middle link
TEST_P(DynamicsTest, RegressorMatchesInverseDynamicsWithPayload) {
  const ArmModel arm = Arm();
  DynamicsData data(arm), loaded(arm);
  Rng rng(11);
  for (const int link : {arm.nq - 1, arm.nq / 2}) {
    for (int trial = 0; trial < 20; ++trial) {
      const test::RandomState s = test::MakeRandomState(arm, &rng);
      const Payload p = test::MakeRandomPayload(link, &rng);
      SetPayloads(arm, &loaded, {p});
      Eigen::VectorXd tau0(arm.nq), tau(arm.nq);
      RigidBodyInverseDynamics(arm, &data, s.q, s.qd, s.qdd, tau0);
      RigidBodyInverseDynamics(arm, &loaded, s.q, s.qd, s.qdd, tau);
      MatrixUpTo7x10d Y;
      LinkRegressor(arm, &data, link, s.q, s.qd, s.qdd, &Y);
      const Eigen::VectorXd predicted = tau0 + Y * InertialParameters(p.inertia);
      EXPECT_TRUE(CompareMatrices(predicted, tau, 1e-10)) << "link " << link << " trial " << trial;
      // the payload changes the torque visibly, so the comparison means something
      EXPECT_GT((tau - tau0).norm(), 1e-3);
    }
  }
}

TEST_P(DynamicsTest, InverseDynamicsIsMassMatrixTimesAccelerationPlusBias) {
  const ArmModel arm = Arm();
  DynamicsData data(arm);
  Rng rng(5);
  const test::RandomState s = test::MakeRandomState(arm, &rng);
  SetPayloads(arm, &data, {test::MakeRandomPayload(arm.nq - 1, &rng)});
  Eigen::VectorXd tau(arm.nq), bias(arm.nq);
  RigidBodyInverseDynamics(arm, &data, s.q, s.qd, s.qdd, tau);
  RigidBodyInverseDynamics(arm, &data, s.q, s.qd, Eigen::VectorXd::Zero(arm.nq), bias);
  MatrixUpTo7d M;
  MassMatrix(arm, &data, s.q, &M);
  EXPECT_TRUE(CompareMatrices(M, M.transpose(), 1e-12));
  EXPECT_GT(Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(M).eigenvalues().minCoeff(), 0.0);
  EXPECT_TRUE(CompareMatrices(Eigen::VectorXd(M * s.qdd + bias), tau, 1e-10));
}

TEST_P(DynamicsTest, FrictionIsAddedOnTopOfRigidBodyDynamics) {
  const ArmModel arm = Arm();
  DynamicsData data(arm);
  Rng rng(6);
  const test::RandomState s = test::MakeRandomState(arm, &rng);
  Eigen::VectorXd rb(arm.nq), full(arm.nq), fr(arm.nq);
  RigidBodyInverseDynamics(arm, &data, s.q, s.qd, s.qdd, rb);
  InverseDynamics(arm, &data, s.q, s.qd, s.qdd, full);
  arm.FrictionTorque(s.qd, fr);
  EXPECT_TRUE(CompareMatrices(Eigen::VectorXd(full - rb), fr, 1e-12));
  EXPECT_GT(fr.norm(), 0.0);
}

TEST_P(DynamicsTest, JacobianMatchesFiniteDifferencesOfForwardKinematics) {
  const ArmModel arm = Arm();
  DynamicsData data(arm);
  Rng rng(7);
  const test::RandomState s = test::MakeRandomState(arm, &rng);
  Matrix6xUpTo7d J;
  EndEffectorJacobian(arm, &data, s.q, &J);
  const double h = 1e-6;
  for (int i = 0; i < arm.nq; ++i) {
    Eigen::VectorXd qp = s.q, qm = s.q;
    qp[i] += h;
    qm[i] -= h;
    const Eigen::Vector3d v =
        (EndEffectorPose(arm, &data, qp).translation() - EndEffectorPose(arm, &data, qm).translation()) / (2 * h);
    EXPECT_TRUE(CompareMatrices(v, Eigen::Vector3d(J.col(i).head<3>()), 1e-8)) << "joint " << i;
  }
}

TEST_P(DynamicsTest, GravityTorqueIsTheGradientOfPotentialEnergy) {
  const ArmModel arm = Arm();
  DynamicsData data(arm);
  Rng rng(8);
  const test::RandomState s = test::MakeRandomState(arm, &rng);
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(arm.nq);
  Eigen::VectorXd g(arm.nq);
  RigidBodyInverseDynamics(arm, &data, s.q, zero, zero, g);
  const double h = 1e-6;
  for (int i = 0; i < arm.nq; ++i) {
    Eigen::VectorXd qp = s.q, qm = s.q;
    qp[i] += h;
    qm[i] -= h;
    const double dV = (ComputeEnergy(arm, &data, qp, zero).potential -
                       ComputeEnergy(arm, &data, qm, zero).potential) / (2 * h);
    EXPECT_NEAR(dV, g[i], 1e-6) << "joint " << i;
  }
}

INSTANTIATE_TEST_SUITE_P(BothArms, DynamicsTest, ::testing::Values(3, 7),
                         [](const auto& p) { return "Dof" + std::to_string(p.param); });

}  // namespace
}  // namespace adb::sim
