#pragma once

// Shared test helpers: the two sample arms, matrix comparison, random states.

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <string>

#include "common/build_info.h"
#include "common/rng.h"
#include "sim/arm_model.h"
#include "sim/payload.h"
#include "sim/urdf_loader.h"

namespace adb::test {

/// The repository root (tests run with it as working directory too).
inline std::string SourceDir() { return std::string(build::SourceDir()); }
inline std::string AssetsDir() { return SourceDir() + "/assets"; }
inline std::string TestData(const std::string& name) {
  return SourceDir() + "/tests/testdata/" + name;
}

inline sim::ArmModel MakeThreeLinkArm() {
  return sim::LoadArmModel(AssetsDir() + "/robots/arm3.urdf");
}
inline sim::ArmModel MakeSevenDofArm() {
  return sim::LoadArmModel(AssetsDir() + "/robots/iiwa14.urdf");
}

/// The same arm without joint friction (for energy tests).
inline sim::ArmModel WithoutFriction(sim::ArmModel model) {
  for (auto& j : model.joints) j.damping = j.friction = 0.0;
  return model;
}

/// Max-norm comparison with a readable failure message.
template <typename A, typename B>
::testing::AssertionResult CompareMatrices(const Eigen::MatrixBase<A>& a,
                                           const Eigen::MatrixBase<B>& b, double tol) {
  if (a.rows() != b.rows() || a.cols() != b.cols()) {
    return ::testing::AssertionFailure() << "sizes differ: " << a.rows() << "x" << a.cols()
                                         << " vs " << b.rows() << "x" << b.cols();
  }
  const double err = (a - b).cwiseAbs().maxCoeff();
  if (err <= tol) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "max |a - b| = " << err << " > " << tol << "\na =\n"
                                       << a << "\nb =\n"
                                       << b;
}

/// A random joint state within 80 % of the limits (or +-2 rad), velocities and accelerations.
struct RandomState {
  Eigen::VectorXd q, qd, qdd;
};
inline RandomState MakeRandomState(const sim::ArmModel& model, Rng* rng) {
  RandomState s{Eigen::VectorXd(model.nq), Eigen::VectorXd(model.nq), Eigen::VectorXd(model.nq)};
  for (int i = 0; i < model.nq; ++i) {
    const double lo = std::max(model.joints[i].lower, -2.0),
                 hi = std::min(model.joints[i].upper, 2.0);
    s.q[i] = rng->Uniform(0.8 * lo, 0.8 * hi);
    s.qd[i] = rng->Uniform(-1.5, 1.5);
    s.qdd[i] = rng->Uniform(-3.0, 3.0);
  }
  return s;
}

/// A random payload with a plausible inertia, in the frame of `link`.
inline sim::Payload MakeRandomPayload(int link, Rng* rng) {
  sim::Payload p;
  p.name = "random";
  p.link = link;
  p.inertia.mass = rng->Uniform(0.2, 3.0);
  p.inertia.com =
      Eigen::Vector3d(rng->Uniform(-0.1, 0.1), rng->Uniform(-0.1, 0.1), rng->Uniform(-0.1, 0.1));
  // a rotated box: symmetric positive definite with the triangle inequality
  const Eigen::Vector3d d(rng->Uniform(0.05, 0.3), rng->Uniform(0.05, 0.3),
                          rng->Uniform(0.05, 0.3));
  Eigen::Matrix3d I = Eigen::Matrix3d::Zero();
  const double m = p.inertia.mass;
  I.diagonal() << m * (d.y() * d.y() + d.z() * d.z()) / 12,
      m * (d.x() * d.x() + d.z() * d.z()) / 12, m * (d.x() * d.x() + d.y() * d.y()) / 12;
  const Eigen::Matrix3d R =
      Eigen::AngleAxisd(rng->Uniform(-3, 3),
                        Eigen::Vector3d(rng->Uniform(-1, 1), rng->Uniform(-1, 1), 1).normalized())
          .toRotationMatrix();
  p.inertia.inertia = R * I * R.transpose();
  return p;
}

}  // namespace adb::test
