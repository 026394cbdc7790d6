#include "harness/episode_step.h"

#include <cmath>
#include <sstream>

#include "common/check.h"

namespace adb::harness {

EpisodeStep::EpisodeStep(const sim::ArmModel& arm, const Trajectory& trajectory,
                         sim::BulletPlant* plant, sim::SensorState* sensors, Method* method,
                         double dt, double divergence_velocity_factor)
    : trajectory_(trajectory),
      plant_(*plant),
      sensors_(*sensors),
      method_(*method),
      n_(arm.nq),
      dt_(dt),
      vel_factor_(divergence_velocity_factor),
      vel_limit_(arm.nq),
      effort_(arm.nq),
      q_des_(arm.nq),
      qd_des_(arm.nq),
      qdd_des_(arm.nq),
      tau_(arm.nq),
      tau_prev_(arm.nq) {
  for (int i = 0; i < n_; ++i) vel_limit_[i] = vel_factor_ * arm.joints[i].velocity_limit;
  for (int i = 0; i < n_; ++i) effort_[i] = arm.joints[i].effort_limit;
  state_.q_des = &q_des_;
  state_.measurement = &m_;
  state_.command = &out_;
  state_.tau = &tau_;
  state_.q = &plant_.q();
  state_.sample = &sample_;
  state_.sample_torque = &tau_prev_;
}

void EpisodeStep::SetPayloads(const std::vector<sim::Payload>& payloads) {
  plant_.SetPayloads(payloads);
  method_.SetTruePayloads(payloads);
}

void EpisodeStep::Reset() {
  trajectory_.At(0, q_des_, qd_des_, qdd_des_);
  plant_.Reset(q_des_, qd_des_);
  sensors_.Reset();
  tau_prev_.setZero();
  has_prev_ = false;
}

void EpisodeStep::Reset(const Eigen::VectorXd& q_offset, const Eigen::VectorXd& qd_offset) {
  ADB_CHECK_SIZE(q_offset.size(), n_);
  ADB_CHECK_SIZE(qd_offset.size(), n_);
  trajectory_.At(0, q_des_, qd_des_, qdd_des_);
  // the start state (held in the step buffers, which Run overwrites with the desired state)
  qd_des_ += qd_offset;
  q_des_ += q_offset;
  plant_.Reset(q_des_, qd_des_);
  sensors_.Reset();
  tau_prev_.setZero();
  has_prev_ = false;
}

bool EpisodeStep::Run(long k, const StepCommand& command, StepObserver* observer,
                      std::string* why) {
  const double t = k * dt_;
  // measure
  trajectory_.At(k, q_des_, qd_des_, qdd_des_);
  sensors_.Measure(plant_.q(), plant_.qd(), tau_prev_, dt_, &m_);
  // control
  in_.t = t;
  in_.iteration = command.iteration;
  in_.q = m_.q;
  in_.qd = m_.qd;
  in_.qdd = m_.qdd;
  in_.q_des = q_des_;
  in_.qd_des = qd_des_;
  in_.qdd_des = qdd_des_;
  in_.gain_scale = command.gain_scale;
  in_.feedforward_enabled = command.feedforward;
  in_.training_phase = command.training_phase;
  out_.tau_ff.setZero(n_);
  out_.tau_fb.setZero(n_);
  method_.Control(in_, &out_);
  tau_ = out_.tau_ff + out_.tau_fb;
  // saturate: actuators clip at their effort limits
  bool sat = false;
  for (int i = 0; i < n_; ++i) {
    if (std::abs(tau_[i]) > effort_[i]) {
      tau_[i] = std::copysign(effort_[i], tau_[i]);
      sat = true;
    }
  }
  saturated_steps_ += sat ? 1 : 0;
  // observe: the sample completed by this measurement (previous state, this acceleration, the
  // measured previous torque)
  if (has_prev_) {
    sample_.q = prev_m_.q;
    sample_.qd = prev_m_.qd;
    sample_.qdd = m_.qdd;
    sample_.tau = m_.tau;
  }
  state_.k = k;
  state_.t = t;
  state_.iteration = command.iteration;
  state_.has_sample = has_prev_;
  observer->Observe(state_);
  // step the plant
  prev_m_ = m_;
  has_prev_ = true;
  plant_.Step(tau_);
  tau_prev_ = tau_;
  // check for divergence
  return !Diverged(why);
}

// non-finite state, a joint speed far beyond its limit, or numerical warnings of the method
bool EpisodeStep::Diverged(std::string* why) const {
  if (!plant_.healthy()) {
    *why = "non-finite simulation state";
    return true;
  }
  for (int i = 0; i < n_; ++i) {
    if (std::abs(plant_.qd()[i]) > vel_limit_[i]) {
      std::ostringstream os;
      os << "joint " << (i + 1) << " velocity " << plant_.qd()[i] << " rad/s exceeds "
         << vel_factor_ << " x its limit";
      *why = os.str();
      return true;
    }
  }
  if (method_.warnings() > 0) {
    *why = "the method reported " + std::to_string(method_.warnings()) + " numerical warnings";
    return true;
  }
  return false;
}

}  // namespace adb::harness
