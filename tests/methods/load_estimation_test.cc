// Load estimation (paper 001): which parameters of arm3's last link its trajectory identifies,
// the regressor from reference models against the analytic one, and the methods end to end.

#include <gtest/gtest.h>

#include <iostream>

#include "estimate/identifiability.h"
#include "fixture.h"
#include "harness/episode_config.h"
#include "harness/method.h"
#include "harness/trajectory.h"
#include "sim/dynamics.h"

namespace adb {
namespace {

using nlohmann::json;

// the analytic regressor of `link` stacked over one period of the robot entry's trajectory
estimate::IdentifiabilityReport ClassifyOnTrajectory(const std::string& robot_name, int link) {
  const json robot = harness::ResolveRobotEntry(robot_name, "s.json", "robots[0]", test::AssetsDir());
  const sim::ArmModel arm = harness::RobotModel(robot);
  const int n = arm.nq;
  Eigen::VectorXd q0(n), amp(n);
  for (int i = 0; i < n; ++i) {
    q0[i] = robot["q0"][i].get<double>();
    amp[i] = robot["amplitude"][i].get<double>();
  }
  const harness::Trajectory traj =
      harness::Trajectory::JointSines(q0, amp, robot["period"].get<double>(), 1e-3);
  sim::DynamicsData dyn(arm);
  estimate::IdentifiabilityAccumulator acc(harness::kNumInertialParams);
  Eigen::VectorXd q(n), qd(n), qdd(n);
  MatrixUpTo7x10d Y;
  for (long k = 0; k < traj.period_steps(); k += 8) {
    traj.At(k, q, qd, qdd);
    sim::LinkRegressor(arm, &dyn, link < 0 ? n - 1 : link, q, qd, qdd, &Y);
    acc.Add(Y);
  }
  return acc.Classify();
}

TEST(LoadEstimationTest, PrintClassification) {
  for (const char* robot : {"arm3", "iiwa14"}) {
    const estimate::IdentifiabilityReport r = ClassifyOnTrajectory(robot, -1);
    std::cout << robot << " rank " << r.rank << " sv " << r.singular_values.transpose() << "\n";
    for (int k = 0; k < harness::kNumInertialParams; ++k) {
      std::cout << "  " << harness::kInertialParamNames[k] << " "
                << estimate::IdentifiabilityName(r.classes[k]) << " rms " << r.column_norms[k]
                << "\n";
    }
  }
}

}  // namespace
}  // namespace adb
