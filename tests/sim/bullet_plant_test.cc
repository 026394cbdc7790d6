// Tests for sim/bullet_plant.cc.

#include "sim/bullet_plant.h"

#include <gtest/gtest.h>

#include "fixture.h"
#include "sim/dynamics.h"

namespace adb::sim {
namespace {

using test::CompareMatrices;

struct Case {
  int dof;
  int payload_link;  // -1: none, -2: last link, else that link
};

class BulletPlantTest : public ::testing::TestWithParam<Case> {};

// one step of Bullet driven by ID(q, qd, qdd_des) reaches qdd_des
TEST_P(BulletPlantTest, InverseDynamicsTorqueReachesDesiredAcceleration) {
  const Case c = GetParam();
  const ArmModel arm = c.dof == 3 ? test::MakeThreeLinkArm() : test::MakeSevenDofArm();
  BulletPlant plant(arm, PlantOptions{});
  DynamicsData dyn(arm);
  Rng rng(21 + c.dof);
  std::vector<Payload> payloads;
  if (c.payload_link != -1) {
    const int link = c.payload_link == -2 ? arm.nq - 1 : c.payload_link;
    payloads.push_back(test::MakeRandomPayload(link, &rng));
  }
  plant.SetPayloads(payloads);
  SetPayloads(arm, &dyn, payloads);
  for (int trial = 0; trial < 10; ++trial) {
    const test::RandomState s = test::MakeRandomState(arm, &rng);
    plant.Reset(s.q, s.qd);
    Eigen::VectorXd tau(arm.nq);
    InverseDynamics(arm, &dyn, s.q, s.qd, s.qdd, tau);
    plant.Step(tau);
    EXPECT_TRUE(CompareMatrices(plant.qdd(), s.qdd, 1e-9)) << "trial " << trial;
    EXPECT_TRUE(plant.healthy());
  }
}

// the comparison above has teeth: a payload the dynamics does not know about is visible
class BulletPlantPayloadTest : public ::testing::TestWithParam<Case> {};

TEST_P(BulletPlantPayloadTest, UnmodelledPayloadIsVisibleInTheAcceleration) {
  const Case c = GetParam();
  const ArmModel arm = c.dof == 3 ? test::MakeThreeLinkArm() : test::MakeSevenDofArm();
  BulletPlant plant(arm, PlantOptions{});
  DynamicsData dyn(arm);  // without the payload
  Rng rng(31 + c.dof);
  const int link = c.payload_link == -2 ? arm.nq - 1 : c.payload_link;
  plant.SetPayloads({test::MakeRandomPayload(link, &rng)});
  const test::RandomState s = test::MakeRandomState(arm, &rng);
  plant.Reset(s.q, s.qd);
  Eigen::VectorXd tau(arm.nq);
  InverseDynamics(arm, &dyn, s.q, s.qd, s.qdd, tau);
  plant.Step(tau);
  EXPECT_GT((plant.qdd() - s.qdd).cwiseAbs().maxCoeff(), 1e-2);
}

INSTANTIATE_TEST_SUITE_P(LastAndMiddleLink, BulletPlantPayloadTest,
                         ::testing::Values(Case{3, -2}, Case{3, 1}, Case{7, -2}, Case{7, 3}),
                         [](const auto& p) {
                           return "Dof" + std::to_string(p.param.dof) + "Link" +
                                  (p.param.payload_link == -2
                                       ? std::string("Last")
                                       : std::to_string(p.param.payload_link));
                         });

INSTANTIATE_TEST_SUITE_P(ArmsAndPayloads, BulletPlantTest,
                         ::testing::Values(Case{3, -1}, Case{3, -2}, Case{3, 1}, Case{7, -1},
                                           Case{7, -2}, Case{7, 3}),
                         [](const auto& p) {
                           const Case& c = p.param;
                           const std::string where =
                               c.payload_link == -1 ? "NoPayload"
                               : c.payload_link == -2
                                   ? "PayloadOnLastLink"
                                   : "PayloadOnLink" + std::to_string(c.payload_link);
                           return "Dof" + std::to_string(c.dof) + where;
                         });

// free motion under RK4 conserves energy (no friction)
TEST(BulletPlantEnergyTest, Rk4ConservesEnergyInFreeMotion) {
  const ArmModel arm = test::WithoutFriction(test::MakeThreeLinkArm());
  PlantOptions opt;
  opt.rk4 = true;
  BulletPlant plant(arm, opt);
  DynamicsData dyn(arm);
  const Eigen::VectorXd q0 = Eigen::Vector3d(0.3, -0.5, 0.8), qd0 = Eigen::Vector3d(0.5, 1.0, -1.0);
  plant.Reset(q0, qd0);
  const double e0 = ComputeEnergy(arm, &dyn, q0, qd0).total();
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(arm.nq);
  double max_drift = 0.0;
  for (int k = 0; k < 10000; ++k) {
    plant.Step(zero);
    if (k % 100 == 99) {
      max_drift = std::max(max_drift,
                           std::abs(ComputeEnergy(arm, &dyn, plant.q(), plant.qd()).total() - e0));
    }
  }
  EXPECT_LT(max_drift, 1e-3) << "energy " << e0;
  RecordProperty("max_energy_drift_J", ::testing::PrintToString(max_drift));
  // the arm really moved
  EXPECT_GT((plant.q() - q0).norm(), 0.1);
}

TEST(BulletPlantEnergyTest, FrictionDissipatesEnergy) {
  const ArmModel arm = test::MakeThreeLinkArm();
  PlantOptions opt;
  opt.rk4 = true;
  BulletPlant plant(arm, opt);
  DynamicsData dyn(arm);
  const Eigen::VectorXd q0 = Eigen::Vector3d(0.3, -0.5, 0.8), qd0 = Eigen::Vector3d(0.5, 1.0, -1.0);
  plant.Reset(q0, qd0);
  const double e0 = ComputeEnergy(arm, &dyn, q0, qd0).total();
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(arm.nq);
  for (int k = 0; k < 2000; ++k) plant.Step(zero);
  EXPECT_LT(ComputeEnergy(arm, &dyn, plant.q(), plant.qd()).total(), e0 - 1e-3);
}

TEST(BulletPlantTest2, PayloadOnLinkWithoutSlotIsRejected) {
  const ArmModel arm = test::MakeThreeLinkArm();
  PlantOptions opt;
  opt.payload_links = {2};
  BulletPlant plant(arm, opt);
  Payload p;
  p.link = 0;
  p.inertia.mass = 1.0;
  EXPECT_THROW(plant.SetPayloads({p}), std::exception);
  p.link = 2;
  EXPECT_NO_THROW(plant.SetPayloads({p}));
}

TEST(BulletPlantTest2, NonFiniteTorqueIsCountedNotApplied) {
  const ArmModel arm = test::MakeThreeLinkArm();
  BulletPlant plant(arm, PlantOptions{});
  Eigen::VectorXd tau = Eigen::VectorXd::Zero(3);
  tau[1] = std::numeric_limits<double>::quiet_NaN();
  plant.Step(tau);
  EXPECT_FALSE(plant.healthy());
  EXPECT_EQ(plant.warnings()[kNonFiniteTorque], 1);
  EXPECT_TRUE(plant.q().allFinite());
}

}  // namespace
}  // namespace adb::sim
