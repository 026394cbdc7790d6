#pragma once

/// @file
/// Online estimation of one rigid body's ten inertial parameters that stays physically
/// consistent: an extended Kalman filter on the log-Cholesky coordinates theta
/// (inertia_param.h), every value of which is a body with a positive-definite pseudo-inertia.
///
///   observation  r = Y pi(theta) + v,    v ~ N(0, diag(sigma_j^2))   (one row per joint)
///   transition   theta' = theta + b (theta_0 - theta) + w,     P' = a^2 P + (1 - a^2) P_0
///
/// with r = tau - c the torque the body explains, Y its regressor (rows x 10, in the order of
/// inertia_param.h), and the prior N(theta_0, P_0) of a nominal body. The transition is a random
/// walk (the continuous analogue of forgetting: a well-excited direction's information settles
/// where what the walk adds balances what the data bring) whose covariance relaxes toward the
/// prior's, 1 - a^2 = q^2 of the way per update, so that a never-excited direction stays at the
/// prior, N(theta_0, P_0), instead of winding up; b (prior_pull, 0 by default) optionally pulls
/// the mean back toward the prior as well. The update is the iterated EKF (Gauss-Newton on the
/// step's MAP objective, `iterations` linearisations), the covariance updated in Joseph form with
/// the innovation covariance factored by Cholesky; a step is limited to `max_step` in every
/// coordinate (a trust region). Optionally each row's observation variance is floored by its
/// innovations' running mean square (noise_memory), so that a residual noisier than assumed
/// (differentiated accelerations, model error) is weighted as it is. Parameters whose value is
/// known (e.g. those a learned regressor holds fixed) can be pinned by pseudo-observations of pi.
///
/// Fixed maximum sizes (rows <= kMaxUpdateRows): no update allocates.

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "estimate/inertia_param.h"
#include "estimate/least_squares.h"

namespace adb::estimate {

struct ConsistentEstimatorOptions {
  /// q: the random walk's standard deviation per update as a share of the prior's (>= 0, < 1).
  double process_std = 1e-2;
  /// Gauss-Newton iterations (linearisations) per update (>= 1; 1: the plain EKF).
  int iterations = 1;
  /// The largest change of any coordinate of theta in one update (> 0).
  double max_step = 0.5;
  /// The share of the distance to the prior mean the transition removes per update, in [0, 1):
  /// 0 (the default) leaves the mean a pure random walk, so that exact data are fitted exactly.
  double prior_pull = 0.0;
  /// The memory, in updates, of each row's innovation variance, which floors that row's
  /// observation variance (the residual's actual spread: sensor noise, model error); 0 (the
  /// default) uses the given standard deviations alone.
  double noise_memory = 0.0;
};

/// The estimator; one per estimation problem; not thread-safe.
class ConsistentInertiaEstimator {
 public:
  /// The prior: the consistent body `prior_mean` and the standard deviations `prior_std` (> 0)
  /// of its log-Cholesky coordinates.
  /// @throws std::invalid_argument if the prior body is not consistent, a standard deviation
  ///         is not positive and finite, or an option is out of range.
  ConsistentInertiaEstimator(const InertialVector& prior_mean, const LogCholeskyVector& prior_std,
                             const ConsistentEstimatorOptions& options);

  /// Pins parameter `k` (0..9, the regressor's order) at `value` with the standard deviation
  /// `std` (> 0), observed with every update. Call before the first update.
  /// @throws std::invalid_argument for k out of range or std not positive.
  void Pin(int k, double value, double std);

  /// Back to the prior.
  void Reset();

  /// One update: the transition, then the observation `r` = `Y` pi + noise of standard
  /// deviations `sigma` (rows each, rows <= kMaxUpdateRows; Y rows x 10). Rows with a non-finite
  /// value or a sigma that is not positive are skipped (counted in skipped()). Allocation-free.
  void Update(const Eigen::Ref<const Eigen::MatrixXd>& Y,
              const Eigen::Ref<const Eigen::VectorXd>& r,
              const Eigen::Ref<const Eigen::VectorXd>& sigma);

  /// The estimated body pi(theta) (always consistent).
  const InertialVector& estimate() const { return pi_; }
  /// The log-Cholesky coordinates and their covariance.
  const LogCholeskyVector& theta() const { return theta_; }
  const Eigen::Matrix<double, 10, 10>& covariance() const { return P_; }
  const LogCholeskyVector& prior_theta() const { return theta0_; }
  long updates() const { return updates_; }
  long skipped() const { return skipped_; }

 private:
  static constexpr int kMaxRows = kMaxUpdateRows + 10;
  using Rows = Eigen::Matrix<double, Eigen::Dynamic, 10, 0, kMaxRows, 10>;
  using RowVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxRows, 1>;
  using RowSquare = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxRows, kMaxRows>;
  using Gain = Eigen::Matrix<double, 10, Eigen::Dynamic, 0, 10, kMaxRows>;

  ConsistentEstimatorOptions options_;
  LogCholeskyVector theta0_, theta_, theta_pred_, step_;
  Eigen::Matrix<double, 10, 10> P0_, P_, A_;
  InertialVector pi_;
  InertialJacobian dpi_;
  // pinned parameters
  int n_pins_ = 0;
  int pin_k_[10] = {};
  double pin_value_[10] = {}, pin_std_[10] = {};
  // per-update scratch
  Rows Yv_, H_, Kt_;
  RowVector r_, sigma_, nu_;
  RowSquare S_;
  // per row of the regressor (joint): the innovations' mean square (noise_memory)
  Eigen::Matrix<double, kMaxUpdateRows, 1> nu2_;
  Gain PHt_, K_;
  Eigen::LLT<RowSquare> llt_;
  double a_ = 1.0;
  long updates_ = 0, skipped_ = 0;
};

}  // namespace adb::estimate
