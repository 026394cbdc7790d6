#pragma once

/// @file
/// What the controller and the learner see: measured joint positions and velocities with
/// Gaussian noise, accelerations from differentiating the measured velocity (optionally through
/// a first-order low-pass filter), and the applied torque with optional sensor noise. Ground
/// truth stays with the plant. Every noise source has its own stream seeded from the run seed.

#include <cstdint>

#include "common/eigen_types.h"
#include "common/rng.h"

namespace adb::sim {

/// Sensor settings (all standard deviations >= 0).
struct SensorConfig {
  double q_std = 0.0;          // joint position noise [rad]
  double qd_std = 0.0;         // joint velocity noise [rad/s]
  double tau_std = 0.0;        // torque sensor noise [N m]
  double qdd_cutoff_hz = 0.0;  // low-pass cutoff of the differentiated velocity; 0: unfiltered
};

/// The gain per step of the first-order low-pass on the differentiated velocity:
/// dt / (dt + 1 / (2 pi cutoff_hz)), or 1 (unfiltered) for a cutoff of 0.
double AccelerationFilterGain(double cutoff_hz, double dt);

/// The noise level of the estimated acceleration [rad/s^2] for velocity noise `config.qd_std`:
/// the differentiated noise's deviation sqrt(2) qd_std / dt, taken through the low-pass as if
/// it were white, sqrt(alpha / (2 - alpha)) with alpha the filter gain. Exact when unfiltered;
/// with the filter it bounds the true deviation from above (the differences of successive
/// noises are correlated), which suits its use as a floor on the learner's input scales.
double AccelerationNoiseStd(const SensorConfig& config, double dt);

/// One sample of the sensors.
struct Measurement {
  VectorUpTo7d q;    // [rad] (nq)
  VectorUpTo7d qd;   // [rad/s] (nq)
  VectorUpTo7d qdd;  // estimated from measured qd [rad/s^2] (nq)
  VectorUpTo7d tau;  // applied motor torque as measured [N m] (nq)
};

/// The sensors' state: noise streams and the differentiator's memory. One per run.
class SensorState {
 public:
  /// @throws std::exception if a standard deviation is negative or not finite.
  SensorState(const SensorConfig& config, int nq, std::uint64_t seed);

  /// Forgets the previous sample (the next acceleration estimate is 0).
  void Reset();

  /// Measures the true state (q, qd) and the applied torque; dt is the time since the last call.
  void Measure(const Eigen::Ref<const Eigen::VectorXd>& q,
               const Eigen::Ref<const Eigen::VectorXd>& qd,
               const Eigen::Ref<const Eigen::VectorXd>& tau, double dt, Measurement* out);

  const SensorConfig& config() const { return config_; }

 private:
  SensorConfig config_;
  int nq_;
  Rng q_noise_, qd_noise_, tau_noise_;
  VectorUpTo7d last_qd_, qdd_filtered_;
  bool has_last_ = false;
};

}  // namespace adb::sim
