#pragma once

/// @file
/// The immutable description of a fixed-base serial arm with revolute joints: kinematics,
/// inertias, limits and joint friction. Built once (from URDF, see urdf_loader.h), validated,
/// then const; everything that changes during a simulation lives elsewhere (BulletPlant,
/// DynamicsData). Frames follow URDF: link i's frame is the frame of the joint that moves it.

#include <string>
#include <vector>

#include "common/eigen_types.h"

namespace adb::sim {

/// Mass properties of a rigid body in some frame F.
struct SpatialInertia {
  double mass = 0.0;                    // [kg]
  Vector3d com = Vector3d::Zero();      // centre of mass in F [m]
  Matrix3d inertia = Matrix3d::Zero();  // inertia about the COM, axes of F [kg m^2]
};

/// One actuated revolute joint; joint i moves link i.
struct JointModel {
  std::string name;
  Isometry3d X_PJ = Isometry3d::Identity();  // joint frame in the parent link frame at q = 0
  Vector3d axis = Vector3d::UnitZ();         // unit rotation axis in the joint frame
  double lower = 0.0;                        // position limit [rad]
  double upper = 0.0;                        // position limit [rad]
  double velocity_limit = 0.0;               // [rad/s]
  double effort_limit = 0.0;                 // [N m]
  double damping = 0.0;                      // viscous friction [N m s/rad]
  double friction = 0.0;                     // Coulomb friction [N m]
};

/// One moving link, in its own frame (the frame of the joint that moves it).
struct LinkModel {
  std::string name;
  SpatialInertia inertia;
};

/// A named frame rigidly attached to a moving link: the link itself, or a link that a fixed
/// joint lumped into it (a flange, a tool), where payloads may be mounted.
struct FrameModel {
  std::string name;
  int link = 0;                              // index of the moving link it is fixed to
  Isometry3d X_LF = Isometry3d::Identity();  // the frame in that link's frame
};

/// A fixed-base serial arm. nq joints, nq links (link i moved by joint i).
struct ArmModel {
  std::string name;                              // robot name from the URDF
  std::string source;                            // the file it was loaded from, for messages
  int nq = 0;                                    // number of actuated joints (<= kMaxDof)
  std::string base_link;                         // the fixed root link
  std::vector<JointModel> joints;                // (nq)
  std::vector<LinkModel> links;                  // (nq)
  std::vector<FrameModel> frames;                // every named frame on a moving link (>= nq)
  Isometry3d X_LE = Isometry3d::Identity();      // end effector in the last link's frame
  Vector3d gravity = Vector3d(0.0, 0.0, -9.81);  // in the base frame [m/s^2]
  /// Velocity scale of the smoothed Coulomb term: friction * tanh(qd / scale) [rad/s].
  double coulomb_velocity_scale = 0.1;

  /// Index into `frames` of the frame called `name`, or -1.
  int FindFrame(const std::string& frame_name) const;
  /// Index of the moving link called `name`, or -1.
  int FindLink(const std::string& link_name) const;

  /// Joint friction torque for joint velocities `qd` (nq) [N m]:
  /// damping * qd + friction * tanh(qd / coulomb_velocity_scale).
  void FrictionTorque(const Eigen::Ref<const Eigen::VectorXd>& qd,
                      Eigen::Ref<Eigen::VectorXd> tau_friction) const;
};

/// Checks the model's invariants (sizes, unit axes, positive masses, symmetric positive
/// definite inertias satisfying the triangle inequality, ordered limits).
/// @throws std::exception (ConfigError) naming model.source and the offending element.
void ValidateArmModel(const ArmModel& model);

/// Checks one inertia; `where` names the element in messages.
/// With `allow_zero_mass` (payloads) the mass may be 0 and the tensor may be zero (a point mass).
/// @throws std::exception (ConfigError) if mass < 0, not finite, or the tensor is not symmetric
///         positive definite.
void ValidateInertia(const SpatialInertia& inertia, const std::string& file,
                     const std::string& where, bool allow_zero_mass);

/// The ten inertial parameters pi = [m, m cx, m cy, m cz, Ixx, Ixy, Ixz, Iyy, Iyz, Izz] with the
/// inertia taken about the frame's origin (parallel axis), in which rigid-body dynamics is linear.
Vector10d InertialParameters(const SpatialInertia& inertia);

/// The inverse of InertialParameters for m > 0.
SpatialInertia FromInertialParameters(const Vector10d& pi);

/// `inertia` (given in frame F) expressed in frame L, where X_LF is F's pose in L.
SpatialInertia TransformInertia(const SpatialInertia& inertia, const Isometry3d& X_LF);

/// The combined mass properties of two bodies given in the same frame.
SpatialInertia CombineInertia(const SpatialInertia& a, const SpatialInertia& b);

}  // namespace adb::sim
