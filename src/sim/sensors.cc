#include "sim/sensors.h"

#include <cmath>
#include <numbers>

#include "common/check.h"

namespace adb::sim {

double AccelerationFilterGain(double cutoff_hz, double dt) {
  return cutoff_hz > 0.0 ? dt / (dt + 1.0 / (2.0 * std::numbers::pi * cutoff_hz)) : 1.0;
}

double AccelerationNoiseStd(const SensorConfig& config, double dt) {
  const double alpha = AccelerationFilterGain(config.qdd_cutoff_hz, dt);
  return std::sqrt(2.0) * config.qd_std / dt * std::sqrt(alpha / (2.0 - alpha));
}

SensorState::SensorState(const SensorConfig& config, int nq, std::uint64_t seed)
    : config_(config),
      nq_(nq),
      q_noise_(seed, "sensor.q"),
      qd_noise_(seed, "sensor.qd"),
      tau_noise_(seed, "sensor.tau"),
      last_qd_(VectorUpTo7d::Zero(nq)),
      qdd_filtered_(VectorUpTo7d::Zero(nq)) {
  for (const double s : {config.q_std, config.qd_std, config.tau_std, config.qdd_cutoff_hz}) {
    ADB_THROW_UNLESS_MSG(std::isfinite(s) && s >= 0.0, "sensor settings must be finite and >= 0");
  }
}

void SensorState::Reset() {
  has_last_ = false;
  qdd_filtered_.setZero();
}

void SensorState::Measure(const Eigen::Ref<const Eigen::VectorXd>& q,
                          const Eigen::Ref<const Eigen::VectorXd>& qd,
                          const Eigen::Ref<const Eigen::VectorXd>& tau, double dt,
                          Measurement* out) {
  ADB_CHECK_SIZE(q.size(), nq_);
  ADB_CHECK_SIZE(qd.size(), nq_);
  ADB_CHECK_SIZE(tau.size(), nq_);
  out->q.resize(nq_);
  out->qd.resize(nq_);
  out->qdd.resize(nq_);
  out->tau.resize(nq_);
  // noisy positions, velocities and torques; a zero deviation draws nothing
  for (int i = 0; i < nq_; ++i) {
    out->q[i] = q[i] + (config_.q_std > 0 ? config_.q_std * q_noise_.Gaussian() : 0.0);
    out->qd[i] = qd[i] + (config_.qd_std > 0 ? config_.qd_std * qd_noise_.Gaussian() : 0.0);
    out->tau[i] = tau[i] + (config_.tau_std > 0 ? config_.tau_std * tau_noise_.Gaussian() : 0.0);
  }
  // acceleration by differentiating the measured velocity, then the low-pass
  if (!has_last_ || !(dt > 0.0)) {
    out->qdd.setZero();
    qdd_filtered_.setZero();
  } else {
    const double alpha = AccelerationFilterGain(config_.qdd_cutoff_hz, dt);
    for (int i = 0; i < nq_; ++i) {
      const double raw = (out->qd[i] - last_qd_[i]) / dt;
      qdd_filtered_[i] += alpha * (raw - qdd_filtered_[i]);
    }
    out->qdd = qdd_filtered_;
  }
  last_qd_ = out->qd;
  has_last_ = true;
}

}  // namespace adb::sim
