#pragma once

/// @file
/// Analytic kinematics and dynamics of an ArmModel (orocos-kdl underneath): inverse dynamics
/// with payloads and joint friction, forward kinematics, the end-effector Jacobian, the mass
/// matrix, energy, and the inertial regressor of any link.
///
/// Free functions over `const ArmModel&` and a `DynamicsData*` that holds the current payloads
/// and every solver and scratch buffer, one per thread. None of the per-step functions allocates.

#include <memory>
#include <vector>

#include "common/eigen_types.h"
#include "sim/arm_model.h"
#include "sim/payload.h"

namespace adb::sim {

/// Mutable state and scratch for the dynamics functions of one ArmModel. Not copyable; one per
/// thread. Holds the payloads currently mounted (none after construction).
class DynamicsData {
 public:
  explicit DynamicsData(const ArmModel& model);
  ~DynamicsData();
  DynamicsData(const DynamicsData&) = delete;
  DynamicsData& operator=(const DynamicsData&) = delete;

  int nq() const { return nq_; }
  const std::vector<Payload>& payloads() const { return payloads_; }

  struct Impl;
  Impl& impl() { return *impl_; }

 private:
  friend void SetPayloads(const ArmModel&, DynamicsData*, const std::vector<Payload>&);
  int nq_;
  std::vector<Payload> payloads_;
  std::unique_ptr<Impl> impl_;
};

/// Mounts `payloads` (replacing the previous set). Allocates; call between phases, not per step.
void SetPayloads(const ArmModel& model, DynamicsData* data, const std::vector<Payload>& payloads);

/// Rigid-body inverse dynamics with the mounted payloads, without friction:
/// tau = M(q) qdd + C(q, qd) qd + g(q) [N m] (nq). Inputs in [rad], [rad/s], [rad/s^2].
void RigidBodyInverseDynamics(const ArmModel& model, DynamicsData* data,
                              const Eigen::Ref<const Eigen::VectorXd>& q,
                              const Eigen::Ref<const Eigen::VectorXd>& qd,
                              const Eigen::Ref<const Eigen::VectorXd>& qdd,
                              Eigen::Ref<Eigen::VectorXd> tau);

/// The torque the simulated arm needs: rigid-body inverse dynamics plus joint friction(qd).
void InverseDynamics(const ArmModel& model, DynamicsData* data,
                     const Eigen::Ref<const Eigen::VectorXd>& q,
                     const Eigen::Ref<const Eigen::VectorXd>& qd,
                     const Eigen::Ref<const Eigen::VectorXd>& qdd, Eigen::Ref<Eigen::VectorXd> tau);

/// The pose of the end effector in the base (world) frame, X_WE.
Isometry3d EndEffectorPose(const ArmModel& model, DynamicsData* data,
                           const Eigen::Ref<const Eigen::VectorXd>& q);

/// The pose of every moving link in the world frame, X_WL (nq).
void LinkPoses(const ArmModel& model, DynamicsData* data,
               const Eigen::Ref<const Eigen::VectorXd>& q, std::vector<Isometry3d>* X_WL);

/// The geometric Jacobian of the end effector: rows 0-2 linear velocity of the end-effector
/// point, rows 3-5 angular velocity, both in the world frame (6 x nq).
void EndEffectorJacobian(const ArmModel& model, DynamicsData* data,
                         const Eigen::Ref<const Eigen::VectorXd>& q, Matrix6xUpTo7d* J);

/// The joint-space mass matrix with the mounted payloads (nq x nq) [kg m^2].
void MassMatrix(const ArmModel& model, DynamicsData* data,
                const Eigen::Ref<const Eigen::VectorXd>& q, MatrixUpTo7d* M);

/// Kinetic and potential energy with the mounted payloads [J]; potential is zero at the base.
struct Energy {
  double kinetic = 0.0;
  double potential = 0.0;
  double total() const { return kinetic + potential; }
};
Energy ComputeEnergy(const ArmModel& model, DynamicsData* data,
                     const Eigen::Ref<const Eigen::VectorXd>& q,
                     const Eigen::Ref<const Eigen::VectorXd>& qd);

/// The inertial regressor of moving link `link`: Y (nq x 10) such that adding a body with
/// inertial parameters pi (see InertialParameters, in that link's frame) to the link adds
/// Y(q, qd, qdd) pi to the rigid-body inverse dynamics.
void LinkRegressor(const ArmModel& model, DynamicsData* data, int link,
                   const Eigen::Ref<const Eigen::VectorXd>& q,
                   const Eigen::Ref<const Eigen::VectorXd>& qd,
                   const Eigen::Ref<const Eigen::VectorXd>& qdd, MatrixUpTo7x10d* Y);

}  // namespace adb::sim
