#pragma once

/// @file
/// One control step of an episode, shared by the training phases and the test episode: measure,
/// control, saturate, observe, step the plant, check for divergence. What the
/// phase does with the step's sample (record it for training, show it to the method, score it)
/// is its StepObserver's business; the step itself allocates nothing.

#include <string>
#include <vector>

#include "harness/method.h"
#include "harness/trajectory.h"
#include "sim/arm_model.h"
#include "sim/bullet_plant.h"
#include "sim/payload.h"
#include "sim/sensors.h"

namespace adb::harness {

/// How a phase drives the method at one step.
struct StepCommand {
  int iteration = 0;         // trajectory period index
  double gain_scale = 1.0;   // the gain schedule's factor
  bool feedforward = false;  // false under pure PD
  int training_phase = -1;   // the training phase's index (ControlInput::training_phase)
};

/// What one step measured and commanded, before the plant advances. References stay valid
/// for the life of the EpisodeStep; the values are those of the current step.
struct StepState {
  long k = 0;      // step index within the phase
  double t = 0.0;  // k dt [s]
  int iteration = 0;
  const Eigen::VectorXd* q_des = nullptr;         // desired joint positions (nq)
  const sim::Measurement* measurement = nullptr;  // this step's sensor reading
  const ControlOutput* command = nullptr;         // the method's torque, split ff / fb
  const Eigen::VectorXd* tau = nullptr;           // the applied (saturated) torque (nq)
  const VectorUpTo7d* q = nullptr;                // the true joint positions (nq)
  /// The sample completed by this measurement: the previous state, this acceleration and
  /// measured torque; absent at the first step of a phase.
  bool has_sample = false;
  const Sample* sample = nullptr;
  /// The true torque applied over the sample (the nMSE target).
  const Eigen::VectorXd* sample_torque = nullptr;
};

/// What a phase does with each step, after the torque is known and before the plant steps.
class StepObserver {
 public:
  virtual ~StepObserver() = default;
  virtual void Observe(const StepState& step) = 0;
};

/// The step loop's state: the plant, the sensors, the method and their buffers.
class EpisodeStep {
 public:
  /// Keeps pointers to everything; all must outlive it.
  EpisodeStep(const sim::ArmModel& arm, const Trajectory& trajectory, sim::BulletPlant* plant,
              sim::SensorState* sensors, Method* method, double dt,
              double divergence_velocity_factor);

  /// Mounts `payloads` on the plant and tells the method (privileged information).
  void SetPayloads(const std::vector<sim::Payload>& payloads);

  /// Starts a phase: the plant at the trajectory's start, the sensors without memory, no
  /// previous sample.
  void Reset();
  /// Reset(), the plant started off the trajectory's start by `q_offset` [rad] and
  /// `qd_offset` [rad/s] (nq each).
  void Reset(const Eigen::VectorXd& q_offset, const Eigen::VectorXd& qd_offset);

  /// Runs step `k`: measure, control under `command`, saturate at the effort limits, show the
  /// step to `observer`, step the plant, check for divergence. Returns false, with the reason
  /// in `why`, when the simulation diverged.
  bool Run(long k, const StepCommand& command, StepObserver* observer, std::string* why);

  /// Steps whose command was clipped at an effort limit, over all phases.
  long saturated_steps() const { return saturated_steps_; }

 private:
  bool Diverged(std::string* why) const;

  const Trajectory& trajectory_;
  sim::BulletPlant& plant_;
  sim::SensorState& sensors_;
  Method& method_;
  const int n_;
  const double dt_;
  const double vel_factor_;
  Eigen::VectorXd vel_limit_, effort_;
  Eigen::VectorXd q_des_, qd_des_, qdd_des_, tau_, tau_prev_;
  ControlInput in_;
  ControlOutput out_;
  sim::Measurement m_, prev_m_;
  Sample sample_;
  bool has_prev_ = false;
  long saturated_steps_ = 0;
  StepState state_;
};

}  // namespace adb::harness
