// Tests for harness/trajectory.cc.

#include "harness/trajectory.h"

#include <gtest/gtest.h>

#include "fixture.h"
#include "sim/dynamics.h"

namespace adb::harness {
namespace {

TEST(TrajectoryTest, JointSinesDerivativesAreConsistent) {
  const Eigen::VectorXd q0 = Eigen::Vector3d(0.1, 0.5, -0.2), a = Eigen::Vector3d(0.6, 0.4, 0.3);
  const double dt = 1e-3;
  const Trajectory t = Trajectory::JointSines(q0, a, 4.0, dt);
  EXPECT_EQ(t.period_steps(), 4000);
  Eigen::VectorXd q(3), qd(3), qdd(3), qp(3), qdp(3), qddp(3), qm(3), qdm(3), qddm(3);
  for (long k : {1L, 500L, 1234L, 3999L}) {
    t.At(k, q, qd, qdd);
    t.At(k + 1, qp, qdp, qddp);
    t.At(k - 1, qm, qdm, qddm);
    EXPECT_TRUE(test::CompareMatrices(Eigen::VectorXd((qp - qm) / (2 * dt)), qd, 1e-5));
    EXPECT_TRUE(test::CompareMatrices(Eigen::VectorXd((qdp - qdm) / (2 * dt)), qdd, 1e-4));
  }
  // periodic
  t.At(4000 + 17, qp, qdp, qddp);
  t.At(17, q, qd, qdd);
  EXPECT_TRUE(test::CompareMatrices(qp, q, 0.0));
}

TEST(TrajectoryTest, FigureEightIsTrackedByTheJointPathAndPeriodic) {
  const sim::ArmModel arm = test::MakeSevenDofArm();
  Eigen::VectorXd q0(7);
  q0 << 0, 0.628, 0, -0.628, 0, 0.628, 0;
  const double dt = 1e-3;
  const Trajectory t = Trajectory::FigureEight(arm, q0, nullptr, 0.15, 0.1, 8.0, dt);
  ASSERT_TRUE(t.has_task_path());
  sim::DynamicsData dyn(arm);
  Eigen::VectorXd q(7), qd(7), qdd(7);
  double worst = 0;
  for (long k = 0; k < t.period_steps(); k += 97) {
    t.At(k, q, qd, qdd);
    worst =
        std::max(worst, (sim::EndEffectorPose(arm, &dyn, q).translation() - t.TaskAt(k)).norm());
  }
  EXPECT_LT(worst, 1e-4) << "the joint path must put the end effector on the figure-eight";
  // the path spans the figure: 0.3 m across in y, 0.2 m in z
  const Eigen::Vector3d c = t.TaskAt(0);
  double ymax = 0, zmax = 0;
  for (long k = 0; k < t.period_steps(); ++k) {
    ymax = std::max(ymax, std::abs(t.TaskAt(k).y() - c.y()));
    zmax = std::max(zmax, std::abs(t.TaskAt(k).z() - c.z()));
  }
  EXPECT_NEAR(ymax, 0.15, 1e-3);
  EXPECT_NEAR(zmax, 0.10, 1e-3);
  // the joint path closes: no jump at the wrap
  const Eigen::VectorXd first = t.q_table().col(0), last = t.q_table().col(t.period_steps() - 1);
  EXPECT_LT((first - last).cwiseAbs().maxCoeff(), 0.01);
  EXPECT_TRUE(t.qdd_table().allFinite());
  EXPECT_LT(t.qdd_table().cwiseAbs().maxCoeff(), 50.0);
}

TEST(TrajectoryTest, UnreachableFigureEightIsAnError) {
  const sim::ArmModel arm = test::MakeSevenDofArm();
  Eigen::VectorXd q0(7);
  q0 << 0, 0.628, 0, -0.628, 0, 0.628, 0;
  EXPECT_THROW(Trajectory::FigureEight(arm, q0, nullptr, 3.0, 3.0, 8.0, 1e-3), std::exception);
}

}  // namespace
}  // namespace adb::harness
