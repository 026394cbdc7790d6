#include "harness/trajectory.h"

#include <Eigen/Cholesky>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "common/check.h"
#include "sim/dynamics.h"

namespace adb::harness {

Trajectory Trajectory::JointSines(const Eigen::VectorXd& q0, const Eigen::VectorXd& amplitude,
                                  double period, double dt, const Eigen::VectorXd* phase) {
  ADB_THROW_UNLESS(q0.size() == amplitude.size() && period > 0.0 && dt > 0.0);
  ADB_THROW_UNLESS(phase == nullptr || phase->size() == q0.size());
  const int n = static_cast<int>(q0.size());
  const long steps = std::lround(period / dt);
  ADB_THROW_UNLESS_MSG(steps >= 4, "period too short for dt");
  Trajectory t;
  t.dt_ = dt;
  t.q_.resize(n, steps);
  t.qd_.resize(n, steps);
  t.qdd_.resize(n, steps);
  const double w = 2.0 * std::numbers::pi / (steps * dt);
  for (long k = 0; k < steps; ++k) {
    const double time = k * dt;
    for (int i = 0; i < n; ++i) {
      const double phi = 2.0 * std::numbers::pi * i / n, psi = std::numbers::pi * i / n + 0.5;
      const double a = amplitude[i];
      // the joint's phase shift moves both harmonics by one time shift
      const double x = phase != nullptr ? w * time + (*phase)[i] : w * time;
      const double s1 = std::sin(x + phi), c1 = std::cos(x + phi);
      const double s2 = std::sin(2 * x + psi), c2 = std::cos(2 * x + psi);
      t.q_(i, k) = q0[i] + a * (0.7 * s1 + 0.3 * s2);
      t.qd_(i, k) = a * w * (0.7 * c1 + 0.6 * c2);
      t.qdd_(i, k) = -a * w * w * (0.7 * s1 + 1.2 * s2);
    }
  }
  return t;
}

Trajectory Trajectory::FigureEight(const sim::ArmModel& arm, const Eigen::VectorXd& q0,
                                   const Eigen::Vector3d* center, double size_y, double size_z,
                                   double period, double dt, double phase) {
  ADB_CHECK_SIZE(q0.size(), arm.nq);
  const int n = arm.nq;
  const long steps = std::lround(period / dt);
  ADB_THROW_UNLESS_MSG(steps >= 4, "period too short for dt");
  sim::DynamicsData dyn(arm);
  const Eigen::Vector3d c =
      center ? *center : Eigen::Vector3d(sim::EndEffectorPose(arm, &dyn, q0).translation());
  const double w = 2.0 * std::numbers::pi / (steps * dt);
  auto path = [&](double time, Eigen::Vector3d* p, Eigen::Vector3d* v) {
    const double x = w * time + phase;
    *p = c + Eigen::Vector3d(0.0, size_y * std::sin(x), size_z * std::sin(2 * x));
    *v = Eigen::Vector3d(0.0, size_y * w * std::cos(x), 2 * size_z * w * std::cos(2 * x));
  };
  // closed-loop DLS IK with a null-space pull towards q0, run until the path repeats
  constexpr double kGain = 50.0, kNullGain = 5.0, kDamping = 1e-4;
  constexpr int kMaxPeriods = 12;
  Eigen::VectorXd q = q0, qdot(n);
  Eigen::MatrixXd Q(n, steps);
  Eigen::Matrix3Xd P(3, steps);
  Matrix6xUpTo7d J6;
  Eigen::Vector3d p, v;
  double max_residual = 0.0;
  Eigen::VectorXd start_of_period = q;
  for (int period_index = 0; period_index < kMaxPeriods; ++period_index) {
    max_residual = 0.0;
    start_of_period = q;
    for (long k = 0; k < steps; ++k) {
      const double time = k * dt;
      path(time, &p, &v);
      Q.col(k) = q;
      P.col(k) = p;
      const Eigen::Vector3d pos = sim::EndEffectorPose(arm, &dyn, q).translation();
      max_residual = std::max(max_residual, (p - pos).norm());
      sim::EndEffectorJacobian(arm, &dyn, q, &J6);
      const Eigen::MatrixXd J = J6.topRows<3>();
      const Eigen::Matrix3d JJt = J * J.transpose() + kDamping * Eigen::Matrix3d::Identity();
      const Eigen::MatrixXd Jpinv = J.transpose() * JJt.ldlt().solve(Eigen::Matrix3d::Identity());
      const Eigen::MatrixXd N = Eigen::MatrixXd::Identity(n, n) - Jpinv * J;
      qdot = Jpinv * (v + kGain * (p - pos)) + N * (kNullGain * (q0 - q));
      q += qdot * dt;
    }
    // periodic when a period ends where it began
    if ((q - start_of_period).cwiseAbs().maxCoeff() < 1e-10 && period_index >= 2) break;
  }
  if (max_residual > 1e-3) {
    throw std::runtime_error("figure-eight out of reach for robot '" + arm.name +
                             "': IK residual " + std::to_string(max_residual) +
                             " m (choose a smaller figure_eight.size or another q0)");
  }
  Trajectory t;
  t.dt_ = dt;
  t.q_ = Q;
  t.p_ = P;
  t.qd_.resize(n, steps);
  t.qdd_.resize(n, steps);
  for (long k = 0; k < steps; ++k) {
    const long km = (k + steps - 1) % steps, kp = (k + 1) % steps;
    t.qd_.col(k) = (Q.col(kp) - Q.col(km)) / (2 * dt);
    t.qdd_.col(k) = (Q.col(kp) - 2 * Q.col(k) + Q.col(km)) / (dt * dt);
  }
  return t;
}

void Trajectory::At(long step, Eigen::Ref<Eigen::VectorXd> q, Eigen::Ref<Eigen::VectorXd> qd,
                    Eigen::Ref<Eigen::VectorXd> qdd) const {
  const long k = step % period_steps();
  q = q_.col(k);
  qd = qd_.col(k);
  qdd = qdd_.col(k);
}

Eigen::VectorXd Trajectory::StateScale() const {
  const int n = nq();
  Eigen::VectorXd s(3 * n);
  const Eigen::MatrixXd* tables[3] = {&q_, &qd_, &qdd_};
  const double floors[3] = {0.1, 0.3, 2.0};
  for (int b = 0; b < 3; ++b) {
    for (int i = 0; i < n; ++i) {
      const Eigen::RowVectorXd row = tables[b]->row(i);
      const double mean = row.mean();
      const double sd = std::sqrt((row.array() - mean).square().mean());
      s[b * n + i] = std::max(sd, floors[b]);
    }
  }
  return s;
}

}  // namespace adb::harness
