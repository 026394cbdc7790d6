#pragma once

/// @file
/// The simulated arm: an ArmModel as a Bullet btMultiBody (double precision) with a fixed base,
/// torque-controlled revolute joints, joint friction applied as a torque, and payloads that can
/// be swapped at run time. The only file that includes Bullet is bullet_plant.cc.
///
/// Bullet's defaults that would distort torque control are overridden: linear and angular
/// damping 0, the coordinate-velocity clamp raised, the gyroscopic term on, sleeping off.
/// Each link is simulated in its principal frame at its centre of mass; each payload slot is a
/// 0-DOF fixed child link whose mass, principal axes and offsets are set when payloads change.

#include <memory>
#include <vector>

#include "common/eigen_types.h"
#include "sim/arm_model.h"
#include "sim/payload.h"

namespace adb::sim {

/// Simulation settings.
struct PlantOptions {
  double dt = 1e-3;                      // integration step [s]
  bool rk4 = false;                      // Bullet's RK4 instead of semi-implicit Euler
  double max_coordinate_velocity = 1e4;  // Bullet's joint velocity clamp [rad/s]
  /// Moving links that get a payload slot; empty: every link. A payload on another link is an
  /// error. Fewer slots make a step cheaper.
  std::vector<int> payload_links;
};

/// Counters of numerical trouble, MuJoCo-style: the harness reads them to flag a diverged run.
enum PlantWarning { kNonFiniteState = 0, kNonFiniteTorque, kNumPlantWarnings };

/// A Bullet simulation of one arm. Not copyable; one per thread.
class BulletPlant {
 public:
  /// @throws std::exception if the options are invalid (dt <= 0, a payload link out of range).
  BulletPlant(const ArmModel& model, const PlantOptions& options);
  ~BulletPlant();
  BulletPlant(const BulletPlant&) = delete;
  BulletPlant& operator=(const BulletPlant&) = delete;

  /// Sets the joint state, time 0, last acceleration 0; keeps the payloads.
  void Reset(const Eigen::Ref<const Eigen::VectorXd>& q,
             const Eigen::Ref<const Eigen::VectorXd>& qd);

  /// Mounts `payloads` (replacing the previous set); each must sit on a link with a slot.
  /// @throws std::exception if a payload's link has no slot.
  void SetPayloads(const std::vector<Payload>& payloads);
  const std::vector<Payload>& payloads() const { return payloads_; }

  /// Applies motor torques `tau` (nq) [N m] for one step of dt; joint friction opposes them.
  void Step(const Eigen::Ref<const Eigen::VectorXd>& tau);

  const VectorUpTo7d& q() const { return q_; }    // joint positions [rad] (nq)
  const VectorUpTo7d& qd() const { return qd_; }  // joint velocities [rad/s] (nq)
  const VectorUpTo7d& qdd() const {
    return qdd_;
  }  // mean acceleration over the last step [rad/s^2]
  const VectorUpTo7d& tau_friction() const { return tau_friction_; }  // last friction [N m]
  double time() const { return time_; }                               // simulated time [s]
  double dt() const { return options_.dt; }
  int nq() const { return nq_; }
  const int* warnings() const { return warnings_; }  // kNumPlantWarnings counters
  bool healthy() const {
    return warnings_[kNonFiniteState] == 0 && warnings_[kNonFiniteTorque] == 0;
  }

 private:
  struct Impl;
  void ReadState();

  const ArmModel& model_;
  PlantOptions options_;
  int nq_;
  std::vector<Payload> payloads_;
  VectorUpTo7d q_, qd_, qdd_, tau_friction_;
  double time_ = 0.0;
  int warnings_[kNumPlantWarnings] = {};
  std::unique_ptr<Impl> impl_;
};

}  // namespace adb::sim
