#pragma once

/// @file
/// Desired trajectories, periodic and tabulated at the control rate: a joint-space superposition
/// of phase-shifted sinusoids (papers 000/001), or a task-space figure-eight of the end effector
/// (paper 002) mapped to joint space by damped-least-squares inverse kinematics.

#include <Eigen/Core>
#include <vector>

#include "common/eigen_types.h"
#include "sim/arm_model.h"

namespace adb::harness {

/// One period of a desired trajectory, sampled every dt; queried by step index (periodic).
class Trajectory {
 public:
  /// q_i(t) = q0_i + a_i (0.7 sin(w t + phi_i + d_i) + 0.3 sin(2 (w t + d_i) + psi_i)),
  /// w = 2 pi / period, with per-joint phases phi_i = 2 pi i / nq and psi_i = pi i / nq + 0.5,
  /// and per-joint phase shifts d_i (`phase`, nq; none: zero), each joint's path shifted in time.
  static Trajectory JointSines(const Eigen::VectorXd& q0, const Eigen::VectorXd& amplitude,
                               double period, double dt, const Eigen::VectorXd* phase = nullptr);

  /// The end effector traces p(t) = c + (0, a sin(w t + d), b sin(2 (w t + d))) in the base
  /// frame's y-z plane (c: the end-effector position at q0 unless given; d: `phase` [rad]). Joint
  /// angles follow by integrating closed-loop damped-least-squares IK with a null-space pull
  /// towards q0 until the joint path is periodic; velocities and accelerations are central
  /// differences.
  /// @throws std::exception if the IK cannot follow the path (the residual stays above 1 mm).
  static Trajectory FigureEight(const sim::ArmModel& arm, const Eigen::VectorXd& q0,
                                const Eigen::Vector3d* center, double size_y, double size_z,
                                double period, double dt, double phase = 0.0);

  int nq() const { return static_cast<int>(q_.rows()); }
  long period_steps() const { return static_cast<long>(q_.cols()); }
  double dt() const { return dt_; }
  bool has_task_path() const { return p_.cols() > 0; }

  /// The desired state at control step `step` (any step >= 0; wraps every period).
  void At(long step, Eigen::Ref<Eigen::VectorXd> q, Eigen::Ref<Eigen::VectorXd> qd,
          Eigen::Ref<Eigen::VectorXd> qdd) const;
  /// The desired end-effector position at `step` (only with has_task_path()).
  Eigen::Vector3d TaskAt(long step) const { return p_.col(step % period_steps()); }

  /// Per-coordinate spread of (q, qd, qdd) over the period: the standard deviation of each of
  /// the 3 nq inputs a learner sees, floored to stay positive (3 nq).
  Eigen::VectorXd StateScale() const;

  /// The whole period (nq x period_steps) for tests and plots.
  const Eigen::MatrixXd& q_table() const { return q_; }
  const Eigen::MatrixXd& qd_table() const { return qd_; }
  const Eigen::MatrixXd& qdd_table() const { return qdd_; }

 private:
  double dt_ = 1e-3;
  Eigen::MatrixXd q_, qd_, qdd_;  // nq x N
  Eigen::MatrixXd p_;             // 3 x N, or empty
};

}  // namespace adb::harness
