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
  ArmModel Arm() const {
    return GetParam() == 3 ? test::MakeThreeLinkArm() : test::MakeSevenDofArm();
  }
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

// the truth of the inertial parameters: Y pi of the payloads on a link is what they add to the
// torque, and Y pi of the link with them is its whole contribution (against the arm with that
// link massless and bare), with two payloads on the link and one elsewhere
TEST_P(DynamicsTest, RegressorTimesLinkParametersIsTheLinksTorque) {
  const ArmModel arm = Arm();
  DynamicsData data(arm), loaded(arm), others(arm);
  Rng rng(12);
  for (const int link : {arm.nq - 1, arm.nq / 2}) {
    const int elsewhere = link == 0 ? 1 : 0;
    ArmModel bare = arm;
    bare.links[link].inertia = SpatialInertia{};
    DynamicsData stripped(bare);
    for (int trial = 0; trial < 20; ++trial) {
      const test::RandomState s = test::MakeRandomState(arm, &rng);
      const std::vector<Payload> all = {test::MakeRandomPayload(link, &rng),
                                        test::MakeRandomPayload(elsewhere, &rng),
                                        test::MakeRandomPayload(link, &rng)};
      const std::vector<Payload> rest = {all[1]};
      SetPayloads(arm, &loaded, all);
      SetPayloads(arm, &others, rest);
      SetPayloads(bare, &stripped, rest);
      Eigen::VectorXd tau(arm.nq), tau_others(arm.nq), tau_stripped(arm.nq);
      RigidBodyInverseDynamics(arm, &loaded, s.q, s.qd, s.qdd, tau);
      RigidBodyInverseDynamics(arm, &others, s.q, s.qd, s.qdd, tau_others);
      RigidBodyInverseDynamics(bare, &stripped, s.q, s.qd, s.qdd, tau_stripped);
      MatrixUpTo7x10d Y;
      LinkRegressor(arm, &data, link, s.q, s.qd, s.qdd, &Y);
      const Vector10d pi_load = PayloadInertialParameters(all, link);
      const Vector10d pi_link = LinkInertialParameters(arm, all, link);
      EXPECT_TRUE(
          CompareMatrices(Eigen::VectorXd(Y * pi_load), Eigen::VectorXd(tau - tau_others), 1e-9))
          << "link " << link << " trial " << trial;
      EXPECT_TRUE(
          CompareMatrices(Eigen::VectorXd(Y * pi_link), Eigen::VectorXd(tau - tau_stripped), 1e-9))
          << "link " << link << " trial " << trial;
      // the two payloads and the link all weigh in, so the comparison means something
      EXPECT_GT((tau - tau_others).norm(), 1e-3);
      EXPECT_NEAR(pi_load[0], all[0].inertia.mass + all[2].inertia.mass, 1e-15);
      EXPECT_NEAR(pi_link[0] - pi_load[0], arm.links[link].inertia.mass, 1e-12);
    }
    // a link without payloads: the payload part is zero, the compound one the link's own
    EXPECT_EQ(PayloadInertialParameters({}, link), Vector10d::Zero());
    EXPECT_EQ(LinkInertialParameters(arm, {}, link), InertialParameters(arm.links[link].inertia));
  }
  EXPECT_THROW(LinkInertialParameters(arm, {}, arm.nq), std::exception);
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
    const Eigen::Vector3d v = (EndEffectorPose(arm, &data, qp).translation() -
                               EndEffectorPose(arm, &data, qm).translation()) /
                              (2 * h);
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
                       ComputeEnergy(arm, &data, qm, zero).potential) /
                      (2 * h);
    EXPECT_NEAR(dV, g[i], 1e-6) << "joint " << i;
  }
}

INSTANTIATE_TEST_SUITE_P(BothArms, DynamicsTest, ::testing::Values(3, 7),
                         [](const auto& p) { return "Dof" + std::to_string(p.param); });

}  // namespace
}  // namespace adb::sim
